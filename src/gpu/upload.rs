//! Scene upload: the flat Pod arrays of [`SceneData`] become storage buffers
//! in the binding order of `shaders/shared/bindings.wgsl`; binding 8 is the
//! kernel's output (the film, or a test kernel's results). Triangles and
//! BVH nodes above the device's storage-binding limit are cut into
//! [`GEOMETRY_CHUNKS`] bindings (feature `SPLIT_GEOMETRY`, added by
//! [`upload_scene`]); every other buffer, and a chunk, is checked against
//! the limit first, so what still cannot fit is refused with the numbers
//! instead of a device loss.

use bytemuck::Pod;
use wgpu::util::DeviceExt;

use super::compose::Features;
use super::{GpuContext, GpuError};
use crate::layout::Frame;
use crate::scene_data::SceneData;

pub struct SceneBuffers {
    pub frame: wgpu::Buffer,
    /// A small scene's CWBVH nodes, triangles and primitive references as a
    /// uniform buffer ([`HOT_BINDING`], `Hot` in shared/bindings.wgsl),
    /// with `HOT_GEOMETRY`; else 16 unread bytes.
    pub hot: wgpu::Buffer,
    /// Its materials and lights as a uniform buffer, with `HOT_SHADING`.
    pub hot_shading: wgpu::Buffer,
    /// (binding, buffer) of every storage buffer of the scene.
    pub storage: Vec<(u32, wgpu::Buffer)>,
    pub layout: wgpu::BindGroupLayout,
    pub pipeline_layout: wgpu::PipelineLayout,
    /// log2 of the triangles and nodes per chunk with `SPLIT_GEOMETRY`
    /// (written into every frame: `Frame::tri_shift`, `node_shift`).
    pub shifts: (u32, u32),
    /// The features asked for, plus `SPLIT_GEOMETRY` where the upload
    /// split the geometry: what the kernels must be composed with.
    pub features: Features,
}


/// A scene of at most [`HOT_NODES`] CWBVH nodes, [`HOT_TRIS`] triangles
/// and [`HOT_REFS`] primitive references is also uploaded as one uniform
/// buffer (feature `HOT_GEOMETRY`), and the kernels read those from it:
/// llvmpipe reads a uniform with one gather per component, a storage
/// buffer with a loop over the SIMD lanes. (Reading only the first nodes
/// from it, with a branch, made the bunny slower.) The references are
/// stored as leaf words ([`leaf_words`]). 48 KiB: within the 64 KiB that
/// every device binds as a uniform. (256 references make far fewer than
/// 256 nodes: a node has up to eight children.)
pub const HOT_BINDING: u32 = 30;
pub const HOT_NODES: usize = 256;
pub const HOT_TRIS: usize = 256;
pub const HOT_REFS: usize = 256;

/// Likewise a scene of at most [`HOT_MATERIALS`] materials and
/// [`HOT_LIGHTS`] lights has them in a uniform buffer too (binding
/// [`HOT_SHADING_BINDING`], feature `HOT_SHADING`), with the light CDF
/// (37 KiB).
pub const HOT_SHADING_BINDING: u32 = 31;
pub const HOT_MATERIALS: usize = 256;
pub const HOT_LIGHTS: usize = 256;

/// The auxiliary words bound again as `array<vec4<u32>>` for a scene with
/// CSG solids (`aux_quads` in shared/bindings.wgsl).
pub const AUX_QUADS_BINDING: u32 = 45;

/// The primitive references as leaf words (`leaf_word` in
/// shared/bindings.wgsl, feature `LEAF_WORDS`): three 16-byte vectors per
/// reference, its id in the first's w; then a triangle's corners in the
/// three xyz, or a sphere's two words (`Sphere`'s 32 bytes) in the second
/// and third. Measured on lavapipe: the bunny 1.4–1.5× faster than with the
/// references and triangles apart (docs/performance.md).
fn leaf_words(scene: &SceneData, prim_refs: &[u32]) -> Vec<u32> {
    let mut leaf = vec![0u32; prim_refs.len() * 12];
    for (slot, &r) in leaf.chunks_exact_mut(12).zip(prim_refs) {
        if let Some(t) = scene.triangles.get(r as usize) {
            for (k, p) in [t.p0, t.p1, t.p2].iter().enumerate() {
                slot[4 * k..4 * k + 3].copy_from_slice(bytemuck::cast_slice(p));
            }
        } else if let Some(sp) = scene.spheres.get(r as usize - scene.triangles.len()) {
            slot[4..12].copy_from_slice(bytemuck::cast_slice(std::slice::from_ref(sp)));
        }
        slot[3] = r;
    }
    leaf
}

