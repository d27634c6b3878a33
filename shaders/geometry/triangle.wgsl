// Watertight ray-triangle intersection (Woop, Benthin & Wald, JCGT 2013),
// two-sided, edge functions in canonical vertex order so that triangles
// sharing an edge agree on it to the bit. Twin of src/geometry/triangle.rs.
#import shared/types.wgsl
#import geometry/ray.wgsl

struct RayShear {
    kx: u32,
    ky: u32,
    kz: u32,
    s: vec3<f32>,
}

fn ray_shear(dir: vec3<f32>) -> RayShear {
    let a = abs(dir);
    var kz = 2u;
    if (a.x > a.y) {
        if (a.x > a.z) {
            kz = 0u;
        }
    } else if (a.y > a.z) {
        kz = 1u;
    }
    let kx = (kz + 1u) % 3u;
    let ky = (kx + 1u) % 3u;
    return RayShear(kx, ky, kz, vec3<f32>(dir[kx] / dir[kz], dir[ky] / dir[kz], 1.0 / dir[kz]));
}

fn before(p: vec3<f32>, q: vec3<f32>) -> bool {
    return p.x < q.x || (p.x == q.x && (p.y < q.y || (p.y == q.y && p.z < q.z)));
}

fn edge(p: vec2<f32>, q: vec2<f32>, wp: vec3<f32>, wq: vec3<f32>) -> f32 {
    if (before(wp, wq)) {
        return p.x * q.y - p.y * q.x;
    }
    return -(q.x * p.y - q.y * p.x);
}

// (t, u, v) of a hit in (0, tmax] (the traversal decides ties at tmax by
// primitive id); t = -1 when there is none. The hit point
// is (1-u-v) p0 + u p1 + v p2.
fn intersect_triangle(tri: Triangle, ray: Ray, sh: RayShear, tmax: f32) -> vec3<f32> {
    let w0 = tri.p0;
    let w1 = tri.p1;
    let w2 = tri.p2;
    let a = w0 - ray.origin;
    let b = w1 - ray.origin;
    let c = w2 - ray.origin;
    let a2 = vec2<f32>(a[sh.kx] - sh.s.x * a[sh.kz], a[sh.ky] - sh.s.y * a[sh.kz]);
    let b2 = vec2<f32>(b[sh.kx] - sh.s.x * b[sh.kz], b[sh.ky] - sh.s.y * b[sh.kz]);
    let c2 = vec2<f32>(c[sh.kx] - sh.s.x * c[sh.kz], c[sh.ky] - sh.s.y * c[sh.kz]);
    let u = edge(c2, b2, w2, w1);
    let v = edge(a2, c2, w0, w2);
    let w = edge(b2, a2, w1, w0);
    if ((u < 0.0 || v < 0.0 || w < 0.0) && (u > 0.0 || v > 0.0 || w > 0.0)) {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let det = u + v + w;
    if (det == 0.0) {
        return vec3<f32>(-1.0, 0.0, 0.0);
    }
    let t_scaled = u * (sh.s.z * a[sh.kz]) + v * (sh.s.z * b[sh.kz]) + w * (sh.s.z * c[sh.kz]);
    let t = t_scaled / det;
    if (t > 0.0 && t <= tmax) {
        return vec3<f32>(t, v / det, w / det);
    }
    return vec3<f32>(-1.0, 0.0, 0.0);
}

fn triangle_normal(tri: Triangle) -> vec3<f32> {
    let p0 = tri.p0;
    let n = normalize(cross(tri.p1 - p0, tri.p2 - p0));
    return select(n, -n, (tri.flags & FLAG_FLIP_NORMAL) != 0u);
}

fn triangle_point(tri: Triangle, u: f32, v: f32) -> vec3<f32> {
    return tri.p0 * (1.0 - u - v) + tri.p1 * u + tri.p2 * v;
}
