// Perspective pinhole camera. Twin of src/camera.rs.
#import shared/bindings.wgsl
#import geometry/ray.wgsl

// The ray through image position (x, y) in pixels, (0, 0) the top-left corner.
fn camera_ray(x: f32, y: f32) -> Ray {
    let sx = 2.0 * x / f32(frame.width) - 1.0;
    let sy = 1.0 - 2.0 * y / f32(frame.height);
    let dir = frame.cam_forward.xyz + frame.cam_right.xyz * sx + frame.cam_up.xyz * sy;
    return Ray(frame.cam_pos.xyz, normalize(dir));
}