/// One array of a hot uniform: its bytes and its capacity in bytes
/// (`cap` elements, the WGSL array's fixed length).
fn block<T: Pod>(data: &[T], cap: usize) -> (&[u8], usize) {
    (bytemuck::cast_slice(data), cap * std::mem::size_of::<T>())
}

/// A uniform buffer of `blocks` back to back, each zero-padded to its
/// capacity (the layout of `Hot` / `HotShading` in shared/bindings.wgsl),
/// when the scene uses it (`on`); else 16 bytes the kernels do not read.
fn hot_uniform(ctx: &GpuContext, label: &'static str, on: bool, blocks: &[(&[u8], usize)]) -> wgpu::Buffer {
    let mut contents = vec![0u8; 16];
    if on {
        contents = Vec::with_capacity(blocks.iter().map(|b| b.1).sum());
        for &(bytes, cap) in blocks {
            assert!(bytes.len() <= cap, "{label}: {} bytes in a block of {cap}", bytes.len());
            contents.extend_from_slice(bytes);
            contents.resize(contents.len() + cap - bytes.len(), 0);
        }
    }
    ctx.device.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some(label), contents: &contents, usage: wgpu::BufferUsages::UNIFORM })
}

/// What a kernel's binding from [`OUTPUT_BINDING`] on holds: parameters
/// written by the host (a uniform buffer), or read-write storage.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum OutputBinding {
    Uniform,
    Storage,
}

/// Number of scene bindings before the output binding.
pub const OUTPUT_BINDING: u32 = 8;
/// Chunks of a split array; chunk k ≥ 1 of the triangles is at binding
/// `TRIANGLE_CHUNK_BINDING + k - 1`, of the nodes at `NODE_CHUNK_BINDING + k - 1`.
/// Six: the photon kernels' 7 scene and 13 storage output bindings plus 2 × 5
/// chunks stay within lavapipe's 32 storage buffers per stage; 6 × 128 MiB
/// of triangles is 12.5 M of them.
pub const GEOMETRY_CHUNKS: u32 = 6;
pub const TRIANGLE_CHUNK_BINDING: u32 = 32;
pub const NODE_CHUNK_BINDING: u32 = 40;

