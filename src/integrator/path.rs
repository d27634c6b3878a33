//! Unidirectional path tracing with next-event estimation on area lights and
//! the sky, combined with BSDF sampling by multiple importance sampling (power
//! heuristic, Veach 1997), Russian roulette from depth 5, no clamping. At a
//! delta vertex (mirror, dielectric) there is no light sampling, and the
//! emission found after a delta bounce counts with weight 1.
//! `max_depth` counts as in Mitsuba 3: 1 = emitters seen directly, 2 = direct
//! lighting, 65 = up to 64 scattering events.
//!
//! Written as the WGSL kernel runs it (`shaders/integrator/path.wgsl`): a
//! path is a [`PathState`] advanced by [`path_step`], one bounce a step (the
//! megakernel loops over steps; the wavefront variant runs one step per
//! dispatch); flat arrays, tag dispatch, RNG dimensions fixed per bounce.

use glam::Vec3;

use crate::bsdf::{bsdf_eval, bsdf_is_delta, bsdf_pdf, bsdf_sample, bsdf_transmits};
use crate::bvh::{intersect_scene, occluded};
use crate::bsdf::phase::{hg_phase, hg_sample};
use crate::integrator::medium::{current_medium, sample_in_media, shadow_transmittance, trace_media, MediumStack};
use crate::camera::camera_ray;
use crate::geometry::ray::{shadow_tmax, spawn_ray};
use crate::layout::tags;
use crate::lights::{area_light_pdf, emits_towards, sample_light, sky_light_pdf, sky_radiance};
use crate::rng::{dims, path_f32, path_key, path_uv, PathKey};
use crate::sampling::power_heuristic;
use crate::scene_data::SceneData;

/// Russian roulette starts once a path has this many scattering events.
pub const RR_DEPTH: u32 = 5;
/// Shadow rays stop this fraction short of the sampled light point.
pub const SHADOW_EPS: f32 = 1e-4;

pub use super::surface::{emitted_at, material_at_hit, surface_hit, turned_shading_normal, SurfaceHit};

/// The state of one path between bounces: what the megakernel keeps in
/// registers and the wavefront variant in a buffer (`PathState` in WGSL).
#[derive(Clone, Copy, Debug)]
pub struct PathState {
    pub key: PathKey,
    pub ray: crate::geometry::Ray,
    pub radiance: Vec3,
    pub beta: Vec3,
    pub prev_pdf: f32,
    /// The last bounce sampled a delta lobe: emission then counts fully.
    pub prev_delta: bool,
    pub rays: u32,
    pub depth: u32,
    pub done: bool,
    /// The dielectrics the ray is inside (scenes with media only).
    pub media: MediumStack,
}

/// A path's state at the camera.
pub fn path_start(scene: &SceneData, px: u32, py: u32, sample: u32) -> PathState {
    let f = &scene.frame;
    let key = path_key(f.seed, py * f.width + px, sample, f.qmc_dims.min(dims::QMC_END));
    let (jx, jy) = path_uv(key, dims::PIXEL);
    PathState {
        key,
        ray: camera_ray(f, px as f32 + jx, py as f32 + jy),
        radiance: Vec3::ZERO,
        beta: Vec3::ONE,
        prev_pdf: 0.0,
        prev_delta: false,
        rays: 0,
        depth: 0,
        done: false,
        media: MediumStack::EMPTY,
    }
}

/// One bounce: trace the ray, add emission (MIS-weighted), then next-event
/// estimation and BSDF sampling for the next ray; sets `done` at the end.
/// The CPU's packet driver (`cpu::render`) runs the same three parts,
/// [`path_shade`], the shadow ray and [`path_continue`], for several paths
/// at a time, stage by stage.
#[inline(always)]
pub fn path_step(scene: &SceneData, st: &mut PathState) {
    let hit = path_trace(scene, st);
    let Some((v, shadow)) = path_shade(scene, st, &hit) else { return };
    if let Some(sh) = shadow {
        shadow_light(scene, st, &sh);
    }
    path_continue(scene, st, &v);
}

/// The path's next hit. In a scene with media, through skipped interfaces
/// and attenuated by the media on the way (`integrator::medium`).
#[inline(always)]
pub fn path_trace(scene: &SceneData, st: &mut PathState) -> crate::bvh::Hit {
    if scene.has_media {
        // Free flights through scattering media (scenes with fog only).
        let d = dims::MEDIUM + st.depth * dims::PER_MEDIUM;
        let sample = scene.has_fog.then(|| path_uv(st.key, d));
        let m = trace_media(scene, &st.ray, &mut st.media, sample);
        st.beta *= m.tr;
        st.rays += m.rays;
        if m.scatter.is_some() {
            return crate::bvh::Hit { inst: tags::INST_VOLUME, ..m.hit };
        }
        return m.hit;
    }
    st.rays += 1;
    intersect_scene(scene, &st.ray, f32::MAX)
}

