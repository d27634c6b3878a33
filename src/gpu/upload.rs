//! Scene upload: the flat Pod arrays of [`SceneData`] become storage buffers
//! in the binding order of `shaders/shared/bindings.wgsl`; binding 8 is the
//! kernel's output (the film, or a test kernel's results). Every buffer is
//! checked against the device's storage-binding limit first, so an oversized
//! scene is refused with a message instead of a device loss.

use bytemuck::Pod;
use wgpu::util::DeviceExt;

use super::compose::Features;
use super::{GpuContext, GpuError};
use crate::layout::Frame;
use crate::scene_data::SceneData;

pub struct SceneBuffers {
    pub frame: wgpu::Buffer,
    pub storage: Vec<wgpu::Buffer>,
    pub layout: wgpu::BindGroupLayout,
    pub pipeline_layout: wgpu::PipelineLayout,
}

/// Number of scene bindings before the output binding.
pub const OUTPUT_BINDING: u32 = 8;

fn storage_buffer<T: Pod + Default>(ctx: &GpuContext, label: &'static str, data: &[T]) -> Result<wgpu::Buffer, GpuError> {
    // Empty arrays cannot be bound: upload one zeroed element instead (the
    // kernels never read it, since the counts in `Frame` say zero).
    let one = [T::default()];
    let data = if data.is_empty() { &one[..] } else { data };
    let bytes: &[u8] = bytemuck::cast_slice(data);
    let limit = ctx.max_storage_binding();
    if bytes.len() as u64 > limit {
        return Err(GpuError::TooLarge { what: label, size: bytes.len() as u64, limit, adapter: ctx.info.name.clone() });
    }
    Ok(ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some(label),
        contents: bytes,
        usage: wgpu::BufferUsages::STORAGE,
    }))
}

/// Uploads the scene; with feature `BVH_CWBVH` bindings 6 and 7 hold the
/// CWBVH (the scene's own, or one built here).
pub fn upload_scene(ctx: &GpuContext, scene: &SceneData, features: &Features, outputs: u32) -> Result<SceneBuffers, GpuError> {
    let frame = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("frame"),
        size: std::mem::size_of::<Frame>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let mut storage = vec![
        storage_buffer(ctx, "triangles", &scene.triangles)?,
        storage_buffer(ctx, "spheres", &scene.spheres)?,
        storage_buffer(ctx, "materials", &scene.materials)?,
        storage_buffer(ctx, "lights", &scene.lights)?,
        // The environment map's block follows the CDF (lights::envmap), then
        // the instances' records (frame.instance_base) and the triangles'
        // texture coordinates (frame.uv_base).
        storage_buffer(ctx, "light CDF, environment map, instances and uvs", &scene.aux_words())?,
    ];
    if features.0.contains("BVH_CWBVH") {
        let built;
        let cw = match &scene.cwbvh {
            Some(cw) => cw,
            None => {
                built = crate::bvh::cwbvh::build_cwbvh(&scene.triangles, &scene.spheres);
                &built
            }
        };
        storage.push(storage_buffer(ctx, "CWBVH nodes", &cw.nodes)?);
        storage.push(storage_buffer(ctx, "BVH primitive references", &cw.prim_refs)?);
    } else {
        storage.push(storage_buffer(ctx, "BVH nodes", &scene.bvh.nodes)?);
        storage.push(storage_buffer(ctx, "BVH primitive references", &scene.bvh.prim_refs)?);
    }
    let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    };
    let mut entries = vec![entry(0, wgpu::BufferBindingType::Uniform)];
    for b in 1..OUTPUT_BINDING {
        entries.push(entry(b, wgpu::BufferBindingType::Storage { read_only: true }));
    }
    for b in OUTPUT_BINDING..OUTPUT_BINDING + outputs {
        entries.push(entry(b, wgpu::BufferBindingType::Storage { read_only: false }));
    }
    let layout = ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("scene"), entries: &entries });
    let pipeline_layout = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("scene"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    Ok(SceneBuffers { frame, storage, layout, pipeline_layout })
}

impl SceneBuffers {
    /// Binds the scene and `outputs` (bindings 8, 9, …).
    pub fn bind_group(&self, ctx: &GpuContext, outputs: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let mut entries = vec![wgpu::BindGroupEntry { binding: 0, resource: self.frame.as_entire_binding() }];
        for (i, b) in self.storage.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: i as u32 + 1, resource: b.as_entire_binding() });
        }
        for (i, out) in outputs.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: OUTPUT_BINDING + i as u32, resource: out.as_entire_binding() });
        }
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("scene"), layout: &self.layout, entries: &entries })
    }

    pub fn write_frame(&self, ctx: &GpuContext, frame: &Frame) {
        ctx.queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(frame));
    }
}

/// A read-write storage buffer of `bytes` bytes for a kernel's output.
pub fn output_buffer(ctx: &GpuContext, label: &'static str, bytes: u64) -> Result<wgpu::Buffer, GpuError> {
    let limit = ctx.max_storage_binding();
    if bytes > limit {
        return Err(GpuError::TooLarge { what: label, size: bytes, limit, adapter: ctx.info.name.clone() });
    }
    Ok(ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    }))
}
