//! Warps from [0,1)² to directions and points, and the MIS heuristic.
//! Twin of `shaders/shared/sampling.wgsl`.

use glam::Vec3;
use std::f32::consts::PI;

/// Cosine-weighted direction about +Z (Malley's method); pdf = cos θ / π.
#[inline]
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let r = u.sqrt();
    let phi = 2.0 * PI * v;
    let z = (1.0 - u).max(0.0).sqrt();
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform direction on the unit sphere; pdf = 1 / (4π).
#[inline]
pub fn uniform_sphere(u: f32, v: f32) -> Vec3 {
    let z = 1.0 - 2.0 * u;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * v;
    Vec3::new(r * phi.cos(), r * phi.sin(), z)
}

/// Uniform barycentrics (b1, b2) on a triangle; the point is
/// `(1 - b1 - b2)·p0 + b1·p1 + b2·p2`.
#[inline]
pub fn uniform_triangle(u: f32, v: f32) -> (f32, f32) {
    let su = u.sqrt();
    (1.0 - su, v * su)
}

/// Orthonormal basis (t, b) around unit `n` (Duff et al., JCGT 2017).
#[inline]
pub fn onb(n: Vec3) -> (Vec3, Vec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x), Vec3::new(b, s + n.y * n.y * a, -n.y))
}

/// Power heuristic (β = 2) weight of a sample with pdf `a` against pdf `b`,
/// written with the ratio of the smaller to the larger pdf so that huge pdfs
/// (grazing area lights) cannot overflow.
#[inline]
pub fn power_heuristic(a: f32, b: f32) -> f32 {
    if a >= b {
        if a == 0.0 {
            return 0.0;
        }
        let r = b / a;
        return 1.0 / (1.0 + r * r);
    }
    let r = a / b;
    r * r / (1.0 + r * r)
}
