// Where a ray hit: point, unit geometric normal (after flags), material and
// light. Twin of src/integrator/surface.rs.
#import shared/bindings.wgsl
#import geometry/triangle.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif

struct SurfaceHit {
    p: vec3<f32>,
    n: vec3<f32>,
    // The shape's dp/du (unnormalised): the tangent of anisotropic BSDFs.
    dpdu: vec3<f32>,
    material: u32,
    light: u32,
}

fn surface_hit(prim: u32, origin: vec3<f32>, dir: vec3<f32>, t: f32, u: f32, v: f32) -> SurfaceHit {
    if (prim < frame.num_triangles) {
        let tri = triangles[prim];
        let dpdu = vec3<f32>(tri.p1[0] - tri.p0[0], tri.p1[1] - tri.p0[1], tri.p1[2] - tri.p0[2]);
        return SurfaceHit(triangle_point(tri, u, v), triangle_normal(tri), dpdu, tri.material, tri.light);
    }
#ifdef HAS_SPHERES
    let s = spheres[prim - frame.num_triangles];
    let surf = sphere_normal_and_point(s, origin + dir * t);
    return SurfaceHit(surf.p, surf.n, cross(vec3<f32>(0.0, 1.0, 0.0), surf.n), s.material, s.light);
#else
    return SurfaceHit(vec3<f32>(0.0), vec3<f32>(0.0, 0.0, 1.0), vec3<f32>(1.0, 0.0, 0.0), 0u, NONE);
#endif
}
