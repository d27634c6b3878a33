//! The shading stages of the packet driver (`packet.rs`) for all
//! [`LANES`] paths at once, in SIMD, for scenes whose surfaces are all
//! diffuse triangles (flat-shaded, uninstanced) lit only by triangle area
//! lights, like the Cornell box and the throughput bench's bunny.
//!
//! Each lane computes, operation for operation, what `path_shade` and
//! `path_continue` compute for one path (the same IEEE additions,
//! multiplications, divisions and square roots in the same order, glam's
//! formulas for dot, cross and normalize written out, libm's sine and
//! cosine per lane), so the image is the same bits as the scalar path
//! tracer's (tests/suite/cpu.rs compares them). Written as loops over lane
//! arrays, which the compiler turns into vector instructions (AVX2 where
//! the processor has it: [`shade`] and [`advance`] dispatch at run time).
//! Rare events (a path that hits a light, the Russian roulette's draw)
//! use the same code per lane.

use std::f32::consts::FRAC_1_PI;

use glam::Vec3;

use super::lanes::{cosine_about, lanes, rng, rng_uv, simd_dispatch, v3, Triangles, F, V};
use super::packet::LANES;
use crate::bvh::Hit;
use crate::geometry::ray::{shadow_tmax, spawn_ray};
use crate::integrator::path::{add_emission, russian_roulette, PathState, Shadow, SHADOW_EPS};
use crate::layout::tags;
use crate::lights::select_light;
use crate::rng::{dims, PathKey};
use crate::scene_data::SceneData;

/// `power_heuristic(a[i], b[i])` per lane: the same division (of the
/// smaller pdf by the larger) and the same result as its branches.
#[inline(always)]
fn power_heuristics(a: &F, b: &F) -> F {
    let ge: [bool; LANES] = lanes(|i| a[i] >= b[i]);
    let num: F = lanes(|i| if ge[i] { b[i] } else { a[i] });
    let den: F = lanes(|i| if ge[i] { a[i] } else { b[i] });
    let r: F = lanes(|i| num[i] / den[i]);
    let rr: F = lanes(|i| r[i] * r[i]);
    // Both quotients in every lane, then the one its branch takes: the
    // divisions vectorize, and each lane keeps its own answer.
    let one: F = lanes(|i| 1.0 / (1.0 + rr[i]));
    let frac: F = lanes(|i| rr[i] / (1.0 + rr[i]));
    lanes(|i| if ge[i] { if a[i] == 0.0 { 0.0 } else { one[i] } } else { frac[i] })
}

/// `select_light(cdf, u[i])` per lane. The CDF is non-decreasing (a
/// normalised running sum), so the binary search's answer, the first
/// index below the last whose entry exceeds u, is the count of entries
/// below the last that do not; counted in lanes for a few lights.
#[inline(always)]
fn select_lights(cdf: &[f32], u: &F) -> [usize; LANES] {
    if cdf.len() > 16 {
        return lanes(|i| select_light(cdf, u[i]) as usize);
    }
    let mut n = [0usize; LANES];
    for &c in &cdf[..cdf.len() - 1] {
        for i in 0..LANES {
            n[i] += (c <= u[i]) as usize;
        }
    }
    debug_assert!((0..LANES).all(|i| n[i] == select_light(cdf, u[i]) as usize));
    n
}

/// True when every surface of the scene is a diffuse, flat-shaded world
/// triangle and every light a triangle light, with no sky: then [`shade`]
/// and [`advance`] serve every path.
pub fn applies(scene: &SceneData) -> bool {
    let f = &scene.frame;
    scene.spheres.is_empty()
        && scene.instances.is_empty()
        && scene.csgs.is_empty()
        && f.sky_light == tags::NONE
        && f.num_lights > 0
        && !scene.has_media
        && !scene.has_textures
        && scene.materials.iter().all(|m| m.kind == tags::MATERIAL_DIFFUSE)
        && scene.lights.iter().all(|l| l.kind == tags::LIGHT_TRIANGLE)
        && scene.triangles.iter().all(|t| t.flags & tags::FLAG_SHADING_NORMALS == 0)
}

/// The lanes' scattering vertices between [`shade`] and [`advance`].
pub struct Vertices {
    p: V,
    ng: V,
    n: V,
    ns: V,
    albedo: V,
}

