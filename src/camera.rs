//! Perspective pinhole camera. Twin of `shaders/camera.wgsl`.

use glam::{Vec3, Vec4Swizzles};

use crate::geometry::Ray;
use crate::layout::Frame;

/// The ray through image position (x, y) in pixels; (0, 0) is the top-left
/// corner of the image, x grows to the right, y downwards.
pub fn camera_ray(f: &Frame, x: f32, y: f32) -> Ray {
    let sx = 2.0 * x / f.width as f32 - 1.0;
    let sy = 1.0 - 2.0 * y / f.height as f32;
    let v = |a: [f32; 4]| glam::Vec4::from(a).xyz();
    let dir: Vec3 = v(f.cam_forward) + v(f.cam_right) * sx + v(f.cam_up) * sy;
    Ray { origin: v(f.cam_pos), dir: dir.normalize() }
}
