// Anisotropic GGX in the local frame (z = normal): D, Smith Lambda and G1
// (separable masking G1(wo) G1(wi)), visible-normal sampling (Heitz 2018).
// Twin of src/bsdf/microfacet.rs.
#import shared/sampling.wgsl

const MIN_ALPHA: f32 = 1e-4;

fn ggx_d(h: vec3<f32>, ax: f32, ay: f32) -> f32 {
    if (h.z <= 0.0) {
        return 0.0;
    }
    let e = (h.x / ax) * (h.x / ax) + (h.y / ay) * (h.y / ay) + h.z * h.z;
    return 1.0 / (PI * ax * ay * e * e);
}

fn ggx_lambda(w: vec3<f32>, ax: f32, ay: f32) -> f32 {
    let z2 = w.z * w.z;
    if (z2 <= 0.0) {
        return 1e30;
    }
    let a2 = ax * ax * w.x * w.x + ay * ay * w.y * w.y;
    return 0.5 * (-1.0 + sqrt(1.0 + a2 / z2));
}

fn ggx_g1(w: vec3<f32>, h: vec3<f32>, ax: f32, ay: f32) -> f32 {
    if (dot(w, h) * w.z <= 0.0) {
        return 0.0;
    }
    return 1.0 / (1.0 + ggx_lambda(w, ax, ay));
}

fn ggx_sample_visible(wo: vec3<f32>, ax: f32, ay: f32, u: f32, v: f32) -> vec3<f32> {
    let vh = normalize(vec3<f32>(ax * wo.x, ay * wo.y, wo.z));
    let len2 = vh.x * vh.x + vh.y * vh.y;
    var t1 = vec3<f32>(1.0, 0.0, 0.0);
    if (len2 > 0.0) {
        t1 = vec3<f32>(-vh.y, vh.x, 0.0) / sqrt(len2);
    }
    let t2 = cross(vh, t1);
    let r = sqrt(u);
    let phi = 2.0 * PI * v;
    let p1 = r * cos(phi);
    let s = 0.5 * (1.0 + vh.z);
    let p2 = (1.0 - s) * sqrt(max(1.0 - p1 * p1, 0.0)) + s * (r * sin(phi));
    let nh = t1 * p1 + t2 * p2 + vh * sqrt(max(1.0 - p1 * p1 - p2 * p2, 0.0));
    return normalize(vec3<f32>(ax * nh.x, ay * nh.y, max(nh.z, 1e-6)));
}

fn ggx_reflect_pdf(wo: vec3<f32>, h: vec3<f32>, ax: f32, ay: f32) -> f32 {
    if (wo.z <= 0.0) {
        return 0.0;
    }
    return ggx_g1(wo, h, ax, ay) * ggx_d(h, ax, ay) / (4.0 * wo.z);
}
