//! Light sampling for next-event estimation and the matching pdfs for MIS.
//! Lights are picked by the precomputed CDF (power-proportional). Then:
//! triangles and disks: a point uniformly by area; spheres seen from outside: a
//! direction uniformly in the cone they subtend (every sample hits the
//! sphere's visible side), from inside: a point by area; the sky: a uniform
//! direction or the environment map's distribution (mixed with points on
//! the portals where the scene has any: `portal`); point, spot and directional lights: their one direction (delta
//! lights: `delta = true`, pdf = the selection probability, never hit by
//! BSDF sampling, so no MIS). Area lights emit on the side of the geometric
//! normal, or both with `LIGHT_TWO_SIDED`. Pdfs are per unit solid angle
//! and include the selection probability. Twin of `shaders/lights/lights.wgsl`.

pub mod envmap;
pub mod portal;

use glam::Vec3;
use std::f32::consts::PI;

use crate::geometry::sphere::{disk_point, sphere_normal_and_point};
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::layout::{tags, Light, Sphere};
use crate::sampling::{onb, uniform_sphere, uniform_triangle};
use crate::scene_data::SceneData;

#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// Distance to the sampled point (`f32::MAX` for the sky and
    /// directional lights).
    pub dist: f32,
    /// Radiance arriving along `wi` (zero when the back of a light faces
    /// us); for delta lights the irradiance-like I/d² or E.
    pub radiance: Vec3,
    pub pdf: f32,
    /// A point, spot or directional light: no MIS.
    pub delta: bool,
}

impl LightSample {
    pub(crate) fn none(wi: Vec3, dist: f32) -> Self {
        Self { wi, dist, radiance: Vec3::ZERO, pdf: 0.0, delta: false }
    }
}

/// Index of the light whose CDF interval holds `u` (binary search).
pub fn select_light(cdf: &[f32], u: f32) -> u32 {
    let (mut lo, mut hi) = (0u32, cdf.len() as u32 - 1);
    while lo < hi {
        let mid = (lo + hi) / 2;
        if u < cdf[mid as usize] {
            hi = mid;
        } else {
            lo = mid + 1;
        }
    }
    lo
}

/// Cone sampling applies from points this far outside a sphere (squared
/// distance to the centre over r²); closer, area sampling.
pub const CONE_MIN_D2: f32 = 1.0001;

/// 1 − cos θmax of the cone a sphere subtends from `p`, or `None` when `p`
/// is (nearly) inside it.
pub fn sphere_cone(s: &Sphere, p: Vec3) -> Option<f32> {
    let d2 = (Vec3::from(s.center) - p).length_squared();
    let r2 = s.radius * s.radius;
    if !(d2 > r2 * CONE_MIN_D2) {
        return None;
    }
    let sin2 = r2 / d2;
    let cos_max = (1.0 - sin2).max(0.0).sqrt();
    // 1 − cos θmax without cancellation.
    Some(sin2 / (1.0 + cos_max))
}

/// Spot falloff: 0 at and beyond cos_outer, 1 within cos_inner, between
/// smoothstep in cos θ, or with `LIGHT_ANGLE_FALLOFF` linear in θ (Mitsuba
/// 3's spot: (θ_outer − θ)/(θ_outer − θ_inner)).
pub fn spot_falloff(light: &Light, cos: f32) -> f32 {
    if light.flags & tags::LIGHT_ANGLE_FALLOFF != 0 {
        if cos <= light.cos_outer {
            return 0.0;
        }
        if cos >= light.cos_inner {
            return 1.0;
        }
        let outer = light.cos_outer.acos();
        return ((outer - cos.acos()) / (outer - light.cos_inner.acos())).clamp(0.0, 1.0);
    }
    let w = light.cos_inner - light.cos_outer;
    if w <= 1e-6 {
        return if cos > light.cos_outer { 1.0 } else { 0.0 };
    }
    let t = ((cos - light.cos_outer) / w).clamp(0.0, 1.0);
    t * t * (3.0 - 2.0 * t)
}

fn two_sided(light: &Light) -> bool {
    light.flags & tags::LIGHT_TWO_SIDED != 0
}

