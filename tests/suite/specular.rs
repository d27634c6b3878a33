//! The delta BSDFs (mirror, smooth dielectric): geometry of the sampled
//! directions (law of reflection, Snell's law, reversibility), Fresnel
//! against closed forms, lobe selection against F by a binomial test, energy
//! (lossless: weight exactly 1 for photons), the η² radiance scaling, total
//! internal reflection and grazing angles stay finite.

use glam::Vec3;
use liar_gpu::bsdf::dielectric::fresnel_dielectric;
use liar_gpu::bsdf::{bsdf_eval, bsdf_is_delta, bsdf_pdf, bsdf_sample};
use liar_gpu::layout::{tags, Material};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::sampling::uniform_sphere;

fn glass(ior: f32, outside: f32) -> Material {
    Material { kind: tags::MATERIAL_DIELECTRIC, albedo: [1.0; 4], params: [ior, outside, 0.0, 0.0], ..Default::default() }
}

fn mirror(r: [f32; 3]) -> Material {
    Material { kind: tags::MATERIAL_MIRROR, albedo: [r[0], r[1], r[2], 0.0], ..Default::default() }
}

/// Random (n, wo) pairs with wo on n's side.
fn frames(count: u32, seed: u32) -> Vec<(Vec3, Vec3)> {
    (0..count)
        .map(|i| {
            let k = rng_key(seed, i, 0);
            let n = uniform_sphere(rng_f32(k, 0), rng_f32(k, 1));
            let wo = uniform_sphere(rng_f32(k, 2), rng_f32(k, 3));
            (n, if wo.dot(n) < 0.0 { -wo } else { wo })
        })
        .collect()
}

#[test]
fn fresnel_matches_closed_forms() {
    // Normal incidence: ((n1 - n2) / (n1 + n2))².
    let (f, c) = fresnel_dielectric(1.0, 1.0, 1.5);
    assert!((f - 0.04).abs() < 1e-6 && (c - 1.0).abs() < 1e-6, "{f} {c}");
    // Brewster's angle: the parallel component vanishes, F = r_perp² / 2.
    let tb = 1.5f32.atan();
    let (f, ct) = fresnel_dielectric(tb.cos(), 1.0, 1.5);
    let (ci, n) = (tb.cos(), 1.5f32);
    let rs = (ci - n * ct) / (ci + n * ct);
    assert!((f - 0.5 * rs * rs).abs() < 1e-6, "Brewster: {f}");
    // Grazing: F → 1. Total internal reflection beyond the critical angle.
    assert!(fresnel_dielectric(1e-6, 1.0, 1.5).0 > 0.999);
    let crit = (1.0f32 / 1.5).asin();
    assert_eq!(fresnel_dielectric((crit + 0.01).cos(), 1.5, 1.0), (1.0, 0.0));
    assert!(fresnel_dielectric((crit - 0.01).cos(), 1.5, 1.0).0 < 1.0);
    // Reciprocity of F across the interface at matched angles.
    let (f_in, ct) = fresnel_dielectric(0.8, 1.0, 1.5);
    let (f_out, _) = fresnel_dielectric(ct, 1.5, 1.0);
    assert!((f_in - f_out).abs() < 1e-5, "{f_in} vs {f_out}");
}

#[test]
fn delta_lobes_are_never_evaluated() {
    for m in [glass(1.5, 1.0), mirror([1.0; 3])] {
        assert!(bsdf_is_delta(&m));
        for (n, wo) in frames(64, 1) {
            let bs = bsdf_sample(&m, n, Vec3::X, wo, true, true, 0.5, 0.5);
            assert!(bs.delta);
            assert_eq!(bsdf_eval(&m, n, Vec3::X, wo, bs.wi), Vec3::ZERO);
            assert_eq!(bsdf_pdf(&m, n, Vec3::X, wo, bs.wi), 0.0);
        }
    }
    let d = Material { kind: tags::MATERIAL_DIFFUSE, albedo: [0.5; 4], ..Default::default() };
    assert!(!bsdf_is_delta(&d) && !bsdf_sample(&d, Vec3::Z, Vec3::X, Vec3::Z, true, true, 0.3, 0.3).delta);
}

#[test]
fn mirror_reflects_about_the_normal_with_its_reflectance() {
    let m = mirror([0.9, 0.5, 0.1]);
    for (n, wo) in frames(1000, 2) {
        let bs = bsdf_sample(&m, n, Vec3::X, wo, true, true, 0.1, 0.9);
        assert!((bs.wi.dot(n) - wo.dot(n)).abs() < 1e-5, "angle of reflection");
        assert!((bs.wi + wo).cross(n).length() < 1e-4 * (bs.wi + wo).length().max(1e-3), "in the plane of incidence");
        assert!((bs.wi.length() - 1.0).abs() < 1e-5);
        assert_eq!(bs.weight, Vec3::new(0.9, 0.5, 0.1));
    }
}

