// Rays and robust spawning (Waechter & Binder, Ray Tracing Gems ch. 6).
// Twin of src/geometry/ray.rs.

struct Ray {
    origin: vec3<f32>,
    dir: vec3<f32>,
}

fn offset_ray_origin(p: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    let of_i = vec3<i32>(256.0 * n);
    let moved = bitcast<vec3<f32>>(bitcast<vec3<i32>>(p) + select(of_i, -of_i, p < vec3<f32>(0.0)));
    return select(moved, p + (1.0 / 65536.0) * n, abs(p) < vec3<f32>(1.0 / 32.0));
}

fn spawn_ray(p: vec3<f32>, n: vec3<f32>, dir: vec3<f32>) -> Ray {
    let side = select(-n, n, dot(dir, n) >= 0.0);
    return Ray(offset_ray_origin(p, side), dir);
}
