//! Plastic: a dielectric coat of index `ior` over a Lambertian base of
//! albedo ρ, smooth (a delta specular lobe) or rough (a GGX specular lobe of
//! α = `roughness`). The base's light crosses the coat twice, and the light
//! reflected back down by the coat bounces on the base again:
//!   f_d = (1 − F(θi))(1 − F(θo)) ρ / (π η² (1 − ρ F_dr)),
//! F the coat's Fresnel reflectance, F_dr its diffuse reflectance from
//! inside (computed on the host, `plastic_fdr_inside`). This is Mitsuba 3's
//! `plastic` with `nonlinear = true`. For the rough coat, the diffuse term
//! keeps the smooth coat's (1 − F) at the macroscopic angles (an
//! approximation; Mitsuba's `roughplastic` uses tabulated integrals).
//! One lobe is sampled with probability F(θo) : (1 − F(θo))·mean(ρ).
//! TOML: `type = "plastic"`, `albedo`, `ior` (1.5), `roughness` (0).
//! Twin of `shaders/bsdf/plastic.wgsl`.
//!
//! Material: albedo = ρ, params = [ior, α, F_dr, 0].

use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

use super::dielectric::fresnel_dielectric;
use super::microfacet::{ggx_d, ggx_g1, ggx_reflect_pdf, ggx_sample_visible, MIN_ALPHA};
use super::mirror::reflect;
use super::BsdfSample;
use crate::layout::Material;
use crate::sampling::{cosine_hemisphere, onb};

/// The coat's diffuse reflectance seen from inside: 2∫₀¹ F(μ) μ dμ for light
/// going from index `ior` to 1 (total internal reflection included), by the
/// midpoint rule on 4096 steps (host only; stored in `params[2]`).
pub fn plastic_fdr_inside(ior: f32) -> f32 {
    let steps = 4096;
    let mut sum = 0.0f64;
    for k in 0..steps {
        let mu = (k as f64 + 0.5) / steps as f64;
        sum += fresnel_dielectric(mu as f32, ior, 1.0).0 as f64 * mu;
    }
    (2.0 * sum / steps as f64) as f32
}

fn rho(m: &Material) -> Vec3 {
    Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2])
}

fn is_rough(m: &Material) -> bool {
    m.params[1] >= MIN_ALPHA
}

/// Probability of sampling the specular lobe.
fn p_specular(m: &Material, cos_o: f32) -> f32 {
    let f = fresnel_dielectric(cos_o, 1.0, m.params[0]).0;
    let d = (m.albedo[0] + m.albedo[1] + m.albedo[2]) / 3.0;
    let total = f + (1.0 - f) * d;
    if total > 0.0 {
        f / total
    } else {
        1.0
    }
}

fn diffuse_term(m: &Material, cos_o: f32, cos_i: f32) -> Vec3 {
    let ior = m.params[0];
    let (fo, fi) = (fresnel_dielectric(cos_o, 1.0, ior).0, fresnel_dielectric(cos_i, 1.0, ior).0);
    let r = rho(m);
    let denom = Vec3::ONE - r * m.params[2];
    r / denom * ((1.0 - fi) * (1.0 - fo) / (ior * ior) * FRAC_1_PI * cos_i)
}

fn specular_term(m: &Material, lo: Vec3, li: Vec3) -> f32 {
    let a = m.params[1];
    let h = (lo + li).normalize();
    let f = fresnel_dielectric(lo.dot(h).clamp(0.0, 1.0), 1.0, m.params[0]).0;
    f * ggx_d(h, a, a) * ggx_g1(lo, h, a, a) * ggx_g1(li, h, a, a) / (4.0 * lo.z)
}

/// The local frame of the isotropic lobes (no tangent needed).
fn local(n: Vec3, w: Vec3) -> Vec3 {
    let (t, b) = onb(n);
    Vec3::new(w.dot(t), w.dot(b), w.dot(n))
}

pub fn plastic_eval(m: &Material, n: Vec3, wo: Vec3, wi: Vec3) -> Vec3 {
    let (co, ci) = (n.dot(wo), n.dot(wi));
    if co <= 0.0 || ci <= 0.0 {
        return Vec3::ZERO;
    }
    let mut f = diffuse_term(m, co, ci);
    if is_rough(m) {
        f += Vec3::splat(specular_term(m, local(n, wo), local(n, wi)));
    }
    f
}

pub fn plastic_pdf(m: &Material, n: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let (co, ci) = (n.dot(wo), n.dot(wi));
    if co <= 0.0 || ci <= 0.0 {
        return 0.0;
    }
    let ps = p_specular(m, co);
    let mut pdf = (1.0 - ps) * ci * FRAC_1_PI;
    if is_rough(m) {
        let (lo, li) = (local(n, wo), local(n, wi));
        let a = m.params[1];
        pdf += ps * ggx_reflect_pdf(lo, (lo + li).normalize(), a, a);
    }
    pdf
}

pub fn plastic_sample(m: &Material, n: Vec3, wo: Vec3, u: f32, v: f32) -> BsdfSample {
    let co = n.dot(wo);
    if co <= 0.0 {
        return BsdfSample::NONE;
    }
    let ps = p_specular(m, co);
    let wi = if u < ps {
        let u = (u / ps).min(1.0);
        if !is_rough(m) {
            let f = fresnel_dielectric(co, 1.0, m.params[0]).0;
            return BsdfSample { wi: reflect(wo, n), weight: Vec3::splat(f / ps), pdf: ps, delta: true };
        }
        let (t, b) = onb(n);
        let a = m.params[1];
        let h = ggx_sample_visible(local(n, wo), a, a, u, v);
        let li = reflect(local(n, wo), h);
        (t * li.x + b * li.y + n * li.z).normalize()
    } else {
        let u = ((u - ps) / (1.0 - ps)).clamp(0.0, 1.0);
        let l = cosine_hemisphere(u, v);
        let (t, b) = onb(n);
        (t * l.x + b * l.y + n * l.z).normalize()
    };
    let pdf = plastic_pdf(m, n, wo, wi);
    if !(pdf > 0.0) {
        return BsdfSample::NONE;
    }
    BsdfSample { wi, weight: plastic_eval(m, n, wo, wi) / pdf, pdf, delta: false }
}
