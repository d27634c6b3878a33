//! Ray–triangle intersection (Möller & Trumbore 1997), two-sided.
//! Twin of `shaders/geometry/triangle.wgsl`.

use glam::{Vec3, Vec3A};

use super::Ray;
use crate::layout::{tags, Triangle};

/// Distance and barycentrics (u, v) of a hit in (0, tmax), if any.
#[inline(always)]
pub fn intersect_triangle(tri: &Triangle, ray: &Ray, tmax: f32) -> Option<(f32, f32, f32)> {
    let p0 = Vec3A::from(tri.p0);
    let e1 = Vec3A::from(tri.p1) - p0;
    let e2 = Vec3A::from(tri.p2) - p0;
    let dir = Vec3A::from(ray.dir);
    let pv = dir.cross(e2);
    let det = e1.dot(pv);
    if det == 0.0 {
        return None;
    }
    let inv = 1.0 / det;
    let tv = Vec3A::from(ray.origin) - p0;
    let u = tv.dot(pv) * inv;
    if !(0.0..=1.0).contains(&u) {
        return None;
    }
    let qv = tv.cross(e1);
    let v = dir.dot(qv) * inv;
    if v < 0.0 || u + v > 1.0 {
        return None;
    }
    let t = e2.dot(qv) * inv;
    if t > 0.0 && t < tmax {
        Some((t, u, v))
    } else {
        None
    }
}

/// Unit geometric normal, honouring `FLAG_FLIP_NORMAL`.
#[inline]
pub fn triangle_normal(tri: &Triangle) -> Vec3 {
    let p0 = Vec3::from(tri.p0);
    let n = (Vec3::from(tri.p1) - p0).cross(Vec3::from(tri.p2) - p0).normalize();
    if tri.flags & tags::FLAG_FLIP_NORMAL != 0 {
        -n
    } else {
        n
    }
}

/// The point at barycentrics (u, v): `(1-u-v)·p0 + u·p1 + v·p2`.
#[inline]
pub fn triangle_point(tri: &Triangle, u: f32, v: f32) -> Vec3 {
    Vec3::from(tri.p0) * (1.0 - u - v) + Vec3::from(tri.p1) * u + Vec3::from(tri.p2) * v
}
