//! The camera pass of the photon integrator: one camera sample, twin of
//! `shaders/integrator/photon/gather.wgsl`.
//!
//! The camera ray follows specular chains (emission seen along them counts
//! fully) to the first non-delta vertex x. There
//! L = NEE(x) + caustic(x) + gather(x):
//! - direct light: light sampling, MIS-weighted (power heuristic) against
//!   the gather ray, which counts the emission its first segment meets with
//!   the other weight;
//! - caustic: the caustic map at x (cone filter), L S+ x paths;
//! - gather: one BSDF-sampled ray per camera sample, following specular
//!   chains to a non-delta vertex y, which returns ρ(y)/π · E(y) from the
//!   irradiance records (both maps, so every path with a diffuse vertex
//!   before x). Where that last segment is shorter than `CORNER_FACTOR`·r
//!   (corners, contact shadows), the photon estimate at y would see photons
//!   around x itself; there y is treated like x (NEE + caustics + another
//!   gather ray), up to `MAX_CORNER_LEVELS` times.
//! With `final_gather = false`, x returns ρ(x)/π · E(x) from both maps and
//! nothing else: the photon maps shown directly.
//!
//! At a vertex whose material is not Lambertian (glossy, layered), every
//! ρ/π · E above becomes the BSDF-weighted estimate Σ f(wo, ωp) Φp / (π r²)
//! over the photons' own arrival directions ωp ([`radiance_kernel`]), and
//! y reads the maps directly (the records hold irradiance only). A gather
//! ray that took a delta lobe of a mixed material (the smooth plastic's
//! coat) counts the emission it finds, which no other term covers.

use glam::Vec3;
use std::f32::consts::FRAC_1_PI;

use super::estimate::{cached_irradiance, caustic_filter, irradiance_both, Filter};
use super::grid::PhotonGrid;
use super::{CORNER_FACTOR, MAX_CAMERA_CHAIN, MAX_CORNER_LEVELS, MAX_GATHER_CHAIN};
use crate::bsdf::{bsdf_eval, bsdf_is_delta, bsdf_is_lambertian, bsdf_pdf, bsdf_sample, bsdf_transmits};
use crate::lights::{area_light_pdf, sky_light_pdf};
use crate::sampling::power_heuristic;
use crate::bvh::{intersect_scene, occluded};
use super::{GATHER_MARCH_STEPS, MARCH_OPTICAL_DEPTH, MAX_MARCH_STEPS};
use crate::bsdf::phase::hg_phase;
use crate::integrator::medium::{current_medium, skipped_surface, extinction, medium_transmittance, sample_in_media, scatters, shadow_transmittance, stack_cross, trace_media, MediumStack};
use crate::camera::camera_ray;
use crate::geometry::ray::{shadow_tmax, spawn_ray};
use crate::geometry::Ray;
use crate::integrator::path::SHADOW_EPS;
use crate::integrator::surface::{material_at_hit, surface_hit, turned_shading_normal, SurfaceHit};
use crate::layout::{tags, Material};
use crate::lights::sample_light;
use crate::rng::{gather_dims as dims, path_f32, path_key, path_uv, PathKey};
use crate::scene_data::SceneData;

/// The three grids of one pass and their radii.
#[derive(Clone, Debug)]
pub struct PhotonMaps {
    pub caustic: PhotonGrid,
    pub global: PhotonGrid,
    pub records: PhotonGrid,
    pub radius: f32,
    pub caustic_radius: f32,
    pub final_gather: bool,
    /// Adaptive caustic radius (`estimate::caustic_radius`); 0: fixed.
    pub caustic_neighbours: u32,
}

/// Direct light at a non-delta vertex by light sampling, weighted by the
/// power heuristic against the gather ray's BSDF sampling: the gather ray
/// that leaves this vertex counts the emission its first segment meets with
/// the other weight ([`follow_chain`]'s `mis_pdf`).
#[allow(clippy::too_many_arguments)]
fn direct(scene: &SceneData, s: &SurfaceHit, n: Vec3, wo: Vec3, m: &Material, media: &MediumStack, key: PathKey, d: u32, rays: &mut u32) -> Vec3 {
    if scene.frame.num_lights == 0 {
        return Vec3::ZERO;
    }
    let (lu, lv) = path_uv(key, d + 1);
    let ls = sample_light(scene, s.p, path_f32(key, d), lu, lv);
    if ls.pdf <= 0.0 || ls.wi.dot(n) <= 0.0 {
        return Vec3::ZERO;
    }
    let ns = turned_shading_normal(s, n);
    let f = bsdf_eval(m, ns, s.dpdu, wo, ls.wi);
    if f.max_element() <= 0.0 {
        return Vec3::ZERO;
    }
    let f = f * if ls.delta { 1.0 } else { power_heuristic(ls.pdf, bsdf_pdf(m, ns, s.dpdu, wo, ls.wi)) };
    *rays += 1;
    let ray = spawn_ray(s.p, s.n, ls.wi, scene.frame.cam_pos[3]);
    let tmax = shadow_tmax(s.p, ray.origin, ls.dist, SHADOW_EPS);
    if scene.has_media {
        let (tr, n) = shadow_transmittance(scene, &ray, tmax, media);
        *rays += n - 1;
        return f * ls.radiance * tr / ls.pdf;
    }
    if occluded(scene, &ray, tmax) {
        return Vec3::ZERO;
    }
    f * ls.radiance / ls.pdf
}

