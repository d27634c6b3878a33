// Test kernel: draws frame.width random integers, out[i] =
// rng_u32(rng_key(frame.seed, i / 64, i % 64), (i * 13) % 1000) for odd i;
// for even i the bits of path_f32 (i % 4 = 0) or of path_uv's second
// component (i % 4 = 2) of path_key(frame.seed, i / 64, i % 64,
// frame.qmc_dims) at dimension (i * 7) % 50 (Sobol below frame.qmc_dims,
// the hash above), for comparison with src/rng.rs (tests/suite/gpu.rs).
#import shared/bindings.wgsl
#import shared/rng.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<u32>;

@compute @workgroup_size(64, 1, 1)
fn rng_test(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x + gid.y * 65535u * 64u;
    if (i >= frame.width) {
        return;
    }
    if ((i & 1u) == 1u) {
        out[i] = rng_u32(rng_key(frame.seed, i / 64u, i % 64u), (i * 13u) % 1000u);
    } else {
        let k = path_key(frame.seed, i / 64u, i % 64u, frame.qmc_dims);
        let d = (i * 7u) % 50u;
        out[i] = bitcast<u32>(select(path_uv(k, d).y, path_f32(k, d), (i & 3u) == 0u));
    }
}
