// Warps from [0,1)^2 to directions and points, and the MIS heuristic.
// Twin of src/sampling.rs.

const PI: f32 = 3.14159265358979323846;
const FRAC_1_PI: f32 = 0.318309886183790671538;

fn cosine_hemisphere(u: f32, v: f32) -> vec3<f32> {
    let r = sqrt(u);
    let phi = 2.0 * PI * v;
    let z = sqrt(max(1.0 - u, 0.0));
    return vec3<f32>(r * cos(phi), r * sin(phi), z);
}

fn uniform_sphere(u: f32, v: f32) -> vec3<f32> {
    let z = 1.0 - 2.0 * u;
    let r = sqrt(max(1.0 - z * z, 0.0));
    let phi = 2.0 * PI * v;
    return vec3<f32>(r * cos(phi), r * sin(phi), z);
}

// Barycentrics (b1, b2): the point is (1 - b1 - b2) p0 + b1 p1 + b2 p2.
fn uniform_triangle(u: f32, v: f32) -> vec2<f32> {
    let su = sqrt(u);
    return vec2<f32>(1.0 - su, v * su);
}

struct Basis {
    t: vec3<f32>,
    b: vec3<f32>,
}

// Orthonormal basis around unit n (Duff et al., JCGT 2017).
fn onb(n: vec3<f32>) -> Basis {
    let s = select(-1.0, 1.0, n.z >= 0.0);
    let a = -1.0 / (s + n.z);
    let b = n.x * n.y * a;
    return Basis(vec3<f32>(1.0 + s * n.x * n.x * a, s * b, -s * n.x), vec3<f32>(b, s + n.y * n.y * a, -n.y));
}

// Power heuristic (beta = 2) weight of a sample with pdf a against pdf b,
// written with the ratio of the smaller to the larger pdf so that huge pdfs
// (grazing area lights) cannot overflow.
// A unit vector in 32 bits (octahedral map), twin of sampling.rs.
fn oct_encode(d: vec3<f32>) -> u32 {
    let l1 = abs(d.x) + abs(d.y) + abs(d.z);
    var p = d.xy / l1;
    if (d.z < 0.0) {
        let s = select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
        p = (vec2<f32>(1.0) - abs(p.yx)) * s;
    }
    return pack2x16snorm(p);
}

fn oct_decode(e: u32) -> vec3<f32> {
    var p = unpack2x16snorm(e);
    let z = 1.0 - abs(p.x) - abs(p.y);
    if (z < 0.0) {
        let s = select(vec2<f32>(-1.0), vec2<f32>(1.0), p >= vec2<f32>(0.0));
        p = (vec2<f32>(1.0) - abs(p.yx)) * s;
    }
    return normalize(vec3<f32>(p, z));
}

fn power_heuristic(a: f32, b: f32) -> f32 {
    if (a >= b) {
        if (a == 0.0) {
            return 0.0;
        }
        let r = b / a;
        return 1.0 / (1.0 + r * r);
    }
    let r = a / b;
    return r * r / (1.0 + r * r);
}
