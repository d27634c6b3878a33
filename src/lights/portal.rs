//! Portals (`[[portals]]`): rectangles through which the sky enters a
//! scene, such as a window. Twin of `shaders/lights/portal.wgsl`.
//!
//! **Next-event estimation** samples the sky from a point `x` with a
//! one-sample mixture of two strategies, half the samples each:
//! the sky's own (the environment map's distribution, or uniform
//! directions for a constant sky, density p_sky) and a uniform point on
//! the portals by area, density q(ω) = Σ t²/(A |cos θ|) over the portals
//! the ray from `x` leaves the scene through (t: the distance to the
//! portal, θ: the angle to its normal, A: all the portals' area). A portal
//! sample that does not leave through its portal from the inside is
//! rejected (it adds nothing), so q is the density of the samples kept.
//! The pdf is ½ p_sky + ½ q, for the sample and for MIS with BSDF sampling
//! alike. Since p_sky covers every direction the sky lights, the estimate
//! stays unbiased even where the portals do not cover every opening: a
//! portal changes the noise, never the mean.
//!
//! **Photons** from the sky start on the portals instead of the disk
//! about the scene: a point uniformly by area, a direction into the scene
//! from the same kind of mixture: half by the sky's distribution (ω
//! arrives from −d), half cosine-weighted about the portal's normal, pdf
//! p(d) = ½ p_sky(−d) + ½ max(cos θ, 0)/π; directions out of the scene are
//! rejected. Flux L(−d) cos θ A / p(d), per photon and selection
//! probability, and zero where the sky is hidden behind the portal (a ray
//! from the point towards −d hits something). This counts exactly the
//! light that comes in through the portals: it is unbiased when they
//! cover every opening, as `[[portals]]` promises (docs/scene-format.md).
//! (The photon side lives with the other emitters:
//! `integrator::photon::emit::emit_through_portals`.)

use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

use super::LightSample;
use crate::layout::{tags, Light, Portal};
use crate::sampling::uniform_sphere;
use crate::scene_data::SceneData;

/// Most portals in one scene (a linear scan picks one).
pub const MAX_PORTALS: usize = 16;

/// The largest f32 below 1.
const ONE_MINUS_EPSILON: f32 = 1.0 - f32::EPSILON / 2.0;

/// A portal by area with `u`, and `u` stretched back onto [0, 1).
pub fn pick_portal(portals: &[Portal], u: f32) -> (&Portal, f32) {
    let mut lo = 0.0;
    for (i, p) in portals.iter().enumerate() {
        if u < p.cdf || i + 1 == portals.len() {
            let w = p.cdf - lo;
            let s = if w > 0.0 { ((u - lo) / w).clamp(0.0, ONE_MINUS_EPSILON) } else { 0.0 };
            return (p, s);
        }
        lo = p.cdf;
    }
    unreachable!("pick_portal needs a portal")
}

/// The point (a, b) of portal `p`.
pub fn portal_point(p: &Portal, a: f32, b: f32) -> Vec3 {
    Vec3::from(p.corner) + Vec3::from(p.edge1) * a + Vec3::from(p.edge2) * b
}

/// Distance along unit `dir` from `x` to where the ray leaves the scene
/// through portal `p` (from its inner side outwards), or −1.
pub fn exit_distance(p: &Portal, x: Vec3, dir: Vec3) -> f32 {
    let n = Vec3::from(p.normal);
    let cos = dir.dot(n);
    let c = Vec3::from(p.corner);
    let h = (x - c).dot(n);
    if !(cos < 0.0 && h > 0.0) {
        return -1.0;
    }
    let t = -h / cos;
    let q = x + dir * t - c;
    let (e1, e2) = (Vec3::from(p.edge1), Vec3::from(p.edge2));
    let a = q.dot(e1) / e1.length_squared();
    let b = q.dot(e2) / e2.length_squared();
    if (0.0..=1.0).contains(&a) && (0.0..=1.0).contains(&b) {
        t
    } else {
        -1.0
    }
}

