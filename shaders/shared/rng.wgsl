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
