//! Statistical comparison of two renders (../shared/docs/TESTING.md §6):
//! per pixel-channel z-tests with a Šidák-corrected threshold (pass when
//! ≥ 99.75 % pass), tile-mean z-tests corrected over the tile count, and a
//! whole-image Z. Channels are tested separately: in a grey scene R, G and B
//! are perfectly correlated, so pooling them as independent would inflate Z
//! by √3. The whole-image limit is therefore 2.576 Šidák-corrected over the
//! three channels (2.94), the one place where we deviate from TESTING.md's
//! pooled |Z| < 2.576. Each image carries the variance of its
//! pixel means, so a reference can be another render or exact values.

/// A render as the tests see it: per-pixel means and variances of the means.
#[derive(Debug, Clone)]
pub struct Estimate {
    pub width: u32,
    pub height: u32,
    /// Samples per pixel (for the variance floor); 0 for exact references.
    pub spp: u32,
    pub mean: Vec<[f32; 3]>,
    pub var_of_mean: Vec<[f32; 3]>,
}

impl Estimate {
    pub fn from_film(f: &crate::film::Film) -> Self {
        Self { width: f.width, height: f.height, spp: f.spp, mean: f.mean(), var_of_mean: f.variance_of_mean() }
    }

    /// An exact image: every pixel `value`, no variance.
    pub fn constant(width: u32, height: u32, value: [f32; 3]) -> Self {
        let n = (width * height) as usize;
        Self { width, height, spp: 0, mean: vec![value; n], var_of_mean: vec![[0.0; 3]; n] }
    }

    /// Variance of pixel i channel c, with the sample variance floored at 1e-4.
    fn var(&self, i: usize, c: usize) -> f64 {
        if self.spp == 0 {
            return 0.0;
        }
        let n = self.spp as f64;
        (self.var_of_mean[i][c] as f64 * n).max(1e-4) / n
    }
}

#[derive(Debug, Clone)]
pub struct Comparison {
    /// Fraction of pixel-channels whose |z| is below `pixel_threshold`.
    pub pixel_pass_fraction: f64,
    pub pixel_threshold: f64,
    /// Largest |z| of a tile mean, and the tile (x, y) where it is.
    pub worst_tile_z: f64,
    pub worst_tile: (u32, u32),
    pub tile_threshold: f64,
    /// Whole-image Z of the channel with the largest |Z|.
    pub whole_z: f64,
    pub whole_threshold: f64,
    pub mean_a: f64,
    pub mean_b: f64,
}

impl Comparison {
    pub fn pixels_pass(&self) -> bool {
        self.pixel_pass_fraction >= 0.9975
    }
    pub fn tiles_pass(&self) -> bool {
        self.worst_tile_z < self.tile_threshold
    }
    pub fn whole_pass(&self) -> bool {
        self.whole_z.abs() < self.whole_threshold
    }
    pub fn pass(&self) -> bool {
        self.pixels_pass() && self.tiles_pass() && self.whole_pass()
    }
}

impl std::fmt::Display for Comparison {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "pixels {:.4}% pass (|z| < {:.2}), worst tile |z| {:.2} at {:?} (limit {:.2}), whole-image Z {:.3} (limit {:.3}), means {:.5} vs {:.5}",
            100.0 * self.pixel_pass_fraction,
            self.pixel_threshold,
            self.worst_tile_z,
            self.worst_tile,
            self.tile_threshold,
            self.whole_z,
            self.whole_threshold,
            self.mean_a,
            self.mean_b
        )
    }
}

