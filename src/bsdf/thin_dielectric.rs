//! A thin dielectric pane (LiAR's ThinDielectric): a slab with two parallel
//! interfaces of index `ior`, summed over all internal reflections, with
//! Beer's law inside. Per polarisation r = Fresnel reflectance of one
//! interface, t = τ^(1/cos θt) the slab's transmittance along the refracted
//! path (τ = internal transmittance at normal incidence):
//!   R = r + (1−r)² r t² / (1 − r² t²),  T = (1−r)² t / (1 − r² t²),
//! computed for s and p separately and then averaged (beyond LiAR, which
//! averaged r first). Transmission goes straight through (no net bending, no
//! η² scaling: the same medium on both sides). Two delta lobes, one chosen
//! with probability mean(R) / (mean(R) + mean(T)). TOML: `type =
//! "thin_dielectric"`, `ior` (1.5), `transmittance` = τ ([1, 1, 1]).
//! Twin of `shaders/bsdf/thin_dielectric.wgsl`.
//!
//! Material: albedo = τ, params = [ior, 0, 0, 0].

use glam::Vec3;

use super::fresnel::fresnel_polarized;
use super::mirror::reflect;
use super::BsdfSample;
use crate::layout::Material;

/// (R, T) of the pane at cos θ of the incident direction (> 0).
pub fn thin_dielectric_rt(m: &Material, cos_o: f32) -> (Vec3, Vec3) {
    let tau = Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2]);
    let (rs, rp, cos_t) = fresnel_polarized(cos_o, 1.0, m.params[0]);
    if cos_t <= 0.0 {
        return (Vec3::ONE, Vec3::ZERO);
    }
    // Beer's law along the refracted path through the slab.
    let e = 1.0 / cos_t;
    let t = Vec3::new(tau.x.powf(e), tau.y.powf(e), tau.z.powf(e));
    let series = |r: f32| -> (Vec3, Vec3) {
        if r >= 1.0 {
            return (Vec3::ONE, Vec3::ZERO);
        }
        let denom = Vec3::ONE - r * r * t * t;
        let one_r2 = (1.0 - r) * (1.0 - r);
        (Vec3::splat(r) + one_r2 * r * t * t / denom, one_r2 * t / denom)
    };
    let (r_s, t_s) = series(rs);
    let (r_p, t_p) = series(rp);
    (0.5 * (r_s + r_p), 0.5 * (t_s + t_p))
}

pub fn thin_dielectric_sample(m: &Material, n: Vec3, wo: Vec3, u: f32) -> BsdfSample {
    let cos_o = n.dot(wo).clamp(0.0, 1.0);
    let (r, t) = thin_dielectric_rt(m, cos_o);
    let (mr, mt) = ((r.x + r.y + r.z) / 3.0, (t.x + t.y + t.z) / 3.0);
    if !(mr + mt > 0.0) {
        return BsdfSample::NONE;
    }
    let p_r = mr / (mr + mt);
    if u < p_r {
        BsdfSample { wi: reflect(wo, n), weight: r / p_r, pdf: p_r, delta: true }
    } else {
        BsdfSample { wi: -wo, weight: t / (1.0 - p_r), pdf: 1.0 - p_r, delta: true }
    }
}
