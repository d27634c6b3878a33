//! A smooth dielectric interface: Fresnel reflection and refraction (Snell),
//! total internal reflection, one of the two delta lobes chosen with
//! probability F. TOML: `type = "dielectric"`, `ior` (inside, default 1.5),
//! `ior_outside` (default 1). The inside is the side opposite the geometric
//! normal. Twin of `shaders/bsdf/dielectric.wgsl`.
//!
//! Radiance is compressed by (ηi/ηt)² on refraction for camera paths
//! (Veach 1997, §5.2; pbrt-v4's `TransportMode::Radiance`); photons carry
//! importance's adjoint, flux, which is not scaled.

use glam::Vec3;

use super::mirror::reflect;
use super::BsdfSample;
use crate::layout::Material;

/// Unpolarised Fresnel reflectance of light arriving at cos θi (> 0) from a
/// medium of index `eta_i` onto one of index `eta_t`; 1 under total internal
/// reflection. Also returns cos θt (0 under TIR).
#[inline]
pub fn fresnel_dielectric(cos_i: f32, eta_i: f32, eta_t: f32) -> (f32, f32) {
    let eta = eta_i / eta_t;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return (1.0, 0.0);
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let r_par = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    let r_perp = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    (0.5 * (r_par * r_par + r_perp * r_perp), cos_t)
}

/// `n` is turned to `wo`'s side; `front` says whether that is the side of
/// the geometric normal (outside); `radiance` selects camera-path scaling.
pub fn dielectric_sample(m: &Material, n: Vec3, wo: Vec3, front: bool, radiance: bool, u: f32) -> BsdfSample {
    let (ior_in, ior_out) = (m.params[0], m.params[1]);
    let (eta_i, eta_t) = if front { (ior_out, ior_in) } else { (ior_in, ior_out) };
    dielectric_sample_eta(n, wo, eta_i, eta_t, radiance, u)
}

/// The same interface between indices `eta_i` (wo's side) and `eta_t`,
/// as the medium stack gives them (`integrator::medium::crossing`).
pub fn dielectric_sample_eta(n: Vec3, wo: Vec3, eta_i: f32, eta_t: f32, radiance: bool, u: f32) -> BsdfSample {
    let cos_o = n.dot(wo).clamp(0.0, 1.0);
    let (f, cos_t) = fresnel_dielectric(cos_o, eta_i, eta_t);
    if u < f {
        return BsdfSample { wi: reflect(wo, n), weight: Vec3::ONE, pdf: f, delta: true };
    }
    let eta = eta_i / eta_t;
    let wi = (n * (eta * cos_o - cos_t) - wo * eta).normalize();
    let scale = if radiance { eta * eta } else { 1.0 };
    BsdfSample { wi, weight: Vec3::splat(scale), pdf: 1.0 - f, delta: true }
}
