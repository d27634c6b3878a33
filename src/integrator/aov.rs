//! AOV layers (arbitrary output variables) for denoisers and compositors:
//! albedo, normal, depth and position per pixel, the same on both
//! integrators. Twin of `shaders/integrator/aov.wgsl`.
//!
//! Each pixel takes [`aov_samples`] jittered camera rays of a stream of
//! their own ([`crate::rng::streams::AOV`]; the render's numbers are not
//! touched). Along each ray:
//! - **depth** and **position** are those of the first surface hit (delta
//!   or not): the distance along the camera's view axis (Blender's Z) and
//!   the world-space point;
//! - **albedo** and **normal** are those of the first non-delta hit,
//!   reached through at most [`MAX_AOV_CHAIN`] delta vertices (mirrors,
//!   glass, smooth metal; one lobe drawn per vertex, its colour carried),
//!   as Intel Open Image Denoise recommends. The normal is the shading
//!   normal on the side the ray came from, world space.
//!
//! A ray that leaves the scene adds 0 to albedo and normal; depth and
//! position average over the rays that hit something, and are ∞ and 0
//! where none did. Media are not followed (no Beer's law): the albedo is the
//! surfaces' colour.

use glam::Vec3;

use crate::bsdf::{bsdf_is_delta, bsdf_sample};
use crate::bvh::intersect_scene;
use crate::camera::camera_ray;
use crate::geometry::ray::spawn_ray;
use crate::integrator::surface::{material_at_hit, surface_hit, turned_shading_normal};
use crate::layout::{tags, Material};
use crate::rng::{rng_f32, rng_key, streams};
use crate::scene_data::SceneData;

/// A layer: `[render] aovs` and `--aov` name them.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord)]
pub enum AovKind {
    Albedo,
    Normal,
    Depth,
    Position,
}

impl AovKind {
    pub const NAMES: &'static [&'static str] = &["albedo", "normal", "depth", "position"];

    pub fn from_name(name: &str) -> Option<Self> {
        Some(match name {
            "albedo" => Self::Albedo,
            "normal" => Self::Normal,
            "depth" => Self::Depth,
            "position" => Self::Position,
            _ => return None,
        })
    }

    pub fn name(self) -> &'static str {
        Self::NAMES[self as usize]
    }

    /// The EXR channels of the layer (`albedo.R` …, as Open Image Denoise
    /// and Blender's compositor name them).
    pub fn channels(self) -> &'static [&'static str] {
        match self {
            Self::Albedo => &["albedo.R", "albedo.G", "albedo.B"],
            Self::Normal => &["normal.X", "normal.Y", "normal.Z"],
            Self::Depth => &["depth.Z"],
            Self::Position => &["position.X", "position.Y", "position.Z"],
        }
    }
}

/// The most delta vertices followed to the albedo and normal.
pub const MAX_AOV_CHAIN: u32 = 8;
/// The most camera rays per pixel.
pub const MAX_AOV_SAMPLES: u32 = 64;

/// Rays per pixel for a render of `spp` samples (the photon mapper's
/// passes × gather rays): as many, at most [`MAX_AOV_SAMPLES`].
pub fn aov_samples(spp: u64) -> u32 {
    spp.clamp(1, MAX_AOV_SAMPLES as u64) as u32
}

/// A pixel's sums over its rays, as the kernel writes them (three
/// `vec4<f32>`): albedo and the number of rays that hit; normal and depth;
/// position.
#[repr(C)]
#[derive(Debug, Clone, Copy, Default, PartialEq, bytemuck::Pod, bytemuck::Zeroable)]
pub struct AovSums {
    pub albedo: [f32; 3],
    pub hits: f32,
    pub normal: [f32; 3],
    pub depth: f32,
    pub position: [f32; 3],
    pub _pad: f32,
}

/// The finished layers of one image, row 0 at the top.
#[derive(Debug, Clone, PartialEq)]
pub struct Aovs {
    pub albedo: Vec<[f32; 3]>,
    pub normal: Vec<[f32; 3]>,
    pub depth: Vec<f32>,
    pub position: Vec<[f32; 3]>,
}

