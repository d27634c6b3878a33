//! Density estimates over the photon grids and the irradiance records
//! (Christensen 1999), twin of `shaders/integrator/photon/estimate.wgsl`.
//!
//! - Global map: box kernel, E = Σ Φ / (π r²).
//! - Caustic map at the camera vertex: Jensen's cone filter (k = 1),
//!   E = Σ Φ (1 − d/r) / ((1 − 2/3) π r²), sharper edges, no extra bias in
//!   flat regions.
//! - Caustics with `[photons] caustic_neighbours` = k > 0: every caustic
//!   photon has its own cone filter radius, rₚ = rc·√(k/n) for the n
//!   caustic photons within the map's radius rc around it (in [rc/16, rc]),
//!   counted once per pass after the grid is built (the sample-point
//!   estimator); a photon farther than rₚ/8 from the query's tangent plane
//!   does not count.
//! - Only photons whose stored normal agrees with the query's
//!   (n·nₚ ≥ `NORMAL_COS`) count: no light leaks through thin walls or
//!   round corners from the other side.
//! - An irradiance record holds E (global + caustic map, box kernel, each
//!   map at its own radius: r and rc) at a global photon; a lookup takes
//!   the nearest record within r whose normal agrees, and falls back to the
//!   direct estimate where there is none.
//! - No lookup is wider than its grid's radius: a grid's cells are sized
//!   for it (2 cells per axis), and a wider lookup would miss photons.

use glam::Vec3;
use std::f32::consts::PI;

use super::grid::PhotonGrid;
use super::NORMAL_COS;
use crate::layout::{tags, Photon};
use crate::rng::{rng_f32, rng_key, streams};

/// How a lookup of radius r weights its photons: the box kernel, Jensen's
/// cone filter (k = 1), or (caustics, `caustic_neighbours` = k > 0) every
/// photon's cone filter at its own radius ([`adaptive_weight`]). Twin of
/// the `FILTER_*` constants in estimate.wgsl.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Filter {
    Box,
    Cone,
    Adaptive(u32),
}

impl Filter {
    /// Photon `p`'s weight at `x` (normal `n`, squared distance `d2` < r²),
    /// not normalised; 0 where it does not count.
    #[inline]
    pub fn weight(self, p: &Photon, x: Vec3, n: Vec3, d2: f32, r: f32) -> f32 {
        match self {
            Filter::Box => photon_counts(p, x, n, r, false) as u32 as f32,
            Filter::Cone if photon_counts(p, x, n, r, false) => 1.0 - d2.sqrt() / r,
            Filter::Cone => 0.0,
            Filter::Adaptive(k) => adaptive_weight(p, x, n, d2, r, k),
        }
    }

    /// What the sum of weighted fluxes is multiplied by.
    #[inline]
    pub fn norm(self, r: f32) -> f32 {
        match self {
            Filter::Box => 1.0 / (PI * r * r),
            Filter::Cone => 3.0 / (PI * r * r),
            Filter::Adaptive(_) => 3.0 / PI,
        }
    }
}

/// The caustic map's filter: the cone at its radius (`k` = 0), else each
/// photon's own.
pub fn caustic_filter(k: u32) -> Filter {
    if k == 0 { Filter::Cone } else { Filter::Adaptive(k) }
}

/// Irradiance from `grid` at `x` (normal `n`), radius `r`, by `filter`.
pub fn irradiance_kernel(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32, filter: Filter) -> Vec3 {
    let mut sum = Vec3::ZERO;
    grid.for_each_near(x, r, |p, d2| {
        let w = filter.weight(p, x, n, d2, r);
        if w > 0.0 {
            sum += Vec3::from(p.power) * w;
        }
    });
    sum * filter.norm(r)
}

/// Irradiance from `grid` at `x`, box kernel of radius `r`.
pub fn irradiance_box(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32) -> Vec3 {
    irradiance_kernel(grid, x, n, r, Filter::Box)
}

/// Irradiance from `grid` at `x`, cone filter of radius `r` (k = 1).
pub fn irradiance_cone(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32) -> Vec3 {
    irradiance_kernel(grid, x, n, r, Filter::Cone)
}

/// An adaptive caustic lookup counts a photon only within this fraction of
/// its radius of the query's tangent plane (a caustic on a floor does not
/// bleed onto a step or a box standing on it).
pub const CAUSTIC_PLANE: f32 = 0.125;
/// An adaptive caustic radius is at least this fraction of the map's (its
/// cap, the progressive radius r): r/16 is the minimum it had when its cap
/// was r/√Q, (r/√Q)/8 at the default Q = 4.
pub const CAUSTIC_MIN_RADIUS: f32 = 0.0625;

/// A photon counts at `x` (normal `n`) for radius `r`: normals
/// agree, and (adaptive lookups, `plane`) it lies near the tangent plane.
#[inline]
pub fn photon_counts(p: &Photon, x: Vec3, n: Vec3, r: f32, plane: bool) -> bool {
    n.dot(Vec3::from(p.normal)) >= NORMAL_COS && (!plane || (Vec3::from(p.pos) - x).dot(n).abs() <= CAUSTIC_PLANE * r)
}

