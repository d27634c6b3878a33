//! The Ashikhmin–Shirley anisotropic Phong BRDF (Ashikhmin & Shirley 2000),
//! as LiAR had it, with the pdf its sampler really has. With k1 = wo,
//! k2 = wi, h their half vector, (u, v, n) the tangent frame:
//!   ρs = √((nu+1)(nv+1)) / (8π) · (n·h)^(nu cos²φh + nv sin²φh)
//!        / ((h·k) max(n·k1, n·k2)) · F(h·k),  F Schlick's with Rs,
//!   ρd = 28/(23π) Rd (1 − Rs) (1 − (1 − n·k1/2)⁵) (1 − (1 − n·k2/2)⁵).
//! The half vector is sampled with φh = atan(√((nu+1)/(nv+1)) tan(πξ₁/2))
//! (per quadrant) and cos θh = (1 − ξ₂)^(1/(nu cos²φh + nv sin²φh + 1)); its
//! density per solid angle of h is √((nu+1)(nv+1))/(2π) · (n·h)^(nu cos²φh +
//! nv sin²φh) (the cos θh of the solid-angle measure included), and that of
//! k2 is that over 4 (k1·h). One lobe is chosen with probability
//! mean(Rs) : mean(Rd)·(1 − mean(Rs)). TOML: `type = "ashikhmin_shirley"`,
//! `diffuse` = Rd, `specular` = Rs, `nu`, `nv`, `tangent`. Twin of
//! `shaders/bsdf/ashikhmin_shirley.wgsl`.
//!
//! Material: albedo = Rd, extra = Rs, params = [nu, nv, 0, 0].

use glam::Vec3;
use std::f32::consts::{FRAC_PI_2, PI};

use super::frame::{shading_frame, TangentFrame};
use super::fresnel::fresnel_schlick;
use super::mirror::reflect;
use super::BsdfSample;
use crate::layout::Material;
use crate::sampling::cosine_hemisphere;

fn rd(m: &Material) -> Vec3 {
    Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2])
}

fn rs(m: &Material) -> Vec3 {
    Vec3::new(m.extra[0], m.extra[1], m.extra[2])
}

/// The exponent nu cos²φh + nv sin²φh of a local half vector.
fn exponent(m: &Material, h: Vec3) -> f32 {
    let s2 = (1.0 - h.z * h.z).max(0.0);
    if s2 <= 0.0 {
        // φ is undefined at the pole; the power of n·h = 1 is 1 anyway.
        return 0.5 * (m.params[0] + m.params[1]);
    }
    (m.params[0] * h.x * h.x + m.params[1] * h.y * h.y) / s2
}

/// Density of the half vector per solid angle of h.
fn half_pdf(m: &Material, h: Vec3) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let (nu, nv) = (m.params[0], m.params[1]);
    ((nu + 1.0) * (nv + 1.0)).sqrt() / (2.0 * PI) * h.z.powf(exponent(m, h))
}

fn p_specular(m: &Material) -> f32 {
    let s = rs(m).dot(Vec3::ONE) / 3.0;
    let d = rd(m).dot(Vec3::ONE) / 3.0 * (1.0 - s);
    if s + d > 0.0 {
        s / (s + d)
    } else {
        0.5
    }
}

fn eval_local(m: &Material, lo: Vec3, li: Vec3) -> Vec3 {
    if lo.z <= 0.0 || li.z <= 0.0 {
        return Vec3::ZERO;
    }
    let (nu, nv) = (m.params[0], m.params[1]);
    let h = (lo + li).normalize();
    let hk = h.dot(lo).max(1e-8);
    let spec = ((nu + 1.0) * (nv + 1.0)).sqrt() / (8.0 * PI) * h.z.max(0.0).powf(exponent(m, h)) / (hk * lo.z.max(li.z));
    let f = fresnel_schlick(hk, rs(m));
    let p5 = |c: f32| 1.0 - (1.0 - 0.5 * c).powi(5);
    let diff = rd(m) * (Vec3::ONE - rs(m)) * (28.0 / (23.0 * PI) * p5(lo.z) * p5(li.z));
    (f * spec + diff) * li.z
}

fn pdf_local(m: &Material, lo: Vec3, li: Vec3) -> f32 {
    if lo.z <= 0.0 || li.z <= 0.0 {
        return 0.0;
    }
    let h = (lo + li).normalize();
    let ps = p_specular(m);
    ps * half_pdf(m, h) / (4.0 * h.dot(lo).max(1e-8)) + (1.0 - ps) * li.z / PI
}

pub fn ashikhmin_shirley_eval(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    let fr = shading_frame(m, n, dpdu);
    eval_local(m, fr.to_local(wo), fr.to_local(wi))
}

pub fn ashikhmin_shirley_pdf(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let fr = shading_frame(m, n, dpdu);
    pdf_local(m, fr.to_local(wo), fr.to_local(wi))
}

/// A half vector from (u, v) in [0, 1)², by quadrant.
fn sample_half(m: &Material, u: f32, v: f32) -> Vec3 {
    let (nu, nv) = (m.params[0], m.params[1]);
    let q = (u * 4.0).floor().min(3.0);
    let uq = u * 4.0 - q;
    let base = (((nu + 1.0) / (nv + 1.0)).sqrt() * (FRAC_PI_2 * uq).tan()).atan();
    let phi = match q as u32 {
        0 => base,
        1 => PI - base,
        2 => PI + base,
        _ => 2.0 * PI - base,
    };
    let (sp, cp) = crate::trig::sin_cos(phi);
    let e = nu * cp * cp + nv * sp * sp;
    let cos_t = (1.0 - v).max(0.0).powf(1.0 / (e + 1.0));
    let sin_t = (1.0 - cos_t * cos_t).max(0.0).sqrt();
    Vec3::new(sin_t * cp, sin_t * sp, cos_t)
}

pub fn ashikhmin_shirley_sample(m: &Material, n: Vec3, dpdu: Vec3, wo: Vec3, u: f32, v: f32) -> BsdfSample {
    let fr: TangentFrame = shading_frame(m, n, dpdu);
    let lo = fr.to_local(wo);
    if lo.z <= 0.0 {
        return BsdfSample::NONE;
    }
    let ps = p_specular(m);
    let li = if u < ps {
        let h = sample_half(m, (u / ps).min(0.999_999_94), v);
        reflect(lo, h)
    } else {
        cosine_hemisphere(((u - ps) / (1.0 - ps)).clamp(0.0, 1.0), v)
    };
    let pdf = pdf_local(m, lo, li);
    if !(pdf > 0.0) {
        return BsdfSample::NONE;
    }
    BsdfSample { wi: fr.to_world(li).normalize(), weight: eval_local(m, lo, li) / pdf, pdf, delta: false }
}
