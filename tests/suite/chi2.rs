//! Pearson's chi-square goodness of fit of sampled directions against a
//! pdf, on an equal-area (cos θ, φ) grid about a frame (TESTING.md §1).

use std::f64::consts::PI;

use glam::Vec3;
use liar_gpu::sampling::onb;

pub const THETA_BINS: usize = 40;
pub const PHI_BINS: usize = 80;

/// Bin of a direction on the (cos θ ∈ [-1, 1], φ) grid about frame `n`.
pub fn bin(n: Vec3, d: Vec3) -> usize {
    let (t, b) = onb(n);
    let (x, y, z) = (d.dot(t) as f64, d.dot(b) as f64, d.dot(n) as f64);
    let i = (((z + 1.0) * 0.5 * THETA_BINS as f64) as usize).min(THETA_BINS - 1);
    let phi = y.atan2(x).rem_euclid(2.0 * PI);
    let j = ((phi / (2.0 * PI) * PHI_BINS as f64) as usize).min(PHI_BINS - 1);
    i * PHI_BINS + j
}

/// Expected counts of `samples` samples: the pdf integrated over each bin
/// with `sub`×`sub` midpoint sub-samples (the bins are equal-area in
/// (cos θ, φ)).
pub fn expected_counts(n: Vec3, pdf: impl Fn(Vec3) -> f64, samples: u32, sub: u32) -> Vec<f64> {
    let (t, b) = onb(n);
    let cell = (2.0 / THETA_BINS as f64) * (2.0 * PI / PHI_BINS as f64);
    let mut e = vec![0.0; THETA_BINS * PHI_BINS];
    for i in 0..THETA_BINS {
        for j in 0..PHI_BINS {
            let mut acc = 0.0;
            for si in 0..sub {
                for sj in 0..sub {
                    let z = -1.0 + (i as f64 + (si as f64 + 0.5) / sub as f64) * 2.0 / THETA_BINS as f64;
                    let phi = (j as f64 + (sj as f64 + 0.5) / sub as f64) * 2.0 * PI / PHI_BINS as f64;
                    let r = (1.0 - z * z).max(0.0).sqrt();
                    let d = t * (r * phi.cos()) as f32 + b * (r * phi.sin()) as f32 + n * z as f32;
                    acc += pdf(d.normalize());
                }
            }
            e[i * PHI_BINS + j] = acc / (sub * sub) as f64 * cell * samples as f64;
        }
    }
    e
}

/// p-value of Pearson's chi-square test, pooling cells expected below 5.
pub fn chi2_pvalue(observed: &[f64], expected: &[f64]) -> f64 {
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
pub fn gamma_q(a: f64, x: f64) -> f64 {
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
pub fn alpha(runs: usize) -> f64 {
    1.0 - 0.99f64.powf(1.0 / runs as f64)
}

