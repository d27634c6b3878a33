//! The photon integrator on the GPU, pass by pass as `crate::cpu::photon`
//! does on the CPU: emission (`emit.wgsl`), the caustic and global grids
//! (`grid_build.wgsl`, see [`super::photon_grid`]), irradiance records
//! (`records.wgsl`) and their grid, then the camera pass (`gather.wgsl`) in
//! time-sized dispatches. Raw photon storage starts at an estimate and, if
//! a pass stores more, grows and the emission is run again, so what is
//! stored never depends on capacity or thread timing.

use std::time::Instant;

use super::compose::{compose, Features};
use super::kernels;
use super::path_pass::sample_loop;
use super::photon_buffers::{self as pb, dispatch, read_u32s, write_params, PhotonBuffers};
use super::photon_emit::emit;
use super::photon_grid::{build_grid, groups_2d, GridPipelines};
use super::readback::{film_from_pairs, read_buffer, read_film, read_range};
use super::upload::{upload_scene, SceneBuffers};
use super::context::PendingPipelines;
use super::{GpuContext, GpuError};
use crate::cpu::photon::{pass_params, PassStats, PhotonStats};
use crate::film::Film;
use crate::integrator::photon::gather::PhotonMaps;
use crate::integrator::photon::grid::{GridInfo, PhotonGrid};
use crate::integrator::photon::{PhotonSettings, CELL_RADII};
use crate::layout::{tags, GridRange, Photon, PhotonParams};
use crate::scene_data::SceneData;

use super::photon_buffers::PHOTON_BYTES;

struct Pipelines {
    emit: wgpu::ComputePipeline,
    grid: GridPipelines,
    records: wgpu::ComputePipeline,
    /// The caustic photons' neighbour counts, and their store into the grid.
    neighbours: [wgpu::ComputePipeline; 2],
    /// The gather's pipeline takes most of the creation time (lavapipe
    /// converts and optimises its shader even from a warm shader cache,
    /// about a third of a second): it is created on a thread of its own
    /// while the other pipelines are created and the first pass's photons
    /// are traced and sorted, and joined at the first gather.
    gather_pending: Option<PendingPipelines>,
    gather: Option<wgpu::ComputePipeline>,
}

impl Pipelines {
    fn gather(&mut self, ctx: &GpuContext) -> Result<&wgpu::ComputePipeline, GpuError> {
        if let Some(p) = self.gather_pending.take() {
            self.gather = Some(ctx.join(p)?.remove(0));
        }
        self.gather.as_ref().ok_or_else(|| GpuError::Validation("the photon gather's pipeline could not be created (see the first error)".into()))
    }
}

impl Drop for Pipelines {
    /// A mapper that never gathered (one that only builds maps) still
    /// waits for the gather's pipeline: no thread outlives it, and the
    /// driver's shader cache gets the compiled shader.
    fn drop(&mut self) {
        if let Some(p) = self.gather_pending.take() {
            p.discard();
        }
    }
}

fn pipelines(ctx: &GpuContext, features: &Features, layout: &wgpu::PipelineLayout) -> Result<Pipelines, GpuError> {
    let one = |k: (&str, &str)| -> Result<wgpu::ComputePipeline, GpuError> {
        let wgsl = compose(k.0, features).map_err(GpuError::Compose)?;
        Ok(ctx.pipelines(k.0, &wgsl, &[k.1], layout)?.remove(0))
    };
    let wgsl = compose(kernels::GATHER.0, features).map_err(GpuError::Compose)?;
    let gather_pending = Some(ctx.pipelines_in_background(kernels::GATHER.0, wgsl, &[kernels::GATHER.1], layout));
    let wgsl = compose(kernels::GRID_BUILD, features).map_err(GpuError::Compose)?;
    let names = ["grid_clear", "grid_count", "grid_scan_blocks", "grid_scan_top", "grid_scan_add", "grid_place", "grid_rank", "grid_sort"];
    let mut g = ctx.pipelines(kernels::GRID_BUILD, &wgsl, &names, layout)?.into_iter();
    let mut next = || g.next().unwrap();
    let grid = GridPipelines {
        clear: next(),
        count: next(),
        scan_blocks: next(),
        scan_top: next(),
        scan_add: next(),
        place: next(),
        rank: next(),
        sort: next(),
    };
    let wgsl = compose(kernels::RECORDS.0, features).map_err(GpuError::Compose)?;
    let mut r = ctx.pipelines(kernels::RECORDS.0, &wgsl, &[kernels::RECORDS.1, "caustic_neighbours", "store_caustic_neighbours"], layout)?.into_iter();
    let (records, count, store) = (r.next().unwrap(), r.next().unwrap(), r.next().unwrap());
    let emit = one(kernels::EMIT)?;
    Ok(Pipelines { emit, grid, records, neighbours: [count, store], gather_pending, gather: None })
}

