// Fresnel equations shared by the BSDFs: exact conductor reflectance for a
// complex index eta + i k, the polarised dielectric reflectances, Schlick.
// Twin of src/bsdf/fresnel.rs.

fn fresnel_conductor(cos_i: f32, eta: vec3<f32>, k: vec3<f32>) -> vec3<f32> {
    let c = clamp(cos_i, 0.0, 1.0);
    let c2 = c * c;
    let s2 = 1.0 - c2;
    let eta2 = eta * eta;
    let k2 = k * k;
    let t0 = eta2 - k2 - vec3<f32>(s2);
    let a2b2 = sqrt(max(t0 * t0 + 4.0 * eta2 * k2, vec3<f32>(0.0)));
    let t1 = a2b2 + vec3<f32>(c2);
    let a = sqrt(max(0.5 * (a2b2 + t0), vec3<f32>(0.0)));
    let t2 = 2.0 * c * a;
    let rs = (t1 - t2) / max(t1 + t2, vec3<f32>(1e-30));
    let t3 = c2 * a2b2 + vec3<f32>(s2 * s2);
    let t4 = t2 * s2;
    let rp = rs * (t3 - t4) / max(t3 + t4, vec3<f32>(1e-30));
    return clamp(0.5 * (rp + rs), vec3<f32>(0.0), vec3<f32>(1.0));
}

// (r_s^2, r_p^2, cos theta_t); (1, 1, 0) under total internal reflection.
fn fresnel_polarized(cos_in: f32, eta_i: f32, eta_t: f32) -> vec3<f32> {
    let cos_i = clamp(cos_in, 0.0, 1.0);
    let eta = eta_i / eta_t;
    let sin2_t = eta * eta * max(1.0 - cos_i * cos_i, 0.0);
    if (sin2_t >= 1.0) {
        return vec3<f32>(1.0, 1.0, 0.0);
    }
    let cos_t = sqrt(max(1.0 - sin2_t, 0.0));
    let rs = (eta_i * cos_i - eta_t * cos_t) / (eta_i * cos_i + eta_t * cos_t);
    let rp = (eta_t * cos_i - eta_i * cos_t) / (eta_t * cos_i + eta_i * cos_t);
    return vec3<f32>(rs * rs, rp * rp, cos_t);
}

fn fresnel_schlick(cos_i: f32, r0: vec3<f32>) -> vec3<f32> {
    let m = pow(1.0 - clamp(cos_i, 0.0, 1.0), 5.0);
    return r0 + (vec3<f32>(1.0) - r0) * m;
}