/// Caustic photons within `rc` of `x` (normal `n`) that count there with
/// the plane test at `rc`: a photon's neighbour count, itself included.
fn caustic_count(grid: &PhotonGrid, x: Vec3, n: Vec3, rc: f32) -> u32 {
    let mut count = 0u32;
    grid.for_each_near(x, rc, |p, _| count += photon_counts(p, x, n, rc, true) as u32);
    count
}

/// Every caustic photon's neighbour count ([`Photon::neighbours`]) within
/// the map's radius `rc`, in grid order; twin of `caustic_neighbours` in
/// records.wgsl. `k` = 0 (the fixed radius) leaves them 0.
pub fn count_caustic_neighbours(grid: &mut PhotonGrid, rc: f32, k: u32) {
    if k == 0 {
        return;
    }
    use rayon::prelude::*;
    let counts: Vec<u32> = grid.items.par_iter().map(|p| caustic_count(grid, Vec3::from(p.pos), Vec3::from(p.normal), rc)).collect();
    for (p, c) in grid.items.iter_mut().zip(counts) {
        p.neighbours = c;
    }
}

/// A caustic photon's own radius: rc·√(k/count) for its `count`
/// neighbours within rc, in [rc/16, rc]: rc where `count` ≤ k.
pub fn photon_radius(rc: f32, k: u32, count: u32) -> f32 {
    if count <= k {
        return rc;
    }
    (rc * (k as f32 / count as f32).sqrt()).max(rc * CAUSTIC_MIN_RADIUS)
}

/// Caustic photon `p`'s cone filter at `x` (normal `n`, squared distance
/// `d2`) with its own radius (k > 0), not normalised: (1 − d/rₚ)/rₚ² where
/// it counts (normal test, plane test at rₚ), else 0. × 3/π it integrates
/// to 1 over the plane: each photon spreads its flux over its own disk.
#[inline]
pub fn adaptive_weight(p: &Photon, x: Vec3, n: Vec3, d2: f32, rc: f32, k: u32) -> f32 {
    let r = photon_radius(rc, k, p.neighbours);
    if d2 >= r * r || !photon_counts(p, x, n, r, true) {
        return 0.0;
    }
    (1.0 - d2.sqrt() / r) / (r * r)
}

/// Caustic irradiance at `x`: the cone filter at the map's radius (`k` =
/// 0), or with `k` > 0 the sample-point estimate, every photon within rc
/// with its own radius ([`adaptive_weight`]): Σ Φ (1 − d/rₚ) 3/(π rₚ²).
/// A balloon estimate (one radius from the density around `x`) keeps the
/// wide radius beside a dense caustic line, where few photons lie, and
/// reaches into the line: photon-centred radii keep the line's photons on
/// the line (docs/photon-mapping.md).
pub fn caustic_irradiance(grid: &PhotonGrid, x: Vec3, n: Vec3, rc: f32, k: u32) -> Vec3 {
    irradiance_kernel(grid, x, n, rc, caustic_filter(k))
}

/// Whether global photon `id` of pass `pass` carries a record.
#[inline]
pub fn carries_record(seed: u32, pass: u32, id: u32, fraction: f32) -> bool {
    rng_f32(rng_key(seed ^ streams::RECORD, id, pass), 0) < fraction
}

/// The record of global photon `p` (in grid slot `slot`), or an unused slot.
pub fn make_record(global: &PhotonGrid, caustic: &PhotonGrid, p: &Photon, slot: u32, r: f32, rc: f32, selected: bool) -> Photon {
    if !selected {
        return Photon { id: tags::NONE, ..Default::default() };
    }
    let (x, n) = (Vec3::from(p.pos), Vec3::from(p.normal));
    let e = irradiance_both(global, caustic, x, n, r, rc);
    Photon { pos: p.pos, id: slot, power: e.into(), normal: p.normal, ..Default::default() }
}

/// Irradiance at `x` from both maps, box kernel, each at its own radius
/// (the global map's `r`, the caustic map's `rc`).
pub fn irradiance_both(global: &PhotonGrid, caustic: &PhotonGrid, x: Vec3, n: Vec3, r: f32, rc: f32) -> Vec3 {
    irradiance_box(global, x, n, r) + irradiance_box(caustic, x, n, rc)
}

/// Cached irradiance at `x`: the nearest agreeing record within `r`, else
/// the direct estimate from both maps ([`irradiance_both`]).
pub fn cached_irradiance(records: &PhotonGrid, global: &PhotonGrid, caustic: &PhotonGrid, x: Vec3, n: Vec3, r: f32, rc: f32) -> Vec3 {
    let mut best = (f32::MAX, Vec3::ZERO);
    records.for_each_near(x, r, |rec, d2| {
        if d2 < best.0 && n.dot(Vec3::from(rec.normal)) >= NORMAL_COS {
            best = (d2, Vec3::from(rec.power));
        }
    });
    if best.0 < f32::MAX {
        return best.1;
    }
    irradiance_both(global, caustic, x, n, r, rc)
}
