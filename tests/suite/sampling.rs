//! Sampling routines (TESTING.md §1–3): chi-square goodness of fit of the
//! diffuse BSDF and the sphere warp against their pdfs, `sample` agreeing with
//! `eval`/`pdf`, and the energy bound E[f·cos/pdf] ≤ 1.01.

use std::f64::consts::PI;

use glam::Vec3;
use liar_gpu::bsdf::{bsdf_eval, bsdf_pdf, bsdf_sample};
use liar_gpu::layout::{tags, Material};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::sampling::{onb, uniform_sphere};

const THETA_BINS: usize = 40;
const PHI_BINS: usize = 80;
const SAMPLES: u32 = 1_000_000;

fn diffuse(albedo: f32) -> Material {
    Material { kind: tags::MATERIAL_DIFFUSE, albedo: [albedo, albedo, albedo, 0.0], ..Default::default() }
}

/// Bin of a direction on the (cos θ ∈ [-1, 1], φ) grid about frame `n`.
fn bin(n: Vec3, d: Vec3) -> usize {
    let (t, b) = onb(n);
    let (x, y, z) = (d.dot(t) as f64, d.dot(b) as f64, d.dot(n) as f64);
    let i = (((z + 1.0) * 0.5 * THETA_BINS as f64) as usize).min(THETA_BINS - 1);
    let phi = y.atan2(x).rem_euclid(2.0 * PI);
    let j = ((phi / (2.0 * PI) * PHI_BINS as f64) as usize).min(PHI_BINS - 1);
    i * PHI_BINS + j
}

/// Expected counts: the pdf integrated over each bin with 4×4 midpoint
/// sub-samples (the bins are equal-area in (cos θ, φ)).
fn expected(n: Vec3, pdf: impl Fn(Vec3) -> f64) -> Vec<f64> {
    let (t, b) = onb(n);
    let cell = (2.0 / THETA_BINS as f64) * (2.0 * PI / PHI_BINS as f64);
    let mut e = vec![0.0; THETA_BINS * PHI_BINS];
    for i in 0..THETA_BINS {
        for j in 0..PHI_BINS {
            let mut acc = 0.0;
            for si in 0..4 {
                for sj in 0..4 {
                    let z = -1.0 + (i as f64 + (si as f64 + 0.5) / 4.0) * 2.0 / THETA_BINS as f64;
                    let phi = (j as f64 + (sj as f64 + 0.5) / 4.0) * 2.0 * PI / PHI_BINS as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let d = t * (r * phi.cos()) as f32 + b * (r * phi.sin()) as f32 + n * z as f32;
                    acc += pdf(d.normalize());
                }
            }
            e[i * PHI_BINS + j] = acc / 16.0 * cell * SAMPLES as f64;
        }
    }
    e
}

/// p-value of Pearson's chi-square test, pooling cells expected below 5.
fn chi2_pvalue(observed: &[f64], expected: &[f64]) -> f64 {
    let (mut chi2, mut dof, mut pool_o, mut pool_e) = (0.0, 0usize, 0.0, 0.0);
    for (&o, &e) in observed.iter().zip(expected) {
        if e < 5.0 {
            pool_o += o;
            pool_e += e;
            continue;
        }
        chi2 += (o - e) * (o - e) / e;
        dof += 1;
    }
    if pool_e >= 5.0 {
        chi2 += (pool_o - pool_e) * (pool_o - pool_e) / pool_e;
        dof += 1;
    } else {
        assert!(pool_o < 5.0 + 10.0 * pool_e.max(1.0), "{pool_o} samples landed where the pdf is (almost) zero");
    }
    gamma_q((dof - 1) as f64 / 2.0, chi2 / 2.0)
}

/// Regularised upper incomplete gamma Q(a, x) (Numerical Recipes §6.2).
fn gamma_q(a: f64, x: f64) -> f64 {
    let ln_gamma = |z: f64| {
        let c = [76.18009172947146, -86.50532032941677, 24.01409824083091, -1.231739572450155, 0.1208650973866179e-2, -0.5395239384953e-5];
        let mut y = z;
        let tmp = z + 5.5 - (z + 0.5) * (z + 5.5).ln();
        let mut ser = 1.000000000190015;
        for ci in c {
            y += 1.0;
            ser += ci / y;
        }
        -tmp + (2.5066282746310005 * ser / z).ln()
    };
    if x < a + 1.0 {
        let (mut sum, mut del, mut ap) = (1.0 / a, 1.0 / a, a);
        for _ in 0..1000 {
            ap += 1.0;
            del *= x / ap;
            sum += del;
            if del.abs() < sum.abs() * 1e-15 {
                break;
            }
        }
        1.0 - sum * (-x + a * x.ln() - ln_gamma(a)).exp()
    } else {
        let (mut b, mut c, mut d) = (x + 1.0 - a, 1e300, 1.0 / (x + 1.0 - a));
        let mut h = d;
        for i in 1..1000 {
            let an = -(i as f64) * (i as f64 - a);
            b += 2.0;
            d = an * d + b;
            d = if d.abs() < 1e-300 { 1e-300 } else { d };
            c = b + an / c;
            c = if c.abs() < 1e-300 { 1e-300 } else { c };
            d = 1.0 / d;
            let del = d * c;
            h *= del;
            if (del - 1.0).abs() < 1e-15 {
                break;
            }
        }
        (-x + a * x.ln() - ln_gamma(a)).exp() * h
    }
}

/// α = 0.01, Šidák-corrected over `runs`.
fn alpha(runs: usize) -> f64 {
    1.0 - 0.99f64.powf(1.0 / runs as f64)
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
            let bs = bsdf_sample(&m, n, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
            if bs.pdf > 0.0 {
                observed[bin(n, bs.wi)] += 1.0;
            }
        }
        let e = expected(n, |d| bsdf_pdf(&m, n, wo, d) as f64);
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
        observed[bin(n, bsdf_sample(&m, n, n, true, true, rng_f32(k, 0), rng_f32(k, 1)).wi)] += 1.0;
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
            let bs = bsdf_sample(&m, n, wo, true, true, rng_f32(k, 0), rng_f32(k, 1));
            if bs.pdf <= 0.0 {
                continue;
            }
            energy += bs.weight.x as f64;
            if s < 20 {
                let f = bsdf_eval(&m, n, wo, bs.wi);
                let pdf = bsdf_pdf(&m, n, wo, bs.wi);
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
