//! The AOV layers on the GPU: `shaders/integrator/aov.wgsl` over bands of
//! rows, twin of [`crate::integrator::aov::aov_sums_cpu`].

use super::compose::Features;
use super::kernels;
use super::path_pass::BoundKernel;
use super::readback::read_buffer;
use super::{GpuContext, GpuError};
use crate::integrator::aov::AovSums;
use crate::scene_data::SceneData;

/// Camera rays per dispatch, about (a band of whole rows).
const RAYS_PER_BAND: u64 = 1 << 20;

/// Every pixel's sums over `samples` rays.
pub fn aov_sums_gpu(ctx: &GpuContext, scene: &SceneData, samples: u32) -> Result<Vec<AovSums>, GpuError> {
    let f = scene.frame;
    let per_row = f.width as u64 * samples.max(1) as u64;
    let rows = (RAYS_PER_BAND / per_row).clamp(1, f.height as u64) as u32;
    let bytes = |rows: u32| rows as u64 * f.width as u64 * std::mem::size_of::<AovSums>() as u64;
    let k = BoundKernel::new(ctx, scene, kernels::AOV, &Features::of_scene(scene), bytes(rows))?;
    let mut out = Vec::with_capacity((f.width * f.height) as usize);
    let mut row = 0;
    while row < f.height {
        let count = rows.min(f.height - row);
        let mut frame = f;
        frame.row_start = row;
        frame.row_count = count;
        frame.sample_count = samples;
        k.buffers.write_frame(ctx, &frame);
        k.dispatch(ctx, (f.width.div_ceil(8), count.div_ceil(8)), None)?;
        out.extend(bytemuck::pod_collect_to_vec::<u8, AovSums>(&read_buffer(ctx, &k.output, bytes(count))?));
        row += count;
    }
    Ok(out)
}