fn buckets(n: u32) -> u32 {
    crate::integrator::photon::grid::bucket_count(n as usize)
}

/// The photon passes bound to one scene on one device.
pub struct GpuPhotonMapper<'a> {
    ctx: &'a GpuContext,
    scene: &'a SceneData,
    scene_bufs: SceneBuffers,
    pipes: Pipelines,
    pub bufs: PhotonBuffers,
    /// Rows of the film buffer: the image's height, or for a film above
    /// the storage-binding limit a band of rows; then `host_film` keeps the
    /// running sums ((sum, sum of squares) per pixel) between bands.
    band: u32,
    host_film: Vec<[f32; 4]>,
}

impl<'a> GpuPhotonMapper<'a> {
    pub fn new(ctx: &'a GpuContext, scene: &'a SceneData, settings: &PhotonSettings) -> Result<Self, GpuError> {
        let scene_bufs = upload_scene(ctx, scene, &Features::of_scene(scene), &pb::BINDINGS)?;
        let pipes = pipelines(ctx, &scene_bufs.features, &scene_bufs.pipeline_layout)?;
        let (w, h) = (scene.frame.width, scene.frame.height);
        // 32 bytes a pixel; above the limit, bands of rows (see `gather`).
        let band = super::path_pass::film_band_rows(ctx, w, h);
        let host_film = if band < h { vec![[0.0; 4]; 2 * w as usize * h as usize] } else { Vec::new() };
        let mut bufs = PhotonBuffers::new(ctx, &scene_bufs, w as u64 * band as u64 * 32)?;
        // A first guess at the raw maps: two stored photons per path.
        let guess = ((settings.count as u64 * 2).max(1024) * PHOTON_BYTES).min(ctx.max_storage_binding() / PHOTON_BYTES * PHOTON_BYTES);
        bufs.ensure(ctx, &scene_bufs, &[(pb::RAW_CAUSTIC, guess), (pb::RAW_GLOBAL, guess)])?;
        Ok(Self { ctx, scene, scene_bufs, pipes, bufs, band, host_film })
    }

    /// Guides the emission of the pass of `params` by `cdf`
    /// (`integrator::photon::guide`; empty: uniform shooting).
    /// It goes into the grid-build scratch (`scratch_bucket`), which the
    /// emission kernel reads and the grid build overwrites afterwards.
    pub fn set_guide(&mut self, params: &mut PhotonParams, cdf: &[f32]) -> Result<(), GpuError> {
        if !cdf.is_empty() {
            self.bufs.ensure(self.ctx, &self.scene_bufs, &[(pb::SCRATCH_BUCKET, cdf.len() as u64 * 4)])?;
            self.ctx.queue.write_buffer(&self.bufs.buffers[pb::SCRATCH_BUCKET], 0, bytemuck::cast_slice(cdf));
        }
        params.guided = !cdf.is_empty() as u32;
        Ok(())
    }

