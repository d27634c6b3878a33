//! Surface interactions. Twin of `shaders/integrator/surface.wgsl`.

use glam::Vec3;

use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::scene_data::SceneData;

/// Where a ray hit: point, unit geometric normal (after flags), the shape's
/// parameterisation direction ∂p/∂u (unnormalised; the tangent of
/// anisotropic BSDFs), material and light.
pub struct SurfaceHit {
    pub p: Vec3,
    pub n: Vec3,
    pub dpdu: Vec3,
    pub material: u32,
    pub light: u32,
}

pub fn surface_hit(scene: &SceneData, prim: u32, origin: Vec3, dir: Vec3, t: f32, u: f32, v: f32) -> SurfaceHit {
    let ntri = scene.triangles.len() as u32;
    if prim < ntri {
        let tri = &scene.triangles[prim as usize];
        let dpdu = Vec3::from(tri.p1) - Vec3::from(tri.p0);
        SurfaceHit { p: triangle_point(tri, u, v), n: triangle_normal(tri), dpdu, material: tri.material, light: tri.light }
    } else {
        let s = &scene.spheres[(prim - ntri) as usize];
        let (n, p) = sphere_normal_and_point(s, origin + dir * t);
        // Longitude around +Y: ∂p/∂φ ∝ Y × n (zero at the poles).
        SurfaceHit { p, n, dpdu: Vec3::Y.cross(n), material: s.material, light: s.light }
    }
}
