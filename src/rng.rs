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

/// The key of one camera sample: the hash key of [`rng_key`] and the two
/// words it was made from, so that the first dimensions can be drawn from a
/// low-discrepancy sequence over the pixel's samples ([`path_f32`]).
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct PathKey {
    /// `rng_key(seed, pixel, sample)`: the key of the hashed dimensions.
    pub hash: u32,
    /// The pixel's own hash, `pcg_hash(pixel + pcg_hash(seed))`.
    pub pixel: u32,
    /// The sample's index within its pixel.
    pub sample: u32,
    /// Dimensions below this come from Sobol sequences (`Frame::qmc_dims`:
    /// [`QMC_DIMS`], or 0 for independent samples).
    pub qmc: u32,
}

/// The key of camera sample `sample` of pixel `pixel`, its first `qmc`
/// dimensions from Sobol sequences.
#[inline]
pub fn path_key(seed: u32, pixel: u32, sample: u32, qmc: u32) -> PathKey {
    let p = pcg_hash(pixel.wrapping_add(pcg_hash(seed)));
    PathKey { hash: pcg_hash(sample.wrapping_add(p)), pixel: p, sample, qmc }
}

/// `Frame::qmc_dims` with `[render] sampler = "sobol"` (the default; 0
/// with `"independent"`). Each layout takes its dimensions below the
/// smaller of this and its own `QMC_END` from the pixel's scrambled Sobol
/// sequences (the first bounces, where stratification pays; each Sobol
/// draw costs about ten hashes), the rest (and the media's, fog's and
/// guide's ranges) from the hash.
pub const QMC_DIMS: u32 = 64;

/// Laine–Karras style permutation: each output bit depends only on the
/// same and lower input bits (Burley, "Practical Hash-based Owen
/// Scrambling", JCGT 2020).
#[inline]
fn lk_permute(mut x: u32, seed: u32) -> u32 {
    x = x.wrapping_add(seed);
    x ^= x.wrapping_mul(0x6c50_b47c);
    x ^= x.wrapping_mul(0xb82f_1e52);
    x ^= x.wrapping_mul(0xc7af_e638);
    x ^= x.wrapping_mul(0x8d22_f6e6);
    x
}

/// Nested uniform (Owen) scrambling of a 32-bit fraction.
#[inline]
fn owen_scramble(x: u32, seed: u32) -> u32 {
    lk_permute(x.reverse_bits(), seed).reverse_bits()
}

/// Bits of Sobol's index that take part: 2²⁴ samples per pixel.
pub const SOBOL_BITS: u32 = 24;

/// The second Sobol dimension of `index`, bit-reversed: the xor of the
/// reversed direction numbers w₀ = 1, wₖ = wₖ₋₁ ^ (wₖ₋₁ << 1) of its set
/// bits (the kernel's loop), here a byte at a time from a table. (The
/// first dimension, reversed, is the index itself.)
#[inline]
fn sobol_second_reversed(index: u32) -> u32 {
    let t = &SOBOL_SECOND_BYTES;
    t[0][(index & 0xff) as usize] ^ t[1][((index >> 8) & 0xff) as usize] ^ t[2][((index >> 16) & 0xff) as usize]
}

/// `SOBOL_SECOND_BYTES[j][b]`: the xor of the reversed direction numbers
/// of bits 8j … 8j + 7 that are set in byte b.
const SOBOL_SECOND_BYTES: [[u32; 256]; 3] = {
    let mut w = [0u32; 24];
    let mut k = 0;
    let mut d = 1u32;
    while k < 24 {
        w[k] = d;
        d ^= d << 1;
        k += 1;
    }
    let mut t = [[0u32; 256]; 3];
    let mut j = 0;
    while j < 3 {
        let mut b = 0;
        while b < 256 {
            let mut y = 0;
            let mut i = 0;
            while i < 8 {
                if b >> i & 1 == 1 {
                    y ^= w[8 * j + i];
                }
                i += 1;
            }
            t[j][b] = y;
            b += 1;
        }
        j += 1;
    }
    t
};

