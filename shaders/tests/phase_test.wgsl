// Test kernel: Henyey-Greenstein sampling and evaluation. Invocation i of
// frame.width runs asymmetry g = PHASE_TEST_G[i / frame.height] about the
// direction of travel d = PHASE_TEST_D, with (u, v) and a direction r from
// the RNG keyed (frame.seed, i); two vec4 per invocation: (wi, pdf) and
// (phase(d . r), 0, 0, 0). The CPU twin and the chi-square are in
// tests/suite/media.rs.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import bsdf/phase.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

const PHASE_TEST_G = array<f32, 4>(-0.7, 0.0, 0.3, 0.9);
const PHASE_TEST_D = vec3<f32>(0.48, -0.6, 0.64);

@compute @workgroup_size(64, 1, 1)
fn phase_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width) {
        return;
    }
    let g = PHASE_TEST_G[i / frame.height];
    let key = rng_key(frame.seed, i, 0u);
    let s = hg_sample(g, PHASE_TEST_D, rng_f32(key, 0u), rng_f32(key, 1u));
    let r = uniform_sphere(rng_f32(key, 2u), rng_f32(key, 3u));
    out[2u * i] = s;
    out[2u * i + 1u] = vec4<f32>(hg_phase(g, dot(PHASE_TEST_D, r)), 0.0, 0.0, 0.0);
}
