//! Importance-driven photon emission (`[photons] importance`): photons are
//! steered, in the primary sample space of emission, towards what the
//! camera sees. The emission half is the twin of `emit.wgsl`'s
//! `guided_numbers`; the learning is host code that both backends share.
//!
//! 1. **Importance** ([`ImportanceMap`], once per render, on the host):
//!    one camera ray per pixel, followed through delta surfaces to its
//!    first non-delta hit, and (with final gathering) [`GATHER_PROBES`]
//!    BSDF-sampled gather rays from there to theirs, mark the hash-grid
//!    cells (the photon grid's cell of pass 0's global radius, hashed into
//!    2²² bits) where photons are looked up.
//! 2. **Learning** ([`learn`], after each pass): each stored photon of
//!    the pass that lies in a marked cell adds to the bin of its path's
//!    emission numbers (light choice, point and direction: 5 numbers,
//!    binned 2 × 8⁴ = [`GUIDE_BINS`]), a global photon 1 and a caustic one
//!    [`CAUSTIC_WEIGHT`], counted only for paths
//!    drawn by the uniform half below (so the counts estimate, without
//!    bias, how much of each bin's emission lands where the camera
//!    looks). Counts accumulate over the passes.
//! 3. **Guided emission** (passes after the first): a one-sample mixture in
//!    primary sample space, half uniform (as without importance), half a
//!    bin by the counts' CDF and the path's own numbers placed inside it.
//!    The density is p(u) = ½ + ½ g(u), g the counts' piecewise-constant
//!    density (∫g = 1), and the photon's flux is divided by p(u). Since
//!    p ≥ ½ everywhere, every emission the uniform shooting could make
//!    stays possible and the estimate is unbiased with respect to it; the
//!    counts only move photons (and, at worst, double the variance of a
//!    bin the camera does not see).

use glam::Vec3;

use super::grid::{cell_bucket, cell_of};
use super::{CELL_RADII, MAX_CAMERA_CHAIN, MAX_GATHER_CHAIN, MAX_PHOTON_BOUNCES};
use crate::bsdf::{bsdf_is_delta, bsdf_sample};
use crate::bvh::intersect_scene;
use crate::geometry::ray::spawn_ray;
use crate::geometry::Ray;
use crate::integrator::surface::{material_at_hit, surface_hit, turned_shading_normal};
use crate::layout::{tags, Photon};
use crate::rng::{path_f32, path_uv, photon_dims as dims, photon_path_key, rng_f32, rng_key, PathKey};
use crate::scene_data::SceneData;

/// Bins per emission number: light choice, point (2), direction (2).
pub const GUIDE_RES: [u32; 5] = [2, 8, 8, 8, 8];
pub const GUIDE_BINS: u32 = GUIDE_RES[0] * GUIDE_RES[1] * GUIDE_RES[2] * GUIDE_RES[3] * GUIDE_RES[4];
/// 2⁻²⁴: a guided number stays this far below its bin's upper edge.
pub const BELOW_EDGE: f32 = 5.960_464_5e-8;
/// Gather rays per pixel that mark cells (with final gathering).
pub const GATHER_PROBES: u32 = 2;
/// Bits of the importance set (a power of two).
pub const IMPORTANCE_BITS: u32 = 1 << 22;

/// The bin of emission numbers `u` (light, point, direction).
pub fn bin_of(u: &[f32; 5]) -> u32 {
    let mut b = 0;
    for d in 0..5 {
        let r = GUIDE_RES[d];
        b = b * r + ((u[d] * r as f32) as u32).min(r - 1);
    }
    b
}

