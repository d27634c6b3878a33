// A perfect mirror: one delta lobe, wi = reflect(wo), weight = reflectance.
// Twin of src/bsdf/mirror.rs.
#import shared/types.wgsl
#import bsdf/sample.wgsl

fn reflect_about(wo: vec3<f32>, n: vec3<f32>) -> vec3<f32> {
    return n * (2.0 * dot(n, wo)) - wo;
}

fn mirror_sample(m: Material, n: vec3<f32>, wo: vec3<f32>) -> BsdfSample {
    return BsdfSample(reflect_about(wo, n), m.albedo.xyz, 1.0, true);
}
