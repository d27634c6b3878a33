// Where a ray hit: point, unit geometric normal (after flags), material and
// light. Twin of src/integrator/surface.rs.
#import shared/bindings.wgsl
#import geometry/triangle.wgsl
#import shared/sampling.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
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
}

fn surface_hit(prim: u32, origin: vec3<f32>, dir: vec3<f32>, t: f32, u: f32, v: f32) -> SurfaceHit {
    if (prim < frame.num_triangles) {
        let tri = triangles[prim];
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
        return SurfaceHit(triangle_point(tri, u, v), n, ns, dpdu, tri.material, tri.light);
    }
#ifdef HAS_SPHERES
    let s = spheres[prim - frame.num_triangles];
    let surf = sphere_normal_and_point(s, origin + dir * t);
    // Spheres: longitude around +Y; disks: the first axis of their frame.
    var dpdu = cross(vec3<f32>(0.0, 1.0, 0.0), surf.n);
    if ((s.flags & FLAG_DISK) != 0u) {
        dpdu = onb(surf.n).t;
    }
    return SurfaceHit(surf.p, surf.n, surf.n, dpdu, s.material, s.light);
#else
    return SurfaceHit(vec3<f32>(0.0), vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(1.0, 0.0, 0.0), 0u, NONE);
#endif
}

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
