// A smooth dielectric interface: Fresnel reflection and refraction, total
// internal reflection, one delta lobe chosen with probability F; radiance
// scaled by (eta_i / eta_t)^2 on refraction for camera paths only.
// Twin of src/bsdf/dielectric.rs.
#import shared/types.wgsl
#import bsdf/sample.wgsl
#import bsdf/mirror.wgsl

// (F, cos theta_t); F = 1 and cos theta_t = 0 under total internal reflection.
fn fresnel_dielectric(cos_i: f32, eta_i: f32, eta_t: f32) -> vec2<f32> {
    let eta = eta_i / eta_t;
    let sin2_t = eta * eta * max(1.0 - cos_i * cos_i, 0.0);
    if (sin2_t >= 1.0) {
        return vec2<f32>(1.0, 0.0);
    }
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let r_par = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    let r_perp = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    return vec2<f32>(0.5 * (r_par * r_par + r_perp * r_perp), cos_t);
}

fn dielectric_sample(m: Material, n: vec3<f32>, wo: vec3<f32>, front: bool, radiance: bool, u: f32) -> BsdfSample {
    let ior_in = m.params.x;
    let ior_out = m.params.y;
    let eta_i = select(ior_in, ior_out, front);
    let eta_t = select(ior_out, ior_in, front);
    return dielectric_sample_eta(n, wo, eta_i, eta_t, radiance, u);
}

// The same interface between indices eta_i (wo's side) and eta_t, as the
// medium stack gives them (integrator/medium.wgsl: crossing).
fn dielectric_sample_eta(n: vec3<f32>, wo: vec3<f32>, eta_i: f32, eta_t: f32, radiance: bool, u: f32) -> BsdfSample {
    let cos_o = clamp(dot(n, wo), 0.0, 1.0);
    let fc = fresnel_dielectric(cos_o, eta_i, eta_t);
    let f = fc.x;
    if (u < f) {
        return BsdfSample(reflect_about(wo, n), vec3<f32>(1.0), f, true);
    }
    let eta = eta_i / eta_t;
    let wi = normalize(n * (eta * cos_o - fc.y) - wo * eta);
    let scale = select(1.0, eta * eta, radiance);
    return BsdfSample(wi, vec3<f32>(scale), 1.0 - f, true);
}