    /// Traces pass `params.pass_index` and builds its three grids; fills in
    /// the counts and grid ranges of `params` and the pass's stats.
    pub fn build_maps(&mut self, params: &mut PhotonParams, st: &mut PassStats) -> Result<u64, GpuError> {
        let (ctx, scene_bufs) = (self.ctx, &self.scene_bufs);
        scene_bufs.write_frame(ctx, &self.scene.frame);
        let t = Instant::now();
        let (nc, ng, photon_rays) = emit(ctx, &self.pipes.emit, scene_bufs, &mut self.bufs, params)?;
        st.trace_seconds = t.elapsed().as_secs_f64();
        params.num_caustic = nc;
        params.num_global = ng;
        let (bc, bg) = (buckets(nc), buckets(ng));
        params.grids[tags::GRID_CAUSTIC as usize] = GridRange { start_off: 0, item_off: 0, mask: bc - 1, inv_cell: 1.0 / (CELL_RADII * params.caustic_radius) };
        let global = GridRange { start_off: bc + 1, item_off: nc, mask: bg - 1, inv_cell: 1.0 / (CELL_RADII * params.radius) };
        params.grids[tags::GRID_GLOBAL as usize] = global;
        params.grids[tags::GRID_RECORDS as usize] = GridRange { start_off: bc + 1 + bg + 1, item_off: nc + ng, ..global };
        let items = nc.max(ng).max(1) as u64;
        let max_buckets = bc.max(bg) as u64;
        self.bufs.ensure(
            ctx,
            scene_bufs,
            &[
                (pb::GRID_START, (bc as u64 + 1 + 2 * (bg as u64 + 1)) * 4),
                (pb::GRID_ITEMS, (nc as u64 + 2 * ng as u64).max(1) * PHOTON_BYTES),
                (pb::RECORDS, (ng as u64).max(1) * PHOTON_BYTES),
                (pb::SCRATCH_BUCKET, items * 4),
                (pb::SCRATCH_COUNT, max_buckets * 4),
                (pb::SCRATCH_IDX, items * 4),
                (pb::SCRATCH_KEY, items.div_ceil(4) * 16),
                (pb::SCRATCH_CURSOR, items * 4),
                (pb::BLOCK_SUMS, max_buckets.div_ceil(super::photon_grid::SCAN_BLOCK as u64) * 4),
            ],
        )?;
        let t = Instant::now();
        for (grid, n) in [(tags::GRID_CAUSTIC, nc), (tags::GRID_GLOBAL, ng)] {
            params.build_grid = grid;
            params.build_n = n;
            write_params(ctx, &self.bufs, params);
            build_grid(ctx, &self.pipes.grid, &self.bufs, n, params.grids[grid as usize].mask + 1)?;
            if grid == tags::GRID_CAUSTIC && nc > 0 && params.caustic_k > 0 {
                // Counts through the scratch, before the next build reuses it.
                for (pipe, what) in self.pipes.neighbours.iter().zip(["caustic neighbours", "caustic neighbours store"]) {
                    dispatch(ctx, pipe, &self.bufs, groups_2d(nc.div_ceil(64)), what)?;
                }
            }
        }
        st.grid_seconds = t.elapsed().as_secs_f64();
        let t = Instant::now();
        dispatch(ctx, &self.pipes.records, &self.bufs, groups_2d(ng.max(1).div_ceil(64)), "irradiance records")?;
        params.build_grid = tags::GRID_RECORDS;
        params.build_n = ng;
        write_params(ctx, &self.bufs, params);
        build_grid(ctx, &self.pipes.grid, &self.bufs, ng, bg)?;
        let rec = params.grids[tags::GRID_RECORDS as usize];
        st.records = read_u32s(ctx, &self.bufs.buffers[pb::GRID_START], (rec.start_off + rec.mask + 1) as u64, 1)?[0] as u64;
        st.record_seconds = t.elapsed().as_secs_f64();
        st.caustic_photons = nc as u64;
        st.global_photons = ng as u64;
        st.bytes = self.bufs.bytes();
        st.radius = params.radius;
        st.caustic_radius = params.caustic_radius;
        Ok(photon_rays)
    }

    /// Adds camera samples `first .. first + count` to the film. A banded
    /// film goes band by band: its running sums are written into the film
    /// buffer, the band's samples added on the GPU, the sums read back, so
    /// every pixel sees the same additions in the same order as unbanded.
    pub fn gather(&mut self, first: u32, count: u32, progress: &dyn Fn(u64)) -> Result<(), GpuError> {
        let ctx = self.ctx;
        let gather = self.pipes.gather(ctx)?;
        let bufs = &self.bufs;
        let (w, h) = (self.scene.frame.width, self.scene.frame.height);
        if self.host_film.is_empty() {
            sample_loop(ctx, self.scene, &self.scene_bufs, (0, h), first, count, progress, &mut |groups| dispatch(ctx, gather, bufs, groups, "photon gather"), None)?;
            return Ok(());
        }
        let film = &bufs.buffers[pb::FILM];
        for r0 in (0..h).step_by(self.band as usize) {
            let rows = self.band.min(h - r0);
            let span = 2 * (r0 * w) as usize..2 * ((r0 + rows) * w) as usize;
            ctx.queue.write_buffer(film, 0, bytemuck::cast_slice(&self.host_film[span.clone()]));
            sample_loop(ctx, self.scene, &self.scene_bufs, (r0, rows), first, count, progress, &mut |groups| dispatch(ctx, gather, bufs, groups, "photon gather"), None)?;
            let bytes = read_buffer(ctx, film, (span.len() * 16) as u64)?;
            self.host_film[span].copy_from_slice(bytemuck::cast_slice(&bytes));
        }
        Ok(())
    }

