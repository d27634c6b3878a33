//! Photon emission and tracing, one photon path per call (one invocation per
//! path on the GPU: `shaders/integrator/photon/emit.wgsl`).
//!
//! A light is picked by the power CDF, a point uniformly on it and a
//! direction cosine-weighted on its emitting side (a two-sided light picks
//! a side first); the sky emits through a disk covering the scene's
//! bounding sphere, from a uniform direction (or through the scene's
//! portals: `lights::portal`), and a directional light
//! through the same disk along its direction; a point light in a uniform
//! direction, a spot light uniformly within its cone (times its falloff). The
//! photon's flux is Φ/(pdf · paths). At each non-delta hit the photon is
//! stored: in the caustic map when every earlier bounce was specular and
//! there was one (L S+ D), else in the global map with probability 1/Q and
//! flux ×Q. Scattering samples the full BSDF (flux transport: no η²), and
//! Russian roulette keeps the flux close to constant: survival probability
//! max(β')/max(β), capped at 1. At most `MAX_PHOTON_BOUNCES` bounces.

use glam::Vec3;
use std::f32::consts::PI;

use super::MAX_PHOTON_BOUNCES;
use crate::bsdf::bsdf_sample;
use crate::bvh::{intersect_scene, Hit};
use crate::integrator::medium::{sample_in_media, trace_media, MediumStack};
use crate::geometry::ray::spawn_ray;
use crate::geometry::sphere::sphere_normal_and_point;
use crate::geometry::triangle::{triangle_normal, triangle_point};
use crate::geometry::Ray;
use crate::integrator::surface::surface_hit;
use crate::layout::{tags, Light, Photon, PhotonParams};
use crate::lights::{portal, select_light};
use crate::rng::{path_f32, path_uv, photon_dims as dims, photon_path_key, PathKey};
use crate::sampling::{cosine_hemisphere, onb, uniform_sphere, uniform_triangle};
use crate::scene_data::SceneData;

/// The two maps a photon can go to.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotonMap {
    Caustic,
    Global,
}

/// A uniform point on the disk of radius `r` that faces direction `d`,
/// behind the scene's bounding sphere (centre `c`): where photons from
/// infinity (the sky, environment maps, directional lights) start.
fn disk_origin(c: Vec3, r: f32, d: Vec3, u: f32, v: f32) -> Vec3 {
    let (t, b) = onb(d);
    let disk = cosine_hemisphere(u, v);
    c - d * r + (t * disk.x + b * disk.y) * r
}

/// A sky photon's start on the portals (numbers `pos` for the point,
/// `dir` for the direction) and its flux per unit `scale` (1 /
/// (selection probability × photons)); zero flux when rejected or hidden.
pub fn emit_through_portals(scene: &SceneData, light: &Light, pos: (f32, f32), dir: (f32, f32), scale: f32) -> (crate::geometry::Ray, Vec3) {
    let portals = &scene.portals;
    let (p, a) = portal::pick_portal(portals, pos.0);
    let y = portal::portal_point(p, a, pos.1);
    let n = Vec3::from(p.normal);
    let d = if dir.0 < 0.5 {
        -portal::sky_dir_sample(scene, light, 2.0 * dir.0, dir.1)
    } else {
        let l = cosine_hemisphere(2.0 * dir.0 - 1.0, dir.1);
        let (t, b) = onb(n);
        (t * l.x + b * l.y + n * l.z).normalize()
    };
    let ray = crate::geometry::Ray { origin: y, dir: d };
    let cos = d.dot(n);
    if !(cos > 0.0) {
        return (ray, Vec3::ZERO);
    }
    let pdf = 0.5 * (portal::sky_dir_pdf(scene, light, -d) + cos * std::f32::consts::FRAC_1_PI);
    if !(pdf > 0.0) || crate::bvh::occluded(scene, &crate::geometry::Ray { origin: y, dir: -d }, f32::MAX) {
        return (ray, Vec3::ZERO);
    }
    (ray, crate::lights::sky_radiance(scene, light, -d) * (cos * p.total_area / pdf * scale))
}

/// A photon's starting ray and flux.
/// `guide`: the pass's importance CDF (`guide::guided_numbers`; empty:
/// uniform shooting).
pub fn emit_photon(scene: &SceneData, params: &PhotonParams, key: PathKey, guide: &[f32]) -> (Ray, Vec3) {
    let (nums, weight) = super::guide::guided_numbers(key, guide);
    let (ray, flux) = emit_with(scene, params, &nums);
    (ray, flux * weight)
}

