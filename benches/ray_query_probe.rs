//! Probe: what would the driver's own ray traversal (Vulkan ray queries,
//! wgpu's `EXPERIMENTAL_RAY_QUERY`) give against ours? Traces diffuse
//! paths with a shadow ray per vertex (`ray_query_probe.wgsl`) through a
//! BLAS of the scene's triangles, and prints its rays/s beside the rays/s
//! of our GPU path tracer (CWBVH megakernel, which also shades and samples
//! lights) and of the CPU backend on the same scenes: the Cornell box and
//! the bunny in it (`benches/throughput.rs`'s scenes).
//! `cargo bench --bench ray_query_probe [-- SPP]`. Prints "skipped" where
//! the adapter has no ray queries (lavapipe of Mesa 22.3). Not a renderer
//! path: the driver's intersections are not the CPU twin's, so its images
//! could not be compared bit for bit (docs/performance.md, eighteenth
//! session, has its figures: on lavapipe of Mesa 25.0.7 the driver's
//! traversal is 0.4–0.8× ours on the Cornell box and 0.004× on the bunny).

use std::path::Path;
use std::time::Instant;

use liar_gpu::gpu::readback::read_buffer;
use liar_gpu::gpu::GpuContext;
use liar_gpu::scene_data::{build_scene, SceneData};
use wgpu::util::DeviceExt;

const DEPTH: u32 = 8;
/// A first run longer than this (seconds) is the only one.
const SLOW: f64 = 10.0;

#[repr(C)]
#[derive(Clone, Copy, bytemuck::Pod, bytemuck::Zeroable)]
struct Probe {
    cam_pos: [f32; 4],
    cam_forward: [f32; 4],
    cam_right: [f32; 4],
    cam_up: [f32; 4],
    light: [f32; 4],
    width: u32,
    height: u32,
    spp: u32,
    max_depth: u32,
}

/// Rays/s of the probe on `scene` at `size`² and `spp`, and its build time.
fn probe(ctx: &GpuContext, scene: &SceneData, size: u32, spp: u32) -> (f64, f64) {
    let dev = &ctx.device;
    let corners: Vec<f32> = scene.triangles.iter().flat_map(|t| t.p0.into_iter().chain(t.p1).chain(t.p2)).collect();
    let vertex_count = corners.len() as u32 / 3;
    let vbuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor {
        label: Some("probe corners"),
        contents: bytemuck::cast_slice(&corners),
        usage: wgpu::BufferUsages::BLAS_INPUT | wgpu::BufferUsages::STORAGE,
    });
    let size_desc = wgpu::BlasTriangleGeometrySizeDescriptor { vertex_format: wgpu::VertexFormat::Float32x3, vertex_count, index_format: None, index_count: None, flags: wgpu::AccelerationStructureGeometryFlags::OPAQUE };
    let blas = dev.create_blas(
        &wgpu::CreateBlasDescriptor { label: Some("probe blas"), flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE, update_mode: wgpu::AccelerationStructureUpdateMode::Build },
        wgpu::BlasGeometrySizeDescriptors::Triangles { descriptors: vec![size_desc.clone()] },
    );
    let mut tlas = dev.create_tlas(&wgpu::CreateTlasDescriptor { label: Some("probe tlas"), max_instances: 1, flags: wgpu::AccelerationStructureFlags::PREFER_FAST_TRACE, update_mode: wgpu::AccelerationStructureUpdateMode::Build });
    *tlas.get_mut_single(0).unwrap() = Some(wgpu::TlasInstance::new(&blas, [1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 0.0, 1.0, 0.0], 0, 0xff));
    let t = Instant::now();
    let mut enc = dev.create_command_encoder(&Default::default());
    enc.build_acceleration_structures(
        std::iter::once(&wgpu::BlasBuildEntry {
            blas: &blas,
            geometry: wgpu::BlasGeometries::TriangleGeometries(vec![wgpu::BlasTriangleGeometry { size: &size_desc, vertex_buffer: &vbuf, first_vertex: 0, vertex_stride: 12, index_buffer: None, first_index: None, transform_buffer: None, transform_buffer_offset: None }]),
        }),
        std::iter::once(&tlas),
    );
    ctx.wait(ctx.queue.submit([enc.finish()]), "acceleration structure build").unwrap();
    let build = t.elapsed().as_secs_f64();

    let f = &scene.frame;
    let params = Probe { cam_pos: f.cam_pos, cam_forward: f.cam_forward, cam_right: f.cam_right, cam_up: f.cam_up, light: [0.0, 0.98, 0.0, 0.0], width: size, height: size, spp, max_depth: DEPTH };
    let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe params"), contents: bytemuck::bytes_of(&params), usage: wgpu::BufferUsages::UNIFORM });
    let out_bytes = (size * size) as u64 * 8;
    let out = dev.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size: out_bytes, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
    let entry = |binding, ty| wgpu::BindGroupLayoutEntry { binding, visibility: wgpu::ShaderStages::COMPUTE, ty, count: None };
    let storage = |read_only| wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Storage { read_only }, has_dynamic_offset: false, min_binding_size: None };
    let bgl = dev.create_bind_group_layout(&wgpu::BindGroupLayoutDescriptor {
        label: Some("probe"),
        entries: &[
            entry(0, wgpu::BindingType::Buffer { ty: wgpu::BufferBindingType::Uniform, has_dynamic_offset: false, min_binding_size: None }),
            entry(1, wgpu::BindingType::AccelerationStructure { vertex_return: false }),
            entry(2, storage(true)),
            entry(3, storage(false)),
        ],
    });
    let layout = dev.create_pipeline_layout(&wgpu::PipelineLayoutDescriptor { label: Some("probe"), bind_group_layouts: &[Some(&bgl)], immediate_size: 0 });
    let pipeline = ctx.pipelines("ray query probe", include_str!("ray_query_probe.wgsl"), &["main"], &layout).unwrap().remove(0);
    let bind = dev.create_bind_group(&wgpu::BindGroupDescriptor {
        label: None,
        layout: &bgl,
        entries: &[
            wgpu::BindGroupEntry { binding: 0, resource: ubuf.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 1, resource: tlas.as_binding() },
            wgpu::BindGroupEntry { binding: 2, resource: vbuf.as_entire_binding() },
            wgpu::BindGroupEntry { binding: 3, resource: out.as_entire_binding() },
        ],
    });
    let run = || {
        let t = Instant::now();
        let mut enc = dev.create_command_encoder(&Default::default());
        {
            let mut pass = enc.begin_compute_pass(&Default::default());
            ctx.first_use(&pipeline);
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(size.div_ceil(8), size.div_ceil(8), 1);
        }
        ctx.wait(ctx.queue.submit([enc.finish()]), "ray query probe").unwrap();
        let v = read_buffer(ctx, &out, out_bytes).unwrap();
        let rays: f64 = bytemuck::cast_slice::<u8, [f32; 2]>(&v).iter().map(|p| p[0] as f64).sum();
        (rays, t.elapsed().as_secs_f64())
    };
    // The first run compiles the kernel; the best of the next three counts,
    // unless the first took more than SLOW seconds (lavapipe on the bunny:
    // minutes), when the first counts.
    let (mut rays, first) = run();
    let mut best = rays / first;
    if first < SLOW {
        best = 0.0;
        for _ in 0..3 {
            let (r, s) = run();
            best = best.max(r / s);
            rays = r;
        }
    }
    println!("    (probe: {rays:.0} rays a run, the first run with compilation {first:.2} s{})", if first < SLOW { "" } else { ", counted alone" });
    (best, build)
}

