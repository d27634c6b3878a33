//! Plastic: a dielectric coat of index `ior` over a Lambertian base of
//! albedo ρ, smooth (a delta specular lobe) or rough (a GGX specular lobe of
//! α = `roughness`). The base's light crosses the coat twice, and the light
//! reflected back down by the coat bounces on the base again:
//!   f_d = (1 − F(θi))(1 − F(θo)) ρ / (π η² (1 − ρ F_dr)),
//! F the coat's Fresnel reflectance, F_dr its diffuse reflectance from
//! inside (computed on the host, `plastic_fdr_inside`). This is Mitsuba 3's
//! `plastic` with `nonlinear = true`. For the rough coat, 1 − F(θ) becomes
//! the coat's directional transmittance T(θ) = 1 − (the GGX lobe's
//! albedo at θ) and F_dr the rough coat's internal diffuse reflectance, both
//! integrated on the host (`plastic_rough_tables`) as Mitsuba 3's
//! `roughplastic` does; T is stored at 8 nodes, uniform in √cos θ, and
//! interpolated linearly.
//! One lobe is sampled with probability F(θo) : (1 − F(θo))·mean(ρ).
//! TOML: `type = "plastic"`, `albedo`, `ior` (1.5), `roughness` (0).
//! Twin of `shaders/bsdf/plastic.wgsl`.
//!
//! Material: albedo = ρ, params = [ior, α, F_dr, 0]; rough coats also
//! extra, tangent = T at √cos θ = 0, 1/7, …, 1.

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

/// Albedo of the rough coat's reflection lobe at cos θo for light from index
/// `eta_i` onto `eta_t`: E[F(wo·h)·G1(wi)] over visible normals h, by a
/// fixed 64 × 64 stratified set (host only).
fn rough_coat_albedo(cos_o: f32, alpha: f32, eta_i: f32, eta_t: f32) -> f64 {
    let c = cos_o.clamp(1e-4, 1.0);
    let wo = Vec3::new((1.0 - c * c).sqrt(), 0.0, c);
    let n = 64;
    let mut sum = 0.0f64;
    for i in 0..n {
        for j in 0..n {
            let (u, v) = ((i as f32 + 0.5) / n as f32, (j as f32 + 0.5) / n as f32);
            let h = ggx_sample_visible(wo, alpha, alpha, u, v);
            let wi = reflect(wo, h);
            if wi.z > 0.0 {
                sum += (fresnel_dielectric(wo.dot(h).clamp(0.0, 1.0), eta_i, eta_t).0 * ggx_g1(wi, h, alpha, alpha)) as f64;
            }
        }
    }
    sum / (n * n) as f64
}

/// Nodes of the rough coat's transmittance table: √cos θ = k/7.
pub const T_NODES: usize = 8;

/// The rough coat's transmittance T(θ) at the table's nodes and its
/// internal diffuse reflectance F_dr = 1 − 2∫ T_inside(μ) μ dμ (host only).
pub fn plastic_rough_tables(ior: f32, alpha: f32) -> ([f32; T_NODES], f32) {
    let mut t = [0.0f32; T_NODES];
    for (k, tk) in t.iter_mut().enumerate() {
        let s = k as f32 / (T_NODES - 1) as f32;
        *tk = if k == 0 { 0.0 } else { (1.0 - rough_coat_albedo(s * s, alpha, 1.0, ior)) as f32 };
    }
    let steps = 64;
    let mut fdr = 0.0f64;
    for k in 0..steps {
        let mu = (k as f64 + 0.5) / steps as f64;
        fdr += rough_coat_albedo(mu as f32, alpha, ior, 1.0) * mu;
    }
    (t, (2.0 * fdr / steps as f64) as f32)
}

/// T(θ) from the table in `extra` and `tangent`.
fn rough_transmittance(m: &Material, cos: f32) -> f32 {
    let t = [m.extra[0], m.extra[1], m.extra[2], m.extra[3], m.tangent[0], m.tangent[1], m.tangent[2], m.tangent[3]];
    let x = cos.clamp(0.0, 1.0).sqrt() * (T_NODES - 1) as f32;
    let k = (x.floor() as usize).min(T_NODES - 2);
    let f = x - k as f32;
    t[k] * (1.0 - f) + t[k + 1] * f
}

/// The coat's transmittance at cos θ: 1 − F smooth, tabulated rough.
fn coat_transmittance(m: &Material, cos: f32) -> f32 {
    if is_rough(m) {
        rough_transmittance(m, cos)
    } else {
        1.0 - fresnel_dielectric(cos, 1.0, m.params[0]).0
    }
}

/// The material record of a plastic (the host's tables included).
pub fn plastic_material(albedo: [f32; 3], ior: f32, alpha: f32) -> Material {
    let mut m = Material { kind: crate::layout::tags::MATERIAL_PLASTIC, albedo: [albedo[0], albedo[1], albedo[2], 0.0], ..Default::default() };
    if alpha >= MIN_ALPHA {
        let (t, fdr) = plastic_rough_tables(ior, alpha);
        m.params = [ior, alpha, fdr, 0.0];
        m.extra = [t[0], t[1], t[2], t[3]];
        m.tangent = [t[4], t[5], t[6], t[7]];
    } else {
        m.params = [ior, 0.0, plastic_fdr_inside(ior), 0.0];
    }
    m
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
    let (to, ti) = (coat_transmittance(m, cos_o), coat_transmittance(m, cos_i));
    let r = rho(m);
    let denom = Vec3::ONE - r * m.params[2];
    r / denom * (ti * to / (ior * ior) * FRAC_1_PI * cos_i)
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
