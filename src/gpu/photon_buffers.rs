//! The photon passes' buffers (bindings 8 ..= 21 of
//! `shaders/integrator/photon/bindings.wgsl`, in this order) and their one
//! bind group. Buffers grow on demand; each size is checked against the
//! device's storage-binding limit first, so a photon count too large for the
//! device is refused with the numbers instead of a device loss.

use super::readback::read_range;
use super::upload::{output_buffer, uniform_buffer, OutputBinding, SceneBuffers};
use super::{GpuContext, GpuError};
use crate::layout::{Photon, PhotonParams};

pub const PHOTON_BYTES: u64 = std::mem::size_of::<Photon>() as u64;

/// Binding order after the scene's.
pub const PARAMS: usize = 0;
pub const COUNTERS: usize = 1;
pub const RAW_CAUSTIC: usize = 2;
pub const RAW_GLOBAL: usize = 3;
pub const GRID_START: usize = 4;
pub const GRID_ITEMS: usize = 5;
pub const RECORDS: usize = 6;
pub const FILM: usize = 7;
pub const SCRATCH_BUCKET: usize = 8;
pub const SCRATCH_COUNT: usize = 9;
pub const SCRATCH_IDX: usize = 10;
pub const SCRATCH_KEY: usize = 11;
pub const BLOCK_SUMS: usize = 12;
pub const SCRATCH_CURSOR: usize = 13;
pub const COUNT: usize = 14;

/// The params are a uniform buffer, the rest read-write storage.
pub const BINDINGS: [OutputBinding; COUNT] = {
    let mut b = [OutputBinding::Storage; COUNT];
    b[PARAMS] = OutputBinding::Uniform;
    b
};

const LABELS: [&str; COUNT] = [
    "photon params",
    "photon counters",
    "caustic photons",
    "global photons",
    "photon grid starts",
    "photon grid items",
    "irradiance records",
    "film",
    "grid scratch: buckets",
    "grid scratch: counts",
    "grid scratch: indices",
    "grid scratch: keys",
    "grid scratch: block sums",
    "grid scratch: cursors",
];

pub struct PhotonBuffers {
    pub buffers: Vec<wgpu::Buffer>,
    sizes: Vec<u64>,
    pub bind_group: wgpu::BindGroup,
}

impl PhotonBuffers {
    /// Minimal buffers and a film of `film_bytes`.
    pub fn new(ctx: &GpuContext, scene: &SceneBuffers, film_bytes: u64) -> Result<Self, GpuError> {
        let mut sizes = vec![256u64; COUNT];
        sizes[PARAMS] = std::mem::size_of::<PhotonParams>() as u64;
        sizes[FILM] = film_bytes;
        let buffers = (0..COUNT)
            .map(|i| match BINDINGS[i] {
                OutputBinding::Uniform => Ok(uniform_buffer(ctx, LABELS[i], sizes[i])),
                OutputBinding::Storage => output_buffer(ctx, LABELS[i], sizes[i]),
            })
            .collect::<Result<Vec<_>, _>>()?;
        let bind_group = Self::bind(ctx, scene, &buffers);
        Ok(Self { buffers, sizes, bind_group })
    }

    fn bind(ctx: &GpuContext, scene: &SceneBuffers, buffers: &[wgpu::Buffer]) -> wgpu::BindGroup {
        let refs: Vec<&wgpu::Buffer> = buffers.iter().collect();
        scene.bind_group(ctx, &refs)
    }

    /// Makes buffer `which` at least `bytes` long (its contents are lost if
    /// it grows); rebinds when anything grew. Returns whether it grew.
    pub fn ensure(&mut self, ctx: &GpuContext, scene: &SceneBuffers, sizes: &[(usize, u64)]) -> Result<bool, GpuError> {
        let mut grew = false;
        for &(which, bytes) in sizes {
            if bytes > self.sizes[which] {
                // Grow by half again, so a slowly rising count rebinds rarely.
                let limit = ctx.max_storage_binding();
                let want = ((bytes + bytes / 2).min(limit.max(bytes)) + 15) / 16 * 16;
                self.buffers[which] = output_buffer(ctx, LABELS[which], want).map_err(|e| match e {
                    // Name the remedy: the photons of one pass must fit one binding.
                    GpuError::TooLarge { what, size, limit, adapter } if which != FILM => GpuError::PhotonsTooLarge { what, size, limit, adapter },
                    e => e,
                })?;
                self.sizes[which] = want;
                grew = true;
            }
        }
        if grew {
            self.bind_group = Self::bind(ctx, scene, &self.buffers);
        }
        Ok(grew)
    }

    /// Bytes held by the photon data (everything but the film and params).
    pub fn bytes(&self) -> u64 {
        self.sizes.iter().enumerate().filter(|(i, _)| *i != FILM && *i != PARAMS).map(|(_, s)| s).sum()
    }
}

/// One dispatch of a photon kernel with the photon bind group, waited for.
pub fn dispatch(ctx: &GpuContext, pipeline: &wgpu::ComputePipeline, bufs: &PhotonBuffers, groups: (u32, u32), what: &str) -> Result<(), GpuError> {
    let mut enc = ctx.device.create_command_encoder(&wgpu::CommandEncoderDescriptor { label: Some(what) });
    {
        let mut pass = enc.begin_compute_pass(&wgpu::ComputePassDescriptor { label: Some(what), timestamp_writes: None });
        ctx.first_use(pipeline);
        pass.set_pipeline(pipeline);
        pass.set_bind_group(0, &bufs.bind_group, &[]);
        pass.dispatch_workgroups(groups.0, groups.1, 1);
    }
    let sub = ctx.queue.submit([enc.finish()]);
    ctx.wait(sub, what)
}

pub fn write_params(ctx: &GpuContext, bufs: &PhotonBuffers, p: &PhotonParams) {
    ctx.queue.write_buffer(&bufs.buffers[PARAMS], 0, bytemuck::bytes_of(p));
}

/// `count` words of `buffer` from word `offset_words`.
pub fn read_u32s(ctx: &GpuContext, buffer: &wgpu::Buffer, offset_words: u64, count: u64) -> Result<Vec<u32>, GpuError> {
    // read_buffer copies from offset 0; read the prefix and slice.
    let bytes = read_range(ctx, buffer, offset_words * 4, count * 4)?;
    Ok(bytemuck::cast_slice::<u8, u32>(&bytes).to_vec())
}
