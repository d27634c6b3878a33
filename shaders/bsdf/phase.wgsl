// The Henyey-Greenstein phase function and its exact sampler; d is the
// direction of travel before scattering. Twin of src/bsdf/phase.rs.
#import shared/sampling.wgsl

const G_ISOTROPIC: f32 = 1e-3;

fn hg_phase(g: f32, c: f32) -> f32 {
    let denom = 1.0 + g * g - 2.0 * g * c;
    return (1.0 - g * g) / (4.0 * PI * denom * sqrt(max(denom, 0.0)));
}

// (wi, pdf) in a vec4.
fn hg_sample(g: f32, d: vec3<f32>, u: f32, v: f32) -> vec4<f32> {
    var c = 1.0 - 2.0 * u;
    if (abs(g) >= G_ISOTROPIC) {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
        c = clamp((1.0 + g * g - s * s) / (2.0 * g), -1.0, 1.0);
    }
    let sn = sqrt(max(1.0 - c * c, 0.0));
    let phi = 2.0 * PI * v;
    let f = onb(d);
    let wi = normalize(f.t * (sn * cos(phi)) + f.b * (sn * sin(phi)) + d * c);
    return vec4<f32>(wi, hg_phase(g, c));
}
