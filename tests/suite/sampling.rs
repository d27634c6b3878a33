//! Sampling routines (TESTING.md §1–3): chi-square goodness of fit of the
//! diffuse BSDF and the sphere warp against their pdfs, `sample` agreeing with
//! `eval`/`pdf`, and the energy bound E[f·cos/pdf] ≤ 1.01.

use std::f64::consts::PI;

use glam::Vec3;
use liar_gpu::bsdf::{bsdf_eval, bsdf_pdf, bsdf_sample};
use liar_gpu::layout::{tags, Material};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::sampling::uniform_sphere;

use crate::chi2::{alpha, bin, chi2_pvalue, expected_counts, PHI_BINS, THETA_BINS};

const SAMPLES: u32 = 1_000_000;

fn diffuse(albedo: f32) -> Material {
    Material { kind: tags::MATERIAL_DIFFUSE, albedo: [albedo, albedo, albedo, 0.0], ..Default::default() }
}

/// Expected counts of SAMPLES samples, 4×4 sub-samples per bin.
fn expected(n: Vec3, pdf: impl Fn(Vec3) -> f64) -> Vec<f64> {
    expected_counts(n, pdf, SAMPLES, 4)
}

fn normals() -> Vec<Vec3> {
    (0..4u32).map(|i| {
        let k = rng_key(99, i, 0);
        uniform_sphere(rng_f32(k, 0), rng_f32(k, 1))
    }).collect()
}

#[test]
fn diffuse_sampling_matches_its_pdf() {
    let m = diffuse(0.7);
    let ns = normals();
    for (run, &n) in ns.iter().enumerate() {
        let wo = n;
        let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
        for s in 0..SAMPLES {
            let k = rng_key(50 + run as u32, s, 1);
            let bs = bsdf_sample(&m, n, Vec3::X, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
            if bs.pdf > 0.0 {
                observed[bin(n, bs.wi)] += 1.0;
            }
        }
        let e = expected(n, |d| bsdf_pdf(&m, n, Vec3::X, wo, d) as f64);
        let total: f64 = e.iter().sum::<f64>() / SAMPLES as f64;
        assert!(total <= 1.1, "pdf integrates to {total}");
        let p = chi2_pvalue(&observed, &e);
        assert!(p > alpha(ns.len()), "n = {n}: chi-square p-value {p:.3e}");
    }
}

#[test]
fn uniform_sphere_is_uniform() {
    let n = Vec3::new(0.3, -0.5, 0.81).normalize();
    let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
    for s in 0..SAMPLES {
        let k = rng_key(6, s, 1);
        observed[bin(n, uniform_sphere(rng_f32(k, 0), rng_f32(k, 1)))] += 1.0;
    }
    let e = expected(n, |_| 1.0 / (4.0 * PI));
    let p = chi2_pvalue(&observed, &e);
    assert!(p > 0.01, "chi-square p-value {p:.3e}");
}

#[test]
fn a_wrong_pdf_is_caught() {
    // The test has power: cosine samples against a uniform-hemisphere pdf fail.
    let m = diffuse(0.7);
    let n = Vec3::Z;
    let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
    for s in 0..SAMPLES {
        let k = rng_key(7, s, 1);
        observed[bin(n, bsdf_sample(&m, n, Vec3::X, n, true, true, rng_f32(k, 0), rng_f32(k, 1)).wi)] += 1.0;
    }
    let e = expected(n, |d| if d.z > 0.0 { 1.0 / (2.0 * PI) } else { 0.0 });
    assert!(chi2_pvalue(&observed, &e) < 1e-6);
}

#[test]
fn sample_agrees_with_eval_and_pdf_and_conserves_energy() {
    let m = diffuse(1.0);
    for (i, &n) in normals().iter().enumerate() {
        let wo = (n + Vec3::new(0.2, 0.1, -0.3)).normalize();
        let n = if n.dot(wo) < 0.0 { -n } else { n };
        let mut energy = 0.0f64;
        let count = 16_384;
        for s in 0..count {
            let k = rng_key(8, i as u32, s);
            let bs = bsdf_sample(&m, n, Vec3::X, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
            if bs.pdf <= 0.0 {
                continue;
            }
            energy += bs.weight.x as f64;
            if s < 20 {
                let f = bsdf_eval(&m, n, Vec3::X, wo, bs.wi);
                let pdf = bsdf_pdf(&m, n, Vec3::X, wo, bs.wi);
                assert!((pdf - bs.pdf).abs() <= 1e-4 * pdf, "pdf {pdf} vs sampled {}", bs.pdf);
                let w = f / pdf;
                assert!((w - bs.weight).abs().max_element() <= 1e-4 * w.max_element().max(1e-6), "weight {w} vs {}", bs.weight);
            }
        }
        let mean = energy / count as f64;
        assert!(mean <= 1.01, "E[f cos / pdf] = {mean} for albedo 1");
        assert!(mean > 0.99, "albedo 1 should reflect everything: {mean}");
    }
}
