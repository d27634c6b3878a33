//! Lambertian reflection, two-sided (the normal is turned towards `wo` by the
//! caller). TOML: `type = "diffuse"`, `albedo = [r, g, b]` (linear RGB in
//! [0, 1], default [0.5, 0.5, 0.5]). Twin of `shaders/bsdf/diffuse.wgsl`.

use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

use super::BsdfSample;
use crate::layout::Material;
use crate::sampling::{cosine_hemisphere, onb};

#[inline]
fn albedo(m: &Material) -> Vec3 {
    Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2])
}

pub fn diffuse_eval(m: &Material, n: Vec3, _wo: Vec3, wi: Vec3) -> Vec3 {
    let c = n.dot(wi);
    if c <= 0.0 {
        return Vec3::ZERO;
    }
    albedo(m) * (FRAC_1_PI * c)
}

pub fn diffuse_pdf(_m: &Material, n: Vec3, _wo: Vec3, wi: Vec3) -> f32 {
    n.dot(wi).max(0.0) * FRAC_1_PI
}

pub fn diffuse_sample(m: &Material, n: Vec3, _wo: Vec3, u: f32, v: f32) -> BsdfSample {
    let l = cosine_hemisphere(u, v);
    let (t, b) = onb(n);
    let wi = (t * l.x + b * l.y + n * l.z).normalize();
    let pdf = l.z * FRAC_1_PI;
    if pdf <= 0.0 {
        return BsdfSample { wi, weight: Vec3::ZERO, pdf: 0.0, delta: false };
    }
    BsdfSample { wi, weight: albedo(m), pdf, delta: false }
}
