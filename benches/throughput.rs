//! Cornell box throughput (samples/s and rays/s), printed with the device it
//! ran on. `cargo bench --bench throughput [-- SPP]`.

use std::path::Path;

fn main() {
    let spp: u32 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(16);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let desc = liar_gpu::scene::load_scene(&root.join("scenes/cornell_box.toml")).expect("cornell box");
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let (w, h) = (desc.camera.width, desc.camera.height);
    println!("Cornell box {w}x{h}, {spp} spp, max_depth {}", desc.render.max_depth);
    // Warm up (page in, spin up threads).
    let _ = liar_gpu::cpu::render_cpu(&scene, 0, 1, None, &|_| {});
    let (_, s) = liar_gpu::cpu::render_cpu(&scene, 0, spp, None, &|_| {}).expect("render");
    let cpu_sps = s.samples as f64 / s.seconds;
    println!(
        "CPU reference  [{}, {} threads]: {:.3} M samples/s, {:.3} M rays/s ({:.2} s)",
        liar_gpu::bench_util::cpu_name(),
        rayon::current_num_threads(),
        cpu_sps / 1e6,
        s.rays as f64 / s.seconds / 1e6,
        s.seconds
    );
}
