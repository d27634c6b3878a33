// Where a ray hit: point, unit geometric normal (after flags), material and
// light. Twin of src/integrator/surface.rs.
#import shared/bindings.wgsl
#import bvh/traverse.wgsl
#import geometry/triangle.wgsl
#import shared/sampling.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif
#ifdef HAS_TEXTURES
#import texture.wgsl
#endif

struct SurfaceHit {
    p: vec3<f32>,
    n: vec3<f32>,
    // The shading normal: interpolated vertex normals, on n's side.
    ns: vec3<f32>,
    // The shape's dp/du (unnormalised): the tangent of anisotropic BSDFs.
    dpdu: vec3<f32>,
    material: u32,
    light: u32,
    // The instance hit (its matrices: instance_row), or NONE.
    inst: u32,
    // Texture coordinates (see src/integrator/surface.rs).
    uv: vec2<f32>,
    // The point in the primitive's own space and its shader-space bits.
    local: vec3<f32>,
    space: u32,
}

const SPACE_BITS: u32 = 0xffff0000u;

// Material s.material with its textured colour slots evaluated at the hit
// (twin of material_at_hit in src/integrator/surface.rs).
fn material_at_hit(s: SurfaceHit) -> Material {
    var m = material_at(s.material);
#ifdef HAS_TEXTURES
    if (m.textures != 0xffffffffu) {
        let p = to_shader_space(s.space, s.local);
        let a = m.textures & 0xffffu;
        let b = m.textures >> 16u;
        if (a != NO_TEXTURE) {
            m.albedo = vec4<f32>(texture_eval(a, s.uv, p), m.albedo.w);
        }
        if (b != NO_TEXTURE) {
            m.extra = vec4<f32>(texture_eval(b, s.uv, p), m.extra.w);
        }
    }
#endif
    return m;
}

fn turn(a: f32) -> f32 {
    let x = a / (2.0 * PI);
    return x - floor(x);
}

// The surface at hit of the ray (origin, dir), in world space.
fn surface_hit(hit: Hit, origin: vec3<f32>, dir: vec3<f32>) -> SurfaceHit {
    var s = surface_local(hit.prim, origin, dir, hit.t, hit.u, hit.v);
#ifdef HAS_CSG
    if (hit.inst == INST_TURNED) {
        s.n = -s.n;
        s.ns = -s.ns;
        return s;
    }
#endif
#ifdef HAS_INSTANCES
    if (hit.inst != NONE) {
        // Objects hold triangles, evaluated in object space: points and
        // tangents go to world space by the instance's matrix, normals by
        // its inverse transpose.
        let w0 = instance_row(hit.inst, 1u, 0u);
        let w1 = instance_row(hit.inst, 1u, 1u);
        let w2 = instance_row(hit.inst, 1u, 2u);
        let o0 = instance_row(hit.inst, 0u, 0u).xyz;
        let o1 = instance_row(hit.inst, 0u, 1u).xyz;
        let o2 = instance_row(hit.inst, 0u, 2u).xyz;
        s.local = s.p;
        s.p = vec3<f32>(dot(w0.xyz, s.p) + w0.w, dot(w1.xyz, s.p) + w1.w, dot(w2.xyz, s.p) + w2.w);
        s.n = normalize(o0 * s.n.x + o1 * s.n.y + o2 * s.n.z);
        s.ns = normalize(o0 * s.ns.x + o1 * s.ns.y + o2 * s.ns.z);
        s.dpdu = vec3<f32>(dot(w0.xyz, s.dpdu), dot(w1.xyz, s.dpdu), dot(w2.xyz, s.dpdu));
        s.inst = hit.inst;
    }
#endif
    return s;
}

