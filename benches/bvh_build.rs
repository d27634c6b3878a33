//! BVH build time for the Stanford bunny (69,451 triangles), on the CPU:
//! the BVH2 the CPU reference traverses and the CWBVH the GPU traverses,
//! both with obvhs's spatial pre-splits. `cargo bench --bench bvh_build`.
//! Needs ../shared/assets.

use std::path::Path;
use std::time::Instant;

fn median_ms(mut f: impl FnMut()) -> (f64, f64) {
    let mut times: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            f();
            t.elapsed().as_secs_f64() * 1e3
        })
        .collect();
    let med = liar_gpu::bench_util::median(&mut times);
    (med, times[0])
}

fn main() {
    let Some(ply) = liar_gpu::bench_util::shared_bunny() else {
        println!("skipped: ../shared/assets/meshes/stanford_bunny/bun_zipper.ply not found");
        return;
    };
    let toml = format!(
        "[camera]\nposition = [0, 0.1, 0.4]\nlook_at = [0, 0.1, 0]\nresolution = [64, 64]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n",
        ply.display()
    );
    let t = Instant::now();
    let desc = liar_gpu::scene::parse_scene(Path::new("bunny.toml"), &toml).expect("bunny scene");
    let parse = t.elapsed().as_secs_f64();
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let tris = scene.triangles.len();
    println!("device: CPU, {} ({} threads; the builds are single-threaded)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    println!("bunny: {tris} triangles, ASCII PLY parse {:.3} s", parse);
    let (med, min) = median_ms(|| {
        std::hint::black_box(liar_gpu::bvh::build_bvh(&scene.triangles, &scene.spheres));
    });
    println!(
        "BVH2  (pre-split, PLOC, reinsertion, <= {} prims/leaf): median {med:.1} ms, min {min:.1} ms over 5 runs ({:.2} M tris/s), {} nodes",
        liar_gpu::bvh::MAX_PRIMS_PER_LEAF,
        tris as f64 / med / 1e3,
        scene.bvh.nodes.len()
    );
    let cw = liar_gpu::bvh::cwbvh::build_cwbvh(&scene.triangles, &scene.spheres);
    let (med, min) = median_ms(|| {
        std::hint::black_box(liar_gpu::bvh::cwbvh::build_cwbvh(&scene.triangles, &scene.spheres));
    });
    println!(
        "CWBVH (pre-split, PLOC, reinsertion, <= {} prims/leaf): median {med:.1} ms, min {min:.1} ms over 5 runs ({:.2} M tris/s), {} nodes",
        liar_gpu::bvh::cwbvh::MAX_PRIMS_PER_LEAF,
        tris as f64 / med / 1e3,
        cw.nodes.len()
    );
}
