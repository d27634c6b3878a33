//! Fresnel equations shared by the BSDFs: the exact conductor reflectance
//! for a complex index η + ik, the two polarised reflectances of a
//! dielectric interface, and Schlick's approximation (Ashikhmin–Shirley).
//! The unpolarised dielectric one is `dielectric::fresnel_dielectric`.
//! Twin of `shaders/bsdf/fresnel.wgsl`.

use glam::Vec3;

/// Unpolarised reflectance of a conductor of complex index `eta + i k`
/// (relative to the outside medium) at cos θi in (0, 1], per channel;
/// exact (pbrt-v3's closed form of the complex Fresnel equations).
pub fn fresnel_conductor(cos_i: f32, eta: Vec3, k: Vec3) -> Vec3 {
    let c = cos_i.clamp(0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let eta2 = eta * eta;
    let k2 = k * k;
    let t0 = eta2 - k2 - Vec3::splat(s2);
    let a2b2 = (t0 * t0 + 4.0 * eta2 * k2).max(Vec3::ZERO);
    let a2b2 = Vec3::new(a2b2.x.sqrt(), a2b2.y.sqrt(), a2b2.z.sqrt());
    let t1 = a2b2 + Vec3::splat(c2);
    let a2 = (0.5 * (a2b2 + t0)).max(Vec3::ZERO);
    let a = Vec3::new(a2.x.sqrt(), a2.y.sqrt(), a2.z.sqrt());
    let t2 = 2.0 * c * a;
    let rs = (t1 - t2) / (t1 + t2).max(Vec3::splat(1e-30));
    let t3 = c2 * a2b2 + Vec3::splat(s2 * s2);
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / (t3 + t4).max(Vec3::splat(1e-30));
    (0.5 * (rp + rs)).clamp(Vec3::ZERO, Vec3::ONE)
}

/// The s- and p-polarised reflectances (r_s², r_p²) of light arriving at
/// cos θi from index `eta_i` onto `eta_t`, and cos θt; (1, 1, 0) under
/// total internal reflection.
pub fn fresnel_polarized(cos_i: f32, eta_i: f32, eta_t: f32) -> (f32, f32, f32) {
    let cos_i = cos_i.clamp(0.0, 1.0);
    let eta = eta_i / eta_t;
    let sin2_t = eta * eta * (1.0 - cos_i * cos_i).max(0.0);
    if sin2_t >= 1.0 {
        return (1.0, 1.0, 0.0);
    }
    let cos_t = (1.0 - sin2_t).max(0.0).sqrt();
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    (rs * rs, rp * rp, cos_t)
}

/// Schlick's approximation with normal-incidence reflectance `r0`.
pub fn fresnel_schlick(cos_i: f32, r0: Vec3) -> Vec3 {
    let m = (1.0 - cos_i.clamp(0.0, 1.0)).powi(5);
    r0 + (Vec3::ONE - r0) * m
}
