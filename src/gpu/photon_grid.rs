//! Building a photon grid on the GPU: the dispatches of
//! `shaders/integrator/photon/grid_build.wgsl` in order, in one submission
//! (the counting sort of `PhotonGrid::build`, ranked by id within buckets).

use super::photon_buffers::PhotonBuffers;
use super::{GpuContext, GpuError};

/// The grid-build pipelines, in dispatch order.
pub struct GridPipelines {
    pub clear: wgpu::ComputePipeline,
    pub count: wgpu::ComputePipeline,
    pub scan_blocks: wgpu::ComputePipeline,
    pub scan_top: wgpu::ComputePipeline,
    pub scan_add: wgpu::ComputePipeline,
    pub place: wgpu::ComputePipeline,
    pub rank: wgpu::ComputePipeline,
    pub sort: wgpu::ComputePipeline,
}

/// Buckets per workgroup of `grid_scan_blocks` (`SCAN_BLOCK` in
/// grid_build.wgsl: 256 invocations, a run of 16 buckets each).
pub const SCAN_BLOCK: u32 = 4096;

/// Workgroups for `total` groups as a 2D grid (at most 65535 per side).
pub fn groups_2d(total: u32) -> (u32, u32) {
    let x = total.clamp(1, 65535);
    (x, total.div_ceil(x).max(1))
}

/// Records the dispatches that build grid `params.build_grid` from
/// `n` source items into `buckets` buckets (the params must be written).
pub fn encode_grid_build(ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, p: &GridPipelines, bufs: &PhotonBuffers, n: u32, buckets: u32) {
    encode_steps(ctx, enc, &steps(p, n, buckets), bufs);
}

/// The build's dispatches: (name, pipeline, workgroups).
fn steps(p: &GridPipelines, n: u32, buckets: u32) -> [(&'static str, &wgpu::ComputePipeline, (u32, u32)); 8] {
    let over_buckets = groups_2d(buckets.div_ceil(256));
    let over_items = groups_2d(n.div_ceil(256));
    [
        ("clear", &p.clear, over_buckets),
        ("count", &p.count, over_items),
        ("scan blocks", &p.scan_blocks, groups_2d(buckets.div_ceil(SCAN_BLOCK))),
        ("scan top", &p.scan_top, (1, 1)),
        ("scan add", &p.scan_add, over_buckets),
        ("place", &p.place, over_items),
        ("rank", &p.rank, over_items),
        ("sort", &p.sort, groups_2d(buckets.div_ceil(64))),
    ]
}

fn encode_steps(ctx: &GpuContext, enc: &mut wgpu::CommandEncoder, steps: &[(&'static str, &wgpu::ComputePipeline, (u32, u32))], bufs: &PhotonBuffers) {
    for &(_, pipeline, (x, y)) in steps {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("grid build"), timestamp_writes: None });
        ctx.first_use(pipeline);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bufs.bind_group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
}

/// Builds one grid and waits for it.
pub fn build_grid(ctx: &GpuContext, p: &GridPipelines, bufs: &PhotonBuffers, n: u32, buckets: u32) -> Result<(), GpuError> {
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("grid build") });
    encode_grid_build(ctx, &mut enc, p, bufs, n, buckets);
    let sub = ctx.queue.submit([enc.finish()]);
    ctx.wait(sub, "building a photon grid")
}

/// [`build_grid`] one dispatch per submission, timed (for the benchmark).
pub fn build_grid_profiled(ctx: &GpuContext, p: &GridPipelines, bufs: &PhotonBuffers, n: u32, buckets: u32) -> Result<Vec<(&'static str, f64)>, GpuError> {
    let mut times = Vec::new();
    for step in steps(p, n, buckets) {
        let t = std::time::Instant::now();
        let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("grid build step") });
        encode_steps(ctx, &mut enc, &[step], bufs);
        let sub = ctx.queue.submit([enc.finish()]);
        ctx.wait(sub, "building a photon grid")?;
        times.push((step.0, t.elapsed().as_secs_f64()));
    }
    Ok(times)
}