/// The emission numbers of a photon path: its own five, or, in a guided
/// pass, the mixture's; and the weight 1 / p(u) its flux takes. `cdf`:
/// [`GUIDE_BINS`] inclusive values (empty: not guided). Twin of
/// `guided_numbers` in `shaders/integrator/photon/emit.wgsl`.
pub fn guided_numbers(key: PathKey, cdf: &[f32]) -> ([f32; 5], f32) {
    let (p, d) = (path_uv(key, dims::LIGHT_POS), path_uv(key, dims::LIGHT_DIR));
    let mut u = [path_f32(key, dims::LIGHT_SELECT), p.0, p.1, d.0, d.1];
    if cdf.is_empty() {
        return (u, 1.0);
    }
    let g = path_f32(key, dims::GUIDE);
    if g >= 0.5 {
        // A bin by the CDF, the path's own numbers inside it.
        // (The light CDF's binary search serves any inclusive CDF.)
        let mut b = crate::lights::select_light(cdf, 2.0 * g - 1.0);
        for d in (0..5).rev() {
            let r = GUIDE_RES[d];
            // Inside the bin, below its upper edge (f32 rounding).
            u[d] = (((b % r) as f32 + u[d]) / r as f32).min(((b % r + 1) as f32) / r as f32 - BELOW_EDGE);
            b /= r;
        }
    }
    let b = bin_of(&u) as usize;
    let below = if b == 0 { 0.0 } else { cdf[b - 1] };
    let density = (cdf[b] - below) * GUIDE_BINS as f32;
    (u, 1.0 / (0.5 + 0.5 * density))
}

/// Where the camera looks up photons: a set of hashed grid cells.
#[derive(Clone, Debug, PartialEq)]
pub struct ImportanceMap {
    pub inv_cell: f32,
    pub bits: Vec<u32>,
    /// Cells marked (with hash collisions counted once).
    pub marked: u32,
}

impl ImportanceMap {
    fn bit(&self, p: Vec3) -> u32 {
        cell_bucket(cell_of(p, self.inv_cell), IMPORTANCE_BITS - 1)
    }

    fn mark(&mut self, p: Vec3) {
        let b = self.bit(p);
        let (w, m) = ((b / 32) as usize, 1u32 << (b % 32));
        if self.bits[w] & m == 0 {
            self.marked += 1;
        }
        self.bits[w] |= m;
    }

    pub fn contains(&self, p: Vec3) -> bool {
        let b = self.bit(p);
        self.bits[(b / 32) as usize] & (1 << (b % 32)) != 0
    }

    /// Marks the cells of the camera's first non-delta hits and, with
    /// `final_gather`, of their gather rays' (pixel centres, keys of their
    /// own: `sample` = u32::MAX).
    pub fn build(scene: &SceneData, radius: f32, final_gather: bool) -> Self {
        use rayon::prelude::*;
        let mut map = Self { inv_cell: 1.0 / (CELL_RADII * radius), bits: vec![0; (IMPORTANCE_BITS / 32) as usize], marked: 0 };
        let f = &scene.frame;
        // Rows in parallel; a set of bits does not depend on the order.
        let points: Vec<Vec<Vec3>> = (0..f.height)
            .into_par_iter()
            .map(|y| {
                let mut pts = Vec::new();
                for x in 0..f.width {
                    let key = rng_key(f.seed ^ 0x1a9e_0c75, y * f.width + x, u32::MAX);
                    let ray = crate::camera::camera_ray(f, x as f32 + 0.5, y as f32 + 0.5);
                    let Some((p, n, wo, m, front, dpdu, ng)) = first_diffuse(scene, ray, key, 0, MAX_CAMERA_CHAIN) else { continue };
                    pts.push(p);
                    if !final_gather {
                        continue;
                    }
                    for k in 0..GATHER_PROBES {
                        let d = 64 + k * 32;
                        let bs = bsdf_sample(&m, n, dpdu, wo, front, true, rng_f32(key, d), rng_f32(key, d + 1));
                        if bs.pdf <= 0.0 {
                            continue;
                        }
                        let ray = spawn_ray(p, ng, bs.wi, f.cam_pos[3]);
                        if let Some((q, ..)) = first_diffuse(scene, ray, key, d + 2, MAX_GATHER_CHAIN) {
                            pts.push(q);
                        }
                    }
                }
                pts
            })
            .collect();
        for p in points.into_iter().flatten() {
            map.mark(p);
        }
        map
    }
}

type DiffuseHit = (Vec3, Vec3, Vec3, crate::layout::Material, bool, Vec3, Vec3);

