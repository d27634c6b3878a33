//! The CPU driver of the photon integrator (twin of `src/gpu/photon_pass.rs`):
//! per progressive pass, trace the photons, build the caustic and global
//! grids, compute the irradiance records and their grid, then add that
//! pass's camera samples to the film. Every pass is deterministic for any
//! thread count: photons are gathered in path order, grids are ranked by id,
//! and each pixel's samples are summed in sample order.

use rayon::prelude::*;
use std::time::Instant;

use super::render::{render_tiles, thread_pool};
use crate::film::{Accum, Film};
use crate::integrator::photon::emit::{photon_qmc, trace_photon, PhotonMap};
use crate::integrator::photon::estimate::{carries_record, count_caustic_neighbours, make_record};
use crate::integrator::photon::gather::{photon_sample, PhotonMaps};
use crate::integrator::photon::grid::PhotonGrid;
use crate::integrator::photon::{auto_radius, pass_radii, PhotonSettings};
use crate::layout::{Photon, PhotonParams};
use crate::scene_data::SceneData;

/// Times and sizes of one pass (both backends report these).
#[derive(Debug, Clone, Default)]
pub struct PassStats {
    pub trace_seconds: f64,
    pub grid_seconds: f64,
    pub record_seconds: f64,
    pub gather_seconds: f64,
    pub caustic_photons: u64,
    pub global_photons: u64,
    pub records: u64,
    /// Bytes held by the pass's photon data (maps, grids, records).
    pub bytes: u64,
    pub radius: f32,
    pub caustic_radius: f32,
}

#[derive(Debug, Clone, Default)]
pub struct PhotonStats {
    pub passes: Vec<PassStats>,
    pub samples: u64,
    pub rays: u64,
    pub seconds: f64,
}

/// Scene bounding sphere (centre, radius ≥ 1e-3) for sky photons.
pub fn scene_sphere(scene: &SceneData) -> [f32; 4] {
    if scene.bvh.prim_refs.is_empty() {
        return [0.0, 0.0, 0.0, 1.0];
    }
    let n = &scene.bvh.nodes[0];
    let c = (glam::Vec3::from(n.min) + glam::Vec3::from(n.max)) * 0.5;
    [c.x, c.y, c.z, scene.bvh.bounds_radius().max(1e-3)]
}

/// The pass constants shared by both backends.
pub fn pass_params(scene: &SceneData, s: &PhotonSettings, pass: u32) -> PhotonParams {
    let sphere = scene_sphere(scene);
    let r0 = s.radius.unwrap_or_else(|| auto_radius(sphere[3], s.count));
    let (radius, caustic_radius) = pass_radii(r0, s.caustic_quality, s.alpha, pass);
    PhotonParams {
        scene_sphere: sphere,
        pass_index: pass,
        paths: s.count,
        q: s.caustic_quality,
        radius,
        // The adaptive radius (k > 0) shrinks where caustic photons are
        // dense: its cap is the progressive radius r, the fixed one r/√Q.
        caustic_radius: if s.caustic_neighbours > 0 { radius } else { caustic_radius },
        record_fraction: s.irradiance_fraction,
        final_gather: s.final_gather as u32,
        caustic_k: s.caustic_neighbours,
        ..Default::default()
    }
}

/// Importance-driven emission across the passes (`guide`; host code both
/// backends share): the camera's importance, and the counts learned so far.
pub struct Guide {
    importance: Option<crate::integrator::photon::guide::ImportanceMap>,
    counts: Vec<u32>,
}

impl Guide {
    /// The importance map when `settings.importance` (built here, on the
    /// host, from pass 0's global radius), else nothing.
    pub fn new(scene: &SceneData, settings: &PhotonSettings) -> Self {
        use crate::integrator::photon::guide::{ImportanceMap, GUIDE_BINS};
        let importance = (settings.importance && scene.frame.num_lights > 0).then(|| ImportanceMap::build(scene, pass_params(scene, settings, 0).radius, settings.final_gather));
        Self { importance, counts: vec![0; GUIDE_BINS as usize] }
    }

