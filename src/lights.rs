//! Light sampling for next-event estimation and the matching pdfs for MIS.
//! Lights are picked by the precomputed CDF (power-proportional), then a point
//! is sampled uniformly by area (triangles, spheres) or a direction uniformly
//! on the sphere (sky). Pdfs are per unit solid angle and include the
//! selection probability. Twin of `shaders/lights/lights.wgsl`.

use glam::Vec3;
use std::f32::consts::PI;

use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::layout::{tags, Light};
use crate::sampling::{uniform_sphere, uniform_triangle};
use crate::scene_data::SceneData;

#[derive(Clone, Copy, Debug)]
pub struct LightSample {
    /// Unit direction from the shading point to the light.
    pub wi: Vec3,
    /// Distance to the sampled point (`f32::MAX` for the sky).
    pub dist: f32,
    /// Radiance arriving along `wi` (zero when the back of a light faces us).
    pub radiance: Vec3,
    pub pdf: f32,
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

pub fn sample_light(scene: &SceneData, p: Vec3, u_select: f32, u: f32, v: f32) -> LightSample {
    let light = &scene.lights[select_light(&scene.light_cdf, u_select) as usize];
    let e = Vec3::from(light.emission);
    if light.kind == tags::LIGHT_SKY {
        let wi = uniform_sphere(u, v);
        return LightSample { wi, dist: f32::MAX, radiance: e, pdf: light.select_pdf / (4.0 * PI) };
    }
    let (x, n) = if light.kind == tags::LIGHT_TRIANGLE {
        let tri = &scene.triangles[light.prim as usize];
        let (b1, b2) = uniform_triangle(u, v);
        (triangle_point(tri, b1, b2), triangle_normal(tri))
    } else {
        let s = &scene.spheres[light.prim as usize];
        let (n, x) = sphere_normal_and_point(s, Vec3::from(s.center) + uniform_sphere(u, v) * s.radius);
        (x, n)
    };
    let d = x - p;
    let d2 = d.length_squared();
    let dist = d2.sqrt();
    let wi = d / dist;
    let cos_l = -n.dot(wi);
    if cos_l <= 0.0 || d2 == 0.0 {
        return LightSample { wi, dist, radiance: Vec3::ZERO, pdf: 0.0 };
    }
    LightSample { wi, dist, radiance: e, pdf: light.select_pdf * d2 / (cos_l * light.area) }
}

/// Pdf with which `sample_light` would have produced a hit on area light
/// `light` at distance `dist`, seen under `cos_l` (> 0) from its front.
pub fn area_light_pdf(light: &Light, dist: f32, cos_l: f32) -> f32 {
    light.select_pdf * dist * dist / (cos_l * light.area)
}

/// Pdf of sampling the sky in any direction.
pub fn sky_light_pdf(light: &Light) -> f32 {
    light.select_pdf / (4.0 * PI)
}