/// Adds a shadow ray's light unless something blocks it (in a scene with
/// media: times the media's transmittance along it).
#[inline(always)]
pub fn shadow_light(scene: &SceneData, st: &mut PathState, sh: &Shadow) {
    if scene.has_media {
        let (tr, rays) = shadow_transmittance(scene, &sh.ray, sh.tmax, &st.media);
        st.rays += rays - 1;
        st.radiance += sh.radiance * tr;
    } else if !occluded(scene, &sh.ray, sh.tmax) {
        st.radiance += sh.radiance;
    }
}

/// A path's scattering vertex between its shadow ray and its BSDF sample.
#[derive(Clone, Copy, Debug)]
pub struct Vertex {
    pub p: Vec3,
    /// The geometric normal (as the surface gives it) and turned towards wo.
    pub ng: Vec3,
    pub n: Vec3,
    /// The shading normal on `n`'s side.
    pub ns: Vec3,
    pub dpdu: Vec3,
    pub wo: Vec3,
    pub front: bool,
    pub material: u32,
    /// Material `material` with its textures evaluated at `p`.
    pub mat: crate::layout::Material,
    /// A scattering event in this medium (then no surface: `material` is
    /// `tags::NONE`), or `tags::NONE`.
    pub medium: u32,
}

/// Next-event estimation's shadow ray and what it adds when nothing blocks it.
#[derive(Clone, Copy, Debug)]
pub struct Shadow {
    pub ray: crate::geometry::Ray,
    pub tmax: f32,
    pub radiance: Vec3,
}

/// The bounce at `hit` of the path's ray up to its shadow ray: emission
/// (MIS-weighted) added, the light sampled. `None` when the path ends here
/// (a miss, or `max_depth`).
#[inline(always)]
pub fn path_shade(scene: &SceneData, st: &mut PathState, hit: &crate::bvh::Hit) -> Option<(Vertex, Option<Shadow>)> {
    let f = &scene.frame;
    let key = st.key;
    let ray = st.ray;
    let depth = st.depth;
    if hit.inst == tags::INST_VOLUME {
        return volume_shade(scene, st, hit.t);
    }
    if hit.prim == tags::NONE {
        if f.sky_light != tags::NONE {
            let sky = &scene.lights[f.sky_light as usize];
            let w = if depth == 0 || st.prev_delta { 1.0 } else { power_heuristic(st.prev_pdf, sky_light_pdf(scene, sky, ray.origin, ray.dir)) };
            st.radiance += st.beta * sky_radiance(scene, sky, ray.dir) * w;
        }
        st.done = true;
        return None;
    }
    let s = surface_hit(scene, hit, ray.origin, ray.dir);
    let wo = -ray.dir;
    let cos_o = s.n.dot(wo);
    if scene.has_textures && s.light != tags::NONE {
        add_emitted(scene, st, s.light, hit.t, cos_o, emitted_at(scene, &scene.lights[s.light as usize], &s));
    } else {
        add_emission(scene, st, s.light, hit.t, cos_o);
    }
    if depth + 1 >= f.max_depth {
        st.done = true;
        return None;
    }
    let n = if cos_o >= 0.0 { s.n } else { -s.n };
    // BSDFs see the shading normal; the geometric one decides which side a
    // direction is on (no light through the surface from a shading normal).
    let ns = turned_shading_normal(&s, n);
    let material = &material_at_hit(scene, &s);
    let base = dims::BOUNCE + depth * dims::PER_BOUNCE;
    let v = Vertex { p: s.p, ng: s.n, n, ns, dpdu: s.dpdu, wo, front: cos_o >= 0.0, material: s.material, mat: *material, medium: tags::NONE };

    // Next-event estimation (never at a delta vertex: it would see nothing).
    let mut shadow = None;
    if f.num_lights > 0 && !bsdf_is_delta(material) {
        let (lu, lv) = path_uv(key, base + dims::LIGHT_UV);
        let ls = sample_light(scene, s.p, path_f32(key, base + dims::LIGHT_SELECT), lu, lv);
        if ls.pdf > 0.0 && ls.wi.dot(n) > 0.0 {
            let fv = bsdf_eval(material, ns, s.dpdu, wo, ls.wi);
            if fv.max_element() > 0.0 {
                st.rays += 1;
                let w = if ls.delta { 1.0 } else { power_heuristic(ls.pdf, bsdf_pdf(material, ns, s.dpdu, wo, ls.wi)) };
                let ray = spawn_ray(s.p, s.n, ls.wi, scene.frame.cam_pos[3]);
                let tmax = shadow_tmax(s.p, ray.origin, ls.dist, SHADOW_EPS);
                shadow = Some(Shadow { ray, tmax, radiance: st.beta * fv * ls.radiance * (w / ls.pdf) });
            }
        }
    }
    Some((v, shadow))
}

