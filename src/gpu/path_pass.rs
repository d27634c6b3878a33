//! The path-tracing pass: the megakernel `render_path` dispatched in chunks
//! of samples (and, for images where one sample is already slow, in bands of
//! rows). The first dispatch is one sample of 16 rows; later ones are sized
//! from the measured time so that one submission takes about
//! [`TARGET_SUBMIT_SECONDS`]: the progress bar moves and no submission runs
//! long, on lavapipe or a real GPU, at any resolution. Per-dispatch GPU time comes from
//! timestamp queries where the device has them.

use std::time::Instant;

use super::compose::{compose, Features};
use super::kernels;
use super::readback::read_buffer;
use super::upload::{output_buffer, upload_scene, OutputBinding, SceneBuffers};
use super::{GpuContext, GpuError};
use crate::film::{Accum, Film, SAMPLE_BLOCK};
use crate::scene_data::SceneData;

pub const TARGET_SUBMIT_SECONDS: f64 = 0.5;
pub const MAX_SAMPLES_PER_DISPATCH: u32 = 1024;
/// Workgroup shape of the path kernel (`PATH_WG_X`, `PATH_WG_Y` in WGSL).
pub const PATH_WG: (u32, u32) = (8, 8);

#[derive(Debug, Clone, Default)]
pub struct GpuStats {
    pub samples: u64,
    pub rays: u64,
    /// Wall time of the sample loop (dispatches and waits), seconds.
    pub seconds: f64,
    /// Sum of the path kernel's GPU times from timestamp queries, if any.
    pub gpu_seconds: Option<f64>,
    pub dispatches: u32,
    /// Shader composition, scene upload and pipeline creation, seconds.
    pub compile_seconds: f64,
    pub features: Vec<&'static str>,
}

/// A compiled kernel bound to an uploaded scene and an output buffer.
pub struct BoundKernel {
    pub buffers: SceneBuffers,
    pub pipeline: wgpu::ComputePipeline,
    pub bind_group: wgpu::BindGroup,
    pub output: wgpu::Buffer,
}

impl BoundKernel {
    pub fn new(ctx: &GpuContext, scene: &SceneData, kernel: (&str, &str), features: &Features, output_bytes: u64) -> Result<Self, GpuError> {
        let buffers = upload_scene(ctx, scene, features, &[OutputBinding::Storage])?;
        let wgsl = compose(kernel.0, &buffers.features).map_err(GpuError::Compose)?;
        let pipeline = ctx.pipelines(kernel.0, &wgsl, &[kernel.1], &buffers.pipeline_layout)?.remove(0);
        let output = output_buffer(ctx, "film / kernel output", output_bytes)?;
        let bind_group = buffers.bind_group(ctx, &[&output]);
        Ok(Self { buffers, pipeline, bind_group, output })
    }

    /// One dispatch (with optional timestamps), waited for.
    pub fn dispatch(&self, ctx: &GpuContext, workgroups: (u32, u32), timer: Option<&Timer>) -> Result<(), GpuError> {
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("dispatch") });
        {
            let timestamp_writes = timer.map(|t| wgpu::ComputePassTimestampWrites {
                query_set: &t.queries,
                beginning_of_pass_write_index: Some(0),
                end_of_pass_write_index: Some(1),
            });
            let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("kernel"), timestamp_writes });
            ctx.first_use(&self.pipeline);
            pass.set_pipeline(&self.pipeline);
            pass.set_bind_group(0, &self.bind_group, &[]);
            pass.dispatch_workgroups(workgroups.0, workgroups.1, 1);
        }
        if let Some(t) = timer {
            enc.resolve_query_set(&t.queries, 0..2, &t.resolve, 0);
        }
        let sub = ctx.queue.submit([enc.finish()]);
        ctx.wait(sub, "a compute dispatch")
    }
}

/// Timestamp queries around one compute pass.
pub struct Timer {
    queries: wgpu::QuerySet,
    resolve: wgpu::Buffer,
}

impl Timer {
    pub fn new(ctx: &GpuContext) -> Option<Self> {
        if !ctx.timestamps {
            return None;
        }
        let queries = ctx.device.create_query_set(&wgpu::QuerySetDescriptor { label: Some("timer"), ty: wgpu::QueryType::Timestamp, count: 2 });
        let resolve = ctx.device.create_buffer(&wgpu::BufferDescriptor {
            label: Some("timer resolve"),
            size: 16,
            usage: wgpu::BufferUsages::QUERY_RESOLVE | wgpu::BufferUsages::COPY_SRC,
            mapped_at_creation: false,
        });
        Some(Self { queries, resolve })
    }

