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
    pub sort: wgpu::ComputePipeline,
}

/// Workgroups for `total` groups as a 2D grid (at most 65535 per side).
pub fn groups_2d(total: u32) -> (u32, u32) {
    let x = total.clamp(1, 65535);
    (x, total.div_ceil(x).max(1))
}

/// Records the dispatches that build grid `params.build_grid` from
/// `n` source items into `buckets` buckets (the params must be written).
pub fn encode_grid_build(enc: &mut wgpu::CommandEncoder, p: &GridPipelines, bufs: &PhotonBuffers, n: u32, buckets: u32) {
    let over_buckets = groups_2d(buckets.div_ceil(256));
    let over_items = groups_2d(n.div_ceil(256));
    let steps: [(&wgpu::ComputePipeline, (u32, u32)); 8] = [
        (&p.clear, over_buckets),
        (&p.count, over_items),
        (&p.scan_blocks, over_buckets),
        (&p.scan_top, (1, 1)),
        (&p.scan_add, over_buckets),
        (&p.clear, over_buckets),
        (&p.place, over_items),
        (&p.sort, groups_2d(buckets.div_ceil(64))),
    ];
    for (pipeline, (x, y)) in steps {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some("grid build"), timestamp_writes: None });
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bufs.bind_group, &[]);
        pass.dispatch_workgroups(x, y, 1);
    }
}

/// Builds one grid and waits for it.
pub fn build_grid(ctx: &GpuContext, p: &GridPipelines, bufs: &PhotonBuffers, n: u32, buckets: u32) -> Result<(), GpuError> {
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some("grid build") });
    encode_grid_build(&mut enc, p, bufs, n, buckets);
    let sub = ctx.queue.submit([enc.finish()]);
    ctx.wait(sub, "building a photon grid")
}