/// What one photon path of the pass carries of `light`'s power, per unit
/// of the power it is given: 1 / (the light's selection pdf × paths).
#[inline]
pub fn photon_scale(light: &Light, params: &PhotonParams) -> f32 {
    1.0 / (light.select_pdf * params.paths as f32)
}

/// The side an area light emits from, picked with its first direction
/// number `u`: a two-sided light takes its back for u ≥ 0.5 and `u`
/// rescaled to [0, 1) is left for the direction. Returns that number,
/// whether it is the back, and the emitting sides (1 or 2).
#[inline]
pub fn emitting_side(two_sided: bool, u: f32) -> (f32, bool, f32) {
    if !two_sided {
        (u, false, 1.0)
    } else if u < 0.5 {
        (u * 2.0, false, 2.0)
    } else {
        (2.0 * u - 1.0, true, 2.0)
    }
}

/// A photon's starting ray and flux from its emission numbers (light,
/// point (2), direction (2)).
fn emit_with(scene: &SceneData, params: &PhotonParams, nums: &[f32; 5]) -> (Ray, Vec3) {
    let u = |d: u32| nums[d as usize];
    let li = select_light(&scene.light_cdf, u(dims::LIGHT_SELECT));
    let light = &scene.lights[li as usize];
    let le = Vec3::from(light.emission);
    let scale = photon_scale(light, params);
    if light.kind == tags::LIGHT_SKY {
        // Travel along d; start on a disk of radius R facing d, behind the scene.
        let c = Vec3::new(params.scene_sphere[0], params.scene_sphere[1], params.scene_sphere[2]);
        let r = params.scene_sphere[3];
        if !scene.portals.is_empty() {
            return emit_through_portals(scene, light, (u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1)), (u(dims::LIGHT_DIR), u(dims::LIGHT_DIR + 1)), scale);
        }
        if light.prim != tags::NONE {
            // An environment map: the direction it arrives from by its own
            // distribution, flux L(ω)/pdf(ω) through the disk.
            let (w, pdf) = crate::lights::envmap::env_sample(&scene.env_data, u(dims::LIGHT_DIR), u(dims::LIGHT_DIR + 1));
            let d = -w;
            let o = disk_origin(c, r, d, u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1));
            let flux = if pdf > 0.0 { crate::lights::envmap::env_eval(&scene.env_data, w) * (PI * r * r / pdf * scale) } else { Vec3::ZERO };
            return (Ray { origin: o, dir: d }, flux);
        }
        let d = -uniform_sphere(u(dims::LIGHT_DIR), u(dims::LIGHT_DIR + 1));
        let o = disk_origin(c, r, d, u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1));
        return (Ray { origin: o, dir: d }, le * (PI * r * r * 4.0 * PI * scale));
    }
    match light.kind {
        tags::LIGHT_POINT => {
            let d = uniform_sphere(u(dims::LIGHT_DIR), u(dims::LIGHT_DIR + 1));
            return (Ray { origin: Vec3::from(light.position), dir: d }, le * (4.0 * PI * scale));
        }
        tags::LIGHT_SPOT => {
            let axis = Vec3::from(light.direction);
            let one_minus = 1.0 - light.cos_outer;
            let cos = 1.0 - u(dims::LIGHT_DIR) * one_minus;
            let sin = (1.0 - cos * cos).max(0.0).sqrt();
            let phi = 2.0 * PI * u(dims::LIGHT_DIR + 1);
            let (t, b) = onb(axis);
            let (sp, cp) = crate::trig::sin_cos(phi);
            let d = (t * (sin * cp) + b * (sin * sp) + axis * cos).normalize();
            let power = le * (crate::lights::spot_falloff(light, cos) * 2.0 * PI * one_minus * scale);
            return (Ray { origin: Vec3::from(light.position), dir: d }, power);
        }
        tags::LIGHT_DIRECTIONAL => {
            let d = Vec3::from(light.direction);
            let c = Vec3::new(params.scene_sphere[0], params.scene_sphere[1], params.scene_sphere[2]);
            let r = params.scene_sphere[3];
            let o = disk_origin(c, r, d, u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1));
            return (Ray { origin: o, dir: d }, le * (PI * r * r * scale));
        }
        _ => {}
    }
    let mut bary = (0.0, 0.0);
    let (p, n) = if light.kind == tags::LIGHT_TRIANGLE {
        let tri = &scene.triangles[light.prim as usize];
        let (b1, b2) = uniform_triangle(u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1));
        bary = (b1, b2);
        (triangle_point(tri, b1, b2), triangle_normal(tri))
    } else if light.kind == tags::LIGHT_DISK {
        crate::geometry::sphere::disk_point(&scene.spheres[light.prim as usize], u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1))
    } else {
        let s = &scene.spheres[light.prim as usize];
        let (n, p) = sphere_normal_and_point(s, Vec3::from(s.center) + uniform_sphere(u(dims::LIGHT_POS), u(dims::LIGHT_POS + 1)) * s.radius);
        (p, n)
    };
    let (ud, back, sides) = emitting_side(light.flags & tags::LIGHT_TWO_SIDED != 0, u(dims::LIGHT_DIR));
    let n = if back { -n } else { n };
    let l = cosine_hemisphere(ud.min(1.0), u(dims::LIGHT_DIR + 1));
    let (t, b) = onb(n);
    let d = (t * l.x + b * l.y + n * l.z).normalize();
    // Φ = π A Le per emitting side of a Lambertian emitter (Le at the
    // point for a textured emitter).
    let le = if scene.has_textures { crate::integrator::surface::emitted_at_point(scene, light, p, bary.0, bary.1) } else { le };
    (spawn_ray(p, n, d, scene.frame.cam_pos[3]), le * (PI * light.area * sides * scale))
}

