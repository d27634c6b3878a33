//! Exact sums of `f32` values, so that adding up the same values in any order
//! or grouping gives the same bits (integer addition is associative; float
//! addition is not). This is what makes a render split into sample-range
//! shards merge into exactly the image one machine makes.
//!
//! A channel's value is `window · 2⁻⁸⁰ + wide · 2⁻¹⁴⁹`:
//! - `window` is an `i128` fixed-point number with 80 fraction bits: every
//!   f32 in [2⁻⁵⁷, 2⁴⁶) (and many outside) lands there exactly, which is
//!   where radiance and its square live in practice;
//! - `wide` is a 320-bit two's-complement integer in units of 2⁻¹⁴⁹, the
//!   smallest f32 subnormal, used only for the values the window cannot
//!   hold exactly (tiny, huge, or a window that would overflow). It covers
//!   every finite f32 and sums of up to 2³⁰ of the largest ones.
//!
//! [`to_f64`] rounds the exact value once, correctly (round to nearest,
//! ties to even), whatever the split between window and wide.

/// Fraction bits of the window.
pub const WINDOW_FRAC: i32 = 80;
/// Units of the wide accumulator: 2^-149.
pub const WIDE_FRAC: i32 = 149;
pub const WIDE_LIMBS: usize = 5;

pub type Wide = [u64; WIDE_LIMBS];

/// An f32 split into (negative, integer mantissa, exponent): |x| = m · 2^e.
/// `None` for NaN and infinities.
fn decompose(x: f32) -> Option<(bool, u32, i32)> {
    if !x.is_finite() {
        return None;
    }
    let bits = x.to_bits();
    let neg = bits >> 31 != 0;
    let exp = ((bits >> 23) & 0xff) as i32;
    let frac = bits & 0x7f_ffff;
    Some(if exp == 0 { (neg, frac, -149) } else { (neg, frac | 0x80_0000, exp - 150) })
}

/// `x` as a window value, when it is exactly representable with room to
/// spare (|x| < 2^46), else `None` (also for NaN/inf).
pub fn to_window(x: f32) -> Option<i128> {
    let (neg, m, e) = decompose(x)?;
    if m == 0 {
        return Some(0);
    }
    let shift = e + WINDOW_FRAC;
    let mag = if shift >= 0 {
        if shift > 102 {
            return None; // m < 2^24: keeps |value| < 2^126 units (2^46)
        }
        (m as i128) << shift
    } else {
        let s = (-shift) as u32;
        if s >= 24 || m & ((1u32 << s) - 1) != 0 {
            return None;
        }
        (m >> s) as i128
    };
    Some(if neg { -mag } else { mag })
}

/// Adds `v << bit` (v ≥ 0) to the two's-complement number `w`, or subtracts it.
fn wide_add_shifted(w: &mut Wide, v: u128, bit: u32, subtract: bool) {
    let limb = (bit / 64) as usize;
    let sh = bit % 64;
    // v < 2^127 here and sh < 64: split into three 64-bit pieces.
    let lo = (v as u64) as u128;
    let hi = v >> 64;
    let p0 = lo << sh;
    let p1 = (hi << sh) + (p0 >> 64);
    let pieces = [p0 as u64, p1 as u64, (p1 >> 64) as u64];
    let mut carry = 0u128;
    for (k, limb_i) in (limb..WIDE_LIMBS).enumerate() {
        let piece = pieces.get(k).copied().unwrap_or(0) as u128;
        if piece == 0 && carry == 0 && k >= pieces.len() {
            break;
        }
        if subtract {
            // borrow in `carry` (0 or 1)
            let cur = w[limb_i] as u128;
            let take = piece + carry;
            if cur >= take {
                w[limb_i] = (cur - take) as u64;
                carry = 0;
            } else {
                w[limb_i] = ((1u128 << 64) + cur - take) as u64;
                carry = 1;
            }
        } else {
            let s = w[limb_i] as u128 + piece + carry;
            w[limb_i] = s as u64;
            carry = s >> 64;
        }
    }
}

/// Adds a finite f32 to a wide accumulator exactly. Returns false for NaN/inf.
pub fn wide_add_f32(w: &mut Wide, x: f32) -> bool {
    let Some((neg, m, e)) = decompose(x) else { return false };
    if m != 0 {
        wide_add_shifted(w, m as u128, (e + WIDE_FRAC) as u32, neg);
    }
    true
}

/// Adds a window value to a wide accumulator exactly.
pub fn wide_add_window(w: &mut Wide, v: i128) {
    if v != 0 {
        wide_add_shifted(w, v.unsigned_abs(), (WIDE_FRAC - WINDOW_FRAC) as u32, v < 0);
    }
}

/// Adds two wide accumulators.
pub fn wide_add(a: &mut Wide, b: &Wide) {
    let mut carry = 0u128;
    for k in 0..WIDE_LIMBS {
        let s = a[k] as u128 + b[k] as u128 + carry;
        a[k] = s as u64;
        carry = s >> 64;
    }
}

