//! The reproducible photon hash grid, twin of
//! `shaders/integrator/photon/grid.wgsl` (lookups) and of the GPU build in
//! `src/gpu/photon_grid.rs` (kernels in `shaders/integrator/photon/grid_build.wgsl`).
//!
//! Cells are `CELL_RADII`·r wide, so a lookup sphere of radius r touches at
//! most 2 cells per axis. A cell (i, j, k) = ⌊p / cell⌋ hashes into one of
//! 2ᵏ ≈ n/2 buckets (see [`ITEMS_PER_BUCKET`]); `start[b] .. start[b + 1]`
//! are bucket b's photons, ordered by photon id. The build is a counting
//! sort ranked by id: count per bucket, exclusive prefix sum, place. It never depends on the order in
//! which photons were produced (the GPU appends them atomically and ranks
//! them by id within their bucket), so a seed gives the same grid, bit for
//! bit, on every run. Several cells may share a bucket; a lookup visits each
//! bucket once.

use glam::Vec3;

use super::CELL_RADII;
use crate::layout::{tags, Photon};
use crate::rng::pcg_hash;

/// Cell width and bucket mask of one grid (`GridInfo` in WGSL).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct GridInfo {
    /// 1 / cell width.
    pub inv_cell: f32,
    /// Bucket count − 1 (a power of two minus one).
    pub mask: u32,
}

/// Items per bucket the table is sized for. Photons lie on surfaces, so
/// most cells are empty and the occupied ones hold only a few: the caustic
/// map of cornell_glass (14 k photons, its radius half the global one) fills
/// 5.9 k cells. With n/16 buckets each bucket held ~6 occupied cells and a
/// caustic lookup scanned 114 photons, 2.5 of them from its own cells; with
/// n/2 it scans 15.5 (records 38 → 20, global map 152 → 82; counted at the
/// global photons' positions). The build (clear, scan, one sorting
/// invocation per bucket) grows with the bucket count, 4 bytes a bucket.
pub const ITEMS_PER_BUCKET: u32 = 2;

/// Buckets of a grid over `items` source items: a power of two.
pub fn bucket_count(items: usize) -> u32 {
    ((items.min(u32::MAX as usize) as u32) / ITEMS_PER_BUCKET).max(1).next_power_of_two()
}

impl GridInfo {
    pub fn new(radius: f32, items: usize) -> Self {
        let buckets = bucket_count(items);
        Self { inv_cell: 1.0 / (CELL_RADII * radius), mask: buckets - 1 }
    }

    pub fn buckets(&self) -> usize {
        self.mask as usize + 1
    }
}

/// `x.floor() as i32`, saturating alike (NaN: 0), without the libm call
/// that `floor` compiles to on baseline x86-64 (no SSE4.1): truncate, then
/// step down where that rounded up.
#[inline]
pub fn floor_i32(x: f32) -> i32 {
    let t = x as i32;
    t.saturating_sub(((t as f32) > x) as i32)
}

#[inline]
pub fn cell_of(p: Vec3, inv_cell: f32) -> [i32; 3] {
    [floor_i32(p.x * inv_cell), floor_i32(p.y * inv_cell), floor_i32(p.z * inv_cell)]
}

#[inline]
pub fn cell_bucket(c: [i32; 3], mask: u32) -> u32 {
    pcg_hash((c[0] as u32).wrapping_add(pcg_hash((c[1] as u32).wrapping_add(pcg_hash(c[2] as u32))))) & mask
}

#[derive(Clone, Debug, PartialEq)]
pub struct PhotonGrid {
    pub info: GridInfo,
    /// Bucket ranges: `buckets + 1` entries.
    pub start: Vec<u32>,
    /// The items in bucket order, by id within a bucket.
    pub items: Vec<Photon>,
}

impl PhotonGrid {
    /// Builds the grid over the items whose id is not `tags::NONE`, for
    /// lookups of radius `radius`. `items` may come in any order.
    pub fn build(items: &[Photon], radius: f32) -> Self {
        // Buckets from the source length, dead slots included (as on the GPU).
        let info = GridInfo::new(radius, items.len());
        let live: Vec<&Photon> = items.iter().filter(|p| p.id != tags::NONE).collect();
        let bucket = |p: &Photon| cell_bucket(cell_of(Vec3::from(p.pos), info.inv_cell), info.mask) as usize;
        let mut start = vec![0u32; info.buckets() + 1];
        for p in &live {
            start[bucket(p) + 1] += 1;
        }
        for b in 0..info.buckets() {
            start[b + 1] += start[b];
        }
        // Rank by id: place the items in id order.
        let mut by_id = live;
        by_id.sort_by_key(|p| p.id);
        let mut cursor = start.clone();
        let mut out = vec![Photon::default(); by_id.len()];
        for p in by_id {
            let b = bucket(p);
            out[cursor[b] as usize] = *p;
            cursor[b] += 1;
        }
        Self { info, start, items: out }
    }

    /// Calls `f` with every item within `radius` of `x` (squared distance),
    /// each once, in grid order. (The kernels visit the same items in the
    /// same order as one run over the buckets: `item_run` in grid.wgsl.)
    #[inline]
    pub fn for_each_near(&self, x: Vec3, radius: f32, mut f: impl FnMut(&Photon, f32)) {
        if self.items.is_empty() {
            return;
        }
        // A lookup wider than the grid's radius would need a third cell per
        // axis: each map is looked up at most at its own radius.
        debug_assert!(radius * self.info.inv_cell * super::CELL_RADII <= 1.0 + 1e-5, "lookup radius {radius} wider than the grid's cells allow");
        let r2 = radius * radius;
        let lo = cell_of(x - Vec3::splat(radius), self.info.inv_cell);
        let hi = cell_of(x + Vec3::splat(radius), self.info.inv_cell);
        let mut seen = [tags::NONE; 8];
        let mut count = 0;
        for dz in 0..=(hi[2] - lo[2]).min(1) {
            for dy in 0..=(hi[1] - lo[1]).min(1) {
                for dx in 0..=(hi[0] - lo[0]).min(1) {
                    let b = cell_bucket([lo[0] + dx, lo[1] + dy, lo[2] + dz], self.info.mask);
                    if seen[..count].contains(&b) {
                        continue;
                    }
                    seen[count] = b;
                    count += 1;
                    for p in &self.items[self.start[b as usize] as usize..self.start[b as usize + 1] as usize] {
                        let d2 = (Vec3::from(p.pos) - x).length_squared();
                        if d2 < r2 {
                            f(p, d2);
                        }
                    }
                }
            }
        }
    }
}

#[cfg(test)]
mod floor_tests {
    use super::floor_i32;

    /// Equal to `floor() as i32` on every 251st bit pattern of f32: the
    /// cells of points far out, infinities and NaN included.
    #[test]
    fn floor_i32_is_floor_as_i32() {
        for bits in (0..=u32::MAX).step_by(251).chain([0x7f80_0000, 0xff80_0000, 0x7fc0_0000, 0x4f00_0000, 0xcf00_0000, 0xcf00_0001]) {
            let x = f32::from_bits(bits);
            assert_eq!(floor_i32(x), x.floor() as i32, "{x} ({bits:#x})");
        }
    }
}