fn albedo(m: &Material) -> Vec3 {
    Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2])
}

/// A non-delta vertex reached by a ray.
struct Vertex {
    s: SurfaceHit,
    n: Vec3,
    wo: Vec3,
    front: bool,
    t: f32,
}

/// Follows `ray` through at most `max_chain` delta vertices, drawing the lobe
/// choices from dimensions `d ..`; `camera` adds emission seen on the way.
/// `mis_pdf` > 0: `ray` is a gather ray drawn from a non-delta lobe with
/// this pdf, and the emission its first segment meets (the sky, an area
/// light) counts with the power heuristic's weight against the light
/// sampling of [`direct`] at its origin. `media`: the dielectrics the ray
/// is inside (scenes with media).
#[allow(clippy::too_many_arguments)]
fn follow_chain(scene: &SceneData, fog: &mut Fog, mut ray: Ray, beta: &mut Vec3, l: &mut Vec3, camera: bool, mis_pdf: f32, media: &mut MediumStack, key: PathKey, d: u32, max_chain: u32, rays: &mut u32) -> Option<Vertex> {
    let f = &scene.frame;
    let mut k = 0;
    loop {
        let hit = if scene.has_fog {
            let steps = if camera { MAX_MARCH_STEPS } else { GATHER_MARCH_STEPS };
            let (hit, n) = trace_fog(scene, fog, &ray, media, key, steps, beta, l);
            *rays += n;
            hit
        } else if scene.has_media {
            let m = trace_media(scene, &ray, media, None);
            *beta *= m.tr;
            *rays += m.rays;
            m.hit
        } else {
            *rays += 1;
            intersect_scene(scene, &ray, f32::MAX)
        };
        let mis = !camera && k == 0 && mis_pdf > 0.0;
        if hit.prim == tags::NONE {
            if (camera || mis) && f.sky_light != tags::NONE {
                let sky = &scene.lights[f.sky_light as usize];
                let w = if mis { power_heuristic(mis_pdf, sky_light_pdf(scene, sky, ray.origin, ray.dir)) } else { 1.0 };
                *l += *beta * crate::lights::sky_radiance(scene, sky, ray.dir) * w;
            }
            return None;
        }
        let s = surface_hit(scene, &hit, ray.origin, ray.dir);
        let wo = -ray.dir;
        let cos_o = s.n.dot(wo);
        if (camera || mis) && s.light != tags::NONE && crate::lights::emits_towards(&scene.lights[s.light as usize], cos_o) {
            let light = &scene.lights[s.light as usize];
            let w = if mis { power_heuristic(mis_pdf, area_light_pdf(scene, light, ray.origin, hit.t, cos_o.abs())) } else { 1.0 };
            *l += *beta * crate::integrator::surface::emitted_at(scene, light, &s) * w;
        }
        let n = if cos_o >= 0.0 { s.n } else { -s.n };
        let m = &material_at_hit(scene, &s);
        if !bsdf_is_delta(m) {
            return Some(Vertex { s, n, wo, front: cos_o >= 0.0, t: hit.t });
        }
        if k >= max_chain {
            return None;
        }
        let ns = turned_shading_normal(&s, n);
        let bs = if scene.has_media {
            sample_in_media(scene, media, s.material, m, ns, n, s.dpdu, wo, cos_o >= 0.0, true, path_f32(key, d + k), 0.0)
        } else {
            bsdf_sample(m, ns, s.dpdu, wo, cos_o >= 0.0, true, path_f32(key, d + k), 0.0)
        };
        if bs.pdf <= 0.0 || (bs.wi.dot(n) <= 0.0 && !bsdf_transmits(m)) {
            return None;
        }
        *beta *= bs.weight;
        ray = spawn_ray(s.p, s.n, bs.wi, scene.frame.cam_pos[3]);
        k += 1;
    }
}

/// The photon maps and the number of segments marched so far, for the
/// in-scattered radiance along rays through fog.
struct Fog<'a> {
    maps: &'a PhotonMaps,
    marched: u32,
}

