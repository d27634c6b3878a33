//! [`Accum`]: a film whose per-pixel sums are exact ([`super::exact`]), fed
//! with the f32 sums of fixed blocks of samples. Block `j` holds the sample
//! indices `j·B .. (j+1)·B` ([`SAMPLE_BLOCK`] = B); each block is summed in
//! f32 from zero in sample order, exactly as the GPU kernel sums a dispatch,
//! and the block sums are then added exactly. A render of samples `a..b`
//! therefore has the same bits however it is cut at block boundaries: into
//! dispatches, threads, or shards on other machines ([`Accum::merge`]).

use std::collections::{BTreeMap, BTreeSet};

use super::exact::{to_f64, to_window, wide_add, wide_add_f32, Wide, WIDE_LIMBS};
use super::Film;

/// Samples per block. Shard boundaries are multiples of it.
pub const SAMPLE_BLOCK: u32 = 16;
/// Exact channels per pixel: sum r, g, b, then sum of squares r, g, b.
pub const CHANNELS: usize = 6;

/// The blocks that samples `start .. end` fall into, as sub-ranges cut at
/// multiples of [`SAMPLE_BLOCK`].
pub fn blocks(start: u32, end: u32) -> impl Iterator<Item = (u32, u32)> {
    let mut s = start;
    std::iter::from_fn(move || {
        if s >= end {
            return None;
        }
        let e = ((s / SAMPLE_BLOCK + 1) * SAMPLE_BLOCK).min(end);
        let r = (s, e);
        s = e;
        Some(r)
    })
}

#[derive(Debug, Clone, PartialEq)]
pub struct Accum {
    pub width: u32,
    pub height: u32,
    /// The sample indices this holds: `sample_start .. sample_end`.
    pub sample_start: u32,
    pub sample_end: u32,
    /// Per pixel, the window part of each exact channel (units of 2^-80).
    pub window: Vec<[i128; CHANNELS]>,
    /// (pixel, channel) → the wide part, only where the window could not
    /// take a value exactly.
    pub wide: BTreeMap<(u32, u8), Wide>,
    /// Rays cast per pixel.
    pub rays: Vec<u64>,
    /// Pixels where a block sum was NaN or infinite.
    pub non_finite: BTreeSet<u32>,
}

impl Accum {
    pub fn new(width: u32, height: u32, sample_start: u32, sample_end: u32) -> Self {
        let n = width as usize * height as usize;
        Self { width, height, sample_start, sample_end, window: vec![[0; CHANNELS]; n], wide: BTreeMap::new(), rays: vec![0; n], non_finite: BTreeSet::new() }
    }

    pub fn pixels(&self) -> usize {
        self.window.len()
    }

    /// Adds one block's f32 sums to pixel `i`: `sum` = (r, g, b, rays),
    /// `sq` = (r², g², b², unused).
    pub fn add_block(&mut self, i: usize, sum: [f32; 4], sq: [f32; 4]) {
        let values = [sum[0], sum[1], sum[2], sq[0], sq[1], sq[2]];
        for (c, &x) in values.iter().enumerate() {
            self.add_value(i, c, x);
        }
        // Ray counts ride in w as small integers (exact in f32 per block).
        self.rays[i] += if sum[3].is_finite() && sum[3] > 0.0 { sum[3] as u64 } else { 0 };
    }

    fn add_value(&mut self, i: usize, c: usize, x: f32) {
        if let Some(v) = to_window(x) {
            if let Some(s) = self.window[i][c].checked_add(v) {
                self.window[i][c] = s;
                return;
            }
        }
        let entry = self.wide.entry((i as u32, c as u8)).or_insert([0; WIDE_LIMBS]);
        if !wide_add_f32(entry, x) {
            self.non_finite.insert(i as u32);
        }
    }

    /// Adds another accumulator of the same size: the result holds both
    /// sample ranges (the caller checks that they are adjacent).
    pub fn merge(&mut self, other: &Accum) {
        assert_eq!((self.width, self.height), (other.width, other.height));
        self.merge_at(other, 0, 0);
    }

    /// Adds `other`, a smaller accumulator (a tile), to the pixels from
    /// (x0, y0) on. Exact: the order of merges does not change any value.
    pub fn merge_at(&mut self, other: &Accum, x0: u32, y0: u32) {
        assert!(x0 + other.width <= self.width && y0 + other.height <= self.height);
        let at = |j: usize| ((y0 + j as u32 / other.width) * self.width + x0 + j as u32 % other.width) as usize;
        for (j, b) in other.window.iter().enumerate() {
            let i = at(j);
            for c in 0..CHANNELS {
                match self.window[i][c].checked_add(b[c]) {
                    Some(s) => self.window[i][c] = s,
                    None => {
                        let entry = self.wide.entry((i as u32, c as u8)).or_insert([0; WIDE_LIMBS]);
                        super::exact::wide_add_window(entry, b[c]);
                    }
                }
            }
            self.rays[i] += other.rays[j];
        }
        for (&(j, c), w) in &other.wide {
            wide_add(self.wide.entry((at(j as usize) as u32, c)).or_insert([0; WIDE_LIMBS]), w);
        }
        self.non_finite.extend(other.non_finite.iter().map(|&j| at(j as usize) as u32));
        self.sample_start = self.sample_start.min(other.sample_start);
        self.sample_end = self.sample_end.max(other.sample_end);
    }