/// Component `comp` (0 or 1) of the `sample`-th point of the pixel's
/// shuffled, Owen-scrambled 2D Sobol sequence number `dim` (Burley 2020):
/// each point alone is uniform, any 2ᵐ consecutive samples from 0 form a
/// (0, m, 2)-net, and every `dim` has a shuffle of its own, so sequences do
/// not correlate. The scrambling works on bit-reversed values, so the
/// reversed Sobol components go in as they are.
#[inline]
fn sobol_f32(k: PathKey, dim: u32, comp: u32) -> f32 {
    let (seed, i) = sobol_index(k, dim);
    let r = if comp == 0 { i } else { sobol_second_reversed(i) };
    scrambled_f32(r, seed, comp)
}

/// Sequence `dim`'s seed, and the shuffled Sobol index of sample `k.sample`.
#[inline]
fn sobol_index(k: PathKey, dim: u32) -> (u32, u32) {
    let seed = pcg_hash(k.pixel.wrapping_add(pcg_hash(dim ^ 0x5bd1_e995)));
    (seed, owen_scramble(k.sample, seed) & ((1 << SOBOL_BITS) - 1))
}

/// A component given bit-reversed (`r`), Owen-scrambled, as a float in [0, 1).
#[inline]
fn scrambled_f32(r: u32, seed: u32, comp: u32) -> f32 {
    (lk_permute(r, pcg_hash(seed.wrapping_add(comp))).reverse_bits() >> 8) as f32 * (1.0 / 16777216.0)
}

/// A float in [0, 1) for dimension `dim` of a camera sample: a scrambled
/// Sobol sequence over the pixel's samples below `k.qmc`, the hash
/// (`rng_f32(k.hash, dim)`) above.
#[inline]
pub fn path_f32(k: PathKey, dim: u32) -> f32 {
    if dim < k.qmc {
        sobol_f32(k, dim, 0)
    } else {
        rng_f32(k.hash, dim)
    }
}

/// Two floats for dimensions `dim` and `dim + 1`, stratified jointly below
/// `k.qmc` (one 2D sequence), as [`path_f32`] each above.
#[inline]
pub fn path_uv(k: PathKey, dim: u32) -> (f32, f32) {
    if dim < k.qmc {
        let (seed, i) = sobol_index(k, dim);
        (scrambled_f32(i, seed, 0), scrambled_f32(sobol_second_reversed(i), seed, 1))
    } else {
        (rng_f32(k.hash, dim), rng_f32(k.hash, dim + 1))
    }
}

/// [`path_f32`] for eight keys and dimensions at once (the CPU's packets):
/// the same values, computed stage by stage for every lane, both the
/// Sobol and the hashed value, then picked, so that the compiler can
/// vectorise it.
#[inline(always)]
pub fn path_f32_lanes(k: &[PathKey; 8], dim: &[u32; 8]) -> [f32; 8] {
    let mut out = [0f32; 8];
    for l in 0..8 {
        let (seed, i) = sobol_index(k[l], dim[l]);
        let q = scrambled_f32(i, seed, 0);
        let h = rng_f32(k[l].hash, dim[l]);
        out[l] = if dim[l] < k[l].qmc { q } else { h };
    }
    out
}

