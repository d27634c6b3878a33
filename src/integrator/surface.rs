//! Surface interactions. Twin of `shaders/integrator/surface.wgsl`.

use glam::Vec3;

use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::layout::tags;
use crate::sampling::oct_decode;
use crate::scene_data::SceneData;

/// Where a ray hit: point, unit geometric normal (after flags), unit
/// shading normal (interpolated vertex normals where the mesh has them,
/// else the geometric one; on the geometric normal's side), the shape's
/// parameterisation direction ∂p/∂u (unnormalised; the tangent of
/// anisotropic BSDFs), material and light.
pub struct SurfaceHit {
    pub p: Vec3,
    pub n: Vec3,
    pub ns: Vec3,
    pub dpdu: Vec3,
    pub material: u32,
    pub light: u32,
}

pub fn surface_hit(scene: &SceneData, prim: u32, origin: Vec3, dir: Vec3, t: f32, u: f32, v: f32) -> SurfaceHit {
    let ntri = scene.triangles.len() as u32;
    if prim < ntri {
        let tri = &scene.triangles[prim as usize];
        let dpdu = Vec3::from(tri.p1) - Vec3::from(tri.p0);
        let n = triangle_normal(tri);
        let mut ns = n;
        if tri.flags & tags::FLAG_SHADING_NORMALS != 0 {
            let i = oct_decode(tri.n0) * (1.0 - u - v) + oct_decode(tri.n1) * u + oct_decode(tri.n2) * v;
            let i = if tri.flags & tags::FLAG_FLIP_NORMAL != 0 { -i } else { i };
            if i.length_squared() > 1e-12 {
                ns = i.normalize();
                // Keep it on the geometric normal's side.
                if ns.dot(n) < 0.0 {
                    ns = -ns;
                }
            }
        }
        SurfaceHit { p: triangle_point(tri, u, v), n, ns, dpdu, material: tri.material, light: tri.light }
    } else {
        let s = &scene.spheres[(prim - ntri) as usize];
        let (n, p) = sphere_normal_and_point(s, origin + dir * t);
        // Spheres: longitude around +Y, ∂p/∂φ ∝ Y × n (zero at the poles);
        // disks: the first axis of their frame.
        let dpdu = if s.flags & tags::FLAG_DISK != 0 { crate::sampling::onb(n).0 } else { Vec3::Y.cross(n) };
        SurfaceHit { p, n, ns: n, dpdu, material: s.material, light: s.light }
    }
}

/// The shading normal turned to the side of `n`, the geometric normal
/// already turned towards wo.
#[inline]
pub fn turned_shading_normal(s: &SurfaceHit, n: Vec3) -> Vec3 {
    if s.n.dot(n) >= 0.0 {
        s.ns
    } else {
        -s.ns
    }
}

/// The factor that makes a photon's (importance's) throughput right with
/// shading normals (Veach 1997, §5.3): |wo·ns| |wi·ng| / (|wo·ng| |wi·ns|),
/// wo towards the previous vertex, wi the sampled direction.
#[inline]
pub fn adjoint_shading_correction(ng: Vec3, ns: Vec3, wo: Vec3, wi: Vec3) -> f32 {
    let den = wo.dot(ng).abs() * wi.dot(ns).abs();
    if den <= 0.0 {
        return 0.0;
    }
    wo.dot(ns).abs() * wi.dot(ng).abs() / den
}
