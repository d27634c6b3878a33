//! BSDFs, dispatched on `Material::kind` (`tags::MATERIAL_*`) with a `match`,
//! as `shaders/bsdf/bsdf.wgsl` does with a `switch`. Conventions (both sides):
//! `n` is the unit geometric normal turned to the side of `wo`; `eval`
//! returns f·|cos θi|; `sample` returns the weight f·|cos θi| / pdf and the
//! solid-angle pdf (pdf = 0: no sample).

pub mod diffuse;

use glam::Vec3;

use crate::layout::{tags, Material};

#[derive(Clone, Copy, Debug)]
pub struct BsdfSample {
    pub wi: Vec3,
    pub weight: Vec3,
    pub pdf: f32,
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

pub fn bsdf_sample(m: &Material, n: Vec3, wo: Vec3, u: f32, v: f32) -> BsdfSample {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_sample(m, n, wo, u, v),
        _ => BsdfSample { wi: Vec3::ZERO, weight: Vec3::ZERO, pdf: 0.0 },
    }
}
