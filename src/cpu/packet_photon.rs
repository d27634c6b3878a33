//! The CPU photon tracer's driver for a job of photon paths: [`LANES`]
//! paths at a time, advanced bounce by bounce in stages (all closest
//! hits, then all surface bounces), a lane taking the job's next path as
//! soon as its own ends, as the camera paths do in `packet.rs`. Paths
//! start in SIMD lanes, eight at a time, where every light is a triangle
//! light ([`start_lanes`]); the bounces at diffuse, flat-shaded world
//! triangles (most of a room's walls) run in SIMD lanes
//! ([`diffuse_bounces`]); every other start and bounce goes through the
//! scalar code (`photon_start`, `photon_surface`), lane by lane.
//!
//! Each lane computes, operation for operation, what `trace_photon`
//! computes for its path (the same IEEE operations in the same order), so
//! the same photons are stored; each lane keeps its own in id order, and
//! the job hands them on merged by id, which is the order of one path at
//! a time (tests/suite/photon.rs compares the two bit for bit). Scenes
//! with media trace one path at a time (`trace_photon`): their free
//! flights are not staged.

use std::f32::consts::{FRAC_1_PI, PI};
use std::ops::Range;

use glam::Vec3;

use super::lanes::{cosine_about, lanes, rng, rng_uv, simd_dispatch, v3, Triangles, F, V};
use super::packet::LANES;
use crate::bvh::{intersect_scene, Hit};
use crate::integrator::medium::MediumStack;
use crate::integrator::photon::emit::{emitting_side, photon_roulette, photon_scale, photon_start, photon_surface, store_surface_photon, PhotonMap, PhotonPath};
use crate::geometry::ray::spawn_ray;
use crate::lights::select_light;
use crate::layout::{tags, Photon, PhotonParams};
use crate::rng::{photon_dims as dims, PathKey};
use crate::scene_data::SceneData;

/// Whether [`trace_paths`] serves the scene (no media).
pub fn applies(scene: &SceneData) -> bool {
    !scene.has_media
}

/// Traces photon paths `paths` of the pass (emission guided by `guide`,
/// empty: uniform), handing every stored photon to `store` in id order
/// (as `trace_photon` path after path would); returns the rays traced.
pub fn trace_paths(scene: &SceneData, params: &PhotonParams, guide: &[f32], paths: Range<u32>, store: &mut impl FnMut(PhotonMap, Photon)) -> u64 {
    debug_assert!(applies(scene));
    let simd_start = starts_in_simd(scene);
    let mut lane: [Option<PhotonPath>; LANES] = [None; LANES];
    // Paths emitted eight at a time: `queue[taken..queued]` are not yet
    // in a lane.
    let (mut queue, mut taken, mut queued) = ([None; LANES], 0usize, 0usize);
    let mut next = paths.start;
    let mut rays = 0u64;
    let mut hits = [Hit::miss(0.0); LANES];
    let mut media = MediumStack::EMPTY;
    // Each lane's photons, in id order (a lane takes its paths in order);
    // merged at the end.
    let mut stored: [Vec<(PhotonMap, Photon)>; LANES] = Default::default();
    loop {
        let mut any = false;
        for l in lane.iter_mut() {
            while l.is_none() && (taken < queued || next < paths.end) {
                if taken == queued {
                    let n = (paths.end - next).min(LANES as u32);
                    queue = if simd_start { start_lanes(scene, params, guide, next) } else { lanes(|i| Some(photon_start(scene, params, guide, next + i as u32))) };
                    (taken, queued, next) = (0, n as usize, next + n);
                }
                let p = queue[taken].take().unwrap();
                taken += 1;
                if p.goes_on() {
                    *l = Some(p);
                }
            }
            any |= l.is_some();
        }
        if !any {
            merge_by_id(&mut stored, store);
            return rays;
        }
        for (l, hit) in lane.iter_mut().zip(hits.iter_mut()) {
            if let Some(p) = l {
                p.rays += 1;
                *hit = intersect_scene(scene, &p.ray, f32::MAX);
            }
        }
        let served: [bool; LANES] = lanes(|i| lane[i].is_some() && served_in_simd(scene, &hits[i]));
        let on = if served.iter().any(|&s| s) { diffuse_bounces(scene, params, &mut lane, &hits, &served, &mut stored) } else { [false; LANES] };
        for i in 0..LANES {
            let Some(p) = &mut lane[i] else { continue };
            let goes = if served[i] { on[i] } else { photon_surface(scene, params, p, &hits[i], &mut media, &mut |m, ph| stored[i].push((m, ph))) };
            if !(goes && p.goes_on()) {
                rays += p.rays as u64;
                lane[i] = None;
            }
        }
    }
}

