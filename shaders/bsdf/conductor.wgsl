// A conductor: exact complex-index Fresnel, smooth (delta) or rough
// (anisotropic GGX, visible-normal sampling). albedo = eta, extra = k,
// params = [alpha_u, alpha_v, 0, 0]. Twin of src/bsdf/conductor.rs.
#import shared/types.wgsl
#import bsdf/sample.wgsl
#import bsdf/mirror.wgsl
#import bsdf/frame.wgsl
#import bsdf/fresnel.wgsl
#import bsdf/microfacet.wgsl

fn conductor_is_smooth(m: Material) -> bool {
    return m.params.x < MIN_ALPHA && m.params.y < MIN_ALPHA;
}

fn conductor_eval(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    if (conductor_is_smooth(m)) {
        return vec3<f32>(0.0);
    }
    let fr = shading_frame(m, n, dpdu);
    let lo = frame_to_local(fr, wo);
    let li = frame_to_local(fr, wi);
    if (lo.z <= 0.0 || li.z <= 0.0) {
        return vec3<f32>(0.0);
    }
    let h = normalize(lo + li);
    let ax = max(m.params.x, MIN_ALPHA);
    let ay = max(m.params.y, MIN_ALPHA);
    let g = ggx_g1(lo, h, ax, ay) * ggx_g1(li, h, ax, ay);
    return fresnel_conductor(dot(lo, h), m.albedo.xyz, m.extra.xyz) * (ggx_d(h, ax, ay) * g / (4.0 * lo.z));
}

fn conductor_pdf(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    if (conductor_is_smooth(m)) {
        return 0.0;
    }
    let fr = shading_frame(m, n, dpdu);
    let lo = frame_to_local(fr, wo);
    let li = frame_to_local(fr, wi);
    if (lo.z <= 0.0 || li.z <= 0.0) {
        return 0.0;
    }
    return ggx_reflect_pdf(lo, normalize(lo + li), max(m.params.x, MIN_ALPHA), max(m.params.y, MIN_ALPHA));
}

fn conductor_sample(m: Material, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, u: f32, v: f32) -> BsdfSample {
    let none = BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
    if (conductor_is_smooth(m)) {
        let f = fresnel_conductor(dot(n, wo), m.albedo.xyz, m.extra.xyz);
        return BsdfSample(reflect_about(wo, n), f, 1.0, true);
    }
    let fr = shading_frame(m, n, dpdu);
    let lo = frame_to_local(fr, wo);
    if (lo.z <= 0.0) {
        return none;
    }
    let ax = max(m.params.x, MIN_ALPHA);
    let ay = max(m.params.y, MIN_ALPHA);
    let h = ggx_sample_visible(lo, ax, ay, u, v);
    let li = reflect_about(lo, h);
    if (li.z <= 0.0) {
        return none;
    }
    let pdf = ggx_reflect_pdf(lo, h, ax, ay);
    if (!(pdf > 0.0)) {
        return none;
    }
    let weight = fresnel_conductor(dot(lo, h), m.albedo.xyz, m.extra.xyz) * ggx_g1(li, h, ax, ay);
    return BsdfSample(normalize(frame_to_world(fr, li)), weight, pdf, false);
}