pub fn sample_light(scene: &SceneData, p: Vec3, u_select: f32, u: f32, v: f32) -> LightSample {
    let light = &scene.lights[select_light(&scene.light_cdf, u_select) as usize];
    let e = Vec3::from(light.emission);
    match light.kind {
        tags::LIGHT_SKY => {
            if !scene.portals.is_empty() {
                return portal::sample_sky(scene, light, p, u, v);
            }
            if light.prim != tags::NONE {
                let (wi, pdf) = envmap::env_sample(&scene.env_data, u, v);
                if !(pdf > 0.0) {
                    return LightSample::none(wi, f32::MAX);
                }
                return LightSample { wi, dist: f32::MAX, radiance: envmap::env_eval(&scene.env_data, wi), pdf: light.select_pdf * pdf, delta: false };
            }
            let wi = uniform_sphere(u, v);
            return LightSample { wi, dist: f32::MAX, radiance: e, pdf: light.select_pdf / (4.0 * PI), delta: false };
        }
        tags::LIGHT_POINT | tags::LIGHT_SPOT => {
            let d = Vec3::from(light.position) - p;
            let d2 = d.length_squared();
            let dist = d2.sqrt();
            let wi = d / dist;
            if !(d2 > 0.0) {
                return LightSample::none(wi, dist);
            }
            let mut radiance = e / d2;
            if light.kind == tags::LIGHT_SPOT {
                radiance *= spot_falloff(light, -wi.dot(Vec3::from(light.direction)));
            }
            return LightSample { wi, dist, radiance, pdf: light.select_pdf, delta: true };
        }
        tags::LIGHT_DIRECTIONAL => {
            return LightSample { wi: -Vec3::from(light.direction), dist: f32::MAX, radiance: e, pdf: light.select_pdf, delta: true };
        }
        _ => {}
    }
    let mut cone_pdf = None;
    let mut bary = (0.0, 0.0);
    let (x, n) = if light.kind == tags::LIGHT_TRIANGLE {
        let tri = &scene.triangles[light.prim as usize];
        let (b1, b2) = uniform_triangle(u, v);
        bary = (b1, b2);
        (triangle_point(tri, b1, b2), triangle_normal(tri))
    } else if light.kind == tags::LIGHT_DISK {
        disk_point(&scene.spheres[light.prim as usize], u, v)
    } else {
        let s = &scene.spheres[light.prim as usize];
        let c = Vec3::from(s.center);
        match sphere_cone(s, p) {
            Some(one_minus) => {
                // A direction in the cone about the centre, then the near hit.
                let dc = c - p;
                let d2 = dc.length_squared();
                let axis = dc / d2.sqrt();
                let q = u * one_minus;
                let cos_t = 1.0 - q;
                let sin2_t = (q * (2.0 - q)).max(0.0);
                let sin_t = sin2_t.sqrt();
                let phi = 2.0 * PI * v;
                let (t, b) = onb(axis);
                let (sp, cp) = crate::trig::sin_cos(phi);
                let wi = (t * (sin_t * cp) + b * (sin_t * sp) + axis * cos_t).normalize();
                let ds = d2.sqrt() * cos_t - (s.radius * s.radius - d2 * sin2_t).max(0.0).sqrt();
                cone_pdf = Some(light.select_pdf / (2.0 * PI * one_minus));
                let (n, x) = sphere_normal_and_point(s, p + wi * ds);
                (x, n)
            }
            None => {
                let (n, x) = sphere_normal_and_point(s, c + uniform_sphere(u, v) * s.radius);
                (x, n)
            }
        }
    };
    let d = x - p;
    let d2 = d.length_squared();
    let dist = d2.sqrt();
    let wi = d / dist;
    let mut cos_l = -n.dot(wi);
    if two_sided(light) {
        cos_l = cos_l.abs();
    }
    if cos_l <= 0.0 || d2 == 0.0 {
        return LightSample::none(wi, dist);
    }
    let pdf = cone_pdf.unwrap_or(light.select_pdf * d2 / (cos_l * light.area));
    let radiance = if scene.has_textures { crate::integrator::surface::emitted_at_point(scene, light, x, bary.0, bary.1) } else { e };
    LightSample { wi, dist, radiance, pdf, delta: false }
}

/// True when a hit on area light `light` at cos θ = `cos_l` (of the
/// geometric normal with the direction back to the viewer) sees emission.
pub fn emits_towards(light: &Light, cos_l: f32) -> bool {
    cos_l > 0.0 || (two_sided(light) && cos_l < 0.0)
}

/// Pdf with which `sample_light` from `origin` would have produced a hit
/// on area light `light` at distance `dist`, seen under |cos| = `cos_l`.
pub fn area_light_pdf(scene: &SceneData, light: &Light, origin: Vec3, dist: f32, cos_l: f32) -> f32 {
    if light.kind == tags::LIGHT_SPHERE {
        if let Some(one_minus) = sphere_cone(&scene.spheres[light.prim as usize], origin) {
            return light.select_pdf / (2.0 * PI * one_minus);
        }
    }
    light.select_pdf * dist * dist / (cos_l * light.area)
}

/// Pdf of sampling the sky in direction `dir` from `origin` (uniform for
/// a constant sky, the map's own distribution for an environment map,
/// mixed with portal sampling where the scene has portals).
pub fn sky_light_pdf(scene: &SceneData, light: &Light, origin: Vec3, dir: Vec3) -> f32 {
    if !scene.portals.is_empty() {
        return portal::sky_pdf(scene, light, origin, dir);
    }
    if light.prim != tags::NONE {
        return light.select_pdf * envmap::env_pdf(&scene.env_data, dir);
    }
    light.select_pdf / (4.0 * PI)
}

/// Radiance of the sky arriving from direction `dir`.
pub fn sky_radiance(scene: &SceneData, light: &Light, dir: Vec3) -> Vec3 {
    if light.prim != tags::NONE {
        return envmap::env_eval(&scene.env_data, dir);
    }
    Vec3::from(light.emission)
}
