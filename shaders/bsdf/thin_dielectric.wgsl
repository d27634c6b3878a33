// A thin dielectric pane: per polarisation r (one interface) and
// t = tau^(1 / cos theta_t), R = r + (1-r)^2 r t^2 / (1 - r^2 t^2),
// T = (1-r)^2 t / (1 - r^2 t^2), averaged over s and p; transmission straight
// through, two delta lobes. albedo = tau, params = [ior, 0, 0, 0].
// Twin of src/bsdf/thin_dielectric.rs.
#import shared/types.wgsl
#import bsdf/sample.wgsl
#import bsdf/mirror.wgsl
#import bsdf/fresnel.wgsl

struct PaneRT {
    r: vec3<f32>,
    t: vec3<f32>,
}

fn pane_series(r: f32, t: vec3<f32>) -> PaneRT {
    if (r >= 1.0) {
        return PaneRT(vec3<f32>(1.0), vec3<f32>(0.0));
    }
    let denom = vec3<f32>(1.0) - r * r * t * t;
    let one_r2 = (1.0 - r) * (1.0 - r);
    return PaneRT(vec3<f32>(r) + one_r2 * r * t * t / denom, one_r2 * t / denom);
}

fn thin_dielectric_rt(m: Material, cos_o: f32) -> PaneRT {
    let f = fresnel_polarized(cos_o, 1.0, m.params.x);
    if (f.z <= 0.0) {
        return PaneRT(vec3<f32>(1.0), vec3<f32>(0.0));
    }
    // max(): pow(0, e) is not defined to be 0 in WGSL.
    let t = pow(max(m.albedo.xyz, vec3<f32>(1e-30)), vec3<f32>(1.0 / f.z));
    let s = pane_series(f.x, t);
    let p = pane_series(f.y, t);
    return PaneRT(0.5 * (s.r + p.r), 0.5 * (s.t + p.t));
}

fn thin_dielectric_sample(m: Material, n: vec3<f32>, wo: vec3<f32>, u: f32) -> BsdfSample {
    let rt = thin_dielectric_rt(m, clamp(dot(n, wo), 0.0, 1.0));
    let mr = (rt.r.x + rt.r.y + rt.r.z) / 3.0;
    let mt = (rt.t.x + rt.t.y + rt.t.z) / 3.0;
    if (!(mr + mt > 0.0)) {
        return BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
    }
    let p_r = mr / (mr + mt);
    if (u < p_r) {
        return BsdfSample(reflect_about(wo, n), rt.r / p_r, p_r, true);
    }
    return BsdfSample(-wo, rt.t / (1.0 - p_r), 1.0 - p_r, true);
}
