// Test kernel: the BSDF dispatch on the scene's materials. Invocation i of
// frame.width runs configuration c = i / frame.height (material c / 3, incident
// cos theta_o = BSDF_TEST_COS[c % 3], frame n = +Z, dp/du = +X) with
// (u, v) and a direction d from the RNG keyed (frame.seed, i); three vec4 per
// invocation: (wi, pdf), (weight, delta), (eval(d), pdf(d)). The CPU twin of
// each value and the chi-square of the sampled directions are in
// tests/suite/gpu.rs.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import bsdf/bsdf.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

const BSDF_TEST_COS = array<f32, 3>(0.95, 0.6, 0.2);

@compute @workgroup_size(64, 1, 1)
fn bsdf_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width) {
        return;
    }
    let c = i / frame.height;
    let m = material_at(c / 3u);
    let co = BSDF_TEST_COS[c % 3u];
    let s = sqrt(1.0 - co * co);
    let wo = vec3<f32>(s * cos(0.3), s * sin(0.3), co);
    let n = vec3<f32>(0.0, 0.0, 1.0);
    let dpdu = vec3<f32>(1.0, 0.0, 0.0);
    let key = rng_key(frame.seed, i, 0u);
    let bs = bsdf_sample(m, n, dpdu, wo, true, true, rng_f32(key, 0u), rng_f32(key, 1u));
    let d = uniform_sphere(rng_f32(key, 2u), rng_f32(key, 3u));
    out[3u * i] = vec4<f32>(bs.wi, bs.pdf);
    out[3u * i + 1u] = vec4<f32>(bs.weight, select(0.0, 1.0, bs.delta));
    out[3u * i + 2u] = vec4<f32>(bsdf_eval(m, n, dpdu, wo, d), bsdf_pdf(m, n, dpdu, wo, d));
}
