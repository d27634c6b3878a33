//! A perfect mirror: one delta lobe, wi = reflect(wo), weight = reflectance.
//! TOML: `type = "mirror"`, `reflectance = [r, g, b]` (default 1). Twin of
//! `shaders/bsdf/mirror.wgsl`. Delta lobes are never evaluated (eval and pdf
//! are 0): light sampling skips them and the sample carries `delta = true`.

use glam::Vec3;

use super::BsdfSample;
use crate::layout::Material;

/// Mirror direction of `wo` about unit `n`.
#[inline]
pub fn reflect(wo: Vec3, n: Vec3) -> Vec3 {
    n * (2.0 * n.dot(wo)) - wo
}

pub fn mirror_sample(m: &Material, n: Vec3, wo: Vec3) -> BsdfSample {
    BsdfSample { wi: reflect(wo, n), weight: Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2]), pdf: 1.0, delta: true }
}