/// `integrator::medium::trace_media` for the camera side of the photon
/// mapper in a scene with fog: the same walk through skipped interfaces
/// with each segment's transmittance, and along each segment through a
/// scattering medium the radiance scattered towards the ray's origin from
/// the volume photons ([`in_scattered`]), added to `l` with weight `beta`.
#[allow(clippy::too_many_arguments)]
fn trace_fog(scene: &SceneData, fog: &mut Fog, ray: &Ray, stack: &mut MediumStack, key: PathKey, steps: u32, beta: &mut Vec3, l: &mut Vec3) -> (crate::bvh::Hit, u32) {
    let mut r = *ray;
    let mut dist = 0.0;
    for k in 0..=crate::integrator::medium::MAX_SKIPPED {
        let hit = intersect_scene(scene, &r, f32::MAX);
        let medium = current_medium(scene, stack);
        let len = if hit.prim == tags::NONE { f32::MAX } else { hit.t };
        if scatters(scene, medium) {
            let u = path_f32(key, dims::MARCH + fog.marched);
            fog.marched += 1;
            *l += *beta * in_scattered(scene, fog.maps, &r, len, medium, u, steps);
        }
        *beta *= medium_transmittance(scene, medium, len);
        if hit.prim == tags::NONE {
            return (hit, k + 1);
        }
        let Some((s, front)) = skipped_surface(scene, stack, &hit, &r) else {
            return (crate::bvh::Hit { t: dist + hit.t, ..hit }, k + 1);
        };
        stack_cross(stack, s.material, front);
        dist += hit.t;
        r = spawn_ray(s.p, s.n, r.dir, scene.frame.cam_pos[3]);
    }
    *beta = Vec3::ZERO;
    (crate::bvh::Hit::miss(f32::MAX), crate::integrator::medium::MAX_SKIPPED + 1)
}

/// Radiance scattered towards `r`'s origin along its first `len` through
/// `medium`, from the volume photons (the global map's photons with no
/// normal): ∫ T(t) Σₚ p(θₚ) Φₚ / (4/3 π r³) dt over the photons within the
/// map's radius r of each point (Jensen and Christensen 1998), by ray
/// marching: at most `max_steps` steps ([`MAX_MARCH_STEPS`] on the camera
/// chain, [`GATHER_MARCH_STEPS`] on gather rays) about r long, jittered by
/// `u`, to where the transmittance falls below 10⁻⁴.
pub fn in_scattered(scene: &SceneData, maps: &PhotonMaps, r: &Ray, len: f32, medium: u32, u: f32, max_steps: u32) -> Vec3 {
    let st = extinction(scene, medium);
    let g = scene.media[medium as usize].phase_g;
    let thinnest = [st.x, st.y, st.z].into_iter().filter(|&c| c > 0.0).fold(f32::INFINITY, f32::min);
    let len = len.min(MARCH_OPTICAL_DEPTH / thinnest);
    let radius = maps.radius;
    let n = ((len / radius).ceil().min(max_steps as f32) as u32).max(1);
    let dt = len / n as f32;
    let mut sum = Vec3::ZERO;
    for k in 0..n {
        let t = (k as f32 + u) * dt;
        let x = r.origin + r.dir * t;
        let mut lk = Vec3::ZERO;
        maps.global.for_each_near(x, radius, |p, _| {
            if p.normal == [0.0; 3] {
                lk += Vec3::from(p.power) * hg_phase(g, crate::sampling::oct_decode(p.dir).dot(r.dir));
            }
        });
        sum += medium_transmittance(scene, medium, t) * lk;
    }
    sum * (dt / (4.0 / 3.0 * std::f32::consts::PI * radius * radius * radius))
}

/// Reflected radiance towards `wo` from `grid`'s photons at `x`: Σ f(wo, ωp)
/// Φp · weight · norm, the photons weighted by `filter` (box, Jensen's cone
/// or each caustic photon's own cone, `estimate::Filter`).
#[allow(clippy::too_many_arguments)]
pub fn radiance_kernel(grid: &PhotonGrid, s: &SurfaceHit, n: Vec3, wo: Vec3, m: &Material, r: f32, filter: Filter) -> Vec3 {
    let mut sum = Vec3::ZERO;
    grid.for_each_near(s.p, r, |p, d2| {
        let w = filter.weight(p, s.p, n, d2, r);
        if w <= 0.0 {
            return;
        }
        let wp = crate::sampling::oct_decode(p.dir);
        // Photon density is flux per geometric area (|ng·ωp| built in); the
        // BSDF integrand wants f·|ns·ωp|: eval(ns) / |ng·ωp|.
        let c = n.dot(wp);
        if c <= 1e-4 {
            return;
        }
        let f = bsdf_eval(m, turned_shading_normal(s, n), s.dpdu, wo, wp) / c;
        sum += Vec3::from(p.power) * f * w;
    });
    sum * filter.norm(r)
}

