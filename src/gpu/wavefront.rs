//! Bounce-synchronous wavefront path tracing (`shaders/integrator/wavefront.wgsl`),
//! kept for the megakernel-vs-wavefront measurement in docs/architecture.md
//! and checked against the CPU in tests. Per sample: `wf_start`, then
//! `wf_bounce` in batches of [`BOUNCES_PER_CHECK`] until no path is alive
//! (a 4-byte readback per batch), then `wf_finish`. Same `path_step` as the
//! megakernel, so the same image statistics.

use std::time::Instant;

use super::compose::{compose, Features};
use super::kernels;
use super::path_pass::GpuStats;
use super::readback::{read_buffer, read_film};
use super::upload::{output_buffer, upload_scene, OutputBinding};
use super::{GpuContext, GpuError};
use crate::film::Film;
use crate::scene_data::SceneData;

pub const BOUNCES_PER_CHECK: u32 = 4;

pub fn render_gpu_wavefront(
    ctx: &GpuContext,
    scene: &SceneData,
    features: &Features,
    first_sample: u32,
    spp: u32,
    progress: &dyn Fn(u64),
) -> Result<(Film, GpuStats), GpuError> {
    let (w, h) = (scene.frame.width, scene.frame.height);
    let pixels = w as u64 * h as u64;
    let t = Instant::now();
    let buffers = upload_scene(ctx, scene, features, &[OutputBinding::Storage; 2])?;
    let features = &buffers.features;
    let wgsl = compose(kernels::WF_START.0, features).map_err(GpuError::Compose)?;
    let entries = [kernels::WF_START.1, kernels::WF_BOUNCE.1, kernels::WF_FINISH.1];
    let p = ctx.pipelines("wavefront", &wgsl, &entries, &buffers.pipeline_layout)?;
    let film_buf = output_buffer(ctx, "film", pixels * 32)?;
    // 64 bytes per path, 80 with a medium stack (wavefront.wgsl: PathSlot).
    let slot = if features.0.contains("HAS_MEDIA") { 80 } else { 64 };
    let wave = output_buffer(ctx, "wave", 16 + pixels * slot)?;
    let bind = buffers.bind_group(ctx, &[&film_buf, &wave]);
    let mut stats = GpuStats { compile_seconds: t.elapsed().as_secs_f64(), features: features.names(), ..Default::default() };
    let groups_2d = (w.div_ceil(8), h.div_ceil(8));
    let groups_1d = (pixels as u32).div_ceil(64);
    let start = Instant::now();
    for k in 0..spp {
        let mut frame = scene.frame;
        frame.sample_start = first_sample + k;
        frame.sample_count = 1;
        buffers.write_frame(ctx, &frame);
        let mut first = true;
        loop {
            let mut enc = ctx.device.create_command_encoder(&Default::default());
            {
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_bind_group(0, &bind, &[]);
                if first {
                    ctx.first_use(&p[0]);
                    pass.set_pipeline(&p[0]);
                    pass.dispatch_workgroups(groups_2d.0, groups_2d.1, 1);
                }
            }
            for _ in 0..BOUNCES_PER_CHECK {
                enc.clear_buffer(&wave, 0, Some(4));
                let mut pass = enc.begin_compute_pass(&Default::default());
                pass.set_bind_group(0, &bind, &[]);
                ctx.first_use(&p[1]);
                    pass.set_pipeline(&p[1]);
                pass.dispatch_workgroups(groups_1d, 1, 1);
            }
            first = false;
            let sub = ctx.queue.submit([enc.finish()]);
            ctx.wait(sub, "a wavefront bounce batch")?;
            stats.dispatches += BOUNCES_PER_CHECK;
            let alive = read_buffer(ctx, &wave, 4)?;
            if u32::from_le_bytes([alive[0], alive[1], alive[2], alive[3]]) == 0 {
                break;
            }
        }
        let mut enc = ctx.device.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            pass.set_bind_group(0, &bind, &[]);
            ctx.first_use(&p[2]);
                    pass.set_pipeline(&p[2]);
            pass.dispatch_workgroups(groups_1d, 1, 1);
        }
        let sub = ctx.queue.submit([enc.finish()]);
        ctx.wait(sub, "a wavefront finish")?;
        progress(pixels);
    }
    stats.seconds = start.elapsed().as_secs_f64();
    let (film, rays) = read_film(ctx, &film_buf, w, h, spp)?;
    stats.rays = rays;
    stats.samples = pixels * spp as u64;
    Ok((film, stats))
}
