//! A conductor: exact Fresnel reflectance of a complex index η + ik, smooth
//! (a delta lobe) or rough (anisotropic GGX, α itself per tangent axis,
//! visible-normal sampling). TOML: `type = "conductor"`, `eta` and `k`
//! (`[r, g, b]`) or `preset`, `roughness` (α, or `[αu, αv]`; 0 = smooth),
//! `tangent` (see docs/scene-format.md). Twin of `shaders/bsdf/conductor.wgsl`.
//!
//! Material: albedo = η, extra = k, params = [αu, αv, 0, 0].

use glam::Vec3;

use super::frame::shading_frame;
use super::fresnel::fresnel_conductor;
use super::microfacet::{ggx_d, ggx_g1, ggx_reflect_pdf, ggx_sample_visible, MIN_ALPHA};
use super::mirror::reflect;
use super::BsdfSample;
use crate::layout::Material;

fn eta_k(m: &Material) -> (Vec3, Vec3) {
    (Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2]), Vec3::new(m.extra[0], m.extra[1], m.extra[2]))
}

/// A smooth conductor (both α below [`MIN_ALPHA`]) is a delta lobe.
pub fn conductor_is_smooth(m: &Material) -> bool {
    m.params[0] < MIN_ALPHA && m.params[1] < MIN_ALPHA
}

fn alphas(m: &Material) -> (f32, f32) {
    (m.params[0].max(MIN_ALPHA), m.params[1].max(MIN_ALPHA))
}

pub fn conductor_eval(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    if conductor_is_smooth(m) {
        return Vec3::ZERO;
    }
    let fr = shading_frame(m, n, dpdu);
    let (lo, li) = (fr.to_local(wo), fr.to_local(wi));
    if lo.z <= 0.0 || li.z <= 0.0 {
        return Vec3::ZERO;
    }
    let h = (lo + li).normalize();
    let (ax, ay) = alphas(m);
    let (eta, k) = eta_k(m);
    let g = ggx_g1(lo, h, ax, ay) * ggx_g1(li, h, ax, ay);
    fresnel_conductor(lo.dot(h), eta, k) * (ggx_d(h, ax, ay) * g / (4.0 * lo.z))
}

pub fn conductor_pdf(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    if conductor_is_smooth(m) {
        return 0.0;
    }
    let fr = shading_frame(m, n, dpdu);
    let (lo, li) = (fr.to_local(wo), fr.to_local(wi));
    if lo.z <= 0.0 || li.z <= 0.0 {
        return 0.0;
    }
    let (ax, ay) = alphas(m);
    ggx_reflect_pdf(lo, (lo + li).normalize(), ax, ay)
}

pub fn conductor_sample(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, u: f32, v: f32) -> BsdfSample {
    let (eta, k) = eta_k(m);
    if conductor_is_smooth(m) {
        let f = fresnel_conductor(n.dot(wo), eta, k);
        return BsdfSample { wi: reflect(wo, n), weight: f, pdf: 1.0, delta: true };
    }
    let fr = shading_frame(m, n, dpdu);
    let lo = fr.to_local(wo);
    if lo.z <= 0.0 {
        return BsdfSample::NONE;
    }
    let (ax, ay) = alphas(m);
    let h = ggx_sample_visible(lo, ax, ay, u, v);
    let li = reflect(lo, h);
    if li.z <= 0.0 {
        return BsdfSample::NONE;
    }
    let pdf = ggx_reflect_pdf(lo, h, ax, ay);
    if !(pdf > 0.0) {
        return BsdfSample::NONE;
    }
    // f·cos/pdf = F·G1(wi): the D and G1(wo) of the pdf cancel.
    let weight = fresnel_conductor(lo.dot(h), eta, k) * ggx_g1(li, h, ax, ay);
    BsdfSample { wi: fr.to_world(li).normalize(), weight, pdf, delta: false }
}
