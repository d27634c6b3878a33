//! Surface interactions. Twin of `shaders/integrator/surface.wgsl`.

use glam::Vec3;

use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::layout::tags;
use crate::sampling::oct_decode;
use crate::bvh::Hit;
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
    /// The instance hit (its object-to-world matrix is
    /// `scene.instances[inst].to_world`: 3D textures in object space), or
    /// `tags::NONE`.
    pub inst: u32,
    /// Texture coordinates: a mesh's own, interpolated; else the hit's
    /// barycentrics (u, v) on triangles, (φ/2π, θ/π) on spheres (φ as the
    /// lat-long map's: atan2(x, −z), θ from +Y, in object space), and
    /// (r/R, φ/2π) on disks about the first axis of their frame. Spheres
    /// and disks have them only in a scene with textures (zero elsewhere,
    /// where nothing reads them).
    pub uv: glam::Vec2,
    /// The point in the primitive's own space (an instance's object space,
    /// else the world), and the primitive's shader-space bits (`flags`
    /// from `texture::SPACE_SHIFT` up): where 3D textures are evaluated.
    pub local: Vec3,
    pub space: u32,
}

/// A sphere's or disk's texture coordinates at `p` (on its surface).
fn analytic_uv(s: &crate::layout::Sphere, p: Vec3) -> glam::Vec2 {
    let d = p - Vec3::from(s.center);
    let turn = |a: f32| (a / std::f32::consts::TAU).rem_euclid(1.0);
    if s.flags & tags::FLAG_DISK != 0 {
        let (t, b) = crate::sampling::onb(crate::geometry::sphere::disk_axis(s));
        return glam::Vec2::new(d.length() / s.radius, turn(d.dot(b).atan2(d.dot(t))));
    }
    let d = d / s.radius;
    glam::Vec2::new(turn(d.x.atan2(-d.z)), d.y.clamp(-1.0, 1.0).acos() / std::f32::consts::PI)
}

/// The surface at `hit` of the ray (origin, dir), in world space.
pub fn surface_hit(scene: &SceneData, hit: &Hit, origin: Vec3, dir: Vec3) -> SurfaceHit {
    let mut s = surface_local(scene, hit.prim, origin, dir, hit.t, hit.u, hit.v);
    if hit.inst == tags::INST_TURNED {
        // A CSG solid's surface whose inside lies on the other side.
        s.n = -s.n;
        s.ns = -s.ns;
    } else if hit.inst != tags::NONE {
        // Objects hold triangles, evaluated in object space: points and
        // tangents go to world space by the instance's matrix, normals by
        // its inverse transpose.
        let ins = &scene.instances[hit.inst as usize];
        let (w, o) = (&ins.to_world, &ins.to_object);
        let lin = |m: &[[f32; 4]; 3], v: Vec3| Vec3::new(m[0][0] * v.x + m[0][1] * v.y + m[0][2] * v.z, m[1][0] * v.x + m[1][1] * v.y + m[1][2] * v.z, m[2][0] * v.x + m[2][1] * v.y + m[2][2] * v.z);
        let normal = |v: Vec3| Vec3::new(o[0][0] * v.x + o[1][0] * v.y + o[2][0] * v.z, o[0][1] * v.x + o[1][1] * v.y + o[2][1] * v.z, o[0][2] * v.x + o[1][2] * v.y + o[2][2] * v.z).normalize();
        s.local = s.p;
        s.p = lin(w, s.p) + Vec3::new(w[0][3], w[1][3], w[2][3]);
        s.n = normal(s.n);
        s.ns = normal(s.ns);
        s.dpdu = lin(w, s.dpdu);
        s.inst = hit.inst;
    }
    s
}

