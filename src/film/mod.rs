//! Per-pixel results: [`Film`] holds each pixel's sum and sum of squares of
//! its samples as `[f32; 4]` (rgb, w: rays), what images, variances and the
//! statistical tests are made from. The path tracer accumulates into an
//! exact [`accum::Accum`] (f32 block sums added exactly, [`exact`]) and
//! rounds it into a `Film` once at the end, so that shards merge exactly.

pub mod accum;
pub mod exact;

pub use accum::{Accum, SAMPLE_BLOCK};

#[derive(Debug, Clone, PartialEq)]
pub struct Film {
    pub width: u32,
    pub height: u32,
    /// Samples accumulated per pixel.
    pub spp: u32,
    pub sum: Vec<[f32; 4]>,
    pub sum_sq: Vec<[f32; 4]>,
}

impl Film {
    pub fn new(width: u32, height: u32) -> Self {
        let n = (width * height) as usize;
        Self { width, height, spp: 0, sum: vec![[0.0; 4]; n], sum_sq: vec![[0.0; 4]; n] }
    }

    /// Mean radiance, linear RGB, row 0 at the top.
    pub fn mean(&self) -> Vec<[f32; 3]> {
        let n = self.spp.max(1) as f64;
        self.sum.iter().map(|s| [(s[0] as f64 / n) as f32, (s[1] as f64 / n) as f32, (s[2] as f64 / n) as f32]).collect()
    }

    /// Variance of each pixel's mean (s²/n, s² the unbiased sample variance).
    pub fn variance_of_mean(&self) -> Vec<[f32; 3]> {
        let n = self.spp as f64;
        self.sum
            .iter()
            .zip(&self.sum_sq)
            .map(|(s, q)| {
                let mut out = [0.0f32; 3];
                if n > 1.0 {
                    for c in 0..3 {
                        let m = s[c] as f64 / n;
                        let var = ((q[c] as f64 / n - m * m) * n / (n - 1.0)).max(0.0);
                        out[c] = (var / n) as f32;
                    }
                }
                out
            })
            .collect()
    }

    /// True when every accumulated value is finite and every sum is ≥ 0.
    pub fn all_finite_non_negative(&self) -> bool {
        self.sum.iter().chain(&self.sum_sq).all(|p| p.iter().all(|&x| x.is_finite() && x >= 0.0))
    }
}
