//! Warps from [0,1)² to directions and points, and the MIS heuristic.
//! Twin of `shaders/shared/sampling.wgsl`.

use glam::Vec3;
use std::f32::consts::PI;

/// Cosine-weighted direction about +Z (Malley's method); pdf = cos θ / π.
#[inline]
pub fn cosine_hemisphere(u: f32, v: f32) -> Vec3 {
    let r = u.sqrt();
    let phi = 2.0 * PI * v;
    let z = (1.0 - u).max(0.0).sqrt();
    let (sin, cos) = crate::trig::sin_cos(phi);
    Vec3::new(r * cos, r * sin, z)
}

/// Uniform direction on the unit sphere; pdf = 1 / (4π).
#[inline]
pub fn uniform_sphere(u: f32, v: f32) -> Vec3 {
    let z = 1.0 - 2.0 * u;
    let r = (1.0 - z * z).max(0.0).sqrt();
    let phi = 2.0 * PI * v;
    let (sin, cos) = crate::trig::sin_cos(phi);
    Vec3::new(r * cos, r * sin, z)
}

/// Uniform barycentrics (b1, b2) on a triangle; the point is
/// `(1 - b1 - b2)·p0 + b1·p1 + b2·p2`.
#[inline]
pub fn uniform_triangle(u: f32, v: f32) -> (f32, f32) {
    let su = u.sqrt();
    (1.0 - su, v * su)
}

/// Orthonormal basis (t, b) around unit `n` (Duff et al., JCGT 2017).
#[inline]
pub fn onb(n: Vec3) -> (Vec3, Vec3) {
    let s = if n.z >= 0.0 { 1.0 } else { -1.0 };
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    (Vec3::new(1.0 + s * n.x * n.x * a, s * b, -s * n.x), Vec3::new(b, s + n.y * n.y * a, -n.y))
}

/// Power heuristic (β = 2) weight of a sample with pdf `a` against pdf `b`,
/// written with the ratio of the smaller to the larger pdf so that huge pdfs
/// (grazing area lights) cannot overflow.
#[inline]
/// A unit vector in 32 bits: the octahedral map (Meyer et al. 2010), each
/// coordinate as WGSL's `pack2x16snorm` stores it (x low, y high).
pub fn oct_encode(d: Vec3) -> u32 {
    let l1 = d.x.abs() + d.y.abs() + d.z.abs();
    let (mut x, mut y) = (d.x / l1, d.y / l1);
    if d.z < 0.0 {
        let sx = if x >= 0.0 { 1.0 } else { -1.0 };
        let sy = if y >= 0.0 { 1.0 } else { -1.0 };
        (x, y) = ((1.0 - y.abs()) * sx, (1.0 - x.abs()) * sy);
    }
    let q = |v: f32| (round_even(v.clamp(-1.0, 1.0) * 32767.0) as i32 as u32) & 0xffff;
    q(x) | (q(y) << 16)
}

/// `x.round_ties_even()` for |x| < 2²² (up to the sign of a zero, which
/// `as i32` drops), without the libm call that
/// `round_ties_even` compiles to on baseline x86-64 (no SSE4.1; `rintf`
/// was 3 % of the CPU's photon tracing): adding 1.5·2²³ leaves no bits
/// below the units, so the addition itself rounds, to nearest, ties to
/// even; the subtraction is exact.
#[inline]
pub fn round_even(x: f32) -> f32 {
    const SHIFT: f32 = 12_582_912.0;
    (x + SHIFT) - SHIFT
}

/// The inverse of [`oct_encode`] (unit length).
pub fn oct_decode(e: u32) -> Vec3 {
    let f = |b: u32| ((b & 0xffff) as u16 as i16 as f32 / 32767.0).max(-1.0);
    let (mut x, mut y) = (f(e), f(e >> 16));
    let z = 1.0 - x.abs() - y.abs();
    if z < 0.0 {
        let sx = if x >= 0.0 { 1.0 } else { -1.0 };
        let sy = if y >= 0.0 { 1.0 } else { -1.0 };
        (x, y) = ((1.0 - y.abs()) * sx, (1.0 - x.abs()) * sy);
    }
    Vec3::new(x, y, z).normalize()
}

pub fn power_heuristic(a: f32, b: f32) -> f32 {
    if a >= b {
        if a == 0.0 {
            return 0.0;
        }
        let r = b / a;
        return 1.0 / (1.0 + r * r);
    }
    let r = a / b;
    r * r / (1.0 + r * r)
}

#[cfg(test)]
mod tests {
    use super::round_even;

    /// Equal to `round_ties_even` (as values: -0.5 gives +0.0, not -0.0)
    /// on every half integer oct_encode can make and on a spread of other
    /// values below 2²² (every 97th bit pattern).
    #[test]
    fn round_even_is_round_ties_even() {
        for k in -65_534i32..=65_534 {
            let x = k as f32 * 0.5;
            assert_eq!(round_even(x), x.round_ties_even(), "{x}");
        }
        for bits in (0..(22 + 127u32) << 23).step_by(97) {
            for x in [f32::from_bits(bits), -f32::from_bits(bits)] {
                assert_eq!(round_even(x), x.round_ties_even(), "{x}");
            }
        }
    }
}
