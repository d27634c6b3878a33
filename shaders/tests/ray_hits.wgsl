// Test kernel: arbitrary rays through the scene's traversal. Ray i is read
// from the output buffer (out[2i] = origin.xyz and tmax, out[2i+1] =
// direction.xyz, as f32 bits) and overwritten with (prim, bits of t, 0, 0);
// frame.width is the number of rays.
#import shared/bindings.wgsl
#import geometry/ray.wgsl
#import bvh/traverse.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<u32>>;

@compute @workgroup_size(64, 1, 1)
fn ray_hits(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * 65535u * 64u;
    if (i >= frame.width) {
        return;
    }
    let a = bitcast<vec4<f32>>(out[2u * i]);
    let b = bitcast<vec4<f32>>(out[2u * i + 1u]);
    let hit = intersect_scene(Ray(a.xyz, b.xyz), a.w);
    out[2u * i] = vec4<u32>(hit.prim, bitcast<u32>(hit.t), 0u, 0u);
}
