//! Rays and robust spawning of secondary rays (Wächter & Binder, "A Fast and
//! Robust Method for Avoiding Self-Intersection", Ray Tracing Gems, ch. 6).
//! Twin of `shaders/geometry/ray.wgsl`.

use glam::Vec3;

#[derive(Clone, Copy, Debug)]
pub struct Ray {
    pub origin: Vec3,
    /// Unit direction.
    pub dir: Vec3,
}

const ORIGIN: f32 = 1.0 / 32.0;
const FLOAT_SCALE: f32 = 1.0 / 65536.0;
const INT_SCALE: f32 = 256.0;

/// The scale of the near-origin rule of [`offset_ray_origin`] for a scene
/// whose geometry has coordinates up to `max_abs` in magnitude: the power
/// of two at or above it, at most 1 (`Frame::cam_pos.w`). Wächter and
/// Binder's constants (a fixed 2^-16 offset within |x| < 1/32) suit scenes
/// of unit size and larger, where it is 1 and changes nothing; a scene of
/// size 1e-4 needs them scaled with it, or the fixed offset is 15 % of the
/// scene. A power of two keeps the scaled constants exact.
pub fn ray_offset_scale(max_abs: f32) -> f32 {
    if max_abs.is_nan() || max_abs <= 0.0 || !max_abs.is_finite() || max_abs >= 0.5 {
        return 1.0;
    }
    // The smallest power of two >= max_abs, not below 2^-100.
    let e = max_abs.log2().ceil().max(-100.0) as i32;
    let s = 2f32.powi(e);
    if s < max_abs { s * 2.0 } else { s }
}

/// Moves `p` off the surface with geometric normal `n` (unit), to the side
/// `n` points to, by a few ulps of `p` (or, within `scale`/32 of the
/// origin, by the constant `scale`·2^-16; `scale` from [`ray_offset_scale`]).
#[inline]
pub fn offset_ray_origin(p: Vec3, n: Vec3, scale: f32) -> Vec3 {
    let of = [(INT_SCALE * n.x) as i32, (INT_SCALE * n.y) as i32, (INT_SCALE * n.z) as i32];
    let pa = p.to_array();
    let na = n.to_array();
    let mut out = [0.0f32; 3];
    for i in 0..3 {
        let bits = pa[i].to_bits() as i32;
        let moved = f32::from_bits(bits.wrapping_add(if pa[i] < 0.0 { -of[i] } else { of[i] }) as u32);
        out[i] = if pa[i].abs() < ORIGIN * scale { pa[i] + (FLOAT_SCALE * scale) * na[i] } else { moved };
    }
    Vec3::from(out)
}

/// The end of a shadow ray that [`spawn_ray`] started at `origin`, off the
/// surface point `p`, towards a point `dist` from `p`: short of that point
/// by `eps` relative to `dist` (the rounding of both ends) and by the
/// offset |origin − p| itself. Near the world origin the offset is a fixed
/// 2^-16, which in a small scene is more than the relative margin: without
/// it, shadow rays in a Cornell box scaled by 1e-2 hit their own light.
#[inline]
pub fn shadow_tmax(p: Vec3, origin: Vec3, dist: f32, eps: f32) -> f32 {
    dist * (1.0 - eps) - (origin - p).length()
}

/// A ray leaving point `p` (geometric normal `n`) in direction `dir`;
/// `scale` is the scene's [`ray_offset_scale`] (`Frame::cam_pos[3]`).
#[inline]
pub fn spawn_ray(p: Vec3, n: Vec3, dir: Vec3, scale: f32) -> Ray {
    let side = if dir.dot(n) >= 0.0 { n } else { -n };
    Ray { origin: offset_ray_origin(p, side, scale), dir }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_offset_scale_is_one_from_half_a_unit_up_and_the_power_of_two_above_below() {
        for (m, s) in [(1e9, 1.0), (1.0, 1.0), (0.5, 1.0), (0.3, 0.5), (0.25, 0.25), (0.01, 1.0 / 64.0), (1e-4, 1.0 / 8192.0), (0.0, 1.0), (f32::NAN, 1.0)] {
            assert_eq!(ray_offset_scale(m), s, "max_abs {m}");
        }
        assert!(ray_offset_scale(1e-38) >= 1e-38 && ray_offset_scale(1e-38) > 0.0);
    }
}