impl Aovs {
    /// Layer `kind`'s values, one `Vec` per channel.
    pub fn channels(&self, kind: AovKind) -> Vec<Vec<f32>> {
        let split = |v: &[[f32; 3]]| (0..3).map(|c| v.iter().map(|p| p[c]).collect()).collect();
        match kind {
            AovKind::Albedo => split(&self.albedo),
            AovKind::Normal => split(&self.normal),
            AovKind::Depth => vec![self.depth.clone()],
            AovKind::Position => split(&self.position),
        }
    }

    /// Means of `sums`, each pixel's taken over `samples` rays.
    pub fn from_sums(sums: &[AovSums], samples: u32) -> Self {
        let n = samples.max(1) as f32;
        let per = |v: [f32; 3], d: f32| v.map(|x| x / d);
        Self {
            albedo: sums.iter().map(|s| per(s.albedo, n)).collect(),
            normal: sums.iter().map(|s| per(s.normal, n)).collect(),
            depth: sums.iter().map(|s| if s.hits > 0.0 { s.depth / s.hits } else { f32::INFINITY }).collect(),
            position: sums.iter().map(|s| if s.hits > 0.0 { per(s.position, s.hits) } else { [0.0; 3] }).collect(),
        }
    }
}

/// The albedo a denoiser wants of a non-delta material: the colour it
/// reflects under uniform light, to first order — the base colour of
/// diffuse and plastic, Rd + Rs of Ashikhmin–Shirley (at most 1), the
/// normal-incidence Fresnel reflectance of a rough conductor.
pub fn aov_albedo(m: &Material) -> Vec3 {
    let a = Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2]);
    match m.kind {
        tags::MATERIAL_CONDUCTOR => crate::bsdf::fresnel::fresnel_conductor(1.0, a, Vec3::new(m.extra[0], m.extra[1], m.extra[2])),
        tags::MATERIAL_ASHIKHMIN_SHIRLEY => (a + Vec3::new(m.extra[0], m.extra[1], m.extra[2])).min(Vec3::ONE),
        _ => a,
    }
}

/// The sums of pixel (`px`, `py`) over `samples` rays.
pub fn aov_pixel(scene: &SceneData, px: u32, py: u32, samples: u32) -> AovSums {
    let f = &scene.frame;
    let v = |a: [f32; 4]| Vec3::new(a[0], a[1], a[2]);
    let (eye, forward) = (v(f.cam_pos), v(f.cam_forward).normalize());
    let mut out = AovSums::default();
    let add = |acc: &mut [f32; 3], x: Vec3| {
        acc[0] += x.x;
        acc[1] += x.y;
        acc[2] += x.z;
    };
    for sample in 0..samples {
        let key = rng_key(f.seed ^ streams::AOV, py * f.width + px, sample);
        let mut ray = camera_ray(f, px as f32 + rng_f32(key, 0), py as f32 + rng_f32(key, 1));
        let mut beta = Vec3::ONE;
        for k in 0..=MAX_AOV_CHAIN {
            let hit = intersect_scene(scene, &ray, f32::MAX);
            if hit.prim == tags::NONE {
                break;
            }
            let s = surface_hit(scene, &hit, ray.origin, ray.dir);
            if k == 0 {
                out.hits += 1.0;
                out.depth += (s.p - eye).dot(forward);
                add(&mut out.position, s.p);
            }
            let wo = -ray.dir;
            let cos_o = s.n.dot(wo);
            let n = if cos_o >= 0.0 { s.n } else { -s.n };
            let m = material_at_hit(scene, &s);
            let ns = turned_shading_normal(&s, n);
            if !bsdf_is_delta(&m) {
                add(&mut out.albedo, beta * aov_albedo(&m));
                add(&mut out.normal, ns);
                break;
            }
            let d = 2 + 2 * k;
            let bs = bsdf_sample(&m, ns, s.dpdu, wo, cos_o >= 0.0, true, rng_f32(key, d), rng_f32(key, d + 1));
            if bs.pdf <= 0.0 {
                break;
            }
            beta *= bs.weight;
            ray = spawn_ray(s.p, s.n, bs.wi, f.cam_pos[3]);
        }
    }
    out
}

/// Every pixel's sums, rows in parallel.
pub fn aov_sums_cpu(scene: &SceneData, samples: u32) -> Vec<AovSums> {
    use rayon::prelude::*;
    let f = &scene.frame;
    (0..f.height).into_par_iter().flat_map_iter(|y| (0..f.width).map(move |x| aov_pixel(scene, x, y, samples))).collect()
}
