//! The glossy and layered BSDFs (conductor, thin dielectric, plastic,
//! Ashikhmin–Shirley) on the CPU: chi-square goodness of fit of every
//! sampler at several incident angles, roughnesses and anisotropies against
//! its pdf, sample/eval/pdf consistency, energy bounds in a white furnace,
//! reciprocity, Fresnel and thin-pane closed forms and limits, and finite
//! values at grazing and degenerate inputs. `materials_gpu` in gpu.rs runs
//! the WGSL twins on the same inputs.

use glam::Vec3;
use liar_gpu::bsdf::fresnel::{fresnel_conductor, fresnel_polarized};
use liar_gpu::bsdf::thin_dielectric::thin_dielectric_rt;
use liar_gpu::bsdf::{bsdf_eval, bsdf_is_delta, bsdf_pdf, bsdf_sample};
use liar_gpu::layout::{tags, Material};
use liar_gpu::rng::{rng_f32, rng_key};

use crate::chi2::{alpha, bin, chi2_pvalue, expected_counts, PHI_BINS, THETA_BINS};

pub fn conductor(alpha: [f32; 2]) -> Material {
    // Gold.
    Material {
        kind: tags::MATERIAL_CONDUCTOR,
        albedo: [0.143119, 0.374957, 1.44248, 0.0],
        extra: [3.98316, 2.38572, 1.60322, 0.0],
        params: [alpha[0], alpha[1], 0.0, 0.0],
        ..Default::default()
    }
}

pub fn plastic(albedo: f32, ior: f32, alpha: f32) -> Material {
    liar_gpu::bsdf::plastic::plastic_material([albedo, albedo * 0.8, albedo * 0.6], ior, alpha)
}

fn white_plastic(alpha: f32) -> Material {
    let mut m = plastic(1.0, 1.5, alpha);
    m.albedo = [1.0, 1.0, 1.0, 0.0];
    m
}

pub fn ashikhmin_shirley(rd: f32, rs: f32, nu: f32, nv: f32) -> Material {
    Material {
        kind: tags::MATERIAL_ASHIKHMIN_SHIRLEY,
        albedo: [rd, rd, rd, 0.0],
        extra: [rs, rs, rs, 0.0],
        params: [nu, nv, 0.0, 0.0],
        ..Default::default()
    }
}

pub fn thin(ior: f32, tau: [f32; 3]) -> Material {
    Material { kind: tags::MATERIAL_THIN_DIELECTRIC, albedo: [tau[0], tau[1], tau[2], 0.0], params: [ior, 0.0, 0.0, 0.0], ..Default::default() }
}

/// The glossy configurations every sampler test runs: (name, material).
pub fn glossy() -> Vec<(&'static str, Material)> {
    vec![
        ("conductor α 0.3", conductor([0.3, 0.3])),
        ("conductor α 0.15", conductor([0.15, 0.15])),
        ("conductor α [0.1, 0.4]", conductor([0.1, 0.4])),
        ("plastic α 0.2", plastic(0.6, 1.5, 0.2)),
        ("plastic smooth", plastic(0.5, 1.5, 0.0)),
        ("ashikhmin-shirley 20/20", ashikhmin_shirley(0.5, 0.3, 20.0, 20.0)),
        ("ashikhmin-shirley 10/200", ashikhmin_shirley(0.4, 0.5, 10.0, 200.0)),
    ]
}

/// Incident directions in the frame n = +Z, dp/du = +X, by cos θo.
pub const COS_O: [f32; 3] = [0.95, 0.6, 0.2];

pub fn wo_at(cos_o: f32) -> Vec3 {
    let s = (1.0 - cos_o * cos_o).sqrt();
    Vec3::new(s * 0.3f32.cos(), s * 0.3f32.sin(), cos_o)
}

const N: Vec3 = Vec3::Z;
const DPDU: Vec3 = Vec3::X;
const SAMPLES: u32 = 400_000;

