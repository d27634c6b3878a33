//! Unidirectional path tracing with next-event estimation on area lights and
//! the sky, combined with BSDF sampling by multiple importance sampling (power
//! heuristic, Veach 1997), Russian roulette from depth 5, no clamping.
//! `max_depth` counts as in Mitsuba 3: 1 = emitters seen directly, 2 = direct
//! lighting, 65 = up to 64 scattering events.
//!
//! Written as the WGSL kernel runs it (`shaders/integrator/path.wgsl`): one
//! iterative loop, flat arrays, tag dispatch, RNG dimensions fixed per bounce.

use glam::Vec3;

use crate::bsdf::{bsdf_eval, bsdf_pdf, bsdf_sample};
use crate::bvh::{intersect_scene, occluded};
use crate::camera::camera_ray;
use crate::geometry::ray::spawn_ray;
use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::layout::tags;
use crate::lights::{area_light_pdf, sample_light, sky_light_pdf};
use crate::rng::{dims, rng_f32, rng_key};
use crate::sampling::power_heuristic;
use crate::scene_data::SceneData;

/// Russian roulette starts once a path has this many scattering events.
pub const RR_DEPTH: u32 = 5;
/// Shadow rays stop this fraction short of the sampled light point.
pub const SHADOW_EPS: f32 = 1e-4;

/// Where a ray hit: point, unit geometric normal (after flags), material and light.
pub struct SurfaceHit {
    pub p: Vec3,
    pub n: Vec3,
    pub material: u32,
    pub light: u32,
}

pub fn surface_hit(scene: &SceneData, prim: u32, origin: Vec3, dir: Vec3, t: f32, u: f32, v: f32) -> SurfaceHit {
    let ntri = scene.triangles.len() as u32;
    if prim < ntri {
        let tri = &scene.triangles[prim as usize];
        SurfaceHit { p: triangle_point(tri, u, v), n: triangle_normal(tri), material: tri.material, light: tri.light }
    } else {
        let s = &scene.spheres[(prim - ntri) as usize];
        let (n, p) = sphere_normal_and_point(s, origin + dir * t);
        SurfaceHit { p, n, material: s.material, light: s.light }
    }
}

/// Radiance of one path through image position (x, y) and how many rays it cast.
pub fn trace_path(scene: &SceneData, px: u32, py: u32, sample: u32) -> (Vec3, u32) {
    let f = &scene.frame;
    let key = rng_key(f.seed, py * f.width + px, sample);
    let jx = rng_f32(key, dims::PIXEL);
    let jy = rng_f32(key, dims::PIXEL + 1);
    let mut ray = camera_ray(f, px as f32 + jx, py as f32 + jy);
    let mut radiance = Vec3::ZERO;
    let mut beta = Vec3::ONE;
    let mut prev_pdf = 0.0f32;
    let mut rays = 0u32;
    let mut depth = 0u32;
    loop {
        let hit = intersect_scene(scene, &ray, f32::MAX);
        rays += 1;
        if hit.prim == tags::NONE {
            if f.sky_light != tags::NONE {
                let sky = &scene.lights[f.sky_light as usize];
                let w = if depth == 0 { 1.0 } else { power_heuristic(prev_pdf, sky_light_pdf(sky)) };
                radiance += beta * Vec3::from(sky.emission) * w;
            }
            break;
        }
        let s = surface_hit(scene, hit.prim, ray.origin, ray.dir, hit.t, hit.u, hit.v);
        let wo = -ray.dir;
        let cos_o = s.n.dot(wo);
        if s.light != tags::NONE && cos_o > 0.0 {
            let light = &scene.lights[s.light as usize];
            let w = if depth == 0 { 1.0 } else { power_heuristic(prev_pdf, area_light_pdf(light, hit.t, cos_o)) };
            radiance += beta * Vec3::from(light.emission) * w;
        }
        if depth + 1 >= f.max_depth {
            break;
        }
        let n = if cos_o >= 0.0 { s.n } else { -s.n };
        let material = &scene.materials[s.material as usize];
        let base = dims::BOUNCE + depth * dims::PER_BOUNCE;

        // Next-event estimation.
        if f.num_lights > 0 {
            let ls = sample_light(
                scene,
                s.p,
                rng_f32(key, base + dims::LIGHT_SELECT),
                rng_f32(key, base + dims::LIGHT_UV),
                rng_f32(key, base + dims::LIGHT_UV + 1),
            );
            if ls.pdf > 0.0 {
                let fv = bsdf_eval(material, n, wo, ls.wi);
                if fv.max_element() > 0.0 {
                    let shadow = spawn_ray(s.p, s.n, ls.wi);
                    rays += 1;
                    if !occluded(scene, &shadow, ls.dist * (1.0 - SHADOW_EPS)) {
                        let w = power_heuristic(ls.pdf, bsdf_pdf(material, n, wo, ls.wi));
                        radiance += beta * fv * ls.radiance * (w / ls.pdf);
                    }
                }
            }
        }

        // BSDF sampling.
        let bs = bsdf_sample(material, n, wo, rng_f32(key, base + dims::BSDF_UV), rng_f32(key, base + dims::BSDF_UV + 1));
        if bs.pdf <= 0.0 {
            break;
        }
        beta *= bs.weight;
        prev_pdf = bs.pdf;
        ray = spawn_ray(s.p, s.n, bs.wi);
        depth += 1;

        if depth >= RR_DEPTH {
            let q = beta.max_element().min(0.95);
            if rng_f32(key, base + dims::ROULETTE) >= q {
                break;
            }
            beta /= q;
        }
    }
    (radiance, rays)
}
