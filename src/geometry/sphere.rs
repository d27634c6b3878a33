//! Ray–sphere intersection with the numerically careful quadratic of
//! Haines et al., "Precision Improvements for Ray/Sphere Intersection"
//! (Ray Tracing Gems, ch. 7), and the analytic disk that shares its record
//! (`FLAG_DISK`). Twin of `shaders/geometry/sphere.wgsl`.

use glam::Vec3;

use super::Ray;
use crate::layout::{tags, Sphere};
use crate::sampling::oct_decode;

/// Nearest distance in (0, tmax], if any (ties at tmax are decided by the
/// traversal). `ray.dir` must be unit length.
#[inline]
pub fn intersect_sphere(s: &Sphere, ray: &Ray, tmax: f32) -> Option<f32> {
    if s.flags & tags::FLAG_DISK != 0 {
        return intersect_disk(s, ray, tmax);
    }
    let (t0, t1) = sphere_roots(s, ray)?;
    if t0 > 0.0 && t0 <= tmax {
        Some(t0)
    } else if t1 > 0.0 && t1 <= tmax {
        Some(t1)
    } else {
        None
    }
}

/// Both distances t0 ≤ t1 where the line of the ray meets the sphere (any
/// sign), if it does. ray.dir must be unit length.
#[inline(always)]
pub fn sphere_roots(s: &Sphere, ray: &Ray) -> Option<(f32, f32)> {
    let c = Vec3::from(s.center);
    let f = ray.origin - c;
    let b = f.dot(ray.dir);
    let l = f - b * ray.dir;
    let r2 = s.radius * s.radius;
    let disc = r2 - l.dot(l);
    if disc < 0.0 {
        return None;
    }
    let cc = f.dot(f) - r2;
    let q = -(b + if b >= 0.0 { disc.sqrt() } else { -disc.sqrt() });
    let (t0, t1) = (cc / q, q);
    Some(if t0 > t1 { (t1, t0) } else { (t0, t1) })
}

/// A disk's unit normal before `FLAG_FLIP_NORMAL`.
#[inline]
pub fn disk_axis(s: &Sphere) -> Vec3 {
    oct_decode(s.axis)
}

/// The disk's plane at distance t in (0, tmax], within `radius` of the
/// centre (one test for both sides).
#[inline]
fn intersect_disk(s: &Sphere, ray: &Ray, tmax: f32) -> Option<f32> {
    let n = disk_axis(s);
    let denom = n.dot(ray.dir);
    if denom == 0.0 {
        return None;
    }
    let c = Vec3::from(s.center);
    let t = n.dot(c - ray.origin) / denom;
    if !(t > 0.0 && t <= tmax) {
        return None;
    }
    let d = ray.origin + ray.dir * t - c;
    if d.length_squared() <= s.radius * s.radius {
        Some(t)
    } else {
        None
    }
}

/// A point on a disk, uniform by area for uniform (u, v), and its normal.
#[inline]
pub fn disk_point(s: &Sphere, u: f32, v: f32) -> (Vec3, Vec3) {
    let a = disk_axis(s);
    let (t, b) = crate::sampling::onb(a);
    let d = crate::sampling::cosine_hemisphere(u, v);
    let p = Vec3::from(s.center) + (t * d.x + b * d.y) * s.radius;
    (p, if s.flags & tags::FLAG_FLIP_NORMAL != 0 { -a } else { a })
}

/// Unit geometric normal at `p` (outward unless flipped; a disk's axis) and
/// `p` projected back onto the surface (removes most of the hit point's error).
#[inline]
pub fn sphere_normal_and_point(s: &Sphere, p: Vec3) -> (Vec3, Vec3) {
    let c = Vec3::from(s.center);
    if s.flags & tags::FLAG_DISK != 0 {
        let a = disk_axis(s);
        let q = p - a * a.dot(p - c);
        return (if s.flags & tags::FLAG_FLIP_NORMAL != 0 { -a } else { a }, q);
    }
    let n = (p - c).normalize();
    let p = c + n * s.radius;
    let n = if s.flags & tags::FLAG_FLIP_NORMAL != 0 { -n } else { n };
    (n, p)
}