    /// Seconds between the two timestamps of the last pass.
    pub fn seconds(&self, ctx: &GpuContext) -> Result<f64, GpuError> {
        let bytes = read_buffer(ctx, &self.resolve, 16)?;
        let t: &[u64] = bytemuck::cast_slice(&bytes);
        Ok(t[1].saturating_sub(t[0]) as f64 * ctx.queue.get_timestamp_period() as f64 * 1e-9)
    }
}

/// Renders `spp` samples per pixel starting at sample `first_sample`;
/// `progress` receives the number of pixel-samples finished per chunk.
pub fn render_gpu(
    ctx: &GpuContext,
    scene: &SceneData,
    first_sample: u32,
    spp: u32,
    progress: &dyn Fn(u64),
) -> Result<(Film, GpuStats), GpuError> {
    render_gpu_with(ctx, scene, &Features::of_scene(scene), first_sample, spp, progress)
}

/// [`render_gpu`] with an explicit feature set (benchmarks, experiments).
pub fn render_gpu_with(
    ctx: &GpuContext,
    scene: &SceneData,
    features: &Features,
    first_sample: u32,
    spp: u32,
    progress: &dyn Fn(u64),
) -> Result<(Film, GpuStats), GpuError> {
    let (acc, stats) = render_gpu_exact(ctx, scene, features, first_sample, spp, progress)?;
    Ok((acc.to_film(), stats))
}

/// The path tracer on the GPU into an exact accumulator: dispatches never
/// cross a block of [`crate::film::SAMPLE_BLOCK`] samples; the kernel sums
/// each block in f32 from zero, and when a block is done the host reads the
/// film buffer, adds it exactly and clears it. Same bits for any dispatch
/// sizing, and for shards cut at block boundaries.
pub fn render_gpu_exact(
    ctx: &GpuContext,
    scene: &SceneData,
    features: &Features,
    first_sample: u32,
    spp: u32,
    progress: &dyn Fn(u64),
) -> Result<(Accum, GpuStats), GpuError> {
    let mut r = PathRenderer::new(ctx, scene, features)?;
    r.render(first_sample, spp, progress)
}

/// The path kernel compiled and bound to an uploaded scene, for rendering
/// sample ranges one after the other (progressive renders: `--time`,
/// `--until-error`, a stop at Ctrl-C) without compiling again.
pub struct PathRenderer<'a> {
    ctx: &'a GpuContext,
    scene: &'a SceneData,
    kernel: BoundKernel,
    timer: Option<Timer>,
    band: u32,
    /// Shader composition, scene upload and pipeline creation, seconds.
    pub compile_seconds: f64,
}

impl<'a> PathRenderer<'a> {
    pub fn new(ctx: &'a GpuContext, scene: &'a SceneData, features: &Features) -> Result<Self, GpuError> {
        let (w, h) = (scene.frame.width, scene.frame.height);
        let t = Instant::now();
        // 32 bytes a pixel; an image above the storage-binding limit (lavapipe:
        // 2048 × 2048) is rendered in bands of rows that fit, one after the
        // other, each through every sample (the sums are exact, so the image
        // does not depend on the bands).
        let band = film_band_rows(ctx, w, h);
        let kernel = BoundKernel::new(ctx, scene, kernels::PATH, features, w as u64 * band as u64 * 32)?;
        let compile_seconds = t.elapsed().as_secs_f64();
        Ok(Self { ctx, scene, kernel, timer: Timer::new(ctx), band, compile_seconds })
    }

    /// Samples `first_sample .. first_sample + spp` of every pixel.
    pub fn render(&mut self, first_sample: u32, spp: u32, progress: &dyn Fn(u64)) -> Result<(Accum, GpuStats), GpuError> {
        let (ctx, scene, kernel, timer) = (self.ctx, self.scene, &self.kernel, &self.timer);
        let (w, h) = (scene.frame.width, scene.frame.height);
        let pixels = w as u64 * h as u64;
        let mut stats = GpuStats { compile_seconds: self.compile_seconds, features: kernel.buffers.features.names(), ..Default::default() };
        let end = first_sample.checked_add(spp).ok_or_else(|| GpuError::Lost("sample range overflows u32".into()))?;
        let mut acc = Accum::new(w, h, first_sample, end);
        let start = Instant::now();
        let mut gpu = 0.0f64;
        for r0 in (0..h).step_by(self.band as usize) {
            let rows = (r0, self.band.min(h - r0));
            let mut fold = |_: (u32, u32)| -> Result<(), GpuError> { fold_block(ctx, &kernel.output, &mut acc, rows) };
            stats.dispatches += sample_loop(
                ctx,
                scene,
                &kernel.buffers,
                rows,
                first_sample,
                spp,
                progress,
                &mut |groups| {
                    kernel.dispatch(ctx, groups, timer.as_ref())?;
                    if let Some(timer) = timer {
                        gpu += timer.seconds(ctx)?;
                    }
                    Ok(())
                },
                Some(&mut fold),
            )?;
        }
        stats.seconds = start.elapsed().as_secs_f64();
        stats.gpu_seconds = timer.as_ref().map(|_| gpu);
        stats.rays = acc.total_rays();
        stats.samples = pixels * spp as u64;
        Ok((acc, stats))
    }
}

