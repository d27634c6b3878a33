// Test kernel: texture lookups. Invocation i of frame.width evaluates
// texture i % frame.height at uv in [-1.5, 2.5]^2 and p in [-3, 3]^3 from
// the RNG keyed (frame.seed, i), p also through shader space 1 when the
// scene has one; two vec4 per invocation: (colour, 0) and (p in space 1,
// 0). The CPU twin is in tests/suite/textures.rs.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import texture.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

@compute @workgroup_size(64, 1, 1)
fn texture_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width) {
        return;
    }
    let key = rng_key(frame.seed, i, 0u);
    let uv = vec2<f32>(rng_f32(key, 0u), rng_f32(key, 1u)) * 4.0 - 1.5;
    let p = vec3<f32>(rng_f32(key, 2u), rng_f32(key, 3u), rng_f32(key, 4u)) * 6.0 - 3.0;
    out[2u * i] = vec4<f32>(texture_eval(i % frame.height, uv, p), 0.0);
    out[2u * i + 1u] = vec4<f32>(to_shader_space(1u << SPACE_SHIFT, p), 0.0);
}
