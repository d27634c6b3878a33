// Rays and robust spawning (Waechter & Binder, Ray Tracing Gems ch. 6).
// Twin of src/geometry/ray.rs.

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

// `scale`: the scene's ray_offset_scale (frame.cam_pos.w), a power of two.
fn offset_ray_origin(p: vec3<f32>, n: vec3<f32>, scale: f32) -> vec3<f32> {
    let of_i = vec3<i32>(256.0 * n);
    let moved = bitcast<vec3<f32>>(bitcast<vec3<i32>>(p) + select(of_i, -of_i, p < vec3<f32>(0.0)));
    return select(moved, p + ((1.0 / 65536.0) * scale) * n, abs(p) < vec3<f32>((1.0 / 32.0) * scale));
}

// Twin of shadow_tmax in src/geometry/ray.rs: short of the target by
// eps relative and by the origin's offset.
fn shadow_tmax(p: vec3<f32>, origin: vec3<f32>, dist: f32, eps: f32) -> f32 {
    return dist * (1.0 - eps) - length(origin - p);
}

fn spawn_ray(p: vec3<f32>, n: vec3<f32>, dir: vec3<f32>, scale: f32) -> Ray {
    let side = select(-n, n, dot(dir, n) >= 0.0);
    return Ray(offset_ray_origin(p, side, scale), dir);
}
