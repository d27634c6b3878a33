// Test kernel: the primary hit through each pixel centre, as
// (prim, bits of t, bits of u, instance), for Tier-1 comparison with the
// CPU traversal.
#import shared/bindings.wgsl
#import bvh/traverse.wgsl
#import camera.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<u32>>;

@compute @workgroup_size(8, 8, 1)
fn primary_hits(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.width || gid.y >= frame.height) {
        return;
    }
    let ray = camera_ray(f32(gid.x) + 0.5, f32(gid.y) + 0.5);
    let hit = intersect_scene(ray, F32_MAX);
    out[gid.y * frame.width + gid.x] = vec4<u32>(hit.prim, bitcast<u32>(hit.t), bitcast<u32>(hit.u), hit.inst);
}