/// Hands the lanes' photons to `store` in id order (each lane's list is
/// in id order) and empties the lists.
fn merge_by_id(stored: &mut [Vec<(PhotonMap, Photon)>; LANES], store: &mut impl FnMut(PhotonMap, Photon)) {
    let mut head = [0usize; LANES];
    loop {
        let mut best = None;
        for l in 0..LANES {
            if let Some((_, p)) = stored[l].get(head[l]) {
                if best.is_none_or(|(_, id)| p.id < id) {
                    best = Some((l, p.id));
                }
            }
        }
        let Some((l, _)) = best else { break };
        let (m, p) = stored[l][head[l]];
        head[l] += 1;
        store(m, p);
    }
    stored.iter_mut().for_each(Vec::clear);
}

/// A hit [`diffuse_bounces`] serves: a diffuse, flat-shaded world
/// triangle in a scene without textures.
#[inline]
fn served_in_simd(scene: &SceneData, hit: &Hit) -> bool {
    if hit.prim as usize >= scene.triangles.len() || hit.inst != tags::NONE || scene.has_textures {
        return false;
    }
    let tri = &scene.triangles[hit.prim as usize];
    tri.flags & tags::FLAG_SHADING_NORMALS == 0 && scene.materials[tri.material as usize].kind == tags::MATERIAL_DIFFUSE
}

/// What [`bounce_geometry`] computes in lanes for a bounce at a diffuse
/// flat triangle.
struct Bounce {
    /// The hit point, the geometric normal, the normal turned to the
    /// photon's side, and the shading normal turned likewise.
    p: V,
    ng: V,
    n: V,
    ns: V,
    /// The cosine-sampled direction about `ns`, its pdf, and its cosine
    /// with `n`.
    wi: V,
    pdf: F,
    wn: F,
    /// The numbers that pick a global photon for the map and play the
    /// roulette.
    u_store: F,
    u_roulette: F,
}

/// `photon_surface` for the lanes with `served[i]` (a diffuse flat world
/// triangle at `hits[i]`): stores their photons and moves them on; true
/// where a lane's path goes on.
fn diffuse_bounces(scene: &SceneData, params: &PhotonParams, lane: &mut [Option<PhotonPath>; LANES], hits: &[Hit; LANES], served: &[bool; LANES], stored: &mut [Vec<(PhotonMap, Photon)>; LANES]) -> [bool; LANES] {
    let b = bounce_geometry(scene, lane, hits, served);
    let mut on = [false; LANES];
    for i in 0..LANES {
        if !served[i] {
            continue;
        }
        let Some(p) = &mut lane[i] else { continue };
        if p.beta.max_element() <= 0.0 {
            continue;
        }
        let wo = -p.ray.dir;
        let (x, n) = (b.p.at(i), b.n.at(i));
        store_surface_photon(p, params, x, n, wo, || b.u_store[i], &mut |m, ph| stored[i].push((m, ph)));
        // diffuse_sample's early out, then photon_surface's.
        if b.pdf[i] <= 0.0 || b.wn[i] <= 0.0 {
            continue;
        }
        let (ns, wi) = (b.ns.at(i), b.wi.at(i));
        let adjoint = if ns == n { 1.0 } else { crate::integrator::surface::adjoint_shading_correction(n, ns, wo, wi) };
        let m = &scene.materials[scene.triangles[hits[i].prim as usize].material as usize];
        let albedo = Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2]);
        on[i] = photon_roulette(p, p.beta * albedo * adjoint, b.u_roulette[i], false, x, b.ng.at(i), wi, scene.frame.cam_pos[3]);
    }
    on
}

simd_dispatch!("avx2,fma", fn bounce_geometry(scene: &SceneData, lane: &[Option<PhotonPath>; LANES], hits: &[Hit; LANES], served: &[bool; LANES]) -> Bounce = bounce_geometry_any);