/// A scattering event at distance `t` along the path's ray, in the medium
/// that fills the space there: next-event estimation with the phase
/// function (MIS against phase sampling), as at a surface.
fn volume_shade(scene: &SceneData, st: &mut PathState, t: f32) -> Option<(Vertex, Option<Shadow>)> {
    let f = &scene.frame;
    let p = st.ray.origin + st.ray.dir * t;
    if st.depth + 1 >= f.max_depth {
        st.done = true;
        return None;
    }
    let medium = current_medium(scene, &st.media);
    let g = scene.media[medium as usize].phase_g;
    let base = dims::BOUNCE + st.depth * dims::PER_BOUNCE;
    let v = Vertex { p, ng: Vec3::ZERO, n: Vec3::ZERO, ns: Vec3::ZERO, dpdu: Vec3::ZERO, wo: -st.ray.dir, front: true, material: tags::NONE, mat: Default::default(), medium };
    let mut shadow = None;
    if f.num_lights > 0 {
        let key = st.key;
        let (lu, lv) = path_uv(key, base + dims::LIGHT_UV);
        let ls = sample_light(scene, p, path_f32(key, base + dims::LIGHT_SELECT), lu, lv);
        let fp = hg_phase(g, st.ray.dir.dot(ls.wi));
        if ls.pdf > 0.0 && fp > 0.0 {
            st.rays += 1;
            let w = if ls.delta { 1.0 } else { power_heuristic(ls.pdf, fp) };
            let ray = crate::geometry::Ray { origin: p, dir: ls.wi };
            shadow = Some(Shadow { ray, tmax: shadow_tmax(p, p, ls.dist, SHADOW_EPS), radiance: st.beta * fp * ls.radiance * (w / ls.pdf) });
        }
    }
    Some((v, shadow))
}

/// The rest of the bounce after its shadow ray: BSDF sampling of the next
/// ray, Russian roulette.
#[inline(always)]
pub fn path_continue(scene: &SceneData, st: &mut PathState, v: &Vertex) {
    if v.medium != tags::NONE {
        // Phase sampling: the HG sampler is exact (weight 1).
        let base = dims::BOUNCE + st.depth * dims::PER_BOUNCE;
        let g = scene.media[v.medium as usize].phase_g;
        let (hu, hv) = path_uv(st.key, base + dims::BSDF_UV);
        let (wi, pdf) = hg_sample(g, -v.wo, hu, hv);
        st.prev_pdf = pdf;
        st.prev_delta = false;
        st.ray = crate::geometry::Ray { origin: v.p, dir: wi };
        st.depth += 1;
        russian_roulette(st, base);
        return;
    }
    let key = st.key;
    let material = &v.mat;
    let base = dims::BOUNCE + st.depth * dims::PER_BOUNCE;
    let (u, w) = path_uv(key, base + dims::BSDF_UV);
    let bs = if scene.has_media {
        sample_in_media(scene, &mut st.media, v.material, material, v.ns, v.n, v.dpdu, v.wo, v.front, true, u, w)
    } else {
        bsdf_sample(material, v.ns, v.dpdu, v.wo, v.front, true, u, w)
    };
    if bs.pdf <= 0.0 || (bs.wi.dot(v.n) <= 0.0 && !bsdf_transmits(material)) {
        st.done = true;
        return;
    }
    st.beta *= bs.weight;
    st.prev_pdf = bs.pdf;
    st.prev_delta = bs.delta;
    st.ray = spawn_ray(v.p, v.ng, bs.wi, scene.frame.cam_pos[3]);
    st.depth += 1;
    russian_roulette(st, base);
}

/// The emission of area light `light` (`tags::NONE`: none) that the path's
/// ray found at distance `t`, seen under cos θ = `cos_o`, MIS-weighted
/// against light sampling unless it is the camera's or a delta bounce's.
#[inline(always)]
pub fn add_emission(scene: &SceneData, st: &mut PathState, light: u32, t: f32, cos_o: f32) {
    if light == tags::NONE {
        return;
    }
    add_emitted(scene, st, light, t, cos_o, Vec3::from(scene.lights[light as usize].emission));
}

/// [`add_emission`] of radiance `le` (a textured emitter's at the hit).
#[inline(always)]
pub fn add_emitted(scene: &SceneData, st: &mut PathState, light: u32, t: f32, cos_o: f32, le: Vec3) {
    if !emits_towards(&scene.lights[light as usize], cos_o) {
        return;
    }
    let light = &scene.lights[light as usize];
    let w = if st.depth == 0 || st.prev_delta { 1.0 } else { power_heuristic(st.prev_pdf, area_light_pdf(scene, light, st.ray.origin, t, cos_o.abs())) };
    st.radiance += st.beta * le * w;
}

/// Russian roulette once the path has `RR_DEPTH` scattering events (after
/// the bounce whose dimensions start at `base`): survival with probability
/// min(max β, 0.95), and β divided by it.
#[inline(always)]
pub fn russian_roulette(st: &mut PathState, base: u32) {
    if st.depth >= RR_DEPTH {
        let q = st.beta.max_element().min(0.95);
        if path_f32(st.key, base + dims::ROULETTE) >= q {
            st.done = true;
            return;
        }
        st.beta /= q;
    }
}

/// Radiance of one path through image position (x, y) and how many rays it cast.
pub fn trace_path(scene: &SceneData, px: u32, py: u32, sample: u32) -> (Vec3, u32) {
    let mut st = path_start(scene, px, py, sample);
    while !st.done {
        path_step(scene, &mut st);
    }
    (st.radiance, st.rays)
}
