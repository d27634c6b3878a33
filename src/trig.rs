//! Sine and cosine of an f32 for the CPU reference, the same bits on every
//! platform, and eight at a time in AVX2 for the packet driver.
//!
//! The algorithm is the one of Arm's optimized-routines `sincosf` (which
//! glibc has shipped since 2.28): reduce by π/2 in f64, then two short f64
//! polynomials, with each `a + b·c` below a fused multiply-add, as glibc's
//! FMA build fuses them. Every f64 operation is correctly rounded
//! (`f64::mul_add` included), so the result does not depend on the
//! processor or on the C library, where `f32::sin` does. Checked against
//! this machine's glibc 2.36 (x86-64, its FMA variant) for every f32 with
//! |x| < 119: the same bits (`matches_the_platform_libm`, ignored by
//! default: it takes seconds and its answer depends on the platform), so
//! images did not change when the renderer switched to it.
//!
//! Beyond |x| ≥ 119 (no sampler of the renderer gets there) it falls back
//! to the standard library's.

/// 2/π · 2^24: the reduction's quadrant lands in bits 24 and up.
const HPI_INV: f64 = 10680707.430881744;
/// π/2.
const HPI: f64 = std::f64::consts::FRAC_PI_2;
/// cos x ≈ C0 + C1 x² + C2 x⁴ + C3 x⁶ + C4 x⁸ on [-π/4, π/4].
const C0: f64 = 1.0;
const C1: f64 = -0.49999999725108224;
const C2: f64 = 0.041666623324344516;
const C3: f64 = -0.001388676379437604;
const C4: f64 = 2.4390450703564542e-5;
/// sin x ≈ x + S1 x³ + S2 x⁵ + S3 x⁷ on [-π/4, π/4].
const S1: f64 = -0.16666654943701084;
const S2: f64 = 0.008332178146138854;
const S3: f64 = -0.00019517298981385725;

/// `abstop12(x)` below which x is tiny (|x| < 2^-12: sin x = x, cos x =
/// 1), and at and above which the fast reduction no longer holds
/// (|x| ≥ 119.5).
const TOP_TINY: u32 = 0x398;
const TOP_LARGE: u32 = 0x42f;

#[inline(always)]
fn abstop12(x: f32) -> u32 {
    (x.to_bits() >> 20) & 0x7ff
}

/// (sin x, cos x).
#[inline]
pub fn sin_cos(x: f32) -> (f32, f32) {
    // The processor's FMA where it has one (`f64::mul_add` is otherwise a
    // call to the C library's `fma`): the same bits either way.
    #[cfg(target_arch = "x86_64")]
    if std::arch::is_x86_feature_detected!("fma") {
        // SAFETY: the processor has FMA (checked just now).
        return unsafe { sin_cos_fma(x) };
    }
    sin_cos_any(x)
}

#[cfg(target_arch = "x86_64")]
#[target_feature(enable = "fma")]
fn sin_cos_fma(x: f32) -> (f32, f32) {
    sin_cos_any(x)
}

#[inline(always)]
fn sin_cos_any(x: f32) -> (f32, f32) {
    let top = abstop12(x);
    if top < TOP_TINY {
        return (x, 1.0);
    }
    if top >= TOP_LARGE {
        return (x.sin(), x.cos());
    }
    let xd = x as f64;
    // Truncation toward zero, then the quadrant: 0 for |x| < π/4, where
    // the reduced angle is x itself (glibc branches there to the same
    // answer).
    let n = ((xd * HPI_INV) as i32).wrapping_add(0x80_0000) >> 24;
    let r = (-(n as f64)).mul_add(HPI, xd);
    let (s, c) = poly(r, n);
    if n & 1 != 0 {
        (c, s)
    } else {
        (s, c)
    }
}

/// The polynomials at the reduced angle r of quadrant n: (the sine's, the
/// cosine's), each with the quadrant's sign, before the swap of odd
/// quadrants.
#[inline(always)]
fn poly(r: f64, n: i32) -> (f32, f32) {
    // sign(n) = +, -, -, + for n mod 4 = 0..3 on the sine's argument; the
    // cosine's polynomial negated in quadrants 2 and 3.
    let rs = if (n ^ (n >> 1)) & 1 != 0 { -r } else { r };
    let r2 = r * r;
    let (r3, r4) = (r2 * rs, r2 * r2);
    let (r5, r6) = (r2 * r3, r2 * r4);
    let s = r5.mul_add(r2.mul_add(S3, S2), r3.mul_add(S1, rs)) as f32;
    let c = r6.mul_add(r2.mul_add(C4, C3), r4.mul_add(C2, r2.mul_add(C1, C0))) as f32;
    (s, if n & 2 != 0 { -c } else { c })
}

