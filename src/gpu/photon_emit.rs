//! The emission pass on the GPU (`shaders/integrator/photon/emit.wgsl`):
//! photon paths in dispatches of [`EMIT_CHUNK`], then the stored counts read
//! back; if a raw map overflowed, it grows and the pass runs again, so what
//! is stored never depends on the capacity.

use super::photon_grid::groups_2d;
use super::photon_buffers::{self as pb, dispatch, read_u32s, write_params, PhotonBuffers, PHOTON_BYTES};
use super::upload::SceneBuffers;
use super::{GpuContext, GpuError};
use crate::layout::PhotonParams;

/// Photon paths per emission dispatch (keeps submissions short).
pub const EMIT_CHUNK: u32 = 1 << 18;

/// Emits the pass's photons; grows the raw maps and re-emits until they fit.
/// Returns (caustic photons, global photons, photon rays).
pub fn emit(ctx: &GpuContext, pipeline: &wgpu::ComputePipeline, scene_bufs: &SceneBuffers, bufs: &mut PhotonBuffers, params: &mut PhotonParams) -> Result<(u32, u32, u64), GpuError> {
    loop {
        params.capacity = ((bufs_capacity(bufs)) as u32).max(1);
        let counters = &bufs.buffers[pb::COUNTERS];
        ctx.queue.write_buffer(counters, 0, &[0u8; 16]);
        let mut base = 0;
        while base < params.paths {
            params.emit_base = base;
            write_params(ctx, bufs, params);
            let n = EMIT_CHUNK.min(params.paths - base);
            dispatch(ctx, pipeline, bufs, groups_2d(n.div_ceil(64)), "photon emission")?;
            base += n;
        }
        let c = read_u32s(ctx, &bufs.buffers[pb::COUNTERS], 0, 3)?;
        let need = c[0].max(c[1]) as u64;
        if need <= params.capacity as u64 {
            return Ok((c[0], c[1], c[2] as u64));
        }
        let bytes = need * PHOTON_BYTES;
        bufs.ensure(ctx, scene_bufs, &[(pb::RAW_CAUSTIC, bytes), (pb::RAW_GLOBAL, bytes)])?;
    }
}

/// Slots in the smaller of the two raw maps.
fn bufs_capacity(bufs: &PhotonBuffers) -> u64 {
    bufs.buffers[pb::RAW_CAUSTIC].size().min(bufs.buffers[pb::RAW_GLOBAL].size()) / PHOTON_BYTES
}
