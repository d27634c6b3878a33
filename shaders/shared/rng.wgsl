// Counter-based random numbers keyed by (seed, pixel, sample, dimension).
// Twin of src/rng.rs: the same integers on both sides (u32 arithmetic wraps
// in WGSL as wrapping_* does in Rust). Hash: PCG-RXS-M-XS (Jarzynski & Olano,
// JCGT 2020). Floats from the top 24 bits, exact on both sides.

fn pcg_hash(v: u32) -> u32 {
    let state = v * 747796405u + 2891336453u;
    let word = ((state >> ((state >> 28u) + 4u)) ^ state) * 277803737u;
    return (word >> 22u) ^ word;
}

fn rng_key(seed: u32, pixel: u32, sample: u32) -> u32 {
    return pcg_hash(sample + pcg_hash(pixel + pcg_hash(seed)));
}

fn rng_u32(key: u32, dim: u32) -> u32 {
    return pcg_hash(key + pcg_hash(dim));
}

fn rng_f32(key: u32, dim: u32) -> f32 {
    return f32(rng_u32(key, dim) >> 8u) * (1.0 / 16777216.0);
}

// Key of photon path `index` of pass `pass_index` (its own stream).
fn photon_key(seed: u32, pass_index: u32, index: u32) -> u32 {
    return rng_key(seed ^ STREAM_PHOTON, index, pass_index);
}

// The key of one camera sample (twin of PathKey in src/rng.rs): the hash
// key of rng_key, the pixel's own hash and the sample's index.
struct PathKey {
    hash: u32,
    pixel: u32,
    sample: u32,
    qmc: u32,
}

fn path_key(seed: u32, pixel: u32, sample: u32, qmc: u32) -> PathKey {
    let p = pcg_hash(pixel + pcg_hash(seed));
    return PathKey(pcg_hash(sample + p), p, sample, qmc);
}

// Photon path `index` of pass `pass_index` as a PathKey: photon_key's
// hash, Sobol sequences over the pass's photons below qmc (twin of
// photon_path_key in src/rng.rs).
fn photon_path_key(seed: u32, pass_index: u32, index: u32, qmc: u32) -> PathKey {
    return PathKey(photon_key(seed, pass_index, index), pcg_hash(pass_index + pcg_hash(seed ^ STREAM_PHOTON)), index, qmc);
}

// Laine–Karras style permutation and nested uniform (Owen) scrambling
// (Burley, JCGT 2020), twins of lk_permute and owen_scramble.
fn lk_permute(x0: u32, seed: u32) -> u32 {
    var x = x0 + seed;
    x ^= x * 0x6c50b47cu;
    x ^= x * 0xb82f1e52u;
    x ^= x * 0xc7afe638u;
    x ^= x * 0x8d22f6e6u;
    return x;
}

fn owen_scramble(x: u32, seed: u32) -> u32 {
    return reverseBits(lk_permute(reverseBits(x), seed));
}

// The second Sobol dimension of index, bit-reversed: the xor of the
// reversed direction numbers w0 = 1, wk = w(k-1) ^ (w(k-1) << 1) of its set
// bits (twin of sobol_second_reversed; the first dimension, reversed, is
// the index itself).
fn sobol_second_reversed(index: u32) -> u32 {
    var w = 1u;
    var y = 0u;
    for (var b = 0u; b < SOBOL_BITS; b++) {
        y ^= w & (0u - ((index >> b) & 1u));
        w ^= w << 1u;
    }
    return y;
}

// Component comp of the sample-th point of the pixel's shuffled,
// Owen-scrambled 2D Sobol sequence number dim (twin of sobol_f32).
fn sobol_f32(k: PathKey, dim: u32, comp: u32) -> f32 {
    let seed = sobol_seed(k, dim);
    let i = sobol_shuffled(k, seed);
    var r = i;
    if (comp != 0u) {
        r = sobol_second_reversed(i);
    }
    return scrambled_f32(r, seed, comp);
}

// Sequence dim's seed, and the shuffled Sobol index of sample k.sample
// (twin of sobol_index).
fn sobol_seed(k: PathKey, dim: u32) -> u32 {
    return pcg_hash(k.pixel + pcg_hash(dim ^ 0x5bd1e995u));
}

fn sobol_shuffled(k: PathKey, seed: u32) -> u32 {
    return owen_scramble(k.sample, seed) & ((1u << SOBOL_BITS) - 1u);
}

// A component given bit-reversed, Owen-scrambled, as a float in [0, 1).
fn scrambled_f32(r: u32, seed: u32, comp: u32) -> f32 {
    return f32(reverseBits(lk_permute(r, pcg_hash(seed + comp))) >> 8u) * (1.0 / 16777216.0);
}

// A camera sample's dimension dim: Sobol below k.qmc, the hash above.
fn path_f32(k: PathKey, dim: u32) -> f32 {
    if (dim < k.qmc) {
        return sobol_f32(k, dim, 0u);
    }
    return rng_f32(k.hash, dim);
}

// Dimensions dim and dim + 1, one 2D sequence below k.qmc.
fn path_uv(k: PathKey, dim: u32) -> vec2<f32> {
    if (dim < k.qmc) {
        let seed = sobol_seed(k, dim);
        let i = sobol_shuffled(k, seed);
        return vec2<f32>(scrambled_f32(i, seed, 0u), scrambled_f32(sobol_second_reversed(i), seed, 1u));
    }
    return vec2<f32>(rng_f32(k.hash, dim), rng_f32(k.hash, dim + 1u));
}
