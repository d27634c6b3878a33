//! Density estimates over the photon grids and the irradiance records
//! (Christensen 1999), twin of `shaders/integrator/photon/estimate.wgsl`.
//!
//! - Global map: box kernel, E = Σ Φ / (π r²).
//! - Caustic map at the camera vertex: Jensen's cone filter (k = 1),
//!   E = Σ Φ (1 − d/r) / ((1 − 2/3) π r²), sharper edges, no extra bias in
//!   flat regions.
//! - Caustics with `[photons] caustic_neighbours` = k > 0: the cone
//!   filter's radius adapts to the density, rc·√(k/n) for the n photons
//!   within the map's radius rc (in [rc/8, rc]), and photons farther than
//!   r/8 from the query's tangent plane do not count.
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

/// Irradiance from `grid` at `x` (normal `n`), radius `r`: box kernel, or
/// the cone filter (k = 1) when `cone`; `plane`: only photons near the
/// tangent plane count ([`photon_counts`]).
pub fn irradiance_kernel(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32, cone: bool, plane: bool) -> Vec3 {
    let mut sum = Vec3::ZERO;
    grid.for_each_near(x, r, |p, d2| {
        if photon_counts(p, x, n, r, plane) {
            sum += Vec3::from(p.power) * if cone { 1.0 - d2.sqrt() / r } else { 1.0 };
        }
    });
    sum * ((if cone { 3.0 } else { 1.0 }) / (PI * r * r))
}

/// Irradiance from `grid` at `x`, box kernel of radius `r`.
pub fn irradiance_box(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32) -> Vec3 {
    irradiance_kernel(grid, x, n, r, false, false)
}

/// Irradiance from `grid` at `x`, cone filter of radius `r` (k = 1).
pub fn irradiance_cone(grid: &PhotonGrid, x: Vec3, n: Vec3, r: f32) -> Vec3 {
    irradiance_kernel(grid, x, n, r, true, false)
}

/// An adaptive caustic lookup counts a photon only within this fraction of
/// its radius of the query's tangent plane (a caustic on a floor does not
/// bleed onto a step or a box standing on it).
pub const CAUSTIC_PLANE: f32 = 0.125;
/// An adaptive caustic radius is at least this fraction of the map's.
pub const CAUSTIC_MIN_RADIUS: f32 = 0.125;

/// A photon counts at `x` (normal `n`) for radius `r`: normals
/// agree, and (adaptive lookups, `plane`) it lies near the tangent plane.
#[inline]
pub fn photon_counts(p: &Photon, x: Vec3, n: Vec3, r: f32, plane: bool) -> bool {
    n.dot(Vec3::from(p.normal)) >= NORMAL_COS && (!plane || (Vec3::from(p.pos) - x).dot(n).abs() <= CAUSTIC_PLANE * r)
}

/// The photons of an adaptive caustic lookup at `x` within the map's
/// radius `rc` (normal and plane tests): their count, and their cone
/// filter's sum at `rc` in `irradiance_kernel`'s order (not normalised).
fn caustic_count(grid: &PhotonGrid, x: Vec3, n: Vec3, rc: f32) -> (u32, Vec3) {
    let (mut count, mut sum) = (0u32, Vec3::ZERO);
    grid.for_each_near(x, rc, |p, d2| {
        if photon_counts(p, x, n, rc, true) {
            count += 1;
            sum += Vec3::from(p.power) * (1.0 - d2.sqrt() / rc);
        }
    });
    (count, sum)
}

/// rc·√(k/count) in [rc/8, rc]: rc where `count` ≤ k.
fn adaptive_radius(rc: f32, k: u32, count: u32) -> f32 {
    if count <= k {
        return rc;
    }
    (rc * (k as f32 / count as f32).sqrt()).max(rc * CAUSTIC_MIN_RADIUS)
}

/// The caustic lookup radius at `x`: the map's `rc`, or with `k` > 0 the
/// radius that holds about `k` photons by the density within `rc`:
/// rc·√(k/n) for the n counting photons within rc, in [rc/8, rc].
pub fn caustic_radius(grid: &PhotonGrid, x: Vec3, n: Vec3, rc: f32, k: u32) -> f32 {
    if k == 0 {
        return rc;
    }
    adaptive_radius(rc, k, caustic_count(grid, x, n, rc).0)
}

/// Caustic irradiance at `x`: the cone filter at the map's radius (`k` =
/// 0), or at the adaptive radius with the plane test. The count that
/// chooses the adaptive radius also sums the estimate at `rc`, which is
/// the answer where the radius stays `rc`: only denser spots search a
/// second time.
pub fn caustic_irradiance(grid: &PhotonGrid, x: Vec3, n: Vec3, rc: f32, k: u32) -> Vec3 {
    if k == 0 {
        return irradiance_kernel(grid, x, n, rc, true, false);
    }
    let (count, sum) = caustic_count(grid, x, n, rc);
    if count <= k {
        return sum * (3.0 / (PI * rc * rc));
    }
    irradiance_kernel(grid, x, n, adaptive_radius(rc, k, count), true, true)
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
