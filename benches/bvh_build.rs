//! BVH build time for the Stanford bunny (69,451 triangles), on the CPU.
//! `cargo bench --bench bvh_build`. Needs ../shared/assets.

use std::path::Path;
use std::time::Instant;

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let ply = root.join("../shared/assets/meshes/stanford_bunny/bun_zipper.ply");
    if !ply.exists() {
        println!("skipped: {} not found", ply.display());
        return;
    }
    let toml = format!(
        "[camera]\nposition = [0, 0.1, 0.4]\nlook_at = [0, 0.1, 0]\nresolution = [64, 64]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n",
        ply.display()
    );
    let t = Instant::now();
    let desc = liar_gpu::scene::parse_scene(Path::new("bunny.toml"), &toml).expect("bunny scene");
    let parse = t.elapsed().as_secs_f64();
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let tris = scene.triangles.len();
    let mut times = Vec::new();
    for _ in 0..5 {
        let t = Instant::now();
        let bvh = liar_gpu::bvh::build_bvh(&scene.triangles, &scene.spheres);
        times.push(t.elapsed().as_secs_f64());
        std::hint::black_box(bvh);
    }
    times.sort_by(|a, b| a.partial_cmp(b).unwrap());
    println!("device: CPU, {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    println!("bunny: {tris} triangles, PLY parse {:.3} s", parse);
    println!(
        "BVH2 build (obvhs medium_build, <=4 prims/leaf): median {:.1} ms, min {:.1} ms over 5 runs ({:.2} M tris/s), {} nodes",
        times[2] * 1e3,
        times[0] * 1e3,
        tris as f64 / times[2] / 1e6,
        scene.bvh.nodes.len()
    );
}