pub(crate) fn surface_local(scene: &SceneData, prim: u32, origin: Vec3, dir: Vec3, t: f32, u: f32, v: f32) -> SurfaceHit {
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
        let uv = if tri.uv != tags::NONE {
            let c = &scene.uvs[tri.uv as usize];
            glam::Vec2::new(c[0], c[1]) * (1.0 - u - v) + glam::Vec2::new(c[2], c[3]) * u + glam::Vec2::new(c[4], c[5]) * v
        } else {
            glam::Vec2::new(u, v)
        };
        let p = triangle_point(tri, u, v);
        SurfaceHit { p, n, ns, dpdu, material: tri.material, light: tri.light, inst: tags::NONE, uv, local: p, space: tri.flags & SPACE_BITS }
    } else {
        let s = &scene.spheres[(prim - ntri) as usize];
        let (n, p) = sphere_normal_and_point(s, origin + dir * t);
        // Spheres: longitude around +Y, ∂p/∂φ ∝ Y × n (zero at the poles);
        // disks: the first axis of their frame.
        let dpdu = if s.flags & tags::FLAG_DISK != 0 { crate::sampling::onb(n).0 } else { Vec3::Y.cross(n) };
        // Only textures read uv: its atan2 and acos were 3 % of the CPU's
        // photon tracing in scenes without any.
        let uv = if scene.has_textures { analytic_uv(s, p) } else { glam::Vec2::ZERO };
        SurfaceHit { p, n, ns: n, dpdu, material: s.material, light: s.light, inst: tags::NONE, uv, local: p, space: s.flags & SPACE_BITS }
    }
}

/// The flags bits of a primitive's shader space.
const SPACE_BITS: u32 = !0 << crate::texture::SPACE_SHIFT;

/// The material at a hit: material `s.material` with its textured colour
/// slots evaluated there (uv for 2D textures, the shader-space point for
/// 3D ones); the material itself in a scene without textures.
#[inline]
pub fn material_at_hit(scene: &SceneData, s: &SurfaceHit) -> crate::layout::Material {
    let m = scene.materials[s.material as usize];
    if !scene.has_textures || m.textures == u32::MAX {
        return m;
    }
    use crate::texture::{texture_eval, to_shader_space, NO_TEXTURE};
    let p = to_shader_space(&scene.space_words, s.space, s.local);
    let mut out = m;
    let (a, b) = (m.textures & 0xffff, m.textures >> 16);
    if a != NO_TEXTURE {
        let c = texture_eval(&scene.texture_words, a, s.uv, p);
        out.albedo = [c.x, c.y, c.z, m.albedo[3]];
    }
    if b != NO_TEXTURE {
        let c = texture_eval(&scene.texture_words, b, s.uv, p);
        out.extra = [c.x, c.y, c.z, m.extra[3]];
    }
    out
}

/// The radiance area light `light` emits at its surface point `s`: its
/// emission texture's there when it has one, else its constant.
#[inline]
pub fn emitted_at(scene: &SceneData, light: &crate::layout::Light, s: &SurfaceHit) -> Vec3 {
    let t = light.flags >> crate::texture::SPACE_SHIFT;
    if t == 0 {
        return Vec3::from(light.emission);
    }
    let p = crate::texture::to_shader_space(&scene.space_words, s.space, s.local);
    crate::texture::texture_eval(&scene.texture_words, t - 1, s.uv, p)
}

/// [`emitted_at`] for a point `x` sampled on area light `light`
/// (barycentrics (b1, b2) on a triangle).
pub fn emitted_at_point(scene: &SceneData, light: &crate::layout::Light, x: Vec3, b1: f32, b2: f32) -> Vec3 {
    if light.flags >> crate::texture::SPACE_SHIFT == 0 {
        return Vec3::from(light.emission);
    }
    let prim = if light.kind == tags::LIGHT_TRIANGLE { light.prim } else { scene.triangles.len() as u32 + light.prim };
    let s = surface_local(scene, prim, x, Vec3::Z, 0.0, b1, b2);
    emitted_at(scene, light, &s)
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
