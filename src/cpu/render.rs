//! Tile-parallel driver for the CPU reference. Deterministic: every pixel's
//! samples are summed per fixed block in sample order by one thread and the
//! block sums added exactly, so the image is bitwise identical for any
//! thread count and any split of the sample range at block boundaries.

use rayon::prelude::*;
use std::time::Instant;

use crate::film::accum::blocks;
use crate::film::{Accum, Film};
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
    let (acc, stats) = render_cpu_exact(scene, first_sample, spp, threads, progress)?;
    Ok((acc.to_film(), stats))
}

/// [`render_cpu`] returning the exact accumulator (for shards and merges).
pub fn render_cpu_exact(
    scene: &SceneData,
    first_sample: u32,
    spp: u32,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Accum, RenderStats), String> {
    let pool = thread_pool(threads)?;
    let end = first_sample.checked_add(spp).ok_or("sample range overflows u32")?;
    let mut acc = Accum::new(scene.frame.width, scene.frame.height, first_sample, end);
    let start = Instant::now();
    let simd = super::packet_diffuse::applies(scene);
    let rays = render_tile_sums(scene, &mut acc, first_sample, spp, &pool, progress, &|t, s0, n| super::packet::path_tile(scene, simd, t, s0, n));
    let (w, h) = (scene.frame.width as u64, scene.frame.height as u64);
    let stats = RenderStats { samples: w * h * spp as u64, rays, seconds: start.elapsed().as_secs_f64() };
    Ok((acc, stats))
}

pub fn thread_pool(threads: Option<usize>) -> Result<rayon::ThreadPool, String> {
    rayon::ThreadPoolBuilder::new().num_threads(threads.unwrap_or(0)).build().map_err(|e| format!("cannot start worker threads: {e}"))
}

/// One camera sample: radiance and rays cast for (x, y, sample index).
pub type SampleFn<'a> = dyn Fn(u32, u32, u32) -> (glam::Vec3, u32) + Sync + 'a;

/// A tile's pixels `x0..x1` × `y0..y1`.
#[derive(Clone, Copy, Debug)]
pub struct Tile {
    pub x0: u32,
    pub y0: u32,
    pub x1: u32,
    pub y1: u32,
}

/// One block of a tile: for samples `s0 .. s0 + n` of each pixel (row by
/// row), the sums (radiance, ray count in w) and sums of squares, each
/// summed in f32 from zero in sample order; and the rays cast.
pub type TileFn<'a> = dyn Fn(Tile, u32, u32) -> (Vec<[[f32; 4]; 2]>, u64) + Sync + 'a;

/// Adds one sample's radiance `l` and ray count `r` to a pixel's block sums.
#[inline(always)]
pub fn add_sample(sum: &mut [[f32; 4]; 2], l: glam::Vec3, r: u32) {
    let [s, q] = sum;
    for c in 0..3 {
        s[c] += l[c];
        q[c] += l[c] * l[c];
    }
    // As on the GPU: the ray count rides in w.
    s[3] += r as f32;
}

/// Adds samples `first_sample .. first_sample + spp` of `sample` to every
/// pixel of `acc` ([`render_tile_sums`] with one sample at a time).
pub fn render_tiles(
    scene: &SceneData,
    acc: &mut Accum,
    first_sample: u32,
    spp: u32,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u64) + Sync),
    sample: &SampleFn,
) -> u64 {
    render_tile_sums(scene, acc, first_sample, spp, pool, progress, &|t: Tile, s0, n| {
        let mut sums = Vec::with_capacity(((t.x1 - t.x0) * (t.y1 - t.y0)) as usize);
        let mut rays = 0u64;
        for y in t.y0..t.y1 {
            for x in t.x0..t.x1 {
                let mut sum = [[0.0f32; 4]; 2];
                for k in 0..n {
                    let (l, r) = sample(x, y, s0 + k);
                    rays += r as u64;
                    add_sample(&mut sum, l, r);
                }
                sums.push(sum);
            }
        }
        (sums, rays)
    })
}

/// Adds samples `first_sample .. first_sample + spp` to every pixel of
/// `acc`, tile by tile: per block of [`crate::film::SAMPLE_BLOCK`] samples,
/// `tile` sums each pixel's samples in f32 from zero in sample order (as
/// the GPU kernel sums them), then the sums are added exactly. Returns the
/// rays cast.
pub fn render_tile_sums(
    scene: &SceneData,
    acc: &mut Accum,
    first_sample: u32,
    spp: u32,
    pool: &rayon::ThreadPool,
    progress: &(dyn Fn(u64) + Sync),
    tile: &TileFn,
) -> u64 {
    let (w, h) = (scene.frame.width, scene.frame.height);
    let end = first_sample + spp;
    let tiles: Vec<(u32, u32)> = (0..h.div_ceil(TILE)).flat_map(|ty| (0..w.div_ceil(TILE)).map(move |tx| (tx, ty))).collect();
    // A task is a tile through all its blocks, into an accumulator of its
    // own, added to the image's when done: exact sums do not depend on the
    // order of the additions, and no thread waits for the others between
    // blocks.
    let shared = std::sync::Mutex::new((acc, 0u64));
    pool.install(|| {
        tiles.par_iter().for_each(|&(tx, ty)| {
            let (x0, y0) = (tx * TILE, ty * TILE);
            let (x1, y1) = ((x0 + TILE).min(w), (y0 + TILE).min(h));
            let mut local = Accum::new(x1 - x0, y1 - y0, first_sample, end);
            let mut rays = 0u64;
            for (s0, s1) in blocks(first_sample, end) {
                let (sums, r) = tile(Tile { x0, y0, x1, y1 }, s0, s1 - s0);
                rays += r;
                for (k, [s, q]) in sums.into_iter().enumerate() {
                    local.add_block(k, s, q);
                }
                progress(((x1 - x0) * (y1 - y0) * (s1 - s0)) as u64);
            }
            let mut g = shared.lock().unwrap_or_else(|e| e.into_inner());
            g.0.merge_at(&local, x0, y0);
            g.1 += rays;
        })
    });
    shared.into_inner().unwrap_or_else(|e| e.into_inner()).1
}
