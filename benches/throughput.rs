//! Throughput, CPU reference and GPU side by side in one run, with ratios:
//! samples/s and rays/s on the Cornell box (and, with ../shared/assets, the
//! Stanford bunny in it), BVH2 and CWBVH kernels, GPU time from timestamp
//! queries. Every figure names its device.
//!
//! `cargo bench --bench throughput [-- CPU_SPP [GPU_SPP]]`

use std::path::Path;

use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::path_pass::render_gpu_with;
use liar_gpu::gpu::wavefront::render_gpu_wavefront;
use liar_gpu::gpu::GpuContext;
use liar_gpu::scene_data::{build_scene, SceneData};

fn bunny_scene(root: &Path) -> Option<SceneData> {
    let ply = root.join("../shared/assets/meshes/stanford_bunny/bun_zipper.ply");
    if !ply.exists() {
        return None;
    }
    let cornell = std::fs::read_to_string(root.join("scenes/cornell_box.toml")).ok()?;
    // The Cornell box without its two boxes, with the 69k-triangle bunny.
    let cut = cornell.find("[[shapes]] # small box")?;
    let toml = format!(
        "{}[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"white\"\ntransform = {{ scale = 9, translate = [0.1, -1.3, 0] }}\n",
        &cornell[..cut],
        ply.display()
    );
    let desc = liar_gpu::scene::parse_scene(Path::new("bunny.toml"), &toml).ok()?;
    Some(build_scene(&desc))
}

struct Row {
    scene: &'static str,
    device: String,
    spp: u32,
    samples_s: f64,
    rays_s: f64,
    wall: f64,
    gpu: Option<f64>,
}

fn main() {
    let args: Vec<u32> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let cpu_spp = args.first().copied().unwrap_or(32);
    let gpu_spp = args.get(1).copied().unwrap_or(4);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cornell = build_scene(&liar_gpu::scene::load_scene(&root.join("scenes/cornell_box.toml")).expect("cornell box"));
    let mut scenes = vec![("cornell box", cornell)];
    match bunny_scene(root) {
        Some(b) => scenes.push(("bunny (69k tris)", b)),
        None => println!("(bunny scene skipped: ../shared/assets not found)"),
    }
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let gpu = GpuContext::new(None).map_err(|e| println!("(GPU rows skipped: {e})")).ok();
    let mut rows = Vec::new();
    for (name, scene) in &scenes {
        let with_cw = scene.clone().with_cwbvh();
        for (bvh, s) in [("BVH2", scene), ("CWBVH", &with_cw)] {
            let _ = liar_gpu::cpu::render_cpu(s, 0, 1, None, &|_| {});
            let (_, st) = liar_gpu::cpu::render_cpu(s, 0, cpu_spp, None, &|_| {}).expect("cpu render");
            rows.push(Row {
                scene: name,
                device: format!("{cpu} {bvh}"),
                spp: cpu_spp,
                samples_s: st.samples as f64 / st.seconds,
                rays_s: st.rays as f64 / st.seconds,
                wall: st.seconds,
                gpu: None,
            });
        }
        let Some(ctx) = &gpu else { continue };
        let scene = with_cw;
        for (kind, bvh) in [("megakernel", "BVH2"), ("megakernel", "CWBVH"), ("wavefront", "CWBVH")] {
            let mut f = Features::of_scene(&scene);
            if bvh == "BVH2" {
                f.0.remove("BVH_CWBVH");
            }
            let render = |spp| {
                if kind == "wavefront" {
                    render_gpu_wavefront(ctx, &scene, &f, 0, spp, &|_| {})
                } else {
                    render_gpu_with(ctx, &scene, &f, 0, spp, &|_| {})
                }
            };
            let _ = render(1);
            let (_, s) = render(gpu_spp).expect("gpu render");
            rows.push(Row {
                scene: name,
                device: format!("GPU {} {kind} {bvh}", ctx.info.name),
                spp: gpu_spp,
                samples_s: s.samples as f64 / s.seconds,
                rays_s: s.rays as f64 / s.seconds,
                wall: s.seconds,
                gpu: s.gpu_seconds,
            });
        }
    }
    println!("{:<18} {:<62} {:>5} {:>12} {:>12} {:>8} {:>8} {:>8}", "scene", "device", "spp", "samples/s", "rays/s", "wall s", "GPU s", "vs CPU");
    // Ratios are against the first CPU row of each scene (BVH2).
    let mut base = 0.0;
    let mut last_scene = "";
    for r in &rows {
        if r.scene != last_scene {
            base = r.samples_s;
            last_scene = r.scene;
        }
        println!(
            "{:<18} {:<62} {:>5} {:>10.3} M {:>10.3} M {:>8.2} {:>8} {:>7.2}x",
            r.scene,
            r.device,
            r.spp,
            r.samples_s / 1e6,
            r.rays_s / 1e6,
            r.wall,
            r.gpu.map(|g| format!("{g:.2}")).unwrap_or_else(|| "-".into()),
            r.samples_s / base
        );
    }
}
