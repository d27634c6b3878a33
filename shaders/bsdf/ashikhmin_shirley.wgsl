// The Ashikhmin-Shirley anisotropic Phong BRDF with its sampler's true pdf.
// albedo = Rd, extra = Rs, params = [nu, nv, 0, 0].
// Twin of src/bsdf/ashikhmin_shirley.rs.
#import shared/types.wgsl
#import shared/sampling.wgsl
#import bsdf/sample.wgsl
#import bsdf/mirror.wgsl
#import bsdf/frame.wgsl
#import bsdf/fresnel.wgsl

fn as_exponent(m: Material, h: vec3<f32>) -> f32 {
    let s2 = max(1.0 - h.z * h.z, 0.0);
    if (s2 <= 0.0) {
        return 0.5 * (m.params.x + m.params.y);
    }
    return (m.params.x * h.x * h.x + m.params.y * h.y * h.y) / s2;
}

fn as_half_pdf(m: Material, h: vec3<f32>) -> f32 {
    if (h.z <= 0.0) {
        return 0.0;
    }
    return sqrt((m.params.x + 1.0) * (m.params.y + 1.0)) / (2.0 * PI) * pow(h.z, as_exponent(m, h));
}

fn as_p_specular(m: Material) -> f32 {
    let s = dot(m.extra.xyz, vec3<f32>(1.0)) / 3.0;
    let d = dot(m.albedo.xyz, vec3<f32>(1.0)) / 3.0 * (1.0 - s);
    return select(0.5, s / (s + d), s + d > 0.0);
}

fn as_p5(c: f32) -> f32 {
    return 1.0 - pow(1.0 - 0.5 * c, 5.0);
}

fn as_eval_local(m: Material, lo: vec3<f32>, li: vec3<f32>) -> vec3<f32> {
    if (lo.z <= 0.0 || li.z <= 0.0) {
        return vec3<f32>(0.0);
    }
    let h = normalize(lo + li);
    let hk = max(dot(h, lo), 1e-8);
    let spec = sqrt((m.params.x + 1.0) * (m.params.y + 1.0)) / (8.0 * PI) * pow(max(h.z, 0.0), as_exponent(m, h)) / (hk * max(lo.z, li.z));
    let f = fresnel_schlick(hk, m.extra.xyz);
    let diff = m.albedo.xyz * (vec3<f32>(1.0) - m.extra.xyz) * (28.0 / (23.0 * PI) * as_p5(lo.z) * as_p5(li.z));
    return (f * spec + diff) * li.z;
}

fn as_pdf_local(m: Material, lo: vec3<f32>, li: vec3<f32>) -> f32 {
    if (lo.z <= 0.0 || li.z <= 0.0) {
        return 0.0;
    }
    let h = normalize(lo + li);
    let ps = as_p_specular(m);
    return ps * as_half_pdf(m, h) / (4.0 * max(dot(h, lo), 1e-8)) + (1.0 - ps) * li.z * FRAC_1_PI;
}

fn ashikhmin_shirley_eval(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let fr = shading_frame(m, n, dpdu);
    return as_eval_local(m, frame_to_local(fr, wo), frame_to_local(fr, wi));
}

fn ashikhmin_shirley_pdf(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let fr = shading_frame(m, n, dpdu);
    return as_pdf_local(m, frame_to_local(fr, wo), frame_to_local(fr, wi));
}

fn as_sample_half(m: Material, u: f32, v: f32) -> vec3<f32> {
    let nu = m.params.x;
    let nv = m.params.y;
    let q = min(floor(u * 4.0), 3.0);
    let uq = u * 4.0 - q;
    let base = atan(sqrt((nu + 1.0) / (nv + 1.0)) * tan(0.5 * PI * uq));
    var phi = base;
    if (q == 1.0) {
        phi = PI - base;
    } else if (q == 2.0) {
        phi = PI + base;
    } else if (q == 3.0) {
        phi = 2.0 * PI - base;
    }
    let sp = sin(phi);
    let cp = cos(phi);
    let e = nu * cp * cp + nv * sp * sp;
    let cos_t = pow(max(1.0 - v, 0.0), 1.0 / (e + 1.0));
    let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
    return vec3<f32>(sin_t * cp, sin_t * sp, cos_t);
}

fn ashikhmin_shirley_sample(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, u: f32, v: f32) -> BsdfSample {
    let none = BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
    let fr = shading_frame(m, n, dpdu);
    let lo = frame_to_local(fr, wo);
    if (lo.z <= 0.0) {
        return none;
    }
    let ps = as_p_specular(m);
    var li: vec3<f32>;
    if (u < ps) {
        li = reflect_about(lo, as_sample_half(m, min(u / ps, 0.99999994), v));
    } else {
        li = cosine_hemisphere(clamp((u - ps) / (1.0 - ps), 0.0, 1.0), v);
    }
    let pdf = as_pdf_local(m, lo, li);
    if (!(pdf > 0.0)) {
        return none;
    }
    return BsdfSample(normalize(frame_to_world(fr, li)), as_eval_local(m, lo, li) / pdf, pdf, false);
}
