// The result of sampling a BSDF (see bsdf/bsdf.wgsl for the conventions).

struct BsdfSample {
    wi: vec3<f32>,
    weight: vec3<f32>,
    pdf: f32,
}
