// Test kernel: the surface at the primary hit through each pixel centre,
// as (p, uv.x), (n, uv.y), (ns, bits of inst), for comparison with the
// CPU's surface_hit (instances, texture coordinates, normals).
#import shared/bindings.wgsl
#import bvh/traverse.wgsl
#import integrator/surface.wgsl
#import camera.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

@compute @workgroup_size(8, 8, 1)
fn surface_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.width || gid.y >= frame.height) {
        return;
    }
    let i = 3u * (gid.y * frame.width + gid.x);
    let ray = camera_ray(f32(gid.x) + 0.5, f32(gid.y) + 0.5);
    let hit = intersect_scene(ray, F32_MAX);
    if (hit.prim == NONE) {
        out[i] = vec4<f32>(0.0);
        out[i + 1u] = vec4<f32>(0.0);
        out[i + 2u] = vec4<f32>(0.0, 0.0, 0.0, bitcast<f32>(NONE));
        return;
    }
    let s = surface_hit(hit, ray.origin, ray.dir);
    out[i] = vec4<f32>(s.p, s.uv.x);
    out[i + 1u] = vec4<f32>(s.n, s.uv.y);
    out[i + 2u] = vec4<f32>(s.ns, bitcast<f32>(s.inst));
}