fn surface_local(prim: u32, origin: vec3<f32>, dir: vec3<f32>, t: f32, u: f32, v: f32) -> SurfaceHit {
    if (prim < frame.num_triangles) {
        let tri = triangle_at(prim);
        let dpdu = vec3<f32>(tri.p1[0] - tri.p0[0], tri.p1[1] - tri.p0[1], tri.p1[2] - tri.p0[2]);
        let n = triangle_normal(tri);
        var ns = n;
        if ((tri.flags & FLAG_SHADING_NORMALS) != 0u) {
            var i = oct_decode(tri.n0) * (1.0 - u - v) + oct_decode(tri.n1) * u + oct_decode(tri.n2) * v;
            if ((tri.flags & FLAG_FLIP_NORMAL) != 0u) {
                i = -i;
            }
            if (dot(i, i) > 1e-12) {
                ns = normalize(i);
                if (dot(ns, n) < 0.0) {
                    ns = -ns;
                }
            }
        }
        var uv = vec2<f32>(u, v);
        if (tri.uv != NONE) {
            let b = frame.uv_base + 6u * tri.uv;
            uv = vec2<f32>(aux_at(b), aux_at(b + 1u)) * (1.0 - u - v) + vec2<f32>(aux_at(b + 2u), aux_at(b + 3u)) * u + vec2<f32>(aux_at(b + 4u), aux_at(b + 5u)) * v;
        }
        let p = triangle_point(tri, u, v);
        return SurfaceHit(p, n, ns, dpdu, tri.material, tri.light, NONE, uv, p, tri.flags & SPACE_BITS);
    }
#ifdef HAS_SPHERES
    let s = sphere_at(prim - frame.num_triangles);
    let surf = sphere_normal_and_point(s, origin + dir * t);
    // Spheres: longitude around +Y; disks: the first axis of their frame.
    var dpdu = cross(vec3<f32>(0.0, 1.0, 0.0), surf.n);
    if ((s.flags & FLAG_DISK) != 0u) {
        dpdu = onb(surf.n).t;
    }
    let d = surf.p - s.center;
    var uv: vec2<f32>;
    if ((s.flags & FLAG_DISK) != 0u) {
        let basis = onb(disk_axis(s));
        uv = vec2<f32>(length(d) / s.radius, turn(atan2(dot(d, basis.b), dot(d, basis.t))));
    } else {
        let e = d / s.radius;
        uv = vec2<f32>(turn(atan2(e.x, -e.z)), acos(clamp(e.y, -1.0, 1.0)) / PI);
    }
    return SurfaceHit(surf.p, surf.n, surf.n, dpdu, s.material, s.light, NONE, uv, surf.p, s.flags & SPACE_BITS);
#else
    return SurfaceHit(vec3<f32>(0.0), vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(1.0, 0.0, 0.0), 0u, NONE, NONE, vec2<f32>(0.0), vec3<f32>(0.0), 0u);
#endif
}

#ifdef HAS_TEXTURES
// The radiance area light `light` emits at its surface point s (its
// emission texture's when it has one; twin of emitted_at in
// src/integrator/surface.rs).
fn emitted_at(light: Light, s: SurfaceHit) -> vec3<f32> {
    let t = light.flags >> SPACE_SHIFT;
    if (t == 0u) {
        return light.emission;
    }
    return texture_eval(t - 1u, s.uv, to_shader_space(s.space, s.local));
}

// emitted_at for a point x sampled on the light (barycentrics on a triangle).
fn emitted_at_point(light: Light, x: vec3<f32>, bary: vec2<f32>) -> vec3<f32> {
    if ((light.flags >> SPACE_SHIFT) == 0u) {
        return light.emission;
    }
    var prim = light.prim;
    if (light.kind != LIGHT_TRIANGLE) {
        prim = frame.num_triangles + light.prim;
    }
    return emitted_at(light, surface_local(prim, x, vec3<f32>(0.0, 0.0, 1.0), 0.0, bary.x, bary.y));
}
#endif

fn turned_shading_normal(s: SurfaceHit, n: vec3<f32>) -> vec3<f32> {
    return select(-s.ns, s.ns, dot(s.n, n) >= 0.0);
}

// |wo.ns| |wi.ng| / (|wo.ng| |wi.ns|) for photons (Veach 1997, 5.3).
fn adjoint_shading_correction(ng: vec3<f32>, ns: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let den = abs(dot(wo, ng)) * abs(dot(wi, ns));
    if (den <= 0.0) {
        return 0.0;
    }
    return abs(dot(wo, ns)) * abs(dot(wi, ng)) / den;
}
