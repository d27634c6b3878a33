//! Photon mapping with final gathering and precomputed irradiance, the CPU
//! twin of `shaders/integrator/photon/`. One file per pass, each the twin of
//! the WGSL file of the same name:
//!
//! - [`emit`]: photon paths from the lights, full-BSDF scattering, Russian
//!   roulette on the throughput; caustic (L S+ D) and global maps
//!   (Keller & Wald 2000: global photons kept with probability 1/Q, ×Q).
//! - [`grid`]: the reproducible hash grid (cell = 2r, counting sort ranked
//!   by photon id, prefix sums to cell ranges).
//! - [`estimate`]: density estimates (box kernel for the global map, cone
//!   filter for caustics, normal test), irradiance records (Christensen 1999)
//!   and their lookup.
//! - [`gather`]: the camera pass: specular chains from the camera, NEE,
//!   caustics, one final-gather ray per sample, corner handling.
//!
//! The decomposition of light paths and the parameters are described in
//! docs/photon-mapping.md; the driver is `crate::cpu::photon`.

pub mod emit;
pub mod estimate;
pub mod gather;
pub mod grid;
pub mod guide;

/// Photon bounces (surface interactions) traced per path at most.
pub const MAX_PHOTON_BOUNCES: u32 = 16;
/// Most steps of one marched segment through fog (`gather::in_scattered`)
/// on the camera chain, and on gather rays (one jittered sample per
/// stratum is unbiased for any number of strata: fewer steps on the many
/// gather rays trade cost for noise, not bias).
pub const MAX_MARCH_STEPS: u32 = 64;
pub const GATHER_MARCH_STEPS: u32 = 8;
/// A marched segment ends where its transmittance falls below e^−9.21 =
/// 10⁻⁴ in every channel that attenuates.
pub const MARCH_OPTICAL_DEPTH: f32 = 9.21;
/// Specular vertices followed from the camera before giving up.
pub const MAX_CAMERA_CHAIN: u32 = 16;
/// Specular vertices a gather ray follows before giving up.
pub const MAX_GATHER_CHAIN: u32 = 8;
/// Extra gather levels traced where a gather ray is short (corners).
pub const MAX_CORNER_LEVELS: u32 = 2;
/// A gather ray shorter than this many global radii is a corner: the
/// segment is traced instead of read from the irradiance cache.
pub const CORNER_FACTOR: f32 = 3.0;
/// Photons and records count only where the normals agree this well.
pub const NORMAL_COS: f32 = 0.9;
/// Grid cells are this many radii wide, so that a lookup sphere spans at
/// most 2 cells per axis (8 cells) despite rounding.
pub const CELL_RADII: f32 = 2.002;

/// The `[photons]` settings, resolved (see docs/scene-format.md).
#[derive(Debug, Clone, PartialEq)]
pub struct PhotonSettings {
    /// Photon paths emitted per pass.
    pub count: u32,
    /// Keller–Wald Q.
    pub caustic_quality: f32,
    /// Global lookup radius of pass 0; `None`: from the scene size.
    pub radius: Option<f32>,
    /// Camera samples per pixel per pass, each with one gather ray.
    pub gather_rays: u32,
    pub irradiance_fraction: f32,
    pub passes: u32,
    pub alpha: f32,
    pub final_gather: bool,
    /// Importance-driven emission (`guide`).
    pub importance: bool,
    /// Adaptive caustic radius: about this many photons per lookup
    /// (`estimate::caustic_radius`); 0: the map's radius.
    pub caustic_neighbours: u32,
}

impl Default for PhotonSettings {
    fn default() -> Self {
        Self { count: 200_000, caustic_quality: 4.0, radius: None, gather_rays: 64, irradiance_fraction: 0.25, passes: 4, alpha: 0.7, final_gather: true, importance: true, caustic_neighbours: DEFAULT_CAUSTIC_NEIGHBOURS }
    }
}

/// `[photons] caustic_neighbours` by default: the adaptive radius, each
/// caustic photon at its own (`estimate::photon_radius`). On the Cornell
/// glass caustic crop it has 0.55× the fixed radius's error at the same
/// photons (docs/performance.md); on a dense caustic it is sharper, beside
/// one it does not bleed, and it never leaks onto a plate above the floor
/// (tests/suite/caustic_radius.rs).
pub const DEFAULT_CAUSTIC_NEIGHBOURS: u32 = 16;

/// `radius = "auto"`: a disk holding ~`AUTO_PHOTONS` photons if `count`
/// photons spread over the scene's bounding sphere of radius `scene_radius`.
pub const AUTO_PHOTONS: f32 = 64.0;

pub fn auto_radius(scene_radius: f32, count: u32) -> f32 {
    scene_radius.max(1e-30) * (AUTO_PHOTONS / count.max(1) as f32).sqrt()
}

/// Radii (global, caustic) of progressive pass `k`: r²ₖ₊₁ = r²ₖ (k+1+α)/(k+2)
/// (Knaus & Zwicker 2011, their pass index i = k + 1). The caustic map is Q
/// times denser for the same flux, so its radius is r/√Q.
pub fn pass_radii(r0: f32, q: f32, alpha: f32, k: u32) -> (f32, f32) {
    let mut r2 = r0 as f64 * r0 as f64;
    for i in 0..k {
        r2 *= (i as f64 + 1.0 + alpha as f64) / (i as f64 + 2.0);
    }
    let r = r2.sqrt() as f32;
    (r, r / q.max(1.0).sqrt())
}