/// The exact value `window · 2^-80 + wide · 2^-149`, rounded once to the
/// nearest f64 (ties to even).
pub fn to_f64(window: i128, wide: Option<&Wide>) -> f64 {
    let mut w: Wide = wide.copied().unwrap_or([0; WIDE_LIMBS]);
    wide_add_window(&mut w, window);
    let neg = w[WIDE_LIMBS - 1] >> 63 != 0;
    if neg {
        // negate: invert and add one
        let mut carry = 1u128;
        for limb in w.iter_mut() {
            let s = (!*limb) as u128 + carry;
            *limb = s as u64;
            carry = s >> 64;
        }
    }
    let Some(top) = (0..WIDE_LIMBS).rev().find(|&k| w[k] != 0) else { return 0.0 };
    let top_bit = top as i32 * 64 + 63 - w[top].leading_zeros() as i32; // index of the highest 1
    // The 64 bits below and including the top bit, with a sticky bit for
    // everything under them: u64 → f64 then rounds correctly to 53 bits.
    let low = top_bit - 63; // bit index of the lowest kept bit (may be < 0)
    let mant = if low >= 0 {
        let (l, s) = ((low / 64) as usize, (low % 64) as u32);
        let mut mant = w[l] >> s;
        if s > 0 && l + 1 < WIDE_LIMBS {
            mant |= w[l + 1] << (64 - s);
        }
        let below_nonzero = w[..l].iter().any(|&x| x != 0) || (s > 0 && w[l] & ((1u64 << s) - 1) != 0);
        if below_nonzero {
            mant |= 1;
        }
        mant
    } else {
        w[0] << (-low) as u32
    };
    let value = mant as f64 * pow2(low - WIDE_FRAC);
    if neg {
        -value
    } else {
        value
    }
}

/// 2^k for k in the normal f64 range, exactly.
fn pow2(k: i32) -> f64 {
    f64::from_bits(((k + 1023) as u64) << 52)
}

#[cfg(test)]
mod tests {
    use super::*;

    fn exact(xs: &[f32]) -> f64 {
        let mut win = 0i128;
        let mut wide = [0u64; WIDE_LIMBS];
        for &x in xs {
            match to_window(x).and_then(|v| win.checked_add(v)) {
                Some(s) => win = s,
                None => assert!(wide_add_f32(&mut wide, x)),
            }
        }
        to_f64(win, Some(&wide))
    }

    #[test]
    fn small_sums_are_exact_and_order_free() {
        let xs = [0.1f32, 3.5, 1e-30, 7e20, 2.0f32.powi(-149), 0.3, -0.25, 1e-3];
        let a = exact(&xs);
        let mut rev = xs;
        rev.reverse();
        assert_eq!(a.to_bits(), exact(&rev).to_bits());
        // Against an f64 sum of the same values where f64 is exact enough.
        let xs2 = [0.1f32, 3.5, 0.3, -0.25, 1e-3, 17.0];
        let s: f64 = xs2.iter().map(|&x| x as f64).sum();
        assert_eq!(exact(&xs2), s);
    }

    #[test]
    fn single_values_round_trip() {
        for x in [0.0f32, 1.0, -1.0, 0.15625, f32::MAX, -f32::MAX, f32::MIN_POSITIVE, 1e-45, 3.4e-39, 123456.78, 2.0f32.powi(46), 2.0f32.powi(-60)] {
            assert_eq!(exact(&[x]), x as f64, "{x:e}");
        }
    }

    #[test]
    fn cancellation_and_huge_range() {
        // f32::MAX + tiny − f32::MAX leaves the tiny value exactly.
        let t = 2.0f32.powi(-140);
        assert_eq!(exact(&[f32::MAX, t, -f32::MAX]), t as f64);
        assert_eq!(exact(&[1e30, 1.0, -1e30]), 1.0);
        // Many maximal values do not overflow.
        let v = vec![f32::MAX; 1000];
        assert_eq!(exact(&v), f32::MAX as f64 * 1000.0);
    }

    #[test]
    fn rounding_is_to_nearest_even() {
        // 1 + 2^-53 is a tie between 1 and 1 + 2^-52: rounds to 1.
        let a = exact(&[1.0, 2.0f32.powi(-53)]);
        assert_eq!(a, 1.0);
        // 1 + 2^-53 + 2^-100 is above the tie: rounds up.
        let b = exact(&[1.0, 2.0f32.powi(-53), 2.0f32.powi(-100)]);
        assert_eq!(b, 1.0 + 2.0f64.powi(-52));
    }

    #[test]
    fn window_and_wide_agree() {
        for x in [0.7f32, 1e-10, 5e12, -3.25] {
            let mut wide = [0u64; WIDE_LIMBS];
            wide_add_f32(&mut wide, x);
            assert_eq!(to_f64(0, Some(&wide)), to_f64(to_window(x).unwrap(), None));
        }
        assert_eq!(to_window(f32::NAN), None);
        assert!(!wide_add_f32(&mut [0; WIDE_LIMBS], f32::INFINITY));
    }
}