/// `Frame::qmc_dims` for photon paths: Sobol sequences over a pass's
/// photons up to the end of bounce 1 (none with independent samples).
#[inline]
pub fn photon_qmc(scene: &SceneData) -> u32 {
    scene.frame.qmc_dims.min(dims::QMC_END)
}

/// A photon path between bounces (what [`trace_photon`] carries from one
/// bounce to the next, and the CPU's photon packets per lane).
#[derive(Clone, Copy, Debug)]
pub struct PhotonPath {
    pub key: PathKey,
    pub index: u32,
    pub ray: Ray,
    pub beta: Vec3,
    /// Every bounce so far was specular (a caustic path when it meets a
    /// diffuse surface after at least one).
    pub all_specular: bool,
    pub bounce: u32,
    pub rays: u32,
}

impl PhotonPath {
    /// Whether the path traces another ray.
    #[inline]
    pub fn goes_on(&self) -> bool {
        self.bounce < MAX_PHOTON_BOUNCES && !(self.beta.max_element() <= 0.0)
    }
}

/// Photon path `index` of the pass as emitted (guided by `guide`, empty:
/// uniform), before its first ray.
#[inline]
pub fn photon_start(scene: &SceneData, params: &PhotonParams, guide: &[f32], index: u32) -> PhotonPath {
    let key = photon_path_key(scene.frame.seed, params.pass_index, index, photon_qmc(scene));
    let (ray, beta) = emit_photon(scene, params, key, guide);
    PhotonPath { key, index, ray, beta, all_specular: true, bounce: 0, rays: 0 }
}

/// Traces photon path `index` of the pass (emission guided by `guide`,
/// empty: uniform) and hands every stored photon to `store`, in bounce
/// order.
pub fn trace_photon(scene: &SceneData, params: &PhotonParams, guide: &[f32], index: u32, store: &mut impl FnMut(PhotonMap, Photon)) -> u32 {
    let mut p = photon_start(scene, params, guide, index);
    // Lights sit in the camera's medium (scenes with media).
    let mut media = MediumStack::EMPTY;
    while p.goes_on() {
        let (key, bounce) = (p.key, p.bounce);
        let hit = if scene.has_media {
            // Free flights through fog (scenes with a scattering medium).
            let d = dims::MEDIUM + bounce * dims::PER_MEDIUM;
            let sample = scene.has_fog.then(|| (path_f32(key, d), path_f32(key, d + 1)));
            let before = p.beta;
            let m = trace_media(scene, &p.ray, &mut media, sample);
            p.beta *= m.tr;
            p.rays += m.rays;
            if let Some((x, medium)) = m.scatter {
                // A volume photon: stored in the global map with no normal
                // (no surface estimate takes it), then HG scattering.
                let base = dims::BOUNCE + bounce * dims::PER_BOUNCE;
                let id = index * MAX_PHOTON_BOUNCES + bounce;
                let dir = crate::sampling::oct_encode(-p.ray.dir);
                if path_f32(key, base + dims::STORE) * params.q < 1.0 {
                    store(PhotonMap::Global, Photon { pos: x.into(), id, power: (p.beta * params.q).into(), dir, normal: [0.0; 3], ..Default::default() });
                }
                // Roulette on the medium's albedo, as on a BSDF's.
                let q = (p.beta.max_element() / before.max_element()).min(1.0);
                if !(q > 0.0) || path_f32(key, base + dims::ROULETTE) >= q {
                    break;
                }
                p.beta /= q;
                let g = scene.media[medium as usize].phase_g;
                let (u, v) = path_uv(key, base + dims::BSDF_UV);
                let (wi, _) = crate::bsdf::phase::hg_sample(g, p.ray.dir, u, v);
                p.all_specular = false;
                p.ray = Ray { origin: x, dir: wi };
                p.bounce += 1;
                continue;
            }
            m.hit
        } else {
            p.rays += 1;
            intersect_scene(scene, &p.ray, f32::MAX)
        };
        if !photon_surface(scene, params, &mut p, &hit, &mut media, store) {
            break;
        }
    }
    p.rays
}