    /// Grid `g` (`tags::GRID_*`, of `n` source items) of the last
    /// `build_maps`, read back as the CPU's structure.
    pub fn read_grid(&self, params: &PhotonParams, g: u32, n: u32) -> Result<PhotonGrid, GpuError> {
        let range = params.grids[g as usize];
        let start = read_u32s(self.ctx, &self.bufs.buffers[pb::GRID_START], range.start_off as u64, range.mask as u64 + 2)?;
        let n = n.min(start[start.len() - 1]);
        let items = if n == 0 {
            Vec::new()
        } else {
            let bytes = read_range(self.ctx, &self.bufs.buffers[pb::GRID_ITEMS], range.item_off as u64 * PHOTON_BYTES, n as u64 * PHOTON_BYTES)?;
            bytemuck::cast_slice::<u8, Photon>(&bytes).to_vec()
        };
        let info = GridInfo { inv_cell: range.inv_cell, mask: range.mask };
        Ok(PhotonGrid { info, start, items })
    }

    /// The grids of the last `build_maps`, read back as the CPU's structures.
    pub fn read_maps(&self, params: &PhotonParams) -> Result<PhotonMaps, GpuError> {
        Ok(PhotonMaps {
            caustic: self.read_grid(params, tags::GRID_CAUSTIC, params.num_caustic)?,
            global: self.read_grid(params, tags::GRID_GLOBAL, params.num_global)?,
            records: self.read_grid(params, tags::GRID_RECORDS, params.num_global)?,
            radius: params.radius,
            caustic_radius: params.caustic_radius,
            final_gather: params.final_gather != 0,
            caustic_neighbours: params.caustic_k,
        })
    }

    /// Runs the grid-lookup test kernel over `queries` (see
    /// `shaders/tests/photon_lookup.wgsl`) against the grids of `params`.
    pub fn lookup_test(&mut self, params: &PhotonParams, queries: &[Photon]) -> Result<Vec<[f32; 4]>, GpuError> {
        let (ctx, scene_bufs) = (self.ctx, &self.scene_bufs);
        let n = queries.len() as u32;
        self.bufs.ensure(ctx, scene_bufs, &[(pb::RECORDS, (n as u64).max(1) * PHOTON_BYTES), (pb::FILM, (n as u64).max(1) * 16)])?;
        ctx.queue.write_buffer(&self.bufs.buffers[pb::RECORDS], 0, bytemuck::cast_slice(queries));
        let mut p = *params;
        p.build_n = n;
        write_params(ctx, &self.bufs, &p);
        let wgsl = compose(kernels::PHOTON_LOOKUP.0, &self.scene_bufs.features).map_err(GpuError::Compose)?;
        let pipeline = ctx.pipelines(kernels::PHOTON_LOOKUP.0, &wgsl, &[kernels::PHOTON_LOOKUP.1], &scene_bufs.pipeline_layout)?.remove(0);
        dispatch(ctx, &pipeline, &self.bufs, groups_2d(n.div_ceil(64)), "photon lookup test")?;
        let bytes = read_buffer(ctx, &self.bufs.buffers[pb::FILM], n as u64 * 16)?;
        Ok(bytemuck::cast_slice(&bytes).to_vec())
    }

    /// Rebuilds the global grid of the last `build_maps` one dispatch at a
    /// time and returns each step's wall time (for the benchmark).
    pub fn profile_global_grid(&self, params: &PhotonParams) -> Result<Vec<(&'static str, f64)>, GpuError> {
        let (p, buckets) = self.global_grid_params(params);
        super::photon_grid::build_grid_profiled(self.ctx, &self.pipes.grid, &self.bufs, p.num_global, buckets)
    }