impl Vertices {
    pub fn new() -> Self {
        let z = V { x: [0.0; LANES], y: [0.0; LANES], z: [0.0; LANES] };
        Vertices { p: z, ng: z, n: z, ns: z, albedo: z }
    }
}

impl Default for Vertices {
    fn default() -> Self {
        Self::new()
    }
}

simd_dispatch!("avx2",
    /// `path_shade` for the lanes with `live[i]` (their ray traced to
    /// `hits[i]`): `cont[i]` says whether lane i goes on to [`advance`],
    /// `shadows[i]` its shadow ray.
    pub fn shade(scene: &SceneData, st: &mut [Option<(usize, PathState)>; LANES], hits: &[Hit; LANES], vx: &mut Vertices, cont: &mut [bool; LANES], shadows: &mut [Option<Shadow>; LANES]) = shade_any
);

simd_dispatch!("avx2,fma",
    /// [`path_continue`](crate::integrator::path::path_continue) for the lanes with `cont[i]`.
    pub fn advance(scene: &SceneData, st: &mut [Option<(usize, PathState)>; LANES], vx: &Vertices, cont: &[bool; LANES]) = advance_any
);

#[inline(always)]
fn shade_any(scene: &SceneData, st: &mut [Option<(usize, PathState)>; LANES], hits: &[Hit; LANES], vx: &mut Vertices, cont: &mut [bool; LANES], shadows: &mut [Option<Shadow>; LANES]) {
    let f = &scene.frame;
    let tris = &scene.triangles;
    // Lanes that hit something; a missing lane computes on triangle 0.
    let live: [bool; LANES] = lanes(|i| st[i].is_some() && hits[i].prim != tags::NONE);
    for i in 0..LANES {
        cont[i] = false;
        shadows[i] = None;
        if let Some((_, s)) = &mut st[i] {
            if hits[i].prim == tags::NONE {
                // No sky in these scenes: a miss ends the path.
                s.done = true;
            }
        }
    }
    if !live.iter().any(|&l| l) {
        return;
    }
    let prim: [usize; LANES] = lanes(|i| if live[i] { hits[i].prim as usize } else { 0 });
    let (hu, hv): (F, F) = (lanes(|i| hits[i].u), lanes(|i| hits[i].v));
    let hit_tris = Triangles::gather(tris, &prim);
    let (ng, p) = (hit_tris.normal(), hit_tris.point(&hu, &hv));
    let dir = v3(|i| st[i].as_ref().map_or(Vec3::Z, |(_, s)| s.ray.dir));
    let wo = V { x: lanes(|i| -dir.x[i]), y: lanes(|i| -dir.y[i]), z: lanes(|i| -dir.z[i]) };
    let cos_o = ng.dot(&wo);
    for i in 0..LANES {
        let Some((_, s)) = &mut st[i] else { continue };
        if !live[i] {
            continue;
        }
        // Emission (rare: the path found a light), as path_shade adds it.
        add_emission(scene, s, tris[prim[i]].light, hits[i].t, cos_o[i]);
        if s.depth + 1 >= f.max_depth {
            s.done = true;
        } else {
            cont[i] = true;
        }
    }
    let turn: [bool; LANES] = lanes(|i| !(cos_o[i] >= 0.0));
    let n = ng.neg_where(&turn);
    let side = ng.dot(&n);
    let ns = ng.neg_where(&lanes(|i| !(side[i] >= 0.0)));

    // Next-event estimation on the triangle lights.
    let key: [PathKey; LANES] = lanes(|i| st[i].as_ref().map_or(PathKey::default(), |(_, s)| s.key));
    let base: [u32; LANES] = lanes(|i| st[i].as_ref().map_or(0, |(_, s)| dims::BOUNCE + s.depth * dims::PER_BOUNCE));
    let u_sel = rng(&key, &lanes(|i| base[i] + dims::LIGHT_SELECT));
    let (lu, lv) = rng_uv(&key, &lanes(|i| base[i] + dims::LIGHT_UV));
    let light = select_lights(&scene.light_cdf, &u_sel);
    let ltri: [usize; LANES] = lanes(|i| scene.lights[light[i]].prim as usize);
    let light_tris = Triangles::gather(tris, &ltri);
    // uniform_triangle.
    let su: F = lanes(|i| lu[i].sqrt());
    let (b1, b2): (F, F) = (lanes(|i| 1.0 - su[i]), lanes(|i| lv[i] * su[i]));
    let (x, nl) = (light_tris.point(&b1, &b2), light_tris.normal());
    let d = x.sub(&p);
    let d2 = d.dot(&d);
    let dist: F = lanes(|i| d2[i].sqrt());
    let wi = V { x: lanes(|i| d.x[i] / dist[i]), y: lanes(|i| d.y[i] / dist[i]), z: lanes(|i| d.z[i] / dist[i]) };
    let two: [bool; LANES] = lanes(|i| scene.lights[light[i]].flags & tags::LIGHT_TWO_SIDED != 0);
    let cl = nl.dot(&wi);
    let cos_l: F = lanes(|i| if two[i] { (-cl[i]).abs() } else { -cl[i] });
    let sel: F = lanes(|i| scene.lights[light[i]].select_pdf);
    let area: F = lanes(|i| scene.lights[light[i]].area);
    let lpdf_any: F = lanes(|i| sel[i] * d2[i] / (cos_l[i] * area[i]));
    let lpdf: F = lanes(|i| if cos_l[i] <= 0.0 || d2[i] == 0.0 { 0.0 } else { lpdf_any[i] });
    let wn = wi.dot(&n);
    let c = ns.dot(&wi);
    let albedo = v3(|i| {
        let m = &scene.materials[tris[prim[i]].material as usize];
        Vec3::new(m.albedo[0], m.albedo[1], m.albedo[2])
    });
    // diffuse_eval: albedo · (c/π) for c > 0.
    let k: F = lanes(|i| FRAC_1_PI * c[i]);
    let fv = V {
        x: lanes(|i| if c[i] <= 0.0 { 0.0 } else { albedo.x[i] * k[i] }),
        y: lanes(|i| if c[i] <= 0.0 { 0.0 } else { albedo.y[i] * k[i] }),
        z: lanes(|i| if c[i] <= 0.0 { 0.0 } else { albedo.z[i] * k[i] }),
    };
    // diffuse_pdf and the power heuristic.
    let bpdf: F = lanes(|i| c[i].max(0.0) * FRAC_1_PI);
    let w = power_heuristics(&lpdf, &bpdf);
    for i in 0..LANES {
        if !cont[i] || !(lpdf[i] > 0.0 && wn[i] > 0.0) {
            continue;
        }
        let fvi = fv.at(i);
        if !(fvi.max_element() > 0.0) {
            continue;
        }
        let Some((_, s)) = &mut st[i] else { continue };
        s.rays += 1;
        let w = w[i];
        let e = Vec3::from(scene.lights[light[i]].emission);
        let ray = spawn_ray(p.at(i), ng.at(i), wi.at(i), scene.frame.cam_pos[3]);
        let tmax = shadow_tmax(p.at(i), ray.origin, dist[i], SHADOW_EPS);
        shadows[i] = Some(Shadow { ray, tmax, radiance: s.beta * fvi * e * (w / lpdf[i]) });
    }
    *vx = Vertices { p, ng, n, ns, albedo };
}

