//! Tile-parallel driver for the CPU reference. Deterministic: every pixel's
//! samples are accumulated in sample order by one thread, so the image is
//! bitwise identical for any thread count and any chunking of the samples.

use rayon::prelude::*;
use std::time::Instant;

use crate::film::Film;
use crate::integrator::path::trace_path;
use crate::scene_data::SceneData;

pub const TILE: u32 = 16;

#[derive(Debug, Clone, Copy, Default)]
pub struct RenderStats {
    pub samples: u64,
    pub rays: u64,
    pub seconds: f64,
}

/// Renders `spp` samples per pixel starting at sample index `first_sample`.
/// `progress` is called with the number of pixel-samples finished since the
/// last call. `threads = None` uses rayon's default.
pub fn render_cpu(
    scene: &SceneData,
    first_sample: u32,
    spp: u32,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Film, RenderStats), String> {
    let pool = thread_pool(threads)?;
    let mut film = Film::new(scene.frame.width, scene.frame.height);
    let start = Instant::now();
    let rays = render_tiles(scene, &mut film, first_sample, spp, &pool, progress, &|x, y, s| trace_path(scene, x, y, s));
    film.spp = spp;
    let (w, h) = (scene.frame.width as u64, scene.frame.height as u64);
    let stats = RenderStats { samples: w * h * spp as u64, rays, seconds: start.elapsed().as_secs_f64() };
    Ok((film, stats))
}

pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build().map_err(|e| format!("cannot start worker threads: {e}"))
}

/// One camera sample: radiance and rays cast for (x, y, sample index).
pub type SampleFn<'a> = dyn Fn(u32, u32, u32) -> (glam::Vec3, u32) + Sync + 'a;

/// Adds samples `first_sample .. first_sample + spp` of `sample` to every
/// pixel of `film`, in sample order; returns the rays cast. (`film.spp` is
/// left to the caller.)
pub fn render_tiles(
    scene: &SceneData,
    film: &mut Film,
    first_sample: u32,
    spp: u32,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u64) + Sync),
    sample: &SampleFn,
) -> u64 {
    let (w, h) = (scene.frame.width, scene.frame.height);
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE)).flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx, ty))).collect();
    let mut rays = 0u64;
    // Samples per pass: enough work per tile to amortise scheduling, small
    // enough that progress moves.
    let pass = (65536 / (w * h).max(1)).clamp(1, 16);
    let mut done = 0;
    while done < spp {
        let n = pass.min(spp - done);
        let s0 = first_sample + done;
        let results: Vec<(Vec<[f32; 4]>, Vec<[f32; 4]>, u64)> = pool.install(|| {
            tiles
                .par_iter()
                .map(|&(tx, ty)| {
                    let (x0, y0) = (tx * TILE, ty * TILE);
                    let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
                    let mut sum = Vec::with_capacity((TILE * TILE) as usize);
                    let mut sq = Vec::with_capacity((TILE * TILE) as usize);
                    let mut rays = 0u64;
                    for y in y0..y1 {
                        for x in x0..x1 {
                            let i = (y * w + x) as usize;
                            let (mut s, mut q) = (film.sum[i], film.sum_sq[i]);
                            for k in 0..n {
                                let (l, r) = sample(x, y, s0 + k);
                                rays += r as u64;
                                for c in 0..3 {
                                    s[c] += l[c];
                                    q[c] += l[c] * l[c];
                                }
                                // As on the GPU: the ray count rides in w.
                                s[3] += r as f32;
                            }
                            sum.push(s);
                            sq.push(q);
                        }
                    }
                    progress(((x1 - x0) * (y1 - y0) * n) as u64);
                    (sum, sq, rays)
                })
                .collect()
        });
        for (&(tx, ty), (sum, sq, r)) in tiles.iter().zip(results) {
            rays += r;
            let (x0, y0) = (tx * TILE, ty * TILE);
            let x1 = (x0 + TILE).min(w);
            let mut k = 0;
            for y in y0..(y0 + TILE).min(h) {
                for x in x0..x1 {
                    let i = (y * w + x) as usize;
                    film.sum[i] = sum[k];
                    film.sum_sq[i] = sq[k];
                    k += 1;
                }
            }
        }
        done += n;
    }
    rays
}