    /// The CDF the next pass emits by (empty: uniform).
    pub fn cdf(&self) -> Vec<f32> {
        if self.importance.is_none() {
            return Vec::new();
        }
        crate::integrator::photon::guide::guide_cdf(&self.counts)
    }

    /// Counts pass `pass`'s photons (emitted by `cdf`) in marked cells.
    pub fn learn(&mut self, scene: &SceneData, pass: u32, cdf: &[f32], caustic: &[Photon], global: &[Photon]) {
        if let Some(imp) = &self.importance {
            crate::integrator::photon::guide::learn(&mut self.counts, scene.frame.seed, pass, photon_qmc(scene), cdf, imp, caustic, global);
        }
    }

    pub fn active(&self) -> bool {
        self.importance.is_some()
    }
}

/// Photon paths per parallel job.
const PATHS_PER_JOB: u32 = 4096;

/// How the CPU traces a pass's photon paths.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum PhotonDriver {
    /// `trace_photon`, one path after another.
    OneByOne,
    /// Eight paths per thread advanced in stages, with SIMD stages for
    /// triangle lights and diffuse flat triangles (`packet_photon.rs`):
    /// the same photons, in the same order.
    Packets,
}

impl PhotonDriver {
    /// The driver the renderer uses for `scene`: packets unless the scene
    /// has media.
    pub fn of(scene: &SceneData) -> Self {
        if super::packet_photon::applies(scene) {
            Self::Packets
        } else {
            Self::OneByOne
        }
    }
}

/// Traces pass `params.pass_index`'s photon paths (emission guided by
/// `guide`, empty: uniform) with `driver`: the caustic and the global
/// photons, each in id order, and the rays traced.
pub fn trace_photons(scene: &SceneData, params: &PhotonParams, guide: &[f32], pool: &rayon::ThreadPool, driver: PhotonDriver) -> (Vec<Photon>, Vec<Photon>, u64) {
    assert!(driver == PhotonDriver::OneByOne || super::packet_photon::applies(scene), "photon packets do not serve scenes with media");
    let jobs: Vec<u32> = (0..params.paths.div_ceil(PATHS_PER_JOB)).collect();
    let traced: Vec<(Vec<Photon>, Vec<Photon>, u64)> = pool.install(|| {
        jobs.par_iter()
            .map(|&j| {
                let (mut caustic, mut global) = (Vec::new(), Vec::new());
                let mut store = |map, p| match map {
                    PhotonMap::Caustic => caustic.push(p),
                    PhotonMap::Global => global.push(p),
                };
                let paths = j * PATHS_PER_JOB..((j + 1) * PATHS_PER_JOB).min(params.paths);
                let rays = match driver {
                    PhotonDriver::Packets => super::packet_photon::trace_paths(scene, params, guide, paths, &mut store),
                    PhotonDriver::OneByOne => paths.map(|i| trace_photon(scene, params, guide, i, &mut store) as u64).sum(),
                };
                (caustic, global, rays)
            })
            .collect()
    });
    let (mut caustic, mut global, mut rays) = (Vec::new(), Vec::new(), 0);
    for (c, g, r) in traced {
        caustic.extend(c);
        global.extend(g);
        rays += r;
    }
    (caustic, global, rays)
}

