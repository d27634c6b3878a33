//! Counter-based random numbers, keyed by (seed, pixel, sample, dimension).
//!
//! Twin of `shaders/shared/rng.wgsl`. Only wrapping `u32` multiply, add, xor
//! and shifts, so WGSL yields the same integers; floats come from the top 24
//! bits, `(x >> 8) · 2⁻²⁴`, which is exact on both sides. The hash is PCG's
//! output permutation used as a hash (Jarzynski & Olano, "Hash Functions for
//! GPU Rendering", JCGT 2020). No state is carried between draws, so the value
//! of a dimension never depends on how many numbers were drawn before it, nor
//! on thread order.

/// PCG-RXS-M-XS hash of one `u32`.
#[inline]
pub fn pcg_hash(v: u32) -> u32 {
    let state = v.wrapping_mul(747796405).wrapping_add(2891336453);
    let word = ((state >> ((state >> 28) + 4)) ^ state).wrapping_mul(277803737);
    (word >> 22) ^ word
}

/// The key of one path: (seed, pixel index, sample index).
#[inline]
pub fn rng_key(seed: u32, pixel: u32, sample: u32) -> u32 {
    pcg_hash(sample.wrapping_add(pcg_hash(pixel.wrapping_add(pcg_hash(seed)))))
}

/// The integer for dimension `dim` of the path with key `key`.
#[inline]
pub fn rng_u32(key: u32, dim: u32) -> u32 {
    pcg_hash(key.wrapping_add(pcg_hash(dim)))
}

/// A float in [0, 1) for dimension `dim`.
#[inline]
pub fn rng_f32(key: u32, dim: u32) -> f32 {
    (rng_u32(key, dim) >> 8) as f32 * (1.0 / 16777216.0)
}

/// Dimension layout of one path (shared with WGSL).
pub mod dims {
    /// Pixel jitter x, y.
    pub const PIXEL: u32 = 0;
    /// First dimension of bounce 0; each bounce takes `PER_BOUNCE`.
    pub const BOUNCE: u32 = 2;
    pub const PER_BOUNCE: u32 = 6;
    /// Offsets within a bounce.
    pub const LIGHT_SELECT: u32 = 0;
    pub const LIGHT_UV: u32 = 1;
    pub const BSDF_UV: u32 = 3;
    pub const ROULETTE: u32 = 5;
    /// Free-flight sampling in scattering media of the segment after
    /// bounce k: channel and distance at `MEDIUM + 2k` (a range of its
    /// own, so scenes without fog keep their numbers).
    pub const MEDIUM: u32 = 1 << 30;
    pub const PER_MEDIUM: u32 = 2;
}

/// Key of photon path `index` of progressive pass `pass`: the same hash
/// chain as camera paths, on a seed of its own so the streams never meet.
#[inline]
pub fn photon_key(seed: u32, pass: u32, index: u32) -> u32 {
    rng_key(seed ^ streams::PHOTON, index, pass)
}

/// Seeds of the streams that are not camera paths (xored into the seed).
pub mod streams {
    pub const PHOTON: u32 = 0x9e37_79b9;
    /// Which global photons carry an irradiance record.
    pub const RECORD: u32 = 0x85eb_ca6b;
    /// The AOV layers' camera samples (`integrator::aov`).
    pub const AOV: u32 = 0xc2b2_ae35;
}

/// Dimension layout of one photon path (shared with WGSL).
pub mod photon_dims {
    pub const LIGHT_SELECT: u32 = 0;
    /// Point on the emitter (2).
    pub const LIGHT_POS: u32 = 1;
    /// Emitted direction (2).
    pub const LIGHT_DIR: u32 = 3;
    /// First dimension of bounce 0; each bounce takes `PER_BOUNCE`.
    pub const BOUNCE: u32 = 5;
    pub const PER_BOUNCE: u32 = 4;
    /// Offsets within a bounce: BSDF (2), global-map selection, roulette.
    pub const BSDF_UV: u32 = 0;
    pub const STORE: u32 = 2;
    pub const ROULETTE: u32 = 3;
    /// Free flights through fog after bounce k: channel and distance at
    /// `MEDIUM + 2k` (a range of its own, as for camera paths).
    pub const MEDIUM: u32 = 1 << 30;
    pub const PER_MEDIUM: u32 = 2;
    /// Importance-driven emission: the mixture's choice and bin
    /// (`integrator::photon::guide`), a dimension of its own.
    pub const GUIDE: u32 = 1 << 29;
}

/// Dimension layout of one camera sample of the photon integrator.
pub mod gather_dims {
    /// Pixel jitter x, y (as for paths).
    pub const PIXEL: u32 = 0;
    /// Lobe choice at each specular vertex of the camera chain.
    pub const CAMERA_CHAIN: u32 = 2;
    /// Next-event estimation at the first diffuse vertex (3).
    pub const NEE: u32 = 2 + super::super::integrator::photon::MAX_CAMERA_CHAIN;
    /// First dimension of gather level 0; each level takes `PER_LEVEL`.
    pub const LEVEL: u32 = NEE + 3;
    pub const PER_LEVEL: u32 = 2 + super::super::integrator::photon::MAX_GATHER_CHAIN + 3;
    /// Offsets within a level: BSDF (2), the specular chain, then NEE at
    /// the vertex it reaches when that vertex is a corner (3).
    pub const BSDF_UV: u32 = 0;
    pub const CHAIN: u32 = 2;
    pub const CORNER_NEE: u32 = 2 + super::super::integrator::photon::MAX_GATHER_CHAIN;
    /// The jitter of the k-th segment marched through fog (`MARCH + k`).
    pub const MARCH: u32 = 1 << 30;
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn floats_are_in_unit_interval_and_roughly_uniform() {
        let key = rng_key(7, 123, 4);
        let n = 100_000;
        let mut mean = 0.0f64;
        for d in 0..n {
            let x = rng_f32(key, d);
            assert!((0.0..1.0).contains(&x));
            mean += x as f64;
        }
        mean /= n as f64;
        // Standard error of the mean of U(0,1) is 0.2887/sqrt(n) ≈ 0.0009.
        assert!((mean - 0.5).abs() < 0.005, "mean {mean}");
    }

    #[test]
    fn keys_differ_across_pixels_samples_and_seeds() {
        assert_ne!(rng_key(0, 0, 1), rng_key(0, 1, 0));
        assert_ne!(rng_key(1, 0, 0), rng_key(0, 0, 0));
        assert_ne!(rng_u32(rng_key(0, 0, 0), 0), rng_u32(rng_key(0, 0, 0), 1));
    }
}
