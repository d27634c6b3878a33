//! Ray–sphere intersection with the numerically careful quadratic of
//! Haines et al., "Precision Improvements for Ray/Sphere Intersection"
//! (Ray Tracing Gems, ch. 7). Twin of `shaders/geometry/sphere.wgsl`.

use glam::Vec3;

use super::Ray;
use crate::layout::{tags, Sphere};

/// Nearest distance in (0, tmax], if any (ties at tmax are decided by the
/// traversal). `ray.dir` must be unit length.
#[inline]
pub fn intersect_sphere(s: &Sphere, ray: &Ray, tmax: f32) -> Option<f32> {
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
    let (mut t0, mut t1) = (cc / q, q);
    if t0 > t1 {
        std::mem::swap(&mut t0, &mut t1);
    }
    if t0 > 0.0 && t0 <= tmax {
        Some(t0)
    } else if t1 > 0.0 && t1 <= tmax {
        Some(t1)
    } else {
        None
    }
}

/// Unit geometric normal at `p` (outward unless flipped) and `p` projected
/// back onto the surface (removes most of the hit point's error).
#[inline]
pub fn sphere_normal_and_point(s: &Sphere, p: Vec3) -> (Vec3, Vec3) {
    let c = Vec3::from(s.center);
    let n = (p - c).normalize();
    let p = c + n * s.radius;
    let n = if s.flags & tags::FLAG_FLIP_NORMAL != 0 { -n } else { n };
    (n, p)
}