/// Chi-square of sampled directions (the non-delta ones) against the pdf,
/// for `samples` directions from `sample(k)`; asserts p > `alpha` and that
/// the pdf integrates to at most one.
pub fn check_chi2(name: &str, m: &Material, wo: Vec3, dirs: impl Iterator<Item = Option<Vec3>>, samples: u32, alpha: f64) {
    let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
    for d in dirs.flatten() {
        observed[bin(N, d)] += 1.0;
    }
    let e = expected_counts(N, |d| bsdf_pdf(m, N, DPDU, wo, d) as f64, samples, 8);
    let total: f64 = e.iter().sum::<f64>() / samples as f64;
    assert!(total <= 1.01, "{name}: the pdf integrates to {total}");
    let p = chi2_pvalue(&observed, &e);
    assert!(p > alpha, "{name}, wo = {wo}: chi-square p-value {p:.3e}");
}

#[test]
fn every_glossy_sampler_matches_its_pdf() {
    let configs = glossy();
    let runs = configs.len() * COS_O.len();
    for (c, (name, m)) in configs.iter().enumerate() {
        for (a, &co) in COS_O.iter().enumerate() {
            let wo = wo_at(co);
            let dirs = (0..SAMPLES).map(|s| {
                let k = rng_key(300 + (c * 3 + a) as u32, s, 1);
                let bs = bsdf_sample(m, N, DPDU, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
                (bs.pdf > 0.0 && !bs.delta).then_some(bs.wi)
            });
            check_chi2(&format!("{name} cos θo {co}"), m, wo, dirs, SAMPLES, alpha(runs));
        }
    }
}

/// The chi-square test has power: Ashikhmin–Shirley's half vectors checked
/// against a pdf with an extra cos θh (the kind of slip the issue found in
/// LiAR's Phong lobe) fail it.
#[test]
fn a_half_vector_pdf_off_by_cos_theta_h_is_caught() {
    let m = ashikhmin_shirley(0.0, 1.0, 20.0, 20.0);
    let wo = wo_at(0.8);
    let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
    for s in 0..SAMPLES {
        let k = rng_key(11, s, 1);
        let bs = bsdf_sample(&m, N, DPDU, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
        if bs.pdf > 0.0 {
            observed[bin(N, bs.wi)] += 1.0;
        }
    }
    let wrong = |d: Vec3| {
        let h = (wo + d).normalize();
        bsdf_pdf(&m, N, DPDU, wo, d) as f64 * h.z as f64 * 1.1
    };
    let e = expected_counts(N, wrong, SAMPLES, 8);
    assert!(chi2_pvalue(&observed, &e) < 1e-6);
}

#[test]
fn sample_agrees_with_eval_and_pdf() {
    for (name, m) in glossy() {
        for &co in &COS_O {
            let wo = wo_at(co);
            for s in 0..2000 {
                let k = rng_key(21, s, 0);
                let bs = bsdf_sample(&m, N, DPDU, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
                if bs.pdf <= 0.0 || bs.delta {
                    continue;
                }
                let (f, pdf) = (bsdf_eval(&m, N, DPDU, wo, bs.wi), bsdf_pdf(&m, N, DPDU, wo, bs.wi));
                assert!((pdf - bs.pdf).abs() <= 1e-3 * pdf, "{name}: pdf {pdf} vs sampled {}", bs.pdf);
                let w = f / pdf;
                assert!((w - bs.weight).abs().max_element() <= 1e-3 * w.max_element().max(1e-4), "{name}: weight {w} vs {}", bs.weight);
            }
        }
    }
}

/// E[f·cos/pdf] over the sampled directions (delta lobes included) with
/// its standard error, per channel mean.
fn albedo_estimate(m: &Material, wo: Vec3, count: u32, seed: u32) -> (f64, f64) {
    let (mut sum, mut sq) = (0.0f64, 0.0f64);
    for s in 0..count {
        let k = rng_key(seed, s, 0);
        let bs = bsdf_sample(m, N, DPDU, wo, true, false, rng_f32(k, 0), rng_f32(k, 1));
        let w = if bs.pdf > 0.0 { (bs.weight.x + bs.weight.y + bs.weight.z) as f64 / 3.0 } else { 0.0 };
        assert!(w.is_finite() && w >= 0.0, "weight {w}");
        sum += w;
        sq += w * w;
    }
    let mean = sum / count as f64;
    let var = (sq / count as f64 - mean * mean).max(0.0);
    (mean, (var / count as f64).sqrt())
}

#[test]
fn white_furnace_energy_bounds() {
    let count = 100_000;
    let mut cases = glossy();
    cases.push(("white plastic", white_plastic(0.0)));
    cases.push(("white rough plastic", white_plastic(0.3)));
    cases.push(("smooth gold", conductor([0.0, 0.0])));
    for (name, m) in &cases {
        for &co in &COS_O {
            let (e, se) = albedo_estimate(m, wo_at(co), count, 31);
            assert!(e <= 1.0 + 3.0 * se + 1e-3, "{name} at cos θo {co}: E[f cos/pdf] = {e} ± {se} exceeds 1");
        }
    }
    // Lossless: a clear pane reflects and transmits everything, at any angle
    // and index, exactly per sample.
    for ior in [1.2f32, 1.5, 2.4] {
        for &co in &[1.0f32, 0.7, 0.3, 0.01] {
            let (e, se) = albedo_estimate(&thin(ior, [1.0; 3]), wo_at(co), 20_000, 32);
            assert!((e - 1.0).abs() < 1e-5 && se < 1e-5, "clear pane ior {ior}, cos θo {co}: {e} ± {se}");
        }
    }
    // A white base under a clear coat loses little (only the coat's rough
    // lobe's masking, none when smooth): within 3 % of one.
    for &co in &COS_O {
        let (e, _) = albedo_estimate(&white_plastic(0.0), wo_at(co), count, 33);
        eprintln!("white smooth plastic at cos θo {co}: albedo {e:.4}");
        assert!(e > 0.97, "white smooth plastic at cos θo {co} reflects only {e}");
    }
}

#[test]
fn reciprocity() {
    let mut cases = glossy();
    cases.retain(|(n, _)| !n.contains("smooth"));
    cases.push(("plastic smooth (diffuse part)", plastic(0.5, 1.5, 0.0)));
    for (name, m) in cases {
        for s in 0..500 {
            let k = rng_key(41, s, 0);
            let a = liar_gpu::sampling::cosine_hemisphere(rng_f32(k, 0), rng_f32(k, 1));
            let b = liar_gpu::sampling::cosine_hemisphere(rng_f32(k, 2), rng_f32(k, 3));
            if a.z < 1e-3 || b.z < 1e-3 {
                continue;
            }
            // eval returns f·cos θi: divide it out on both sides.
            let fab = bsdf_eval(&m, N, DPDU, a, b) / b.z;
            let fba = bsdf_eval(&m, N, DPDU, b, a) / a.z;
            let tol = 1e-3 * fab.max_element().max(fba.max_element()).max(1e-6);
            assert!((fab - fba).abs().max_element() <= tol, "{name}: f(a, b) = {fab} but f(b, a) = {fba}");
        }
    }
}

#[test]
fn conductor_fresnel_matches_closed_forms() {
    let (eta, k) = (Vec3::new(0.2, 0.9, 1.1), Vec3::new(3.9, 2.4, 2.1));
    let f0 = fresnel_conductor(1.0, eta, k);
    let want = ((eta - 1.0) * (eta - 1.0) + k * k) / ((eta + 1.0) * (eta + 1.0) + k * k);
    assert!((f0 - want).abs().max_element() < 1e-5, "normal incidence {f0} vs {want}");
    assert!(fresnel_conductor(1e-4, eta, k).min_element() > 0.99, "grazing incidence must reflect everything");
    // k = 0 is a dielectric interface seen from outside.
    for c in [0.9f32, 0.5, 0.1] {
        let fc = fresnel_conductor(c, Vec3::splat(1.5), Vec3::ZERO);
        let fd = liar_gpu::bsdf::dielectric::fresnel_dielectric(c, 1.0, 1.5).0;
        assert!((fc.x - fd).abs() < 1e-5, "cos {c}: conductor {} vs dielectric {fd}", fc.x);
    }
}

#[test]
fn thin_dielectric_limits() {
    let r1 = |c: f32, ior: f32| {
        let (rs, rp, _) = fresnel_polarized(c, 1.0, ior);
        (rs, rp)
    };
    for &c in &[1.0f32, 0.8, 0.4, 0.05] {
        // τ = 1: lossless.
        let (r, t) = thin_dielectric_rt(&thin(1.5, [1.0; 3]), c);
        assert!(((r + t) - Vec3::ONE).abs().max_element() < 1e-6, "τ = 1 at cos {c}: R + T = {}", r + t);
        // τ < 1 absorbs.
        let (r, t) = thin_dielectric_rt(&thin(1.5, [0.5, 0.8, 0.95]), c);
        assert!((r + t).max_element() < 1.0 && (r + t).min_element() > 0.0, "R + T = {}", r + t);
        // τ → 0: only the first surface reflects, per polarisation.
        let (r, t) = thin_dielectric_rt(&thin(1.5, [0.0; 3]), c);
        let (rs, rp) = r1(c, 1.5);
        assert!((r - Vec3::splat(0.5 * (rs + rp))).abs().max_element() < 1e-6 && t.max_element() < 1e-6, "τ = 0: R {r} T {t}");
    }
    // Normal incidence closed form: r = ((n − 1)/(n + 1))², t = τ.
    let (n, tau) = (1.5f32, 0.7f32);
    let r = ((n - 1.0) / (n + 1.0)).powi(2);
    let want_r = r + (1.0 - r).powi(2) * r * tau * tau / (1.0 - r * r * tau * tau);
    let want_t = (1.0 - r).powi(2) * tau / (1.0 - r * r * tau * tau);
    let (rr, tt) = thin_dielectric_rt(&thin(n, [tau; 3]), 1.0);
    assert!((rr.x - want_r).abs() < 1e-6 && (tt.x - want_t).abs() < 1e-6, "{rr} {tt} vs {want_r} {want_t}");
    // Grazing: everything is reflected.
    assert!(thin_dielectric_rt(&thin(1.5, [1.0; 3]), 1e-5).0.min_element() > 0.999);
    // Beer's law grows with the path: at 60° the pane absorbs more than at 0°.
    let a0 = 1.0 - { let (r, t) = thin_dielectric_rt(&thin(1.5, [0.5; 3]), 1.0); (r + t).x };
    let a60 = 1.0 - { let (r, t) = thin_dielectric_rt(&thin(1.5, [0.5; 3]), 0.5); (r + t).x };
    assert!(a60 > a0, "absorption at 60° {a60} should exceed {a0}");
    // Transmission goes straight through, without η² scaling, on both paths.
    let m = thin(1.5, [1.0; 3]);
    assert!(bsdf_is_delta(&m));
    let wo = wo_at(0.6);
    for radiance in [true, false] {
        let bs = bsdf_sample(&m, N, DPDU, wo, true, radiance, 0.999_999, 0.0);
        assert!((bs.wi + wo).length() < 1e-6 && bs.delta, "{:?}", bs.wi);
    }
}

#[test]
fn grazing_and_degenerate_inputs_stay_finite() {
    let mut cases = glossy();
    cases.push(("tiny α", conductor([1e-5, 0.2])));
    cases.push(("huge exponents", ashikhmin_shirley(0.5, 0.5, 1e6, 1.0)));
    cases.push(("pane", thin(1.5, [0.3; 3])));
    cases.push(("smooth gold", conductor([0.0, 0.0])));
    let wos = [Vec3::Z, Vec3::new(1.0, 0.0, 1e-6).normalize(), Vec3::new(0.0, 1.0, 1e-7).normalize(), wo_at(1e-4)];
    for (name, m) in &cases {
        for &wo in &wos {
            for s in 0..200 {
                let k = rng_key(51, s, 0);
                let (u, v) = if s == 0 { (0.0, 0.0) } else if s == 1 { (0.999_999_94, 0.999_999_94) } else { (rng_f32(k, 0), rng_f32(k, 1)) };
                let bs = bsdf_sample(m, N, DPDU, wo, true, true, u, v);
                assert!(bs.weight.is_finite() && bs.pdf.is_finite() && bs.pdf >= 0.0 && bs.weight.min_element() >= 0.0, "{name} wo {wo} u {u} v {v}: {bs:?}");
                if bs.pdf > 0.0 {
                    assert!(bs.wi.is_finite() && (bs.wi.length() - 1.0).abs() < 1e-3, "{name}: wi {:?}", bs.wi);
                }
                let d = liar_gpu::sampling::uniform_sphere(u, v);
                let f = bsdf_eval(m, N, DPDU, wo, d);
                let p = bsdf_pdf(m, N, DPDU, wo, d);
                assert!(f.is_finite() && f.min_element() >= 0.0 && p.is_finite() && p >= 0.0, "{name}: eval {f} pdf {p}");
            }
        }
    }
}

/// The WGSL twins on the GPU: every configuration above plus the delta ones
/// (a pane, smooth gold), at the three incident angles, 60,000 samples each.
/// Each sample, eval and pdf equals the CPU's (TESTING.md tier 1, skipping
/// u within 1e-4 of a lobe boundary, where rounding may pick the other lobe
/// on one side), and the GPU's own samples pass the chi-square test against
/// the pdf.
#[test]
fn the_wgsl_twins_agree_and_their_samples_match_the_pdf() {
    use liar_gpu::gpu::compose::Features;
    use liar_gpu::gpu::kernels;
    let Some(ctx) = crate::gpu::gpu() else { return };
    let mut configs = glossy();
    configs.push(("pane", thin(1.5, [0.6, 0.8, 1.0])));
    configs.push(("smooth gold", conductor([0.0, 0.0])));
    let mut data = liar_gpu::scene_data::build_scene(&crate::common::load("scenes/furnace.toml"));
    data.materials = configs.iter().map(|c| c.1).collect();
    let per = 60_000u32;
    let total = per * 3 * configs.len() as u32;
    let mut frame = data.frame;
    frame.width = total;
    frame.height = per;
    frame.seed = 77;
    let features = Features::of_scene(&data);
    for f in ["MAT_CONDUCTOR", "MAT_PLASTIC", "MAT_ASHIKHMIN_SHIRLEY", "MAT_THIN_DIELECTRIC"] {
        assert!(features.0.contains(f), "{f}");
    }
    let out = crate::gpu::run(ctx, &data, kernels::BSDF_TEST, frame, total as u64 * 48, (total.div_ceil(64), 1));
    let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
    let close = |c: f32, gv: f32| (c - gv).abs() <= 2e-3 + 2e-3 * c.abs();
    let mut compared = 0u32;
    let runs = (configs.len() - 2) * 3;
    for (ci, (name, m)) in configs.iter().enumerate() {
        for (a, &co) in COS_O.iter().enumerate() {
            let wo = wo_at(co);
            let c = (ci * 3 + a) as u32;
            let mut gpu_dirs = Vec::with_capacity(per as usize);
            for s in 0..per {
                let i = c * per + s;
                let r = &g[3 * i as usize..3 * i as usize + 3];
                let key = rng_key(frame.seed, i, 0);
                let (u, v) = (rng_f32(key, 0), rng_f32(key, 1));
                let bs = bsdf_sample(m, N, DPDU, wo, true, true, u, v);
                let gpu_delta = r[1][3] > 0.5;
                gpu_dirs.push((r[0][3] > 0.0 && !gpu_delta).then(|| Vec3::new(r[0][0], r[0][1], r[0][2])));
                let d = liar_gpu::sampling::uniform_sphere(rng_f32(key, 2), rng_f32(key, 3));
                let (fe, pe) = (bsdf_eval(m, N, DPDU, wo, d), bsdf_pdf(m, N, DPDU, wo, d));
                let ev = [fe.x, fe.y, fe.z, pe];
                for k in 0..4 {
                    assert!(close(ev[k], r[2][k]), "{name} cos θo {co} input {s}: eval/pdf[{k}] cpu {} gpu {}", ev[k], r[2][k]);
                }
                // Near a lobe boundary the two sides may pick different lobes.
                let boundary = lobe_boundaries(m, wo).iter().any(|&b| (u - b).abs() < 1e-4);
                if boundary || bs.pdf <= 0.0 || r[0][3] <= 0.0 {
                    continue;
                }
                assert_eq!(bs.delta, gpu_delta, "{name} input {s}: delta");
                let cv = [bs.wi.x, bs.wi.y, bs.wi.z, bs.pdf, bs.weight.x, bs.weight.y, bs.weight.z];
                let gv = [r[0][0], r[0][1], r[0][2], r[0][3], r[1][0], r[1][1], r[1][2]];
                for k in 0..7 {
                    assert!(close(cv[k], gv[k]), "{name} cos θo {co} input {s} (u {u}, v {v}): sample[{k}] cpu {} gpu {}", cv[k], gv[k]);
                }
                compared += 1;
            }
            if ci < configs.len() - 2 {
                check_chi2(&format!("GPU {name} cos θo {co}"), m, wo, gpu_dirs.into_iter(), per, alpha(runs));
            }
        }
    }
    assert!(compared as f64 > 0.95 * total as f64, "only {compared} of {total} samples compared");
}

/// The values of u at which a sampler switches lobes (or quadrants).
fn lobe_boundaries(m: &Material, wo: Vec3) -> Vec<f32> {
    let mut b = vec![0.25, 0.5, 0.75];
    let f = liar_gpu::bsdf::dielectric::fresnel_dielectric(wo.z, 1.0, m.params[0]).0;
    let d = (m.albedo[0] + m.albedo[1] + m.albedo[2]) / 3.0;
    b.push(f / (f + (1.0 - f) * d));
    let s = (m.extra[0] + m.extra[1] + m.extra[2]) / 3.0;
    let ps = s / (s + d * (1.0 - s));
    b.extend([ps, ps * 0.25, ps * 0.5, ps * 0.75]);
    let (r, t) = thin_dielectric_rt(m, wo.z);
    let (mr, mt) = (r.dot(Vec3::ONE), t.dot(Vec3::ONE));
    b.push(mr / (mr + mt));
    b
}

/// The rough plastic's coat transmittance table T(θ) (built on the host from
/// visible-normal samples of the GGX lobe) against 1 − the lobe's albedo by
/// direct quadrature of the evaluated lobe over the hemisphere (a black
/// base leaves only the lobe in `plastic_eval`). The same values come out
/// of an independent numpy integral (scripts/roughplastic_transmittance.py:
/// T(1) = 0.96092, T(cos 80°) = 0.80011); Mitsuba 3's roughplastic implies
/// 0.9587 and about 0.73 there, which is why our rough plastic is brighter
/// than Mitsuba's at grazing angles (docs/gallery.md).
#[test]
fn rough_plastic_transmittance_table_matches_quadrature() {
    use liar_gpu::bsdf::plastic::{plastic_eval, plastic_material, plastic_rough_tables, T_NODES};
    let (ior, alpha) = (1.5, 0.15);
    let (table, _) = plastic_rough_tables(ior, alpha);
    let black = plastic_material([0.0; 3], ior, alpha);
    for (k, &t) in table.iter().enumerate().skip(1) {
        let s = k as f32 / (T_NODES - 1) as f32;
        let co = s * s;
        let wo = Vec3::new((1.0 - co * co).sqrt(), 0.0, co);
        // Midpoint rule in (cos θi, φ); the lobe (α = 0.15) spans many cells.
        let (nm, np) = (700, 1400);
        let mut sum = 0.0f64;
        for i in 0..nm {
            let mu = (i as f32 + 0.5) / nm as f32;
            let st = (1.0 - mu * mu).sqrt();
            for j in 0..np {
                let phi = (j as f32 + 0.5) / np as f32 * std::f32::consts::TAU;
                let wi = Vec3::new(st * phi.cos(), st * phi.sin(), mu);
                sum += plastic_eval(&black, Vec3::Z, wo, wi).x as f64;
            }
        }
        let albedo = sum * std::f64::consts::TAU / (nm * np) as f64;
        let quad = 1.0 - albedo;
        assert!((t as f64 - quad).abs() < 1.5e-3, "T(cos θ = {co}): table {t}, quadrature {quad}");
    }
}

/// Ashikhmin–Shirley against a second, literal transcription of the paper's
/// equations (Ashikhmin & Shirley 2000, eqs. 4 and 5, with φh measured by
/// atan2 from the tangent given as ∂p/∂u, and k the outgoing direction),
/// at random direction pairs in a tilted frame; the BSDF returns f·cos θi.
/// Mitsuba 3 has no such BRDF, so this and the sampler's chi-square test
/// stand in for an outside reference.
#[test]
fn ashikhmin_shirley_matches_the_papers_equations() {
    use liar_gpu::bsdf::ashikhmin_shirley::ashikhmin_shirley_eval;
    use std::f64::consts::PI;
    let n = Vec3::new(0.3, 0.9, -0.2).normalize();
    let dpdu = Vec3::new(1.0, 0.1, 0.4);
    let u = (dpdu - n * n.dot(dpdu)).normalize();
    let v = n.cross(u);
    let (rd, rs, nu, nv) = (0.45f64, 0.3f64, 12.0f64, 180.0f64);
    let m = Material { albedo: [rd as f32; 4], extra: [rs as f32; 4], ..ashikhmin_shirley(0.0, 0.0, nu as f32, nv as f32) };
    let mut checked = 0;
    for i in 0..4000u32 {
        let k = rng_key(77, i, 0);
        let d = |a: u32| liar_gpu::sampling::uniform_sphere(rng_f32(k, a), rng_f32(k, a + 1));
        let (k1, k2) = (d(0), d(2));
        let (c1, c2) = (n.dot(k1) as f64, n.dot(k2) as f64);
        if c1 <= 0.01 || c2 <= 0.01 {
            continue;
        }
        let h = (k1 + k2).normalize();
        let nh = n.dot(h) as f64;
        let phi = (h.dot(v) as f64).atan2(h.dot(u) as f64);
        let hk = h.dot(k1) as f64;
        let fresnel = rs + (1.0 - rs) * (1.0 - hk).powi(5);
        let spec = ((nu + 1.0) * (nv + 1.0)).sqrt() / (8.0 * PI) * nh.powf(nu * phi.cos().powi(2) + nv * phi.sin().powi(2)) / (hk * c1.max(c2)) * fresnel;
        let diff = 28.0 * rd / (23.0 * PI) * (1.0 - rs) * (1.0 - (1.0 - c1 / 2.0).powi(5)) * (1.0 - (1.0 - c2 / 2.0).powi(5));
        let want = (spec + diff) * c2;
        let got = ashikhmin_shirley_eval(&m, n, dpdu, k1, k2).x as f64;
        assert!((got - want).abs() <= 2e-4 * want + 1e-7, "k1 {k1}, k2 {k2}: {got} vs the paper's {want}");
        checked += 1;
    }
    assert!(checked > 500, "{checked}");
}

/// The absorbing pane at oblique incidence against the closed form,
/// summed per polarisation and averaged afterwards: r = Fresnel reflectance
/// of one surface, t = τ^(1/cos θt) (Beer's law along the refracted path),
/// R = r + (1−r)² r t² / (1 − r² t²), T = (1−r)² t / (1 − r² t²).
#[test]
fn absorbing_pane_matches_the_closed_form_per_polarisation() {
    let (ior, tau) = (1.5f64, [0.3f64, 0.7, 0.95]);
    for &c in &[0.9f64, 0.5, 0.2] {
        let sin_t2 = (1.0 - c * c) / (ior * ior);
        let cos_t = (1.0 - sin_t2).sqrt();
        let rs = ((c - ior * cos_t) / (c + ior * cos_t)).powi(2);
        let rp = ((ior * c - cos_t) / (ior * c + cos_t)).powi(2);
        let (r, t) = thin_dielectric_rt(&thin(ior as f32, tau.map(|x| x as f32)), c as f32);
        for k in 0..3 {
            let tk = tau[k].powf(1.0 / cos_t);
            let series = |r: f64| (r + (1.0 - r).powi(2) * r * tk * tk / (1.0 - r * r * tk * tk), (1.0 - r).powi(2) * tk / (1.0 - r * r * tk * tk));
            let ((r_s, t_s), (r_p, t_p)) = (series(rs), series(rp));
            let (want_r, want_t) = (0.5 * (r_s + r_p), 0.5 * (t_s + t_p));
            assert!((r[k] as f64 - want_r).abs() < 2e-6 && (t[k] as f64 - want_t).abs() < 2e-6, "cos {c}, τ {}: R {} T {} vs {want_r} {want_t}", tau[k], r[k], t[k]);
        }
    }
}