/// Photon path `p`'s bounce at `hit`, its ray's closest hit: stores the
/// photon (at a non-delta surface), samples the BSDF and plays the
/// roulette; false when the path ends there.
#[inline]
pub fn photon_surface(scene: &SceneData, params: &PhotonParams, p: &mut PhotonPath, hit: &Hit, media: &mut MediumStack, store: &mut impl FnMut(PhotonMap, Photon)) -> bool {
    if hit.prim == tags::NONE || p.beta.max_element() <= 0.0 {
        return false;
    }
    let (key, bounce, ray, beta) = (p.key, p.bounce, p.ray, p.beta);
    let s = surface_hit(scene, hit, ray.origin, ray.dir);
    let wo = -ray.dir;
    let cos_o = s.n.dot(wo);
    let n = if cos_o >= 0.0 { s.n } else { -s.n };
    let material = &crate::integrator::surface::material_at_hit(scene, &s);
    let base = dims::BOUNCE + bounce * dims::PER_BOUNCE;
    if !crate::bsdf::bsdf_is_delta(material) {
        store_surface_photon(p, params, s.p, n, wo, || path_f32(key, base + dims::STORE), store);
    }
    let ns = crate::integrator::surface::turned_shading_normal(&s, n);
    let (u, v) = path_uv(key, base + dims::BSDF_UV);
    let bs = if scene.has_media {
        sample_in_media(scene, media, s.material, material, ns, n, s.dpdu, wo, cos_o >= 0.0, false, u, v)
    } else {
        bsdf_sample(material, ns, s.dpdu, wo, cos_o >= 0.0, false, u, v)
    };
    if bs.pdf <= 0.0 || (bs.wi.dot(n) <= 0.0 && !crate::bsdf::bsdf_transmits(material)) {
        return false;
    }
    // Shading normals make the BSDF non-symmetric: the adjoint's factor.
    let adjoint = if ns == n { 1.0 } else { crate::integrator::surface::adjoint_shading_correction(n, ns, wo, bs.wi) };
    photon_roulette(p, beta * bs.weight * adjoint, path_f32(key, base + dims::ROULETTE), bs.delta, s.p, s.n, bs.wi, scene.frame.cam_pos[3])
}

/// Stores path `p`'s photon at a non-delta surface point `x` (normal `n`
/// on the photon's side, `wo` back along its ray): in the caustic map when
/// every earlier bounce was specular and there was one, else in the
/// global map with probability 1/Q (by the number `u_store`) and flux ×Q.
#[inline]
pub fn store_surface_photon(p: &PhotonPath, params: &PhotonParams, x: Vec3, n: Vec3, wo: Vec3, u_store: impl FnOnce() -> f32, store: &mut impl FnMut(PhotonMap, Photon)) {
    let id = p.index * MAX_PHOTON_BOUNCES + p.bounce;
    let dir = crate::sampling::oct_encode(wo);
    let photon = |power: Vec3| Photon { pos: x.into(), id, power: power.into(), dir, normal: n.into(), ..Default::default() };
    if p.all_specular && p.bounce > 0 {
        store(PhotonMap::Caustic, photon(p.beta));
    } else if u_store() * params.q < 1.0 {
        store(PhotonMap::Global, photon(p.beta * params.q));
    }
}

/// The end of a surface bounce: the Russian roulette (number `u`) on the
/// throughput `next` after it (survival max(β')/max(β), capped at 1),
/// then the new ray from `x` (geometric normal `ng`) along `wi`; false
/// when the path ends.
#[inline]
#[allow(clippy::too_many_arguments)]
pub fn photon_roulette(p: &mut PhotonPath, next: Vec3, u: f32, delta: bool, x: Vec3, ng: Vec3, wi: Vec3, scale: f32) -> bool {
    let q = (next.max_element() / p.beta.max_element()).min(1.0);
    if u >= q {
        return false;
    }
    p.beta = next / q;
    p.all_specular &= delta;
    p.ray = spawn_ray(x, ng, wi, scale);
    p.bounce += 1;
    true
}