/// Compares two estimates of the same image; `tile` is the tile side in pixels.
pub fn compare(a: &Estimate, b: &Estimate, tile: u32) -> Comparison {
    assert_eq!((a.width, a.height), (b.width, b.height), "image sizes differ");
    let (w, h) = (a.width, a.height);
    let n = (w * h) as usize;
    let pixel_threshold = sidak_z(n * 3);
    let (mut pass, mut sa, mut sb) = (0usize, 0.0f64, 0.0f64);
    let (mut num, mut den) = ([0.0f64; 3], [0.0f64; 3]);
    for i in 0..n {
        for c in 0..3 {
            let d = a.mean[i][c] as f64 - b.mean[i][c] as f64;
            let v = a.var(i, c) + b.var(i, c);
            if (d / v.sqrt()).abs() < pixel_threshold {
                pass += 1;
            }
            num[c] += d;
            den[c] += v;
            sa += a.mean[i][c] as f64;
            sb += b.mean[i][c] as f64;
        }
    }
    let (tx, ty) = (w.div_ceil(tile), h.div_ceil(tile));
    let tile_threshold = sidak_z((tx * ty * 3) as usize);
    let (mut worst, mut worst_at) = (0.0f64, (0, 0));
    for ty_ in 0..ty {
        for tx_ in 0..tx {
            for c in 0..3 {
                let (mut d, mut v) = (0.0, 0.0);
                for y in ty_ * tile..((ty_ + 1) * tile).min(h) {
                    for x in tx_ * tile..((tx_ + 1) * tile).min(w) {
                        let i = (y * w + x) as usize;
                        d += a.mean[i][c] as f64 - b.mean[i][c] as f64;
                        v += a.var(i, c) + b.var(i, c);
                    }
                }
                let z = (d / v.sqrt()).abs();
                if z > worst {
                    worst = z;
                    worst_at = (tx_, ty_);
                }
            }
        }
    }
    Comparison {
        pixel_pass_fraction: pass as f64 / (n * 3) as f64,
        pixel_threshold,
        worst_tile_z: worst,
        worst_tile: worst_at,
        tile_threshold,
        whole_z: (0..3).map(|c| num[c] / den[c].sqrt()).fold(0.0, |a: f64, z| if z.abs() > a.abs() { z } else { a }),
        whole_threshold: sidak_z(3),
        mean_a: sa / (n * 3) as f64,
        mean_b: sb / (n * 3) as f64,
    }
}

/// Two-sided z threshold for α = 0.01 Šidák-corrected over `tests` tests.
pub fn sidak_z(tests: usize) -> f64 {
    let alpha = 1.0 - 0.99f64.powf(1.0 / tests.max(1) as f64);
    // Solve erfc(z / √2) = alpha by bisection (erfc is decreasing).
    let (mut lo, mut hi) = (0.0f64, 40.0f64);
    for _ in 0..200 {
        let mid = 0.5 * (lo + hi);
        if erfc(mid / std::f64::consts::SQRT_2) > alpha {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    0.5 * (lo + hi)
}

/// Complementary error function (Numerical Recipes `erfcc`, |rel err| < 1.2e-7).
pub fn erfc(x: f64) -> f64 {
    let z = x.abs();
    let t = 1.0 / (1.0 + 0.5 * z);
    let r = t * (-z * z - 1.26551223
        + t * (1.00002368
            + t * (0.37409196
                + t * (0.09678418
                    + t * (-0.18628806 + t * (0.27886807 + t * (-1.13520398 + t * (1.48851587 + t * (-0.82215223 + t * 0.17087277)))))))))
        .exp();
    if x >= 0.0 {
        r
    } else {
        2.0 - r
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn sidak_threshold_matches_testing_md() {
        // TESTING.md: for 64×64×3 pixel-channels, about |z| > 4.9.
        let z = sidak_z(64 * 64 * 3);
        assert!((z - 4.9).abs() < 0.1, "{z}");
        assert!((sidak_z(1) - 2.5758).abs() < 1e-3);
    }

    #[test]
    fn a_biased_image_fails_and_an_equal_one_passes() {
        let mut a = Estimate::constant(32, 32, [0.5; 3]);
        a.spp = 16;
        a.var_of_mean = vec![[0.01 / 16.0; 3]; 32 * 32];
        let b = Estimate::constant(32, 32, [0.5; 3]);
        assert!(compare(&a, &b, 8).pass());
        let biased = Estimate::constant(32, 32, [0.51; 3]);
        let c = compare(&a, &biased, 8);
        assert!(c.pixels_pass(), "a 2% bias hides in per-pixel noise");
        assert!(!c.whole_pass() && !c.pass(), "{c}");
    }
}

/// relMSE of `x` against `reference` (TESTING.md §7): the mean over pixels
/// and channels of (x − ref)² / (ref² + 0.01).
pub fn rel_mse(x: &[[f32; 3]], reference: &[[f32; 3]]) -> f64 {
    rel_mse_where(x, reference, |_| true)
}

/// relMSE over the pixels `keep(i)` selects.
pub fn rel_mse_where(x: &[[f32; 3]], reference: &[[f32; 3]], keep: impl Fn(usize) -> bool) -> f64 {
    let (mut sum, mut n) = (0.0f64, 0usize);
    for (_, (a, r)) in x.iter().zip(reference).enumerate().filter(|(i, _)| keep(*i)) {
        for c in 0..3 {
            let d = a[c] as f64 - r[c] as f64;
            sum += d * d / (r[c] as f64 * r[c] as f64 + 0.01);
            n += 1;
        }
    }
    sum / n.max(1) as f64
}