#[inline(always)]
fn advance_any(scene: &SceneData, st: &mut [Option<(usize, PathState)>; LANES], vx: &Vertices, cont: &[bool; LANES]) {
    let key: [PathKey; LANES] = lanes(|i| st[i].as_ref().map_or(PathKey::default(), |(_, s)| s.key));
    let base: [u32; LANES] = lanes(|i| st[i].as_ref().map_or(0, |(_, s)| dims::BOUNCE + s.depth * dims::PER_BOUNCE));
    let (u, v) = rng_uv(&key, &lanes(|i| base[i] + dims::BSDF_UV));
    let (wi, z) = cosine_about(&vx.ns, &u, &v);
    let pdf: F = lanes(|i| z[i] * FRAC_1_PI);
    let wn = wi.dot(&vx.n);
    for i in 0..LANES {
        if !cont[i] {
            continue;
        }
        let Some((_, s)) = &mut st[i] else { continue };
        if pdf[i] <= 0.0 || wn[i] <= 0.0 {
            s.done = true;
            continue;
        }
        s.beta *= vx.albedo.at(i);
        s.prev_pdf = pdf[i];
        s.prev_delta = false;
        s.ray = spawn_ray(vx.p.at(i), vx.ng.at(i), wi.at(i), scene.frame.cam_pos[3]);
        s.depth += 1;
        russian_roulette(s, base[i]);
    }
}