fn main() {
    let spp: u32 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(16);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    // One device for the probe and our path tracer.
    let ctx = match GpuContext::with_features(None, wgpu::Features::EXPERIMENTAL_RAY_QUERY) {
        Ok(c) => c,
        Err(e) => {
            println!("skipped: {e}");
            return;
        }
    };
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let mut scenes = vec![("cornell box", build_scene(&liar_gpu::scene::load_scene(&root.join("scenes/cornell_box.toml")).expect("cornell box")))];
    if let Some(b) = liar_gpu::bench_util::bunny_in_cornell_box() {
        scenes.push(("bunny (69k tris)", b));
    }
    println!("ray query probe: {spp} spp at 128², depth {DEPTH} with a shadow ray per vertex; GPU {}", ctx.device_label());
    println!("| scene | probe: driver's ray queries, rays/s | ours: GPU path tracer (CWBVH), rays/s | {cpu}: path tracer, rays/s | probe / ours |");
    println!("|---|---|---|---|---|");
    for (name, mut scene) in scenes {
        scene.frame.width = 128;
        scene.frame.height = 128;
        let (probe_rays, build) = probe(&ctx, &scene, 128, spp);
        let _ = liar_gpu::gpu::render_gpu(&ctx, &scene, 0, 1, &|_| {}).unwrap();
        let mut ours = 0f64;
        let mut cpu_rays = 0f64;
        for _ in 0..3 {
            let (_, g) = liar_gpu::gpu::render_gpu(&ctx, &scene, 0, spp, &|_| {}).unwrap();
            ours = ours.max(g.rays as f64 / g.seconds);
            let (_, c) = liar_gpu::cpu::render_cpu(&scene, 0, spp, None, &|_| {}).unwrap();
            cpu_rays = cpu_rays.max(c.rays as f64 / c.seconds);
        }
        println!("| {name} | {:.3} M (BLAS + TLAS build {build:.3} s) | {:.3} M | {:.3} M | {:.3}× |", probe_rays / 1e6, ours / 1e6, cpu_rays / 1e6, probe_rays / ours);
    }
}