    /// Rebuilds the global grid of the last `build_maps` in one submission,
    /// as `build_maps` does, and returns its wall time (for the benchmark).
    pub fn time_global_grid(&self, params: &PhotonParams) -> Result<f64, GpuError> {
        let (p, buckets) = self.global_grid_params(params);
        let t = Instant::now();
        super::photon_grid::build_grid(self.ctx, &self.pipes.grid, &self.bufs, p.num_global, buckets)?;
        Ok(t.elapsed().as_secs_f64())
    }

    fn global_grid_params(&self, params: &PhotonParams) -> (PhotonParams, u32) {
        let mut p = *params;
        p.build_grid = tags::GRID_GLOBAL;
        p.build_n = p.num_global;
        write_params(self.ctx, &self.bufs, &p);
        (p, p.grids[tags::GRID_GLOBAL as usize].mask + 1)
    }

    pub fn read_film(&self, spp: u32) -> Result<(Film, u64), GpuError> {
        let (w, h) = (self.scene.frame.width, self.scene.frame.height);
        if self.host_film.is_empty() {
            return read_film(self.ctx, &self.bufs.buffers[pb::FILM], w, h, spp);
        }
        Ok(film_from_pairs(&self.host_film, w, h, spp))
    }
}

/// Renders all passes. `PhotonStats::seconds` counts the passes, not the
/// shader compilation and scene upload before them (as for the path pass).
pub fn render_photon_gpu(ctx: &GpuContext, scene: &SceneData, settings: &PhotonSettings, progress: &dyn Fn(u64)) -> Result<(Film, PhotonStats), GpuError> {
    render_photon_gpu_with(ctx, scene, settings, progress, None)
}

/// [`render_photon_gpu`] with a stop after any pass, as
/// `cpu::photon::render_photon_cpu_with` (the film is read back after a
/// pass only when the hook needs it).
pub fn render_photon_gpu_with(
    ctx: &GpuContext,
    scene: &SceneData,
    settings: &PhotonSettings,
    progress: &dyn Fn(u64),
    mut after_pass: crate::cpu::photon::AfterPass,
) -> Result<(Film, PhotonStats), GpuError> {
    let mut mapper = GpuPhotonMapper::new(ctx, scene, settings)?;
    let start = Instant::now();
    let mut stats = PhotonStats::default();
    let g = settings.gather_rays;
    let mut done = 0;
    // Importance-driven emission: the host's guide, as on the CPU; its CDF
    // goes into the auxiliary words before a guided pass, and the pass's
    // photons come back to teach it.
    let mut guide = crate::cpu::photon::Guide::new(scene, settings);
    if let Some(h) = after_pass.as_mut() {
        h.before_passes();
    }
    for pass in 0..settings.passes {
        let mut st = PassStats::default();
        let mut params = pass_params(scene, settings, pass);
        let cdf = guide.cdf();
        mapper.set_guide(&mut params, &cdf)?;
        stats.rays += mapper.build_maps(&mut params, &mut st)?;
        if guide.active() {
            // The photons only (not the records' grid).
            let caustic = mapper.read_grid(&params, tags::GRID_CAUSTIC, params.num_caustic)?;
            let global = mapper.read_grid(&params, tags::GRID_GLOBAL, params.num_global)?;
            guide.learn(scene, pass, &cdf, &caustic.items, &global.items);
        }
        let t = Instant::now();
        mapper.gather(pass * g, g, progress)?;
        st.gather_seconds = t.elapsed().as_secs_f64();
        stats.passes.push(st);
        done = pass + 1;
        if let Some(h) = after_pass.as_mut() {
            let film = if h.needs_film() { Some(mapper.read_film(done * g)?.0) } else { None };
            if h.after_pass(done, film.as_ref()) {
                break;
            }
        }
    }
    let spp = done * g;
    let (film, rays) = mapper.read_film(spp)?;
    stats.rays += rays;
    stats.samples = scene.frame.width as u64 * scene.frame.height as u64 * spp as u64;
    stats.seconds = start.elapsed().as_secs_f64();
    Ok((film, stats))
}