/// Eight lanes of [`sin_cos`] in AVX2 and FMA: the same operations per
/// lane, so the same bits. Lanes outside the fast range (|x| ≥ 119.5)
/// are done by [`sin_cos`].
#[cfg(target_arch = "x86_64")]
pub mod x86 {
    use std::arch::x86_64::*;

    use super::*;

    /// The four f64 lanes of `x` (the f32s widened), as [`sin_cos`] does
    /// them: (sin, cos) as f32.
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    fn half(x: __m128) -> (__m128, __m128) {
        let xd = _mm256_cvtps_pd(x);
        // Truncation toward zero, then the quadrant, as `sin_cos_any`.
        let q = _mm256_cvttpd_epi32(_mm256_mul_pd(xd, _mm256_set1_pd(HPI_INV)));
        let n = _mm_srai_epi32::<24>(_mm_add_epi32(q, _mm_set1_epi32(0x80_0000)));
        let r = _mm256_fnmadd_pd(_mm256_cvtepi32_pd(n), _mm256_set1_pd(HPI), xd);
        // Sign masks per lane (the f64 sign bit) from the quadrant's bits.
        let sign64 = |bits: __m128i| _mm256_castsi256_pd(_mm256_slli_epi64::<63>(_mm256_cvtepu32_epi64(bits)));
        let one = _mm_set1_epi32(1);
        let flip_s = sign64(_mm_and_si128(_mm_xor_si128(n, _mm_srli_epi32::<1>(n)), one));
        let rs = _mm256_xor_pd(r, flip_s);
        let r2 = _mm256_mul_pd(r, r);
        let (r3, r4) = (_mm256_mul_pd(r2, rs), _mm256_mul_pd(r2, r2));
        let (r5, r6) = (_mm256_mul_pd(r2, r3), _mm256_mul_pd(r2, r4));
        let k = _mm256_set1_pd;
        let s = _mm256_fmadd_pd(r5, _mm256_fmadd_pd(r2, k(S3), k(S2)), _mm256_fmadd_pd(r3, k(S1), rs));
        let c = _mm256_fmadd_pd(r6, _mm256_fmadd_pd(r2, k(C4), k(C3)), _mm256_fmadd_pd(r4, k(C2), _mm256_fmadd_pd(r2, k(C1), k(C0))));
        let (s, c) = (_mm256_cvtpd_ps(s), _mm256_cvtpd_ps(c));
        // Quadrants 2 and 3 negate the cosine's polynomial (a sign flip
        // of the f32, as of the f64); odd quadrants swap the two.
        let c = _mm_xor_ps(c, _mm_castsi128_ps(_mm_slli_epi32::<31>(_mm_srli_epi32::<1>(n))));
        let odd = _mm_castsi128_ps(_mm_slli_epi32::<31>(n));
        (_mm_blendv_ps(s, c, odd), _mm_blendv_ps(c, s, odd))
    }

