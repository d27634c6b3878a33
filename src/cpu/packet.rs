//! The CPU path tracer's tile driver: [`LANES`] paths at a time, advanced
//! bounce by bounce in stages (all closest hits, then all shading up to the
//! shadow rays, then all shadow rays, then all BSDF samples), a lane taking
//! the tile's next path as soon as its own ends. Each stage runs the same
//! functions as `integrator::path::path_step` (`path_shade`, `occluded`,
//! `path_continue`) on independent paths, so the processor overlaps their
//! long chains of divisions and square roots instead of waiting on one
//! path's; each path computes exactly what `trace_path` computes, and the
//! image is the same bits (tests/suite/cpu.rs compares them).

use glam::Vec3;

use super::render::{add_sample, Tile};
use crate::bvh::Hit;
use crate::integrator::path::{path_continue, path_shade, path_start, path_trace, shadow_light, PathState, Shadow, Vertex};
use crate::scene_data::SceneData;

/// Paths in flight per thread.
pub const LANES: usize = 8;

/// Samples `s0 .. s0 + n` of every pixel of `t`, summed per pixel in sample
/// order (the [`super::render::TileFn`] of the path tracer). `simd`: the
/// scene is one for the SIMD stages (`packet_diffuse::applies`, decided
/// once per render by the caller).
pub fn path_tile(scene: &SceneData, simd: bool, t: Tile, s0: u32, n: u32) -> (Vec<[[f32; 4]; 2]>, u64) {
    let (tw, th) = (t.x1 - t.x0, t.y1 - t.y0);
    let total = (tw * th * n) as usize;
    // Path j is pixel j / n (row by row), sample s0 + j % n.
    let mut results = vec![(Vec3::ZERO, 0u32); total];
    let start = |j: usize| {
        let (pixel, k) = (j as u32 / n, j as u32 % n);
        path_start(scene, t.x0 + pixel % tw, t.y0 + pixel / tw, s0 + k)
    };
    let mut lanes: [Option<(usize, PathState)>; LANES] = [None; LANES];
    let mut next = 0usize;
    let mut hits = [Hit::miss(0.0); LANES];
    // Between the stages: which lanes go on to BSDF sampling, their shadow
    // rays, and their vertices (per lane for the scalar stages, in lanes
    // for the SIMD ones).
    let mut cont = [false; LANES];
    let mut shadows: [Option<Shadow>; LANES] = [None; LANES];
    let mut vertices: [Option<Vertex>; LANES] = [None; LANES];
    let mut vx = super::packet_diffuse::Vertices::new();
    loop {
        let mut any = false;
        for lane in lanes.iter_mut() {
            if lane.is_none() && next < total {
                *lane = Some((next, start(next)));
                next += 1;
            }
            any |= lane.is_some();
        }
        if !any {
            break;
        }
        for (lane, hit) in lanes.iter_mut().zip(hits.iter_mut()) {
            if let Some((_, st)) = lane {
                *hit = path_trace(scene, st);
            }
        }
        if simd {
            super::packet_diffuse::shade(scene, &mut lanes, &hits, &mut vx, &mut cont, &mut shadows);
        } else {
            for i in 0..LANES {
                // Each part stored straight into its lane's slot: a tuple of
                // options built first cost three copies of the 160-byte
                // vertex (5 % of a glass scene's time).
                let out = lanes[i].as_mut().and_then(|(_, st)| path_shade(scene, st, &hits[i]));
                cont[i] = out.is_some();
                match out {
                    Some((v, sh)) => {
                        vertices[i] = Some(v);
                        shadows[i] = sh;
                    }
                    None => {
                        vertices[i] = None;
                        shadows[i] = None;
                    }
                }
            }
        }
        for (lane, sh) in lanes.iter_mut().zip(&shadows) {
            if let (Some((_, st)), Some(sh)) = (lane, sh) {
                shadow_light(scene, st, sh);
            }
        }
        if simd {
            super::packet_diffuse::advance(scene, &mut lanes, &vx, &cont);
        } else {
            for (lane, v) in lanes.iter_mut().zip(&vertices) {
                if let (Some((_, st)), Some(v)) = (lane, v) {
                    path_continue(scene, st, v);
                }
            }
        }
        for lane in lanes.iter_mut() {
            if let Some((j, st)) = lane {
                if st.done {
                    results[*j] = (st.radiance, st.rays);
                    *lane = None;
                }
            }
        }
    }
    let mut rays = 0u64;
    let sums = results
        .chunks(n as usize)
        .map(|samples| {
            let mut sum = [[0.0f32; 4]; 2];
            for &(l, r) in samples {
                rays += r as u64;
                add_sample(&mut sum, l, r);
            }
            sum
        })
        .collect();
    (sums, rays)
}
