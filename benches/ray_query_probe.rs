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
//! traversal is 0.4–0.7× ours on the Cornell box and 0.004× on the bunny).

use std::path::Path;
use std::time::{Duration, Instant};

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

struct Rq {
    device: wgpu::Device,
    queue: wgpu::Queue,
    name: String,
}

fn open() -> Result<Rq, String> {
    let adapter = liar_gpu::gpu::context::choose_adapter(None).map_err(|e| e.to_string())?;
    let info = adapter.get_info();
    let need = wgpu::Features::EXPERIMENTAL_RAY_QUERY;
    if !adapter.features().contains(need) {
        return Err(format!("{} has no ray queries", info.name));
    }
    let (device, queue) = pollster::block_on(adapter.request_device(&wgpu::DeviceDescriptor {
        label: Some("ray query probe"),
        required_features: need,
        required_limits: adapter.limits(),
        // SAFETY: a measurement outside the renderer; wgpu's experimental
        // ray queries are used as documented.
        experimental_features: unsafe { wgpu::ExperimentalFeatures::enabled() },
        ..Default::default()
    }))
    .map_err(|e| e.to_string())?;
    device.set_device_lost_callback(|r, m| eprintln!("device lost: {r:?} {m}"));
    device.on_uncaptured_error(std::sync::Arc::new(|e: wgpu::Error| eprintln!("wgpu error: {e}")));
    Ok(Rq { device, queue, name: format!("{} ({})", info.name, info.driver_info) })
}

/// Rays/s of the probe on `scene` at `size`² and `spp`, and its build time.
fn probe(rq: &Rq, scene: &SceneData, size: u32, spp: u32) -> (f64, f64) {
    let dev = &rq.device;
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
    rq.queue.submit([enc.finish()]);
    dev.poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(Duration::from_secs(120)) }).expect("acceleration structure build");
    let build = t.elapsed().as_secs_f64();

    let f = &scene.frame;
    let params = Probe { cam_pos: f.cam_pos, cam_forward: f.cam_forward, cam_right: f.cam_right, cam_up: f.cam_up, light: [0.0, 0.98, 0.0, 0.0], width: size, height: size, spp, max_depth: DEPTH };
    let ubuf = dev.create_buffer_init(&wgpu::util::BufferInitDescriptor { label: Some("probe params"), contents: bytemuck::bytes_of(&params), usage: wgpu::BufferUsages::UNIFORM });
    let out_bytes = (size * size) as u64 * 8;
    let out = dev.create_buffer(&wgpu::BufferDescriptor { label: Some("probe out"), size: out_bytes, usage: wgpu::BufferUsages::STORAGE | wgpu::BufferUsages::COPY_SRC, mapped_at_creation: false });
    let read = dev.create_buffer(&wgpu::BufferDescriptor { label: Some("probe read"), size: out_bytes, usage: wgpu::BufferUsages::MAP_READ | wgpu::BufferUsages::COPY_DST, mapped_at_creation: false });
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
    let oom = dev.push_error_scope(wgpu::ErrorFilter::OutOfMemory);
    let internal = dev.push_error_scope(wgpu::ErrorFilter::Internal);
    let scope = dev.push_error_scope(wgpu::ErrorFilter::Validation);
    let module = dev.create_shader_module(wgpu::ShaderModuleDescriptor { label: Some("ray query probe"), source: wgpu::ShaderSource::Wgsl(include_str!("ray_query_probe.wgsl").into()) });
    let pipeline = dev.create_compute_pipeline(&wgpu::ComputePipelineDescriptor { label: Some("ray query probe"), layout: Some(&layout), module: &module, entry_point: Some("main"), compilation_options: Default::default(), cache: None });
    if let Some(e) = pollster::block_on(scope.pop()) {
        panic!("probe kernel: {e}");
    }
    if let Some(e) = pollster::block_on(internal.pop()) {
        panic!("probe kernel (internal): {e}");
    }
    if let Some(e) = pollster::block_on(oom.pop()) {
        panic!("probe kernel (oom): {e}");
    }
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
            pass.set_pipeline(&pipeline);
            pass.set_bind_group(0, &bind, &[]);
            pass.dispatch_workgroups(size.div_ceil(8), size.div_ceil(8), 1);
        }
        enc.copy_buffer_to_buffer(&out, 0, &read, 0, out_bytes);
        rq.queue.submit([enc.finish()]);
        read.slice(..).map_async(wgpu::MapMode::Read, |r| r.expect("map"));
        dev.poll(wgpu::PollType::Wait { submission_index: None, timeout: Some(Duration::from_secs(300)) }).expect("probe");
        let v: Vec<[f32; 2]> = bytemuck::cast_slice(&read.slice(..).get_mapped_range().expect("mapped")).to_vec();
        read.unmap();
        let rays: f64 = v.iter().map(|p| p[0] as f64).sum();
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
    let rq = match open() {
        Ok(r) => r,
        Err(e) => {
            println!("skipped: {e}");
            return;
        }
    };
    let ctx = liar_gpu::gpu::GpuContext::new(None).expect("GPU context");
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let mut scenes = vec![("cornell box", build_scene(&liar_gpu::scene::load_scene(&root.join("scenes/cornell_box.toml")).expect("cornell box")))];
    if let Some(b) = liar_gpu::bench_util::bunny_in_cornell_box() {
        scenes.push(("bunny (69k tris)", b));
    }
    println!("ray query probe: {spp} spp at 128², depth {DEPTH} with a shadow ray per vertex; GPU {}", rq.name);
    println!("| scene | probe: driver's ray queries, rays/s | ours: GPU path tracer (CWBVH), rays/s | {cpu}: path tracer, rays/s | probe / ours |");
    println!("|---|---|---|---|---|");
    for (name, mut scene) in scenes {
        scene.frame.width = 128;
        scene.frame.height = 128;
        let (probe_rays, build) = probe(&rq, &scene, 128, spp);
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
