// Plastic: a dielectric coat (smooth: delta lobe; rough: GGX) over a
// Lambertian base, f_d = T_i T_o rho / (pi eta^2 (1 - rho F_dr)), T = 1 - F
// (smooth) or the host's table of the rough coat's transmittance.
// albedo = rho, params = [ior, alpha, F_dr inside, 0], extra/tangent = T table.
// Twin of src/bsdf/plastic.rs.
#import shared/types.wgsl
#import shared/sampling.wgsl
#import bsdf/sample.wgsl
#import bsdf/mirror.wgsl
#import bsdf/dielectric.wgsl
#import bsdf/microfacet.wgsl

fn plastic_is_rough(m: Material) -> bool {
    return m.params.y >= MIN_ALPHA;
}

fn plastic_p_specular(m: Material, cos_o: f32) -> f32 {
    let f = fresnel_dielectric(cos_o, 1.0, m.params.x).x;
    let d = (m.albedo.x + m.albedo.y + m.albedo.z) / 3.0;
    let total = f + (1.0 - f) * d;
    return select(1.0, f / total, total > 0.0);
}

// The coat's transmittance at cos theta: 1 - F when smooth; when rough, the
// host's table at sqrt(cos) = k/7 in extra and tangent, interpolated.
fn plastic_transmittance(m: Material, cos: f32) -> f32 {
    if (!plastic_is_rough(m)) {
        return 1.0 - fresnel_dielectric(cos, 1.0, m.params.x).x;
    }
    let t = array<f32, 8>(m.extra.x, m.extra.y, m.extra.z, m.extra.w, m.tangent.x, m.tangent.y, m.tangent.z, m.tangent.w);
    let x = sqrt(clamp(cos, 0.0, 1.0)) * 7.0;
    let k = min(u32(floor(x)), 6u);
    let f = x - f32(k);
    return t[k] * (1.0 - f) + t[k + 1u] * f;
}

fn plastic_diffuse(m: Material, cos_o: f32, cos_i: f32) -> vec3<f32> {
    let ior = m.params.x;
    let to = plastic_transmittance(m, cos_o);
    let ti = plastic_transmittance(m, cos_i);
    let r = m.albedo.xyz;
    let denom = vec3<f32>(1.0) - r * m.params.z;
    return r / denom * (ti * to / (ior * ior) * FRAC_1_PI * cos_i);
}

fn plastic_specular(m: Material, lo: vec3<f32>, li: vec3<f32>) -> f32 {
    let a = m.params.y;
    let h = normalize(lo + li);
    let f = fresnel_dielectric(clamp(dot(lo, h), 0.0, 1.0), 1.0, m.params.x).x;
    return f * ggx_d(h, a, a) * ggx_g1(lo, h, a, a) * ggx_g1(li, h, a, a) / (4.0 * lo.z);
}

fn plastic_local(n: vec3<f32>, w: vec3<f32>) -> vec3<f32> {
    let basis = onb(n);
    return vec3<f32>(dot(w, basis.t), dot(w, basis.b), dot(w, n));
}

fn plastic_eval(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> vec3<f32> {
    let co = dot(n, wo);
    let ci = dot(n, wi);
    if (co <= 0.0 || ci <= 0.0) {
        return vec3<f32>(0.0);
    }
    var f = plastic_diffuse(m, co, ci);
    if (plastic_is_rough(m)) {
        f += vec3<f32>(plastic_specular(m, plastic_local(n, wo), plastic_local(n, wi)));
    }
    return f;
}

fn plastic_pdf(m: Material, n: vec3<f32>, wo: vec3<f32>, wi: vec3<f32>) -> f32 {
    let co = dot(n, wo);
    let ci = dot(n, wi);
    if (co <= 0.0 || ci <= 0.0) {
        return 0.0;
    }
    let ps = plastic_p_specular(m, co);
    var pdf = (1.0 - ps) * ci * FRAC_1_PI;
    if (plastic_is_rough(m)) {
        let lo = plastic_local(n, wo);
        let li = plastic_local(n, wi);
        let a = m.params.y;
        pdf += ps * ggx_reflect_pdf(lo, normalize(lo + li), a, a);
    }
    return pdf;
}

fn plastic_sample(m: Material, n: vec3<f32>, wo: vec3<f32>, u: f32, v: f32) -> BsdfSample {
    let none = BsdfSample(vec3<f32>(0.0), vec3<f32>(0.0), 0.0, false);
    let co = dot(n, wo);
    if (co <= 0.0) {
        return none;
    }
    let ps = plastic_p_specular(m, co);
    let basis = onb(n);
    var wi: vec3<f32>;
    if (u < ps) {
        let us = min(u / ps, 1.0);
        if (!plastic_is_rough(m)) {
            let f = fresnel_dielectric(co, 1.0, m.params.x).x;
            return BsdfSample(reflect_about(wo, n), vec3<f32>(f / ps), ps, true);
        }
        let a = m.params.y;
        let h = ggx_sample_visible(plastic_local(n, wo), a, a, us, v);
        let li = reflect_about(plastic_local(n, wo), h);
        wi = normalize(basis.t * li.x + basis.b * li.y + n * li.z);
    } else {
        let ud = clamp((u - ps) / (1.0 - ps), 0.0, 1.0);
        let l = cosine_hemisphere(ud, v);
        wi = normalize(basis.t * l.x + basis.b * l.y + n * l.z);
    }
    let pdf = plastic_pdf(m, n, wo, wi);
    if (!(pdf > 0.0)) {
        return none;
    }
    return BsdfSample(wi, plastic_eval(m, n, wo, wi) / pdf, pdf, false);
}
