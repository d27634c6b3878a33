// The result of sampling a BSDF (see bsdf/bsdf.wgsl for the conventions).

struct BsdfSample {
    wi: vec3<f32>,
    weight: vec3<f32>,
    pdf: f32,
    // The sampled lobe is a Dirac delta (no light sampling, no MIS).
    delta: bool,
}