/// q(dir): the solid-angle density of portal sampling from `x`.
pub fn portal_pdf(portals: &[Portal], x: Vec3, dir: Vec3) -> f32 {
    let mut pdf = 0.0;
    for p in portals {
        let t = exit_distance(p, x, dir);
        if t > 0.0 {
            pdf += t * t / (p.total_area * -dir.dot(Vec3::from(p.normal)));
        }
    }
    pdf
}

/// The sky's own direction density (no selection probability).
pub fn sky_dir_pdf(scene: &SceneData, light: &Light, dir: Vec3) -> f32 {
    if light.prim != tags::NONE {
        return super::envmap::env_pdf(&scene.env_data, dir);
    }
    0.25 * FRAC_1_PI
}

/// A direction the sky's light arrives from, by the sky's own density.
pub fn sky_dir_sample(scene: &SceneData, light: &Light, u: f32, v: f32) -> Vec3 {
    if light.prim != tags::NONE {
        return super::envmap::env_sample(&scene.env_data, u, v).0;
    }
    uniform_sphere(u, v)
}

/// ½ p_sky + ½ q of direction `dir` from `x`, times the selection
/// probability: the pdf of [`sample_sky`] (and of MIS against it).
pub fn sky_pdf(scene: &SceneData, light: &Light, x: Vec3, dir: Vec3) -> f32 {
    light.select_pdf * 0.5 * (sky_dir_pdf(scene, light, dir) + portal_pdf(&scene.portals, x, dir))
}

/// Next-event estimation of the sky from `x` through the portals.
pub fn sample_sky(scene: &SceneData, light: &Light, x: Vec3, u: f32, v: f32) -> LightSample {
    let wi = if u < 0.5 {
        sky_dir_sample(scene, light, 2.0 * u, v)
    } else {
        let (p, a) = pick_portal(&scene.portals, 2.0 * u - 1.0);
        let d = portal_point(p, a, v) - x;
        let len = d.length();
        let wi = d / len;
        // Rejected unless it leaves through its portal from the inside.
        if !(len > 0.0) || exit_distance(p, x, wi) < 0.0 {
            return LightSample::none(wi, f32::MAX);
        }
        wi
    };
    let pdf = sky_pdf(scene, light, x, wi);
    if !(pdf > 0.0) {
        return LightSample::none(wi, f32::MAX);
    }
    LightSample { wi, dist: f32::MAX, radiance: super::sky_radiance(scene, light, wi), pdf, delta: false }
}

/// The portals' records from the scene's rectangles (host only).
pub fn portal_records(portals: &[crate::scene::PortalDesc]) -> Vec<Portal> {
    let areas: Vec<f64> = portals.iter().map(|p| p.edge1.cross(p.edge2).length() as f64).collect();
    let total: f64 = areas.iter().sum();
    let mut acc = 0.0;
    let mut out: Vec<Portal> = portals
        .iter()
        .zip(&areas)
        .map(|(p, &area)| {
            acc += area;
            Portal {
                corner: p.corner.into(),
                cdf: (acc / total) as f32,
                edge1: p.edge1.into(),
                area: area as f32,
                edge2: p.edge2.into(),
                total_area: total as f32,
                normal: p.edge1.cross(p.edge2).normalize().into(),
                _pad: 0.0,
            }
        })
        .collect();
    if let Some(last) = out.last_mut() {
        last.cdf = 1.0;
    }
    out
}

/// The power the sky sends in through the portals, for light selection:
/// ∫L dω over the sphere, a quarter of it per unit area (a uniform sky's
/// π L A through a one-sided opening of area A).
pub fn sky_power(sky_integral: f64, portals: &[Portal]) -> f64 {
    sky_integral * portals.first().map_or(0.0, |p| p.total_area as f64) / 4.0
}
