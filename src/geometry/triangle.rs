//! Watertight ray–triangle intersection (Woop, Benthin & Wald, "Watertight
//! Ray/Triangle Intersection", JCGT 2013), two-sided. Twin of
//! `shaders/geometry/triangle.wgsl`.
//!
//! Each edge function is evaluated with its two vertices in a canonical
//! (lexicographic) order and negated as needed, so the two triangles sharing
//! an edge compute bit-identical values for it, also where the GPU fuses
//! a·b - c·d differently: a ray through a shared edge hits at least one of
//! them (no cracks, checked by tests/suite/robustness.rs).

use glam::Vec3;

use super::Ray;
use crate::layout::{tags, Triangle};

/// Per-ray constants of the watertight test: the axis permutation that makes
/// z the dominant direction axis, and the shear.
#[derive(Clone, Copy, Debug)]
pub struct RayShear {
    pub kx: usize,
    pub ky: usize,
    pub kz: usize,
    pub sx: f32,
    pub sy: f32,
    pub sz: f32,
}

/// The watertight test's axes: kz the direction's dominant one, then the
/// next two in cyclic order.
#[inline(always)]
pub fn shear_axes(dir: Vec3) -> (usize, usize, usize) {
    let a = dir.abs();
    let kz = if a.x > a.y { if a.x > a.z { 0 } else { 2 } } else if a.y > a.z { 1 } else { 2 };
    let kx = (kz + 1) % 3;
    (kx, (kx + 1) % 3, kz)
}

pub fn ray_shear(dir: Vec3) -> RayShear {
    let (kx, ky, kz) = shear_axes(dir);
    let d = dir.to_array();
    RayShear { kx, ky, kz, sx: d[kx] / d[kz], sy: d[ky] / d[kz], sz: 1.0 / d[kz] }
}

/// Lexicographic order of two vertices.
#[inline(always)]
fn before(p: Vec3, q: Vec3) -> bool {
    p.x < q.x || (p.x == q.x && (p.y < q.y || (p.y == q.y && p.z < q.z)))
}

/// The 2D edge function p × q of sheared vertices, in canonical order of the
/// original vertices `wp`, `wq`.
///
/// On the CPU the order needs no test: Rust never fuses a·b − c·d into an
/// FMA, products commute exactly, and x − y = −(y − x) exactly under
/// round-to-nearest, so both orders give the same value (up to the sign of
/// an exact zero, which no later step distinguishes: zeros fail the
/// inside test's strict comparisons either way). The WGSL twin keeps the
/// comparison, because GPU compilers may fuse.
#[inline(always)]
fn edge(p: (f32, f32), q: (f32, f32), _wp: Vec3, _wq: Vec3) -> f32 {
    p.0 * q.1 - p.1 * q.0
}

/// The canonical form of [`edge`], as the WGSL twin computes it (tests).
#[inline(always)]
pub fn edge_canonical(p: (f32, f32), q: (f32, f32), wp: Vec3, wq: Vec3) -> f32 {
    if before(wp, wq) {
        p.0 * q.1 - p.1 * q.0
    } else {
        -(q.0 * p.1 - q.1 * p.0)
    }
}

/// Distance and barycentrics (u, v) of a hit in (0, tmax], if any (the
/// traversal decides ties at tmax by primitive id); the hit
/// point is `(1-u-v)·p0 + u·p1 + v·p2`.
#[inline(always)]
pub fn intersect_triangle(tri: &Triangle, ray: &Ray, sh: &RayShear, tmax: f32) -> Option<(f32, f32, f32)> {
    let (w0, w1, w2) = (Vec3::from(tri.p0), Vec3::from(tri.p1), Vec3::from(tri.p2));
    let a = (w0 - ray.origin).to_array();
    let b = (w1 - ray.origin).to_array();
    let c = (w2 - ray.origin).to_array();
    let (kx, ky, kz) = (sh.kx, sh.ky, sh.kz);
    let a2 = (a[kx] - sh.sx * a[kz], a[ky] - sh.sy * a[kz]);
    let b2 = (b[kx] - sh.sx * b[kz], b[ky] - sh.sy * b[kz]);
    let c2 = (c[kx] - sh.sx * c[kz], c[ky] - sh.sy * c[kz]);
    let u = edge(c2, b2, w2, w1);
    let v = edge(a2, c2, w0, w2);
    let w = edge(b2, a2, w1, w0);
    if (u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0) {
        return None;
    }
    let det = u + v + w;
    if det == 0.0 {
        return None;
    }
    let t_scaled = u * (sh.sz * a[kz]) + v * (sh.sz * b[kz]) + w * (sh.sz * c[kz]);
    let t = t_scaled / det;
    if t > 0.0 && t <= tmax {
        Some((t, v / det, w / det))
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
