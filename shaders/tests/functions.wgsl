// Test kernel: sampling, BSDF and ray-offset functions on frame.width fixed
// inputs (RNG-derived), eleven vec4 per input; tests/suite/gpu.rs computes the
// same on the CPU and compares (Tier 1 tolerances of TESTING.md).
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl
#import bsdf/diffuse.wgsl
#import bsdf/dielectric.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

@compute @workgroup_size(64, 1, 1)
fn functions(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width) {
        return;
    }
    let key = rng_key(frame.seed, i, 0u);
    let u = rng_f32(key, 0u);
    let v = rng_f32(key, 1u);
    let n = uniform_sphere(rng_f32(key, 2u), rng_f32(key, 3u));
    let wi = uniform_sphere(rng_f32(key, 4u), rng_f32(key, 5u));
    let wo = uniform_sphere(rng_f32(key, 6u), rng_f32(key, 7u));
    let scale = exp2(f32(i32(rng_u32(key, 8u) % 40u)) - 20.0);
    let p = (vec3<f32>(u, v, rng_f32(key, 9u)) - 0.5) * scale;
    let m = Material(MATERIAL_DIFFUSE, NONE, 0, 0xffffffffu, vec4<f32>(0.3, 0.5, 0.7, 0.0), vec4<f32>(0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let c = cosine_hemisphere(u, v);
    let basis = onb(n);
    let tri = uniform_triangle(u, v);
    let ds = diffuse_sample(m, n, wo, u, v);
    let glass = Material(MATERIAL_DIELECTRIC, NONE, 0, 0xffffffffu, vec4<f32>(1.0), vec4<f32>(1.5, 1.0, 0.0, 0.0), vec4<f32>(0.0), vec4<f32>(0.0));
    let nw = select(-n, n, dot(n, wo) >= 0.0);
    let gs = dielectric_sample(glass, nw, wo, (i & 1u) == 0u, (i & 2u) == 0u, u);
    let base = 11u * i;
    out[base + 0u] = vec4<f32>(c, c.z * FRAC_1_PI);
    out[base + 1u] = vec4<f32>(uniform_sphere(u, v), power_heuristic(u, v));
    out[base + 2u] = vec4<f32>(basis.t, tri.x);
    out[base + 3u] = vec4<f32>(basis.b, tri.y);
    out[base + 4u] = vec4<f32>(diffuse_eval(m, n, wo, wi), diffuse_pdf(m, n, wo, wi));
    out[base + 5u] = vec4<f32>(ds.wi, ds.pdf);
    out[base + 6u] = vec4<f32>(offset_ray_origin(p, n, frame.cam_pos.w), 0.0);
    out[base + 7u] = vec4<f32>(ds.weight, 0.0);
    out[base + 8u] = vec4<f32>(n, scale);
    out[base + 9u] = vec4<f32>(gs.wi, gs.pdf);
    out[base + 10u] = vec4<f32>(gs.weight, select(0.0, 1.0, gs.delta));
}
