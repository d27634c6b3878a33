// Lambertian reflection, two-sided (n is turned towards wo by the caller).
// Twin of src/bsdf/diffuse.rs.
#import shared/types.wgsl
#import shared/sampling.wgsl
#import bsdf/sample.wgsl

fn diffuse_eval(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let c = dot(n, wi);
    if (c <= 0.0) {
        return vec3<f32>(0.0);
    }
    return m.albedo.xyz * (FRAC_1_PI * c);
}

fn diffuse_pdf(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    return max(dot(n, wi), 0.0) * FRAC_1_PI;
}

fn diffuse_sample(m: Material, n: vec3<f32>, wo: vec3<f32>, u: f32, v: f32) -> BsdfSample {
    let l = cosine_hemisphere(u, v);
    let basis = onb(n);
    let wi = normalize(basis.t * l.x + basis.b * l.y + n * l.z);
    let pdf = l.z * FRAC_1_PI;
    if (pdf <= 0.0) {
        return BsdfSample(wi, vec3<f32>(0.0), 0.0, false);
    }
    return BsdfSample(wi, m.albedo.xyz, pdf, false);
}
