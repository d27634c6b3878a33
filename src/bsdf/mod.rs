//! BSDFs, dispatched on `Material::kind` (`tags::MATERIAL_*`) with a `match`,
//! as `shaders/bsdf/bsdf.wgsl` does with a `switch`. Conventions (both sides):
//! `n` is the unit geometric normal turned to the side of `wo`, `dpdu` the
//! shape's parameterisation direction at the hit (the tangent of anisotropic
//! materials without an explicit one, [`frame`]), and `front` says whether
//! `wo` is on the side of the geometric normal itself (the outside of a
//! dielectric); `eval` returns f·|cos θi|; `sample` returns the weight
//! f·|cos θi| / pdf and the solid-angle pdf (pdf = 0: no sample).
//! Delta lobes (mirror, dielectrics, smooth conductor, the smooth plastic's
//! coat) are only sampled: `eval` and `pdf` leave them out, the sample says
//! `delta = true` and its pdf is the discrete probability of the lobe.
//! `radiance` is true on camera paths and false for photons (the adjoint: no
//! η² on refraction).

pub mod ashikhmin_shirley;
pub mod conductor;
pub mod dielectric;
pub mod diffuse;
pub mod frame;
pub mod fresnel;
pub mod microfacet;
pub mod mirror;
pub mod phase;
pub mod plastic;
pub mod thin_dielectric;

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
    match m.kind {
        tags::MATERIAL_MIRROR | tags::MATERIAL_DIELECTRIC | tags::MATERIAL_THIN_DIELECTRIC => true,
        tags::MATERIAL_CONDUCTOR => conductor::conductor_is_smooth(m),
        _ => false,
    }
}

/// True when some lobe of the material is a delta (its photons can start
/// caustics): the delta materials and the smooth plastic's coat.
pub fn bsdf_has_delta_lobe(m: &Material) -> bool {
    bsdf_is_delta(m) || (m.kind == tags::MATERIAL_PLASTIC && m.params[1] < microfacet::MIN_ALPHA)
}

/// True when the material can transmit (a sampled direction below the
/// geometric surface is then legitimate, not a shading-normal leak).
pub fn bsdf_transmits(m: &Material) -> bool {
    matches!(m.kind, tags::MATERIAL_DIELECTRIC | tags::MATERIAL_THIN_DIELECTRIC)
}

/// True for the pure Lambertian material, the one the photon mapper's
/// density estimate ρ/π·E assumes at its gather points.
pub fn bsdf_is_lambertian(m: &Material) -> bool {
    m.kind == tags::MATERIAL_DIFFUSE
}

pub fn bsdf_eval(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_eval(m, n, wo, wi),
        tags::MATERIAL_CONDUCTOR => conductor::conductor_eval(m, n, dpdu, wo, wi),
        tags::MATERIAL_PLASTIC => plastic::plastic_eval(m, n, wo, wi),
        tags::MATERIAL_ASHIKHMIN_SHIRLEY => ashikhmin_shirley::ashikhmin_shirley_eval(m, n, dpdu, wo, wi),
        _ => Vec3::ZERO,
    }
}

pub fn bsdf_pdf(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_pdf(m, n, wo, wi),
        tags::MATERIAL_CONDUCTOR => conductor::conductor_pdf(m, n, dpdu, wo, wi),
        tags::MATERIAL_PLASTIC => plastic::plastic_pdf(m, n, wo, wi),
        tags::MATERIAL_ASHIKHMIN_SHIRLEY => ashikhmin_shirley::ashikhmin_shirley_pdf(m, n, dpdu, wo, wi),
        _ => 0.0,
    }
}

#[allow(clippy::too_many_arguments)]
pub fn bsdf_sample(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, front: bool, radiance: bool, u: f32, v: f32) -> BsdfSample {
    match m.kind {
        tags::MATERIAL_DIFFUSE => diffuse::diffuse_sample(m, n, wo, u, v),
        tags::MATERIAL_MIRROR => mirror::mirror_sample(m, n, wo),
        tags::MATERIAL_DIELECTRIC => dielectric::dielectric_sample(m, n, wo, front, radiance, u),
        tags::MATERIAL_CONDUCTOR => conductor::conductor_sample(m, n, dpdu, wo, u, v),
        tags::MATERIAL_THIN_DIELECTRIC => thin_dielectric::thin_dielectric_sample(m, n, wo, u),
        tags::MATERIAL_PLASTIC => plastic::plastic_sample(m, n, wo, u, v),
        tags::MATERIAL_ASHIKHMIN_SHIRLEY => ashikhmin_shirley::ashikhmin_shirley_sample(m, n, dpdu, wo, u, v),
        _ => BsdfSample::NONE,
    }
}
