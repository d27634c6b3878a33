//! The Henyey–Greenstein phase function of scattering media, with its exact
//! sampler. `d` is the direction the light travels before scattering, `wi`
//! the one after; g > 0 scatters forward. Twin of `shaders/bsdf/phase.wgsl`.

use glam::Vec3;
use std::f32::consts::PI;

use crate::sampling::onb;

/// Below this |g| the phase function is sampled as isotropic.
const G_ISOTROPIC: f32 = 1e-3;

/// p(cos θ) = (1 − g²) / (4π (1 + g² − 2g cos θ)^{3/2}), cos θ = d · wi;
/// it integrates to 1 over the sphere.
pub fn hg_phase(g: f32, cos: f32) -> f32 {
    let denom = 1.0 + g * g - 2.0 * g * cos;
    (1.0 - g * g) / (4.0 * PI * denom * denom.max(0.0).sqrt())
}

/// A direction from p(· | d) and its pdf (= the phase function: the
/// sample's weight is 1).
pub fn hg_sample(g: f32, d: Vec3, u: f32, v: f32) -> (Vec3, f32) {
    let cos = if g.abs() < G_ISOTROPIC {
        1.0 - 2.0 * u
    } else {
        let s = (1.0 - g * g) / (1.0 - g + 2.0 * g * u);
        ((1.0 + g * g - s * s) / (2.0 * g)).clamp(-1.0, 1.0)
    };
    let sin = (1.0 - cos * cos).max(0.0).sqrt();
    let (sp, cp) = crate::trig::sin_cos(2.0 * PI * v);
    let (t, b) = onb(d);
    let wi = (t * (sin * cp) + b * (sin * sp) + d * cos).normalize();
    (wi, hg_phase(g, cos))
}