/// Both maps, box kernel, BSDF-weighted, each at its own radius (twin of
/// `radiance_both` in gather.wgsl).
fn radiance_both(maps: &PhotonMaps, s: &SurfaceHit, n: Vec3, wo: Vec3, m: &Material) -> Vec3 {
    radiance_kernel(&maps.global, s, n, wo, m, maps.radius, Filter::Box) + radiance_kernel(&maps.caustic, s, n, wo, m, maps.caustic_radius, Filter::Box)
}

/// Whether ρ/π · E serves at vertex `s`: a Lambertian material without
/// shading normals (else the BSDF-weighted estimate).
fn lambert_estimate(s: &SurfaceHit, m: &Material) -> bool {
    bsdf_is_lambertian(m) && s.ns == s.n
}

/// The caustic term at a gather vertex (cone filter, radius `rc`).
fn caustics(maps: &PhotonMaps, v: &Vertex, m: &Material) -> Vec3 {
    let k = maps.caustic_neighbours;
    if lambert_estimate(&v.s, m) {
        albedo(m) * FRAC_1_PI * super::estimate::caustic_irradiance(&maps.caustic, v.s.p, v.n, maps.caustic_radius, k)
    } else {
        radiance_kernel(&maps.caustic, &v.s, v.n, v.wo, m, maps.caustic_radius, caustic_filter(k))
    }
}

/// Radiance of camera sample `sample` through pixel (px, py), and the rays cast.
pub fn photon_sample(scene: &SceneData, maps: &PhotonMaps, px: u32, py: u32, sample: u32) -> (Vec3, u32) {
    let f = &scene.frame;
    let key = path_key(f.seed, py * f.width + px, sample, f.qmc_dims.min(dims::QMC_END));
    let (jx, jy) = path_uv(key, dims::PIXEL);
    let ray = camera_ray(f, px as f32 + jx, py as f32 + jy);
    let (mut beta, mut l, mut rays) = (Vec3::ONE, Vec3::ZERO, 0u32);
    let mut media = MediumStack::EMPTY;
    let mut fog = Fog { maps, marched: 0 };
    let Some(mut v) = follow_chain(scene, &mut fog, ray, &mut beta, &mut l, true, 0.0, &mut media, key, dims::CAMERA_CHAIN, MAX_CAMERA_CHAIN, &mut rays) else {
        return (l, rays);
    };
    let r = maps.radius;
    let m = &material_at_hit(scene, &v.s);
    if !maps.final_gather {
        if !lambert_estimate(&v.s, m) {
            return (l + beta * radiance_both(maps, &v.s, v.n, v.wo, m), rays);
        }
        let e = irradiance_both(&maps.global, &maps.caustic, v.s.p, v.n, r, maps.caustic_radius);
        return (l + beta * albedo(m) * FRAC_1_PI * e, rays);
    }
    l += beta * direct(scene, &v.s, v.n, v.wo, m, &media, key, dims::NEE, &mut rays);
    l += beta * caustics(maps, &v, m);
    for level in 0..=MAX_CORNER_LEVELS {
        let base = dims::LEVEL + level * dims::PER_LEVEL;
        let m = &material_at_hit(scene, &v.s);
        let (bu, bv) = path_uv(key, base + dims::BSDF_UV);
        let bs = bsdf_sample(m, turned_shading_normal(&v.s, v.n), v.s.dpdu, v.wo, v.front, true, bu, bv);
        if bs.pdf <= 0.0 || (bs.wi.dot(v.n) <= 0.0 && !bsdf_transmits(m)) {
            break;
        }
        beta *= bs.weight;
        let ray = spawn_ray(v.s.p, v.s.n, bs.wi, scene.frame.cam_pos[3]);
        let mis_pdf = if bs.delta { 0.0 } else { bs.pdf };
        let Some(y) = follow_chain(scene, &mut fog, ray, &mut beta, &mut l, bs.delta, mis_pdf, &mut media, key, base + dims::CHAIN, MAX_GATHER_CHAIN, &mut rays) else {
            break;
        };
        let my = &material_at_hit(scene, &y.s);
        if y.t < CORNER_FACTOR * r && level < MAX_CORNER_LEVELS {
            // A corner: trace this segment instead of reading the cache.
            l += beta * direct(scene, &y.s, y.n, y.wo, my, &media, key, base + dims::CORNER_NEE, &mut rays);
            l += beta * caustics(maps, &y, my);
            v = y;
            continue;
        }
        if lambert_estimate(&y.s, my) {
            let e = cached_irradiance(&maps.records, &maps.global, &maps.caustic, y.s.p, y.n, r, maps.caustic_radius);
            l += beta * albedo(my) * FRAC_1_PI * e;
        } else {
            l += beta * radiance_both(maps, &y.s, y.n, y.wo, my);
        }
        break;
    }
    (l, rays)
}