/// `data` in [`GEOMETRY_CHUNKS`] buffers of 2^shift elements each (the
/// largest power of two whose bytes fit the limit; unused chunks hold one
/// zeroed element). Returns the buffers and the shift.
fn chunked_buffers<T: Pod + Default>(ctx: &GpuContext, label: &'static str, data: &[T]) -> Result<(Vec<wgpu::Buffer>, u32), GpuError> {
    let limit = ctx.max_storage_binding();
    let elem = std::mem::size_of::<T>() as u64;
    let per = (limit / elem).max(1);
    let shift = 63 - per.leading_zeros();
    let chunk = 1usize << shift;
    let needed = data.len().div_ceil(chunk).max(1) as u32;
    if needed > GEOMETRY_CHUNKS {
        return Err(GpuError::TooLargeSplit { what: label, size: std::mem::size_of_val(data) as u64, chunks: GEOMETRY_CHUNKS, limit, adapter: ctx.info.name.clone() });
    }
    let mut out = Vec::new();
    for k in 0..GEOMETRY_CHUNKS as usize {
        let part = if k * chunk < data.len() { &data[k * chunk..((k + 1) * chunk).min(data.len())] } else { &[] };
        out.push(storage_buffer(ctx, label, part)?);
    }
    Ok((out, shift))
}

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
/// CWBVH (the scene's own, or one built here). Adds `SPLIT_GEOMETRY` to
/// the features when the triangles or the nodes exceed the device's
/// storage-binding limit, else `LEAF_WORDS` (binding 7 then holds
/// [`leaf_words`]) and, for small scenes, `HOT_GEOMETRY` / `HOT_SHADING`:
/// kernels are composed with [`SceneBuffers::features`].
pub fn upload_scene(ctx: &GpuContext, scene: &SceneData, features: &Features, outputs: &[OutputBinding]) -> Result<SceneBuffers, GpuError> {
    let frame = ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some("frame"),
        size: std::mem::size_of::<Frame>() as u64,
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    });
    let built;
    let cw = if features.0.contains("BVH_CWBVH") {
        match &scene.cwbvh {
            Some(cw) => Some(cw),
            None => {
                built = scene.build_cwbvh();
                built.as_ref()
            }
        }
    } else {
        None
    };
    let node_bytes = cw.map_or(std::mem::size_of_val(scene.bvh.nodes.as_slice()), |cw| std::mem::size_of_val(cw.nodes.as_slice())) as u64;
    let limit = ctx.max_storage_binding();
    let mut features = features.clone();
    if std::mem::size_of_val(scene.triangles.as_slice()) as u64 > limit || node_bytes > limit {
        features.0.insert("SPLIT_GEOMETRY");
    }
    let split = features.0.contains("SPLIT_GEOMETRY");
    let mut shifts = (0, 0);
    // Chunks k ≥ 1 of the split arrays, with their bindings.
    let mut chunks = Vec::new();
    let prim_refs = cw.map_or(&scene.bvh.prim_refs, |cw| &cw.prim_refs);
    let hot_geometry = !split && cw.is_some_and(|cw| cw.nodes.len() <= HOT_NODES) && scene.triangles.len() <= HOT_TRIS && prim_refs.len() <= HOT_REFS;
    // A scene that is not split stores its references as leaf words
    // (LEAF_WORDS), where they fit a binding; a hot one in its uniform.
    let leaf = (!split && prim_refs.len() as u64 * 48 <= limit).then(|| leaf_words(scene, prim_refs));
    if leaf.is_some() {
        features.0.insert("LEAF_WORDS");
    }
    let triangles = array_buffers(ctx, "triangles", &scene.triangles, split, TRIANGLE_CHUNK_BINDING, &mut shifts.0, &mut chunks)?;
    let nodes = match cw {
        Some(cw) => array_buffers(ctx, "CWBVH nodes", &cw.nodes, split, NODE_CHUNK_BINDING, &mut shifts.1, &mut chunks)?,
        None => array_buffers(ctx, "BVH nodes", &scene.bvh.nodes, split, NODE_CHUNK_BINDING, &mut shifts.1, &mut chunks)?,
    };
    let ref_buffer = match &leaf {
        Some(words) if !hot_geometry => storage_buffer(ctx, "BVH primitive references as leaf words", words)?,
        Some(_) => storage_buffer::<u32>(ctx, "BVH primitive references (in the hot uniform)", &[])?,
        None => storage_buffer(ctx, "BVH primitive references", prim_refs)?,
    };
    let shading_fits = !split && scene.materials.len() <= HOT_MATERIALS && scene.lights.len() <= HOT_LIGHTS;
    for (on, name) in [(hot_geometry, "HOT_GEOMETRY"), (shading_fits, "HOT_SHADING")] {
        if on {
            features.0.insert(name);
        }
    }
    let cw_nodes = cw.map_or(&[][..], |cw| cw.nodes.as_slice());
    // (A hot scene is not split, so it has its leaf words.)
    let hot_leaf = leaf.as_deref().filter(|_| hot_geometry).unwrap_or_default();
    let hot = hot_uniform(
        ctx,
        "small scene's geometry (HOT_GEOMETRY)",
        hot_geometry,
        &[block(cw_nodes, HOT_NODES), block(&scene.triangles, HOT_TRIS), block(hot_leaf, 12 * HOT_REFS)],
    );
    let hot_shading = hot_uniform(ctx, "materials and lights (HOT_SHADING)", shading_fits, &[block(&scene.materials, HOT_MATERIALS), block(&scene.lights, HOT_LIGHTS), block(&scene.light_cdf, HOT_LIGHTS)]);
    // Padded to whole vec4s for its second binding (`aux_quads`).
    let mut aux_words = scene.aux_words_with(cw);
    aux_words.resize(aux_words.len().next_multiple_of(4), 0.0);
    let aux = storage_buffer(ctx, "light CDF, environment map, instances, uvs and CSG records", &aux_words)?;
    let storage = vec![
        triangles,
        storage_buffer(ctx, "spheres", &scene.spheres)?,
        storage_buffer(ctx, "materials", &scene.materials)?,
        storage_buffer(ctx, "lights", &scene.lights)?,
        // The environment map's block follows the CDF (lights::envmap), then
        // the instances' records (frame.instance_base), the triangles'
        // texture coordinates (frame.uv_base) and the CSG records.
        aux.clone(),
        nodes,
        ref_buffer,
    ];
    // A CSG scene's kernels read the records four words at a time from the
    // same buffer (`aux_quads`).
    let quads = (!scene.csgs.is_empty()).then_some((AUX_QUADS_BINDING, aux));
    let storage: Vec<(u32, wgpu::Buffer)> = storage.into_iter().enumerate().map(|(i, b)| (i as u32 + 1, b)).chain(chunks).chain(quads).collect();
    let entry = |binding: u32, ty: wgpu::BufferBindingType| wgpu::BindGroupLayoutEntry {
        binding,
        visibility: wgpu::ShaderStages::COMPUTE,
        ty: wgpu::BindingType::Buffer { ty, has_dynamic_offset: false, min_binding_size: None },
        count: None,
    };
    let mut entries = vec![
        entry(0, wgpu::BufferBindingType::Uniform),
        entry(HOT_BINDING, wgpu::BufferBindingType::Uniform),
        entry(HOT_SHADING_BINDING, wgpu::BufferBindingType::Uniform),
    ];
    for (b, _) in &storage {
        entries.push(entry(*b, wgpu::BufferBindingType::Storage { read_only: true }));
    }
    for (b, kind) in (OUTPUT_BINDING..).zip(outputs) {
        let ty = match kind {
            OutputBinding::Uniform => wgpu::BufferBindingType::Uniform,
            OutputBinding::Storage => wgpu::BufferBindingType::Storage { read_only: false },
        };
        entries.push(entry(b, ty));
    }
    let layout = ctx.device.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor { label: Some("scene"), entries: &entries });
    let pipeline_layout = ctx.device.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor {
        label: Some("scene"),
        bind_group_layouts: &[Some(&layout)],
        immediate_size: 0,
    });
    Ok(SceneBuffers { frame, hot, hot_shading, storage, layout, pipeline_layout, shifts, features })
}

