//! The anisotropic GGX (Trowbridge–Reitz) microfacet distribution in the
//! local frame (z = normal): D, Smith's Λ and G1 (the masking G is the
//! separable product G1(wo)·G1(wi), as Mitsuba 3 uses), and sampling of the
//! visible normals (Heitz 2018, "Sampling the GGX Distribution of Visible
//! Normals"). α is the GGX roughness itself, per tangent axis. Twin of
//! `shaders/bsdf/microfacet.wgsl`.

use glam::Vec3;
use std::f32::consts::PI;

/// The smallest α used (smaller ones are treated as smooth by the callers).
pub const MIN_ALPHA: f32 = 1e-4;

/// D(h) for a local half vector (h.z > 0).
pub fn ggx_d(h: Vec3, ax: f32, ay: f32) -> f32 {
    if h.z <= 0.0 {
        return 0.0;
    }
    let e = (h.x / ax) * (h.x / ax) + (h.y / ay) * (h.y / ay) + h.z * h.z;
    1.0 / (PI * ax * ay * e * e)
}

pub fn ggx_lambda(w: Vec3, ax: f32, ay: f32) -> f32 {
    let z2 = w.z * w.z;
    if z2 <= 0.0 {
        return f32::INFINITY;
    }
    let a2 = ax * ax * w.x * w.x + ay * ay * w.y * w.y;
    0.5 * (-1.0 + (1.0 + a2 / z2).sqrt())
}

/// Smith masking of direction `w` by microfacets of normal `h`.
pub fn ggx_g1(w: Vec3, h: Vec3, ax: f32, ay: f32) -> f32 {
    if w.dot(h) * w.z <= 0.0 {
        return 0.0;
    }
    1.0 / (1.0 + ggx_lambda(w, ax, ay))
}

/// A microfacet normal of the visible distribution from `wo` (wo.z > 0).
pub fn ggx_sample_visible(wo: Vec3, ax: f32, ay: f32, u: f32, v: f32) -> Vec3 {
    let vh = Vec3::new(ax * wo.x, ay * wo.y, wo.z).normalize();
    let len2 = vh.x * vh.x + vh.y * vh.y;
    let t1 = if len2 > 0.0 { Vec3::new(-vh.y, vh.x, 0.0) / len2.sqrt() } else { Vec3::X };
    let t2 = vh.cross(t1);
    let r = u.sqrt();
    let phi = 2.0 * PI * v;
    let (sin, cos) = crate::trig::sin_cos(phi);
    let p1 = r * cos;
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * (1.0 - p1 * p1).max(0.0).sqrt() + s * (r * sin);
    let nh = t1 * p1 + t2 * p2 + vh * (1.0 - p1 * p1 - p2 * p2).max(0.0).sqrt();
    Vec3::new(ax * nh.x, ay * nh.y, nh.z.max(1e-6)).normalize()
}

/// The solid-angle pdf of the reflected direction when `h` was sampled by
/// [`ggx_sample_visible`] from `wo`: G1(wo)·D(h) / (4 cos θo).
pub fn ggx_reflect_pdf(wo: Vec3, h: Vec3, ax: f32, ay: f32) -> f32 {
    if wo.z <= 0.0 {
        return 0.0;
    }
    ggx_g1(wo, h, ax, ay) * ggx_d(h, ax, ay) / (4.0 * wo.z)
}
