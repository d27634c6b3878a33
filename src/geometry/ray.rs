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

/// Moves `p` off the surface with geometric normal `n` (unit), to the side
/// `n` points to, by a few ulps of `p` (or a tiny constant near the origin).
#[inline]
pub fn offset_ray_origin(p: Vec3, n: Vec3) -> Vec3 {
    let of = [(INT_SCALE * n.x) as i32, (INT_SCALE * n.y) as i32, (INT_SCALE * n.z) as i32];
    let pa = p.to_array();
    let na = n.to_array();
    let mut out = [0.0f32; 3];
    for i in 0..3 {
        let bits = pa[i].to_bits() as i32;
        let moved = f32::from_bits(bits.wrapping_add(if pa[i] < 0.0 { -of[i] } else { of[i] }) as u32);
        out[i] = if pa[i].abs() < ORIGIN { pa[i] + FLOAT_SCALE * na[i] } else { moved };
    }
    Vec3::from(out)
}

/// A ray leaving point `p` (geometric normal `n`) in direction `dir`.
#[inline]
pub fn spawn_ray(p: Vec3, n: Vec3, dir: Vec3) -> Ray {
    let side = if dir.dot(n) >= 0.0 { n } else { -n };
    Ray { origin: offset_ray_origin(p, side), dir }
}