/// An array as one buffer, or with `split` in chunks: returns the first
/// chunk and appends the others to `chunks`, at bindings `base`, `base + 1`, ….
fn array_buffers<T: Pod + Default>(
    ctx: &GpuContext,
    label: &'static str,
    data: &[T],
    split: bool,
    base: u32,
    shift: &mut u32,
    chunks: &mut Vec<(u32, wgpu::Buffer)>,
) -> Result<wgpu::Buffer, GpuError> {
    if !split {
        return storage_buffer(ctx, label, data);
    }
    let (mut bufs, s) = chunked_buffers(ctx, label, data)?;
    *shift = s;
    chunks.extend(bufs.drain(1..).enumerate().map(|(k, b)| (base + k as u32, b)));
    Ok(bufs.remove(0))
}

impl SceneBuffers {
    /// Binds the scene and `outputs` (bindings 8, 9, …).
    pub fn bind_group(&self, ctx: &GpuContext, outputs: &[&wgpu::Buffer]) -> wgpu::BindGroup {
        let mut entries = vec![
            wgpu::BindGroupEntry { binding: 0, resource: self.frame.as_entire_binding() },
            wgpu::BindGroupEntry { binding: HOT_BINDING, resource: self.hot.as_entire_binding() },
            wgpu::BindGroupEntry { binding: HOT_SHADING_BINDING, resource: self.hot_shading.as_entire_binding() },
        ];
        for (binding, b) in &self.storage {
            entries.push(wgpu::BindGroupEntry { binding: *binding, resource: b.as_entire_binding() });
        }
        for (i, out) in outputs.iter().enumerate() {
            entries.push(wgpu::BindGroupEntry { binding: OUTPUT_BINDING + i as u32, resource: out.as_entire_binding() });
        }
        ctx.device.create_bind_group(&wgpu::BindGroupDescriptor { label: Some("scene"), layout: &self.layout, entries: &entries })
    }

    /// Writes `frame` with this upload's chunk shifts.
    pub fn write_frame(&self, ctx: &GpuContext, frame: &Frame) {
        let frame = Frame { tri_shift: self.shifts.0, node_shift: self.shifts.1, ..*frame };
        ctx.queue.write_buffer(&self.frame, 0, bytemuck::bytes_of(&frame));
    }
}

/// A uniform buffer of `bytes` bytes that the host writes.
pub fn uniform_buffer(ctx: &GpuContext, label: &'static str, bytes: u64) -> wgpu::Buffer {
    ctx.device.create_buffer(&wgpu::BufferDescriptor {
        label: Some(label),
        size: bytes.max(16),
        usage: wgpu::BufferUsages::UNIFORM | wgpu::BufferUsages::COPY_DST,
        mapped_at_creation: false,
    })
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
