// Test kernel: light sampling from the point frame.cam_pos for frame.width
// inputs (u_select, u, v from the RNG keyed (frame.seed, i)); per input
// (wi, pdf) and (radiance, delta). tests/suite/lights.rs compares them with
// the CPU twin and runs the chi-square test on the GPU's own directions.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import lights/lights.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

@compute @workgroup_size(64, 1, 1)
fn light_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width) {
        return;
    }
    let key = rng_key(frame.seed, i, 0u);
    let ls = sample_light(frame.cam_pos.xyz, rng_f32(key, 0u), rng_f32(key, 1u), rng_f32(key, 2u));
    out[2u * i] = vec4<f32>(ls.wi, ls.pdf);
    out[2u * i + 1u] = vec4<f32>(ls.radiance, select(0.0, 1.0, ls.delta));
}