    /// (sin x, cos x) of eight lanes.
    ///
    /// # Safety
    ///
    /// Call only on a processor with AVX2 and FMA (as every caller
    /// outside an AVX2+FMA function must, `unsafe`).
    #[inline]
    #[target_feature(enable = "avx2,fma")]
    pub fn sin_cos8(x: &[f32; 8]) -> ([f32; 8], [f32; 8]) {
        // SAFETY: eight f32 in and out (unaligned loads and stores).
        unsafe {
            let v = _mm256_loadu_ps(x.as_ptr());
            let (s0, c0) = half(_mm256_castps256_ps128(v));
            let (s1, c1) = half(_mm256_extractf128_ps::<1>(v));
            let (mut s, mut c) = (_mm256_set_m128(s1, s0), _mm256_set_m128(c1, c0));
            // Tiny lanes: (x, 1), as the scalar code's early return.
            let top = _mm256_and_si256(_mm256_srli_epi32::<20>(_mm256_castps_si256(v)), _mm256_set1_epi32(0x7ff));
            let tiny = _mm256_castsi256_ps(_mm256_cmpgt_epi32(_mm256_set1_epi32(TOP_TINY as i32), top));
            s = _mm256_blendv_ps(s, v, tiny);
            c = _mm256_blendv_ps(c, _mm256_set1_ps(1.0), tiny);
            let (mut so, mut co) = ([0.0f32; 8], [0.0f32; 8]);
            _mm256_storeu_ps(so.as_mut_ptr(), s);
            _mm256_storeu_ps(co.as_mut_ptr(), c);
            let large = _mm256_movemask_ps(_mm256_castsi256_ps(_mm256_cmpgt_epi32(top, _mm256_set1_epi32(TOP_LARGE as i32 - 1))));
            if large != 0 {
                for i in 0..8 {
                    if large >> i & 1 != 0 {
                        (so[i], co[i]) = super::sin_cos_any(x[i]);
                    }
                }
            }
            (so, co)
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The constants are the decimal forms of Arm's hexadecimal ones.
    #[test]
    fn constants_are_the_published_ones() {
        let hex = |m: u64, e: i32| f64::from_bits((((e + 1023) as u64) << 52) | (m & ((1 << 52) - 1)));
        assert_eq!(HPI_INV, hex(0x1_45F306DC9C883, 23));
        assert_eq!(HPI, hex(0x1_921FB54442D18, 0));
        assert_eq!(C1, -hex(0x1_ffffffd0c621c, -2));
        assert_eq!(C2, hex(0x1_55553e1068f19, -5));
        assert_eq!(C3, -hex(0x1_6c087e89a359d, -10));
        assert_eq!(C4, hex(0x1_99343027bf8c3, -16));
        assert_eq!(S1, -hex(0x1_555545995a603, -3));
        assert_eq!(S2, hex(0x1_1107605230bc4, -7));
        assert_eq!(S3, -hex(0x1_994eb3774cf24, -13));
    }

    /// Every angle the samplers make (2π·v for the 2^24 values of v a
    /// sample takes) and a spread of others: within one ulp of f64's sine
    /// and cosine, and the eight-lane version gives the same bits.
    #[test]
    fn accurate_and_the_lanes_agree() {
        let ulps = |a: f32, exact: f64| (a.to_bits() as i64 - (exact as f32).to_bits() as i64).abs();
        let phis = (0..1u32 << 24).map(|k| 2.0 * std::f32::consts::PI * (k as f32 * (1.0 / 16777216.0)));
        let others = (0..1u32 << 20).map(|k| f32::from_bits(k.wrapping_mul(0x9E37_79B9) & 0x7fff_ffff ^ (k & 1) << 31));
        let specials = [0.0, -0.0, 1e-30, 2e-4, 0.75, -0.75, 0.7853982, 3.1415927, -6.2831855, 100.0, 119.4, 119.5, -200.0, 1e30, f32::INFINITY, f32::NAN];
        let xs: Vec<f32> = phis.chain(others).chain(specials).collect();
        for chunk in xs.chunks_exact(8) {
            let x: [f32; 8] = chunk.try_into().unwrap();
            #[cfg(target_arch = "x86_64")]
            let lanes = std::arch::is_x86_feature_detected!("fma").then(|| unsafe { x86::sin_cos8(&x) });
            for (i, &xi) in x.iter().enumerate() {
                let (s, c) = sin_cos(xi);
                if xi.is_finite() && xi.abs() < 119.0 {
                    assert!(ulps(s, (xi as f64).sin()) <= 1 && ulps(c, (xi as f64).cos()) <= 1, "{xi:e}: {s:e} {c:e}");
                }
                #[cfg(target_arch = "x86_64")]
                if let Some((ls, lc)) = lanes {
                    assert_eq!((ls[i].to_bits(), lc[i].to_bits()), (s.to_bits(), c.to_bits()), "{xi:e}");
                }
            }
        }
    }

    /// Every f32 with |x| < 119 against this platform's `sinf`/`cosf`.
    /// Run by hand (`cargo test --release -- --ignored trig`): on glibc
    /// ≥ 2.28 it finds no difference.
    #[test]
    #[ignore]
    fn matches_the_platform_libm() {
        let mut bad = 0u64;
        for b in 0..119.0f32.to_bits() {
            for x in [f32::from_bits(b), -f32::from_bits(b)] {
                let (s, c) = sin_cos(x);
                if s.to_bits() != x.sin().to_bits() || c.to_bits() != x.cos().to_bits() {
                    bad += 1;
                }
            }
        }
        assert_eq!(bad, 0);
    }
}