#[test]
fn refraction_obeys_snell_and_reverses() {
    for (front, (ior_in, ior_out)) in [(true, (1.5, 1.0)), (false, (1.5, 1.0)), (true, (1.33, 1.5)), (false, (2.4, 1.2))] {
        let m = glass(ior_in, ior_out);
        let (eta_i, eta_t) = if front { (ior_out, ior_in) } else { (ior_in, ior_out) };
        let mut refracted = 0;
        for (n, wo) in frames(2000, 3) {
            // u = 1 - ε picks refraction whenever F < 1.
            let bs = bsdf_sample(&m, n, Vec3::X, wo, front, false, 0.999_999, 0.0);
            assert!(bs.wi.is_finite() && bs.weight.is_finite() && bs.pdf.is_finite());
            if bs.wi.dot(n) >= 0.0 {
                // Total internal reflection.
                let sin_o = (1.0 - wo.dot(n).powi(2)).max(0.0).sqrt();
                assert!(eta_i * sin_o >= eta_t * (1.0 - 1e-4), "reflected although below the critical angle");
                continue;
            }
            refracted += 1;
            let sin_o = wo.cross(n).length();
            let sin_i = bs.wi.cross(n).length();
            assert!((eta_i * sin_o - eta_t * sin_i).abs() < 2e-4, "Snell: {} vs {}", eta_i * sin_o, eta_t * sin_i);
            // Seen from wi's side (normal -n, the other medium), refraction
            // leads back to wo.
            let back = bsdf_sample(&m, -n, Vec3::X, bs.wi, !front, false, 0.999_999, 0.0);
            if back.wi.dot(n) > 0.0 {
                assert!((back.wi - wo).length() < 1e-3, "reversibility: {} vs {}", back.wi, wo);
            }
        }
        assert!(refracted > 200, "{refracted} refracted");
    }
}

#[test]
fn lobe_choice_follows_fresnel_and_photons_keep_their_power() {
    // For photons (radiance = false) every sample's weight is exactly 1, so
    // E[weight] = 1: a lossless interface. The reflected fraction is F,
    // checked by a binomial z-test per angle.
    let m = glass(1.5, 1.0);
    let n = Vec3::Z;
    for (i, cos_o) in [1.0f32, 0.7, 0.3, 0.05].into_iter().enumerate() {
        let wo = Vec3::new((1.0 - cos_o * cos_o).sqrt(), 0.0, cos_o);
        for front in [true, false] {
            let (f, _) = if front { fresnel_dielectric(cos_o, 1.0, 1.5) } else { fresnel_dielectric(cos_o, 1.5, 1.0) };
            let count = 200_000u32;
            let mut reflected = 0u32;
            for s in 0..count {
                let k = rng_key(40 + i as u32, s, front as u32);
                let bs = bsdf_sample(&m, n, Vec3::X, wo, front, false, rng_f32(k, 0), rng_f32(k, 1));
                assert_eq!(bs.weight, Vec3::ONE);
                let expected_pdf = if bs.wi.z > 0.0 { f } else { 1.0 - f };
                assert!((bs.pdf - expected_pdf).abs() < 1e-6);
                reflected += (bs.wi.z > 0.0) as u32;
            }
            let p = reflected as f64 / count as f64;
            let sd = (f as f64 * (1.0 - f as f64) / count as f64).sqrt().max(1e-9);
            assert!((p - f as f64).abs() <= 4.5 * sd + 1e-9, "cos {cos_o} front {front}: reflected {p} vs F {f}");
        }
    }
}

#[test]
fn camera_paths_scale_radiance_by_eta_squared_on_refraction() {
    let m = glass(1.5, 1.0);
    let n = Vec3::Z;
    let wo = Vec3::new(0.6, 0.0, 0.8);
    // Entering glass from air: (1 / 1.5)²; leaving: 1.5².
    let into = bsdf_sample(&m, n, Vec3::X, wo, true, true, 0.999, 0.0);
    assert!(into.wi.z < 0.0 && (into.weight.x - 1.0 / 2.25).abs() < 1e-6, "{}", into.weight);
    let out = bsdf_sample(&m, n, Vec3::X, Vec3::new(0.3, 0.0, 0.954).normalize(), false, true, 0.999, 0.0);
    assert!(out.wi.z < 0.0 && (out.weight.x - 2.25).abs() < 1e-5, "{}", out.weight);
    // Reflection is never scaled.
    assert_eq!(bsdf_sample(&m, n, Vec3::X, wo, true, true, 0.0, 0.0).weight, Vec3::ONE);
}

#[test]
fn total_internal_reflection_and_grazing_stay_finite() {
    let m = glass(1.5, 1.0);
    let n = Vec3::Z;
    for cos_o in [0.0f32, 1e-30, 1e-12, 1e-7, 1e-3, 0.5, 1.0] {
        let wo = Vec3::new((1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o).normalize();
        for front in [true, false] {
            for u in [0.0, 0.5, 0.999_999] {
                for radiance in [true, false] {
                    let bs = bsdf_sample(&m, n, Vec3::X, wo, front, radiance, u, 0.5);
                    assert!(bs.wi.is_finite() && bs.weight.is_finite() && bs.pdf.is_finite() && bs.pdf > 0.0, "cos {cos_o}: {bs:?}");
                    assert!((bs.wi.length() - 1.0).abs() < 1e-4);
                }
            }
        }
    }
    // From inside beyond the critical angle every sample reflects.
    let wo = Vec3::new(0.9, 0.0, (1.0f32 - 0.81).sqrt());
    for u in [0.0, 0.5, 0.999_999] {
        let bs = bsdf_sample(&m, n, Vec3::X, wo, false, true, u, 0.0);
        assert!(bs.wi.z > 0.0 && bs.pdf == 1.0 && bs.weight == Vec3::ONE);
    }
}
