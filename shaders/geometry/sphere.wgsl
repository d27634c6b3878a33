// Ray-sphere intersection with the careful quadratic of Haines et al.
// (Ray Tracing Gems ch. 7). Twin of src/geometry/sphere.rs.
#import shared/types.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl

// A disk's unit normal before FLAG_FLIP_NORMAL.
fn disk_axis(s: Sphere) -> vec3<f32> {
    return oct_decode(s.axis);
}

// The disk's plane at distance t in (0, tmax], within radius of the centre.
fn intersect_disk(s: Sphere, ray: Ray, tmax: f32) -> f32 {
    let n = disk_axis(s);
    let denom = dot(n, ray.dir);
    if (denom == 0.0) {
        return -1.0;
    }
    let c = s.center;
    let t = dot(n, c - ray.origin) / denom;
    if (!(t > 0.0 && t <= tmax)) {
        return -1.0;
    }
    let d = ray.origin + ray.dir * t - c;
    if (dot(d, d) <= s.radius * s.radius) {
        return t;
    }
    return -1.0;
}

// Both distances t0 <= t1 where the line of the ray meets the sphere (any
// sign), and z = 1; z = 0 when it misses. ray.dir must be unit length.
fn sphere_roots(s: Sphere, ray: Ray) -> vec3<f32> {
    let c = s.center;
    let f = ray.origin - c;
    let b = dot(f, ray.dir);
    let l = f - b * ray.dir;
    let r2 = s.radius * s.radius;
    let disc = r2 - dot(l, l);
    if (disc < 0.0) {
        return vec3<f32>(0.0);
    }
    let cc = dot(f, f) - r2;
    let q = -(b + select(-sqrt(disc), sqrt(disc), b >= 0.0));
    let t0 = cc / q;
    if (t0 > q) {
        return vec3<f32>(q, t0, 1.0);
    }
    return vec3<f32>(t0, q, 1.0);
}

// Nearest distance in (0, tmax], or -1 (ties at tmax: see intersect_prim). ray.dir must be unit length.
fn intersect_sphere(s: Sphere, ray: Ray, tmax: f32) -> f32 {
    if ((s.flags & FLAG_DISK) != 0u) {
        return intersect_disk(s, ray, tmax);
    }
    let roots = sphere_roots(s, ray);
    if (roots.z == 0.0) {
        return -1.0;
    }
    let t0 = roots.x;
    let t1 = roots.y;
    if (t0 > 0.0 && t0 <= tmax) {
        return t0;
    }
    if (t1 > 0.0 && t1 <= tmax) {
        return t1;
    }
    return -1.0;
}

struct SphereSurface {
    n: vec3<f32>,
    p: vec3<f32>,
}

// A point on a disk, uniform by area for uniform (u, v), and its normal.
fn disk_point(s: Sphere, u: f32, v: f32) -> SphereSurface {
    let a = disk_axis(s);
    let basis = onb(a);
    let d = cosine_hemisphere(u, v);
    let p = s.center + (basis.t * d.x + basis.b * d.y) * s.radius;
    return SphereSurface(select(a, -a, (s.flags & FLAG_FLIP_NORMAL) != 0u), p);
}

// Unit geometric normal at p (outward unless flipped), and p projected back
// onto the surface.
fn sphere_normal_and_point(s: Sphere, p: vec3<f32>) -> SphereSurface {
    let c = s.center;
    if ((s.flags & FLAG_DISK) != 0u) {
        let a = disk_axis(s);
        let q = p - a * dot(a, p - c);
        return SphereSurface(select(a, -a, (s.flags & FLAG_FLIP_NORMAL) != 0u), q);
    }
    let n = normalize(p - c);
    let q = c + n * s.radius;
    return SphereSurface(select(n, -n, (s.flags & FLAG_FLIP_NORMAL) != 0u), q);
}