/// Rows of a film band: as many rows of `width` pixels (32 bytes each) as
/// one storage binding holds, at least one, at most `height`.
pub fn film_band_rows(ctx: &GpuContext, width: u32, height: u32) -> u32 {
    (ctx.max_storage_binding() / (width as u64 * 32)).clamp(1, height as u64) as u32
}

/// Adds the film buffer's block sums (image rows `rows.0 .. + rows.1`) to
/// `acc` exactly, then zeroes the buffer.
fn fold_block(ctx: &GpuContext, film: &wgpu::Buffer, acc: &mut Accum, rows: (u32, u32)) -> Result<(), GpuError> {
    let (first, pixels) = (rows.0 as usize * acc.width as usize, rows.1 as usize * acc.width as usize);
    let bytes = read_buffer(ctx, film, pixels as u64 * 32)?;
    let data: &[[f32; 4]] = bytemuck::cast_slice(&bytes);
    for i in 0..pixels {
        acc.add_block(first + i, data[2 * i], data[2 * i + 1]);
    }
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("clear film") });
    enc.clear_buffer(film, 0, None);
    let sub = ctx.queue.submit([enc.finish()]);
    ctx.wait(sub, "clearing the film")
}

/// Runs `spp` samples from `first_sample` over the image in dispatches of
/// about [`TARGET_SUBMIT_SECONDS`]: the first is one sample of 16 rows, later
/// ones are sized from the measured time (samples per dispatch, and bands of
/// rows where one sample of the whole image is already slow), over image
/// rows `band.0 .. + band.1` (the film buffer's first row: `Frame::film_row`).
/// Writes the frame's sample and row range before each `dispatch(workgroups)`; returns
/// the number of dispatches. With `block_done`, no dispatch crosses a
/// multiple of [`SAMPLE_BLOCK`], and `block_done((start, end))` is called
/// once every pixel has its samples `start .. end` of a block.
pub fn sample_loop(
    ctx: &GpuContext,
    scene: &SceneData,
    buffers: &SceneBuffers,
    band: (u32, u32),
    first_sample: u32,
    spp: u32,
    progress: &dyn Fn(u64),
    dispatch: &mut dyn FnMut((u32, u32)) -> Result<(), GpuError>,
    mut block_done: Option<&mut dyn FnMut((u32, u32)) -> Result<(), GpuError>>,
) -> Result<u32, GpuError> {
    let (w, h) = (scene.frame.width, band.0 + band.1);
    let pixels = w as u64 * band.1 as u64;
    let (mut done, mut dispatches) = (0u32, 0u32);
    // Seconds per pixel-sample, once measured.
    let mut per_ps: Option<f64> = None;
    while done < spp {
        let mut n = match per_ps {
            None => 1,
            Some(t) => ((TARGET_SUBMIT_SECONDS / (pixels as f64 * t)) as u32).clamp(1, MAX_SAMPLES_PER_DISPATCH).min(spp - done),
        };
        let s0 = first_sample + done;
        let block_end = (s0 / SAMPLE_BLOCK + 1) * SAMPLE_BLOCK;
        if block_done.is_some() {
            n = n.min(block_end - s0);
        }
        let mut row = band.0;
        while row < h {
            let rows = match per_ps {
                None => 16,
                Some(t) => ((TARGET_SUBMIT_SECONDS / (w as f64 * n as f64 * t)) as u32).max(1),
            };
            let count = rows.min(h - row);
            let mut frame = scene.frame;
            frame.sample_start = first_sample + done;
            frame.sample_count = n;
            frame.row_start = row;
            frame.row_count = count;
            frame.film_row = band.0;
            buffers.write_frame(ctx, &frame);
            let t = Instant::now();
            dispatch((w.div_ceil(PATH_WG.0), count.div_ceil(PATH_WG.1)))?;
            let dt = t.elapsed().as_secs_f64();
            dispatches += 1;
            progress(w as u64 * count as u64 * n as u64);
            per_ps = Some((dt / (w as f64 * count as f64 * n as f64)).max(1e-12));
            row += count;
        }
        done += n;
        let s1 = first_sample + done;
        if let Some(f) = block_done.as_mut() {
            if s1 == block_end || done == spp {
                f(((block_end - SAMPLE_BLOCK).max(first_sample), s1))?;
            }
        }
    }
    Ok(dispatches)
}
