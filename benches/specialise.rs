//! What specialisation saves (issue 21, item 3): each scene rendered with
//! its own plan and with every feature compiled in, in one run, every row
//! naming its device.
//! - lavapipe (or the GPU there is): the path kernel composed with the
//!   scene's features (`Features::of_scene`) against one with every
//!   material, sphere, punctual-light and caustic feature added (the
//!   structural BVH and binding features stay the scene's).
//! - CPU: the AVX2 diffuse packet path, where the scene allows it, against
//!   the general packet driver (what every scene gets without it).
//!
//! `cargo bench --bench specialise [-- SIZE SPP]` (default 128 16).

use std::time::Instant;

use liar_gpu::cpu::{path_tile, render_tile_sums, thread_pool};
use liar_gpu::film::Accum;
use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::path_pass::render_gpu_with;
use liar_gpu::gpu::GpuContext;
use liar_gpu::scene_data::{build_scene, SceneData};

fn load(name: &str, size: u32) -> SceneData {
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    let mut d = liar_gpu::scene::load_scene(&root.join(format!("scenes/{name}.toml"))).expect("scene");
    d.camera.width = size;
    d.camera.height = size;
    build_scene(&d)
}

/// CPU samples/s with the packet driver's SIMD diffuse stages on or off.
fn cpu_rate(scene: &SceneData, spp: u32, simd: bool) -> f64 {
    let pool = thread_pool(None).unwrap();
    let (w, h) = (scene.frame.width, scene.frame.height);
    let mut acc = Accum::new(w, h, 0, spp);
    let t = Instant::now();
    render_tile_sums(scene, &mut acc, 0, spp, &pool, &|_| {}, &|tile, s0, n| path_tile(scene, simd, tile, s0, n));
    (w as u64 * h as u64 * spp as u64) as f64 / t.elapsed().as_secs_f64()
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).filter(|a| !a.starts_with("--")).collect();
    let size: u32 = args.first().and_then(|s| s.parse().ok()).unwrap_or(128);
    let spp: u32 = args.get(1).and_then(|s| s.parse().ok()).unwrap_or(16);
    let ctx = GpuContext::new(None).ok();
    let cpu = liar_gpu::bench_util::cpu_name();
    println!("specialisation, {size}x{size}, {spp} spp; samples/s, best of 3");
    println!("{:<16} {:<56} {:>12} {:>12} {:>8}", "scene", "device", "own plan", "everything", "saves");
    for name in ["cornell_box", "cornell_glass", "metal_spheres"] {
        let scene = load(name, size);
        let simd = liar_gpu::cpu::packet_applies(&scene);
        let best = |f: &dyn Fn() -> f64| (0..3).map(|_| f()).fold(0.0, f64::max);
        // On the CPU the specialised path is the diffuse packet stage.
        let (own, all) = (best(&|| cpu_rate(&scene, spp, simd)), best(&|| cpu_rate(&scene, spp, false)));
        let label = format!("CPU {cpu}{}", if simd { ", SIMD diffuse path" } else { " (no specialised path applies)" });
        println!("{name:<16} {label:<56} {:>10.3} M {:>10.3} M {:>7.2}×", own / 1e6, all / 1e6, own / all);
        if let Some(ctx) = &ctx {
            let own_f = Features::of_scene(&scene);
            let all_f = own_f.with_all_tag_features();
            let rate = |f: &Features| {
                // The first render compiles the kernel; time the next ones.
                render_gpu_with(ctx, &scene, f, 0, 1, &|_| {}).unwrap();
                best(&|| {
                    let s = render_gpu_with(ctx, &scene, f, 0, spp, &|_| {}).unwrap().1;
                    s.samples as f64 / s.seconds
                })
            };
            let (own, all) = (rate(&own_f), rate(&all_f));
            println!("{name:<16} {:<56} {:>10.3} M {:>10.3} M {:>7.2}×", format!("GPU {}", ctx.device_label()), own / 1e6, all / 1e6, own / all);
        }
    }
}