    /// Channel `c` of pixel `i`, rounded once to f64.
    pub fn value(&self, i: usize, c: usize) -> f64 {
        if self.non_finite.contains(&(i as u32)) {
            return f64::NAN;
        }
        to_f64(self.window[i][c], self.wide.get(&(i as u32, c as u8)))
    }

    pub fn total_rays(&self) -> u64 {
        self.rays.iter().sum()
    }

    /// The film of f32 sums the image and variance are written from.
    pub fn to_film(&self) -> Film {
        let mut film = Film::new(self.width, self.height);
        film.spp = self.sample_end - self.sample_start;
        for i in 0..self.pixels() {
            let v = |c| self.value(i, c) as f32;
            film.sum[i] = [v(0), v(1), v(2), self.rays[i] as f32];
            film.sum_sq[i] = [v(3), v(4), v(5), 0.0];
        }
        film
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn blocks_cut_at_multiples() {
        let b: Vec<_> = blocks(5, 40).collect();
        assert_eq!(b, vec![(5, 16), (16, 32), (32, 40)]);
        assert_eq!(blocks(3, 3).count(), 0);
    }

    #[test]
    fn merge_equals_one_accumulation() {
        let vals = [0.3f32, 1e9, 2.5e-20, f32::MAX / 4.0, 7.0];
        let mut whole = Accum::new(1, 1, 0, 10);
        let mut a = Accum::new(1, 1, 0, 5);
        let mut b = Accum::new(1, 1, 5, 10);
        for (k, &x) in vals.iter().cycle().take(10).enumerate() {
            whole.add_block(0, [x, x, x, 1.0], [x * 0.5; 4]);
            if k < 5 { &mut a } else { &mut b }.add_block(0, [x, x, x, 1.0], [x * 0.5; 4]);
        }
        let mut m = b.clone();
        m.merge(&a);
        for c in 0..CHANNELS {
            assert_eq!(m.value(0, c).to_bits(), whole.value(0, c).to_bits());
        }
        assert_eq!(m.to_film(), whole.to_film());
        assert_eq!(m.rays[0], 10);
    }

    #[test]
    fn tiles_merged_at_their_place_equal_one_accumulation() {
        // A 3×2 image from a 2×2 tile at x 0 and a 1×2 tile at x 2, with
        // values that need the wide part and a NaN.
        let vals = [0.3f32, f32::MAX / 2.0, 2.5e-20, f32::MAX / 2.0, 7.0, f32::NAN];
        let mut whole = Accum::new(3, 2, 0, 16);
        let (mut left, mut right) = (Accum::new(2, 2, 0, 16), Accum::new(1, 2, 0, 16));
        for (k, &x) in vals.iter().cycle().take(24).enumerate() {
            let (px, py) = (k as u32 % 3, (k as u32 / 3) % 2);
            whole.add_block((py * 3 + px) as usize, [x, x, 1.0, 1.0], [x; 4]);
            if px < 2 { left.add_block((py * 2 + px) as usize, [x, x, 1.0, 1.0], [x; 4]) } else { right.add_block(py as usize, [x, x, 1.0, 1.0], [x; 4]) }
        }
        let mut m = Accum::new(3, 2, 0, 16);
        m.merge_at(&right, 2, 0);
        m.merge_at(&left, 0, 0);
        for i in 0..6 {
            for c in 0..CHANNELS {
                assert_eq!(m.value(i, c).to_bits(), whole.value(i, c).to_bits(), "pixel {i} channel {c}");
            }
        }
        assert_eq!(m.rays, whole.rays);
        assert_eq!(m.non_finite, whole.non_finite);
        assert!(!m.wide.is_empty() && !m.non_finite.is_empty());
    }

    #[test]
    fn nan_marks_the_pixel() {
        let mut a = Accum::new(2, 1, 0, 1);
        a.add_block(1, [f32::NAN, 0.0, 0.0, 1.0], [0.0; 4]);
        assert!(a.value(1, 0).is_nan());
        assert_eq!(a.value(0, 0), 0.0);
        assert!(a.non_finite.contains(&1));
    }
}