/// [`path_uv`] for eight keys and dimensions at once, as [`path_f32_lanes`].
#[inline(always)]
pub fn path_uv_lanes(k: &[PathKey; 8], dim: &[u32; 8]) -> ([f32; 8], [f32; 8]) {
    let (mut seed, mut idx, mut r) = ([0u32; 8], [0u32; 8], [0u32; 8]);
    let (mut u, mut v) = ([0f32; 8], [0f32; 8]);
    for l in 0..8 {
        (seed[l], idx[l]) = sobol_index(k[l], dim[l]);
    }
    for l in 0..8 {
        r[l] = sobol_second_reversed(idx[l]);
    }
    for l in 0..8 {
        let on = dim[l] < k[l].qmc;
        let (qu, qv) = (scrambled_f32(idx[l], seed[l], 0), scrambled_f32(r[l], seed[l], 1));
        let (hu, hv) = (rng_f32(k[l].hash, dim[l]), rng_f32(k[l].hash, dim[l] + 1));
        u[l] = if on { qu } else { hu };
        v[l] = if on { qv } else { hv };
    }
    (u, v)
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
    /// Sobol sequences for bounces 0 and 1 (`super::QMC_DIMS`).
    pub const QMC_END: u32 = BOUNCE + 2 * PER_BOUNCE;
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

/// The key of photon path `index` of pass `pass` as a [`PathKey`]: the
/// hash of [`photon_key`], and below `qmc` Sobol sequences over the pass's
/// photons (one shuffle and scramble per pass and dimension), so that a
/// pass's emissions and first bounces are stratified across its photons
/// as a pixel's samples are across the pixel.
#[inline]
pub fn photon_path_key(seed: u32, pass: u32, index: u32, qmc: u32) -> PathKey {
    PathKey { hash: photon_key(seed, pass, index), pixel: pcg_hash(pass.wrapping_add(pcg_hash(seed ^ streams::PHOTON))), sample: index, qmc }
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
    /// Sobol sequences over the pass's photons for the emission and
    /// bounces 0 and 1 (`super::photon_path_key`, `super::QMC_DIMS`).
    pub const QMC_END: u32 = BOUNCE + 2 * PER_BOUNCE;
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
    /// Sobol sequences up to the end of gather level 0: the camera chain,
    /// the direct light and the first gather ray (`super::QMC_DIMS`).
    pub const QMC_END: u32 = LEVEL + PER_LEVEL;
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
    #[test]
    fn the_second_sobol_dimension_by_bytes_is_the_loop() {
        let by_loop = |index: u32| {
            let (mut v, mut y) = (0x8000_0000u32, 0u32);
            for b in 0..SOBOL_BITS {
                y ^= v & 0u32.wrapping_sub((index >> b) & 1);
                v ^= v >> 1;
            }
            y
        };
        for i in (0..1u32 << 24).step_by(997).chain([0, 1, 2, 3, 0xff_ffff]) {
            assert_eq!(sobol_second_reversed(i).reverse_bits(), by_loop(i), "index {i}");
        }
        // Sobol's second dimension begins 0, 1/2, 3/4, 1/4.
        let first: Vec<u32> = (0..4).map(|i| sobol_second_reversed(i).reverse_bits()).collect();
        assert_eq!(first, [0, 0x8000_0000, 0xc000_0000, 0x4000_0000]);
    }

    #[test]
    fn a_pixels_first_256_samples_form_a_net_in_every_pair() {
        // (0, 8, 2)-net: each of the 256 elementary intervals of every
        // shape 2^a × 2^(8-a) holds exactly one point.
        for (seed, pixel, dim) in [(0, 0, 0), (3, 917, 3), (11, 4242, 21)] {
            let pts: Vec<(u32, u32)> = (0..256)
                .map(|s| {
                    let (u, v) = path_uv(path_key(seed, pixel, s, QMC_DIMS), dim);
                    ((u * 16777216.0) as u32, (v * 16777216.0) as u32)
                })
                .collect();
            for a in 0..=8 {
                let mut seen = [false; 256];
                for &(u, v) in &pts {
                    let cell = ((u >> (24 - a)) << (8 - a)) | (v >> (24 - (8 - a)));
                    assert!(!seen[cell as usize], "seed {seed} pixel {pixel} dim {dim}: two points in one {a}-interval");
                    seen[cell as usize] = true;
                }
            }
        }
    }

    #[test]
    fn a_pass_s_photons_are_stratified_and_their_hashed_dimensions_unchanged() {
        // The first 256 photons of a pass: a (0, 8, 2)-net in the emitted
        // direction's pair; passes and seeds have sequences of their own.
        for (seed, pass) in [(0, 0), (5, 3)] {
            let mut seen = [false; 256];
            for i in 0..256 {
                let (u, v) = path_uv(photon_path_key(seed, pass, i, photon_dims::QMC_END), photon_dims::LIGHT_DIR);
                let cell = (((u * 16.0) as usize) << 4) | (v * 16.0) as usize;
                assert!(!seen[cell], "seed {seed} pass {pass}: two photons in one 1/16 square");
                seen[cell] = true;
            }
        }
        let a = path_f32(photon_path_key(0, 0, 7, photon_dims::QMC_END), photon_dims::LIGHT_SELECT);
        assert_ne!(a, path_f32(photon_path_key(0, 1, 7, photon_dims::QMC_END), photon_dims::LIGHT_SELECT));
        assert_ne!(a, path_f32(photon_path_key(1, 0, 7, photon_dims::QMC_END), photon_dims::LIGHT_SELECT));
        let k = photon_path_key(9, 2, 1234, photon_dims::QMC_END);
        assert_eq!(k.hash, photon_key(9, 2, 1234));
        for d in [photon_dims::QMC_END, photon_dims::GUIDE, photon_dims::MEDIUM + 1] {
            assert_eq!(path_f32(k, d), rng_f32(k.hash, d), "dimension {d}");
        }
        // Independent samples: the photons' numbers as before Sobol.
        let k = photon_path_key(9, 2, 1234, 0);
        assert_eq!(path_uv(k, photon_dims::LIGHT_POS), (rng_f32(k.hash, 1), rng_f32(k.hash, 2)));
    }

    #[test]
    fn sobol_dimensions_are_uniform_and_do_not_correlate() {
        // Over many pixels, sample 5's value in two different sequences:
        // means 1/2, and their products average 1/4 (no correlation).
        let n = 20_000u32;
        let (mut m0, mut m1, mut m01, mut mdiag) = (0.0f64, 0.0, 0.0, 0.0);
        for p in 0..n {
            let k = path_key(1, p, 5, QMC_DIMS);
            let (a, b) = (path_f32(k, 2) as f64, path_f32(k, 7) as f64);
            let (u, v) = path_uv(k, 3);
            m0 += a;
            m1 += b;
            m01 += a * b;
            mdiag += (u as f64) * (v as f64);
        }
        let n = n as f64;
        assert!((m0 / n - 0.5).abs() < 0.01 && (m1 / n - 0.5).abs() < 0.01, "{} {}", m0 / n, m1 / n);
        assert!((m01 / n - 0.25).abs() < 0.01, "E[ab] {}", m01 / n);
        assert!((mdiag / n - 0.25).abs() < 0.01, "E[uv] {}", mdiag / n);
        // Within one pixel, two sequences' first 256 samples do not
        // correlate either.
        let mut c = 0.0f64;
        for s in 0..256 {
            let k = path_key(4, 77, s, QMC_DIMS);
            c += (path_f32(k, 2) as f64 - 0.5) * (path_f32(k, 3) as f64 - 0.5);
        }
        assert!((c / 256.0).abs() < 0.02, "covariance {}", c / 256.0);
    }

    #[test]
    fn the_lanes_give_the_scalar_values() {
        let k: [PathKey; 8] = std::array::from_fn(|l| path_key(3, 100 + l as u32, 7 * l as u32, if l == 5 { 0 } else { QMC_DIMS }));
        for d in [0u32, 5, 13, 62, 63, 64, 200] {
            let dim: [u32; 8] = std::array::from_fn(|l| d + (l as u32 % 3));
            let a = path_f32_lanes(&k, &dim);
            let (u, v) = path_uv_lanes(&k, &dim);
            for l in 0..8 {
                assert_eq!(a[l].to_bits(), path_f32(k[l], dim[l]).to_bits());
                assert_eq!((u[l], v[l]), path_uv(k[l], dim[l]));
            }
        }
    }

    #[test]
    fn path_keys_hash_as_rng_key_and_hashed_dimensions_are_unchanged() {
        let k = path_key(9, 1234, 77, QMC_DIMS);
        assert_eq!(k.hash, rng_key(9, 1234, 77));
        assert_eq!(path_f32(k, QMC_DIMS + 5), rng_f32(k.hash, QMC_DIMS + 5));
        assert_eq!(path_f32(k, dims::MEDIUM), rng_f32(k.hash, dims::MEDIUM));
        // Independent samples: every dimension hashed, as before Sobol.
        let k = path_key(9, 1234, 77, 0);
        assert_eq!(path_f32(k, 3), rng_f32(k.hash, 3));
        assert_eq!(path_uv(k, 0), (rng_f32(k.hash, 0), rng_f32(k.hash, 1)));
    }
}
