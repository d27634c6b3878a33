//! BSDFs, dispatched on `Material::kind` (`tags::MATERIAL_*`) with a `match`,
//! as `shaders/bsdf/bsdf.wgsl` does with a `switch`. Conventions (both sides):
//! `n` is the unit geometric normal turned to the side of `wo`, and `front`
//! says whether `wo` is on the side of the geometric normal itself (the
//! outside of a dielectric); `eval` returns f·|cos θi|; `sample` returns the
//! weight f·|cos θi| / pdf and the solid-angle pdf (pdf = 0: no sample).
//! Delta lobes (mirror, dielectric) are only sampled: `eval` and `pdf` are 0
//! for them, the sample says `delta = true` and its pdf is the discrete
//! probability of the lobe. `radiance` is true on camera paths and false for
//! photons (the adjoint: no η² on refraction).

pub mod dielectric;
pub mod diffuse;
pub mod mirror;

use glam::Vec3;

use crate::layout::{tags, Material};

#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub weight: Vec3,
    pub pdf: f32,
    /// The sampled lobe is a Dirac delta (no light sampling, no MIS).
    pub delta: bool,
}

impl BsdfSample {
    pub const NONE: Self = Self { wi: Vec3::ZERO, weight: Vec3::ZERO, pdf: 0.0, delta: false };
}

/// True when every lobe of the material is a delta (skip light sampling).
pub fn bsdf_is_delta(m: &Material) -> bool {
    matches!(m.kind, tags::MATERIAL_MIRROR | tags::MATERIAL_DIELECTRIC)
}

pub fn bsdf_eval(m: &Material, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_eval(m, n, wo, wi),
        _ => Vec3::ZERO,
    }
}

pub fn bsdf_pdf(m: &Material, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_pdf(m, n, wo, wi),
        _ => 0.0,
    }
}

pub fn bsdf_sample(m: &Material, n: Vec3, wo: Vec3, front: bool, radiance: bool, u: f32, v: f32) -> BsdfSample {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_sample(m, n, wo, u, v),
        tags::MATERIAL_MIRROR => mirror::mirror_sample(m, n, wo),
        tags::MATERIAL_DIELECTRIC => dielectric::dielectric_sample(m, n, wo, front, radiance, u),
        _ => BsdfSample::NONE,
    }
}