/// `surface_hit` at a flat triangle, the turned normals, and
/// `diffuse_sample`'s direction, in lanes (a lane not served computes on
/// triangle 0, and its results are not used).
#[inline(always)]
fn bounce_geometry_any(scene: &SceneData, lane: &[Option<PhotonPath>; LANES], hits: &[Hit; LANES], served: &[bool; LANES]) -> Bounce {
    let tris = &scene.triangles;
    let prim: [usize; LANES] = lanes(|i| if served[i] { hits[i].prim as usize } else { 0 });
    let (hu, hv): (F, F) = (lanes(|i| hits[i].u), lanes(|i| hits[i].v));
    let hit_tris = Triangles::gather(tris, &prim);
    let (ng, p) = (hit_tris.normal(), hit_tris.point(&hu, &hv));
    let dir = v3(|i| lane[i].as_ref().map_or(Vec3::Z, |p| p.ray.dir));
    let wo = V { x: lanes(|i| -dir.x[i]), y: lanes(|i| -dir.y[i]), z: lanes(|i| -dir.z[i]) };
    let cos_o = ng.dot(&wo);
    let n = ng.neg_where(&lanes(|i| !(cos_o[i] >= 0.0)));
    // turned_shading_normal (the shading normal is the geometric one).
    let side = ng.dot(&n);
    let ns = ng.neg_where(&lanes(|i| !(side[i] >= 0.0)));
    let key: [PathKey; LANES] = lanes(|i| lane[i].as_ref().map_or(PathKey::default(), |p| p.key));
    let base: [u32; LANES] = lanes(|i| lane[i].as_ref().map_or(0, |p| dims::BOUNCE + p.bounce * dims::PER_BOUNCE));
    let u_store = rng(&key, &lanes(|i| base[i] + dims::STORE));
    let u_roulette = rng(&key, &lanes(|i| base[i] + dims::ROULETTE));
    let (u, v) = rng_uv(&key, &lanes(|i| base[i] + dims::BSDF_UV));
    // diffuse_sample.
    let (wi, z) = cosine_about(&ns, &u, &v);
    let pdf: F = lanes(|i| z[i] * FRAC_1_PI);
    let wn = wi.dot(&n);
    Bounce { p, ng, n, ns, wi, pdf, wn, u_store, u_roulette }
}

/// Whether [`start_lanes`] serves the scene's lights: triangle lights
/// only, without emission textures.
fn starts_in_simd(scene: &SceneData) -> bool {
    !scene.has_textures && !scene.lights.is_empty() && scene.lights.iter().all(|l| l.kind == tags::LIGHT_TRIANGLE)
}

simd_dispatch!("avx2,fma",
    /// `photon_start` for paths `first .. first + LANES` in lanes (a path
    /// past the job's end is computed and not used).
    fn start_lanes(scene: &SceneData, params: &PhotonParams, guide: &[f32], first: u32) -> [Option<PhotonPath>; LANES] = start_lanes_any
);

/// `emit_photon` at a triangle light (`emit_with`'s last branch), its
/// numbers by `guide::guided_numbers`, in lanes.
#[inline(always)]
fn start_lanes_any(scene: &SceneData, params: &PhotonParams, guide: &[f32], first: u32) -> [Option<PhotonPath>; LANES] {
    let tris = &scene.triangles;
    let qmc = crate::integrator::photon::emit::photon_qmc(scene);
    let key: [PathKey; LANES] = lanes(|i| crate::rng::photon_path_key(scene.frame.seed, params.pass_index, first + i as u32, qmc));
    // guided_numbers: uniform numbers, or the guide's.
    let (mut u, mut weight) = ([[0f32; LANES]; 5], [1f32; LANES]);
    if guide.is_empty() {
        u[0] = rng(&key, &[dims::LIGHT_SELECT; LANES]);
        (u[1], u[2]) = rng_uv(&key, &[dims::LIGHT_POS; LANES]);
        (u[3], u[4]) = rng_uv(&key, &[dims::LIGHT_DIR; LANES]);
    } else {
        for i in 0..LANES {
            let (n, w) = crate::integrator::photon::guide::guided_numbers(key[i], guide);
            (0..5).for_each(|d| u[d][i] = n[d]);
            weight[i] = w;
        }
    }
    let li: [usize; LANES] = lanes(|i| select_light(&scene.light_cdf, u[0][i]) as usize);
    let prim: [usize; LANES] = lanes(|i| scene.lights[li[i]].prim as usize);
    let light_tris = Triangles::gather(tris, &prim);
    // uniform_triangle, triangle_point, triangle_normal.
    let su: F = lanes(|i| u[1][i].sqrt());
    let (b1, b2): (F, F) = (lanes(|i| 1.0 - su[i]), lanes(|i| u[2][i] * su[i]));
    let (p, ng) = (light_tris.point(&b1, &b2), light_tris.normal());
    let side = lanes(|i| emitting_side(scene.lights[li[i]].flags & tags::LIGHT_TWO_SIDED != 0, u[3][i]));
    let (ud, back): (F, [bool; LANES]) = (lanes(|i| side[i].0), lanes(|i| side[i].1));
    let n = ng.neg_where(&back);
    // cosine_hemisphere(min(ud, 1), u4) about n.
    let uc: F = lanes(|i| ud[i].min(1.0));
    let (d, _) = cosine_about(&n, &uc, &u[4]);
    lanes(|i| {
        let light = &scene.lights[li[i]];
        // Φ = π A Le per emitting side of a Lambertian emitter.
        let flux = Vec3::from(light.emission) * (PI * light.area * side[i].2 * photon_scale(light, params));
        let ray = spawn_ray(p.at(i), n.at(i), d.at(i), scene.frame.cam_pos[3]);
        Some(PhotonPath { key: key[i], index: first + i as u32, ray, beta: flux * weight[i], all_specular: true, bounce: 0, rays: 0 })
    })
}