/// The first non-delta hit along `ray` through at most `chain` delta
/// vertices (lobes from dimensions `d ..`): point, shading normal, wo,
/// material, side, dpdu, geometric normal.
fn first_diffuse(scene: &SceneData, mut ray: Ray, key: u32, d: u32, chain: u32) -> Option<DiffuseHit> {
    for k in 0..=chain {
        let hit = intersect_scene(scene, &ray, f32::MAX);
        if hit.prim == tags::NONE {
            return None;
        }
        let s = surface_hit(scene, &hit, ray.origin, ray.dir);
        let wo = -ray.dir;
        let cos_o = s.n.dot(wo);
        let n = if cos_o >= 0.0 { s.n } else { -s.n };
        let m = material_at_hit(scene, &s);
        let ns = turned_shading_normal(&s, n);
        if !bsdf_is_delta(&m) {
            return Some((s.p, ns, wo, m, cos_o >= 0.0, s.dpdu, s.n));
        }
        let bs = bsdf_sample(&m, ns, s.dpdu, wo, cos_o >= 0.0, true, rng_f32(key, d + 2 * k), rng_f32(key, d + 2 * k + 1));
        if bs.pdf <= 0.0 {
            return None;
        }
        ray = spawn_ray(s.p, s.n, bs.wi, scene.frame.cam_pos[3]);
    }
    None
}

/// What a caustic photon in a marked cell counts for in the guide, against
/// 1 for a global photon. Any weight keeps the estimate unbiased (the flux
/// is divided by the density the guide draws with). In the seventh session
/// 16 took cornell_glass's caustic crop from 4.43e-4 to 3.42e-4 with the
/// balloon radius at r/√Q; with photon-centred radii capped by r (eighth
/// session) the weight no longer changes cornell_glass's error (3.49e-4 at
/// 1, 4 and 16) and its crop's (2.04e-4 at 1, 2.02e-4 at 16), while the
/// denser caustic costs lookups: 16 made importance slower than uniform
/// shooting there (lavapipe 17–19 s against 12.9 s for 1.09× lower
/// error), 4 too (14.8 s against 14.0 s). It still helps the sky-lit
/// scenes (sunrise_glass 1.21e-4 at 1, 1.05e-4 at 4), which meet issue
/// 23's target at 1 with room. So it is 1 (docs/performance.md).
pub const CAUSTIC_WEIGHT: u32 = 1;

/// Adds pass `pass`'s caustic and global photons that lie in marked cells
/// to the bins of their paths' emission numbers, a caustic photon
/// [`CAUSTIC_WEIGHT`] times (uniform draws only; `cdf` the pass's guide,
/// empty when unguided).
pub fn learn(counts: &mut [u32], seed: u32, pass: u32, qmc: u32, cdf: &[f32], importance: &ImportanceMap, caustic: &[Photon], global: &[Photon]) {
    for (photons, w) in [(caustic, CAUSTIC_WEIGHT), (global, 1)] {
        for p in photons {
            if p.id == tags::NONE || !importance.contains(Vec3::from(p.pos)) {
                continue;
            }
            let key = photon_path_key(seed, pass, p.id / MAX_PHOTON_BOUNCES, qmc);
            // Only paths the uniform half drew (all of an unguided pass).
            if !cdf.is_empty() && path_f32(key, dims::GUIDE) >= 0.5 {
                continue;
            }
            let (u, _) = guided_numbers(key, &[]);
            let b = bin_of(&u) as usize;
            counts[b] = counts[b].saturating_add(w);
        }
    }
}

/// The inclusive CDF of the counts (empty while nothing was counted).
pub fn guide_cdf(counts: &[u32]) -> Vec<f32> {
    let total: u64 = counts.iter().map(|&c| c as u64).sum();
    if total == 0 {
        return Vec::new();
    }
    let mut acc = 0u64;
    let mut cdf: Vec<f32> = counts
        .iter()
        .map(|&c| {
            acc += c as u64;
            (acc as f64 / total as f64) as f32
        })
        .collect();
    *cdf.last_mut().unwrap() = 1.0;
    cdf
}