/// Traces pass `params.pass_index` (emission guided by `guide`, empty:
/// uniform; `guide::guided_numbers`) and builds its grids.
pub fn build_maps(scene: &SceneData, params: &PhotonParams, guide: &[f32], pool: &rayon::ThreadPool, st: &mut PassStats) -> (PhotonMaps, u64) {
    let t = Instant::now();
    let (caustic, global, rays) = trace_photons(scene, params, guide, pool, PhotonDriver::of(scene));
    st.trace_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let mut caustic = PhotonGrid::build(&caustic, params.caustic_radius);
    pool.install(|| count_caustic_neighbours(&mut caustic, params.caustic_radius, params.caustic_k));
    let global = PhotonGrid::build(&global, params.radius);
    st.grid_seconds = t.elapsed().as_secs_f64();
    let t = Instant::now();
    let seed = scene.frame.seed;
    let records: Vec<Photon> = pool.install(|| {
        global
            .items
            .par_iter()
            .enumerate()
            .map(|(slot, p)| {
                let selected = carries_record(seed, params.pass_index, p.id, params.record_fraction);
                make_record(&global, &caustic, p, slot as u32, params.radius, params.caustic_radius, selected)
            })
            .collect()
    });
    let records = PhotonGrid::build(&records, params.radius);
    st.record_seconds = t.elapsed().as_secs_f64();
    st.caustic_photons = caustic.items.len() as u64;
    st.global_photons = global.items.len() as u64;
    st.records = records.items.len() as u64;
    let grid_bytes = |g: &PhotonGrid| (g.items.len() * std::mem::size_of::<Photon>() + g.start.len() * 4) as u64;
    st.bytes = grid_bytes(&caustic) + grid_bytes(&global) + grid_bytes(&records);
    st.radius = params.radius;
    st.caustic_radius = params.caustic_radius;
    let maps = PhotonMaps { caustic, global, records, radius: params.radius, caustic_radius: params.caustic_radius, final_gather: params.final_gather != 0, caustic_neighbours: params.caustic_k };
    (maps, rays)
}

/// Renders all passes; pass k adds camera samples k·G .. (k+1)·G, G =
/// `gather_rays`. `progress` counts pixel-samples.
pub fn render_photon_cpu(
    scene: &SceneData,
    settings: &PhotonSettings,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
) -> Result<(Film, PhotonStats), String> {
    render_photon_cpu_with(scene, settings, threads, progress, None)
}

/// What decides, after every photon pass, whether to go on
/// ([`crate::progressive::PhotonStopper`]).
pub trait PassHook {
    /// Whether [`PassHook::after_pass`] needs the image so far (reading
    /// it back costs a film copy per pass, so only when asked).
    fn needs_film(&self) -> bool;
    /// Called once, after the set-up (BVHs, buffers, pipelines) and before
    /// the first pass, so that a pass's time never includes the set-up.
    fn before_passes(&mut self) {}
    /// Called with the passes done and, when asked for, the image so far;
    /// true stops the render there.
    fn after_pass(&mut self, passes: u32, film: Option<&Film>) -> bool;
}

pub type AfterPass<'a> = Option<&'a mut dyn PassHook>;

/// [`render_photon_cpu`], with `after_pass` consulted after every pass
/// (`--time`, `--until-error`, Ctrl-C). The passes' radii depend on the
/// pass index alone, so stopping after K passes gives the image of
/// `passes = K`.
pub fn render_photon_cpu_with(
    scene: &SceneData,
    settings: &PhotonSettings,
    threads: Option<usize>,
    progress: &(dyn Fn(u64) + Sync),
    mut after_pass: AfterPass,
) -> Result<(Film, PhotonStats), String> {
    let pool = thread_pool(threads)?;
    let start = Instant::now();
    let g = settings.gather_rays;
    let mut acc = Accum::new(scene.frame.width, scene.frame.height, 0, 0);
    let mut stats = PhotonStats::default();
    let mut guide = pool.install(|| Guide::new(scene, settings));
    if let Some(h) = after_pass.as_mut() {
        h.before_passes();
    }
    for pass in 0..settings.passes {
        let mut st = PassStats::default();
        let params = pass_params(scene, settings, pass);
        let cdf = guide.cdf();
        let (maps, photon_rays) = build_maps(scene, &params, &cdf, &pool, &mut st);
        guide.learn(scene, pass, &cdf, &maps.caustic.items, &maps.global.items);
        let t = Instant::now();
        let rays = render_tiles(scene, &mut acc, pass * g, g, &pool, progress, &|x, y, s| photon_sample(scene, &maps, x, y, s));
        st.gather_seconds = t.elapsed().as_secs_f64();
        stats.rays += rays + photon_rays;
        stats.passes.push(st);
        acc.sample_end = (pass + 1) * g;
        if let Some(h) = after_pass.as_mut() {
            let film = h.needs_film().then(|| acc.to_film());
            if h.after_pass(pass + 1, film.as_ref()) {
                break;
            }
        }
    }
    let film = acc.to_film();
    let (w, h) = (scene.frame.width as u64, scene.frame.height as u64);
    stats.samples = w * h * film.spp as u64;
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((film, stats))
}
