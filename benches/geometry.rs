//! Geometry benchmarks (issue 8): Loop subdivision time per level for the
//! Stanford bunny and the BVH build time of each result; traversal rates of
//! a scene of 1000 bunny instances on the CPU and the GPU (lavapipe where it
//! is the only adapter); that scene's memory against its flattened triangle
//! count (measured first, before the subdivisions raise the peak).
//! `cargo bench --bench geometry [-- LEVELS]` (default 3). Needs
//! ../shared/assets.

use std::path::Path;
use std::time::Instant;

fn peak_rss_mib() -> f64 {
    let status = std::fs::read_to_string("/proc/self/status").unwrap_or_default();
    status.lines().find(|l| l.starts_with("VmHWM:")).and_then(|l| l.split_whitespace().nth(1)).and_then(|k| k.parse::<f64>().ok()).map_or(f64::NAN, |k| k / 1024.0)
}

fn main() {
    let Some(ply) = liar_gpu::bench_util::shared_bunny() else {
        println!("skipped: ../shared/assets/meshes/stanford_bunny/bun_zipper.ply not found");
        return;
    };
    let levels: u32 = std::env::args().skip(1).find_map(|a| a.parse().ok()).unwrap_or(3);
    println!("device: CPU, {} ({} threads; subdivision and BVH builds are single-threaded)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let scene_toml = |extra: &str| {
        format!("[camera]\nposition = [0, 0.1, 0.4]\nlook_at = [0, 0.1, 0]\nresolution = [64, 64]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n{extra}", ply.display())
    };
    // 1000 instances of the bunny in a 10 × 10 × 10 grid, turned.
    let toml = liar_gpu::bench_util::bunny_grid_toml(&ply, 10, 1.2, 0.2, [-0.9, -1.0, -1.0]);
    let rss0 = peak_rss_mib();
    let t = Instant::now();
    let desc = liar_gpu::scene::parse_scene(Path::new("instances.toml"), &toml).unwrap();
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let build = t.elapsed().as_secs_f64();
    let flat = 1000 * scene.object_triangles[0].1 as u64;
    let bytes = std::mem::size_of_val(scene.triangles.as_slice()) + std::mem::size_of_val(scene.bvh.nodes.as_slice()) + std::mem::size_of_val(scene.bvh.prim_refs.as_slice()) + std::mem::size_of_val(scene.instances.as_slice());
    println!("\n1000 bunny instances: {} triangles stored ({flat} flattened), {} instances, parse + build {build:.2} s", scene.triangles.len(), scene.instances.len());
    println!(
        "memory: scene arrays {:.1} MiB (triangles, BVH, instances); flattened, the triangles alone would take {:.0} MiB; peak RSS {:.0} MiB (before the scene: {rss0:.0} MiB)",
        bytes as f64 / (1 << 20) as f64,
        (flat * 64) as f64 / (1 << 20) as f64,
        peak_rss_mib()
    );
    let spp = 4;
    let (_, st) = liar_gpu::cpu::render_cpu(&scene, 0, spp, None, &|_| {}).unwrap();
    let cpu_rays = st.rays as f64 / st.seconds;
    println!("\n| device | samples/s | rays/s |");
    println!("|---|---|---|");
    println!("| CPU ({} threads) | {:.3} M | {:.3} M |", rayon::current_num_threads(), st.samples as f64 / st.seconds / 1e6, cpu_rays / 1e6);
    match liar_gpu::gpu::GpuContext::new(None) {
        Ok(ctx) => {
            let (_, g) = liar_gpu::gpu::render_gpu(&ctx, &scene, 0, spp, &|_| {}).unwrap();
            let rays = g.rays as f64 / g.seconds;
            println!("| GPU: {} | {:.3} M | {:.3} M ({:.2}× the CPU) |", ctx.device_label(), g.samples as f64 / g.seconds / 1e6, rays / 1e6, rays / cpu_rays);
        }
        Err(e) => println!("| GPU | — | — ({e}) |"),
    }

    let t = Instant::now();
    liar_gpu::scene::parse_scene(Path::new("bunny.toml"), &scene_toml("")).unwrap();
    let load = t.elapsed().as_secs_f64();
    println!("\nLoop subdivision of the bunny (PLY load {load:.3} s subtracted):");
    println!("| level | triangles | subdivision s | M triangles out/s | BVH2 build s | M triangles/s |");
    println!("|---|---|---|---|---|---|");
    for level in 1..=levels {
        let t = Instant::now();
        let desc = liar_gpu::scene::parse_scene(Path::new("bunny.toml"), &scene_toml(&format!("subdivision = {{ levels = {level} }}\n"))).unwrap();
        let sub = (t.elapsed().as_secs_f64() - load).max(1e-9);
        let liar_gpu::scene::Geometry::Triangles { positions, indices, .. } = &desc.shapes[0].geometry else { unreachable!() };
        let tris: Vec<liar_gpu::layout::Triangle> = indices
            .iter()
            .map(|t| liar_gpu::layout::Triangle { p0: positions[t[0] as usize].into(), p1: positions[t[1] as usize].into(), p2: positions[t[2] as usize].into(), ..Default::default() })
            .collect();
        let t = Instant::now();
        std::hint::black_box(liar_gpu::bvh::build_bvh(&tris, &[]));
        let build = t.elapsed().as_secs_f64();
        let n = tris.len() as f64;
        println!("| {level} | {} | {sub:.3} | {:.2} | {build:.3} | {:.2} |", tris.len(), n / sub / 1e6, n / build / 1e6);
    }

}
