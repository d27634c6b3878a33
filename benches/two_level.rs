//! Instanced and CSG scenes against their flattened twins (issue 24 item
//! 4): CPU rays/s of each scene's two-level BVH walked as the BVH2 (what a
//! CPU without AVX2 walks) and as the BVH8, and of the same triangles
//! flattened into one BVH8 (instances copied out; CSG solids as plain
//! shapes, every surface kept); then the same on the GPU (lavapipe here):
//! the two-level BVH2, the two-level CWBVH and the flattened CWBVH. One run, side by side, with the ratio
//! "per ray, times slower than flattened". `cargo bench --bench two_level
//! [-- SPP [GPU_SPP]] [--cpu-only | --gpu-only] [--rounds=N]
//! [--scene=PATH ...] [NAME]` (default 8 and 8 spp, 3 rounds, the scenes
//! below; NAME: only the scenes whose name holds it); the bunny grid needs
//! ../shared/assets. Each scene's variants are timed in alternated
//! rounds, so that a slow moment of the machine does not fall on one row.

use std::path::Path;

use glam::{Mat3, Mat4};
use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::path_pass::render_gpu_with;
use liar_gpu::gpu::GpuContext;
use liar_gpu::scene::{Geometry, SceneDesc, ShapeDesc};
use liar_gpu::scene_data::{build_scene, SceneData};

/// The scene with every instance replaced by its object's shapes carried to
/// world space, and every CSG tree by its solids.
fn flatten(desc: &SceneDesc) -> SceneDesc {
    let mut out = desc.clone();
    out.shapes.clear();
    out.objects.clear();
    for s in &desc.shapes {
        match &s.geometry {
            Geometry::Instance { object, to_world } => {
                for o in &desc.objects[*object as usize].1 {
                    out.shapes.push(carried(o, to_world));
                }
            }
            Geometry::Csg(tree) => out.shapes.extend(tree.solids().into_iter().cloned()),
            _ => out.shapes.push(s.clone()),
        }
    }
    out
}

fn carried(s: &ShapeDesc, m: &Mat4) -> ShapeDesc {
    let mut s = s.clone();
    let nm = Mat3::from_mat4(*m).inverse().transpose();
    if let Geometry::Triangles { positions, normals, .. } = &mut s.geometry {
        for p in positions.iter_mut() {
            *p = m.transform_point3(*p);
        }
        if let Some(ns) = normals {
            for c in ns.iter_mut() {
                for n in c.iter_mut() {
                    *n = (nm * *n).normalize();
                }
            }
        }
    }
    s.flip_normals ^= Mat3::from_mat4(*m).determinant() < 0.0;
    s
}

/// Rounds of each row, alternated (`--rounds=N` for more; the best of
/// each is printed, and the median of the rounds' ratios): the machine's
/// other load only slows a run down, and it comes and goes, so each round
/// times every variant of a scene in turn.
const ROUNDS: usize = 3;

/// The rates of each of `runs` in `rounds` alternated rounds.
fn alternated<const N: usize>(rounds: usize, runs: [&dyn Fn() -> f64; N]) -> Vec<[f64; N]> {
    (0..rounds).map(|_| runs.map(|run| run())).collect()
}

/// The best rate of each run.
fn best<const N: usize>(rates: &[[f64; N]]) -> [f64; N] {
    std::array::from_fn(|k| rates.iter().map(|r| r[k]).fold(0.0, f64::max))
}

/// The median over rounds of run `a`'s rate over run `b`'s in the same
/// round: rounds a slow phase of the machine spans keep their ratio.
fn median_ratio<const N: usize>(rates: &[[f64; N]], a: usize, b: usize) -> f64 {
    liar_gpu::bench_util::median(&mut rates.iter().map(|r| r[a] / r[b]).collect::<Vec<f64>>())
}

fn rays_per_second(scene: &SceneData, spp: u32) -> f64 {
    let (_, st) = liar_gpu::cpu::render_cpu(scene, 0, spp, None, &|_| {}).unwrap();
    st.rays as f64 / st.seconds
}

/// The GPU path tracer's rays/s with `features` in one render.
fn gpu_rays_per_second(ctx: &GpuContext, scene: &SceneData, features: &Features, spp: u32) -> f64 {
    let (_, st) = render_gpu_with(ctx, scene, features, 0, spp, &|_| {}).expect("gpu render");
    st.rays as f64 / st.seconds
}

/// A 1-spp render, so that the pipelines are compiled before timing.
fn compile(ctx: &GpuContext, scene: &SceneData, features: &Features) {
    let _ = render_gpu_with(ctx, scene, features, 0, 1, &|_| {}).expect("gpu render");
}

fn main() {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let numbers: Vec<u32> = args.iter().filter_map(|a| a.parse().ok()).collect();
    let spp = numbers.first().copied().unwrap_or(8);
    let gpu_spp = numbers.get(1).copied().unwrap_or(8);
    let rounds = args.iter().find_map(|a| a.strip_prefix("--rounds=")).map_or(ROUNDS, |n| n.parse().expect("--rounds=N"));
    let filter = args.iter().find(|a| !a.starts_with("--") && a.parse::<u32>().is_err()).map_or("", |a| a.as_str());
    let cpu_rows = !args.iter().any(|a| a == "--gpu-only");
    let gpu = if args.iter().any(|a| a == "--cpu-only") { None } else { GpuContext::new(None).map_err(|e| println!("(GPU rows skipped: {e})")).ok() };
    println!("device: CPU, {} ({} threads), path tracer, {spp} spp, M rays/s (best of {rounds} alternated rounds)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    if !liar_gpu::bvh::bvh8::available() {
        println!("no AVX2: the BVH8 is not built here; only the BVH2 rows mean anything");
    }
    // (name, scene, whether its flattened twin is built).
    let mut scenes: Vec<(String, SceneDesc, bool)> = Vec::new();
    let given: Vec<&str> = args.iter().filter_map(|a| a.strip_prefix("--scene=")).collect();
    let bunnies = given.is_empty() && "bunny instances".contains(filter);
    let list = if given.is_empty() { vec!["scenes/instances.toml", "scenes/csg.toml"] } else { given };
    for name in list.into_iter().filter(|n| n.contains(filter)) {
        let mut d = liar_gpu::scene::load_scene(Path::new(name)).unwrap();
        d.camera.width = 128;
        d.camera.height = 128;
        scenes.push((name.into(), d, true));
    }
    if let Some(ply) = liar_gpu::bench_util::shared_bunny().filter(|_| bunnies) {
        // 27 bunnies (3 × 3 × 3, each turned): 1.9 M triangles flattened.
        let toml = liar_gpu::bench_util::bunny_grid_toml(&ply, 3, 4.0, 0.6, [-0.6, -0.8, -0.6]);
        scenes.push(("27 bunny instances".into(), liar_gpu::scene::parse_scene(Path::new("bunnies.toml"), &toml).unwrap(), true));
        // 1000 (10³) in the same cube: 69 M triangles flattened, more than
        // this machine builds a BVH over in a bench, so no twin.
        let toml = liar_gpu::bench_util::bunny_grid_toml(&ply, 10, 1.2, 1.2 / 9.0, [-0.6, -0.8, -0.6]);
        scenes.push(("1000 bunny instances".into(), liar_gpu::scene::parse_scene(Path::new("bunnies.toml"), &toml).unwrap(), false));
    }
    let slower = |q: Option<f64>| q.map_or("-".to_string(), |q| format!("{q:.2}× slower"));
    let ratio = |f: Option<f64>, x: f64| slower(f.map(|f| f / x));
    let rate = |f: Option<f64>| f.map_or("- (not built)".to_string(), |f| format!("{:.3}", f / 1e6));
    if cpu_rows {
        println!("\n| scene | two-level BVH2 | two-level BVH8 | flattened BVH8 | BVH2 / flat | BVH8 / flat | BVH8 / flat, median of rounds |");
        println!("|---|---|---|---|---|---|---|");
    }
    for (name, desc, twin) in scenes.iter().filter(|_| cpu_rows) {
        let two = build_scene(desc);
        let narrow = two.clone().without_wide_bvh();
        let flat = twin.then(|| build_scene(&flatten(desc)));
        let rates = alternated(rounds, [&|| rays_per_second(&narrow, spp), &|| rays_per_second(&two, spp), &|| flat.as_ref().map_or(0.0, |f| rays_per_second(f, spp))]);
        let [b2, b8, fr] = best(&rates);
        let f = twin.then_some(fr);
        println!("| {name} | {:.3} | {:.3} | {} | {} | {} | {} |", b2 / 1e6, b8 / 1e6, rate(f), ratio(f, b2), ratio(f, b8), slower(twin.then(|| median_ratio(&rates, 2, 1))));
    }
    let Some(ctx) = &gpu else { return };
    println!("\ndevice: GPU {}, path tracer (megakernel), {gpu_spp} spp, M rays/s (best of {rounds} alternated rounds)", ctx.device_label());
    println!("\n| scene | two-level BVH2 | two-level CWBVH | flattened CWBVH | BVH2 / flat | CWBVH / flat | CWBVH / flat, median of rounds |");
    println!("|---|---|---|---|---|---|---|");
    for (name, desc, twin) in &scenes {
        let two = build_scene(desc);
        let cw = Features::of_scene(&two);
        let mut bvh2 = cw.clone();
        bvh2.0.remove("BVH_CWBVH");
        let flat = twin.then(|| build_scene(&flatten(desc)));
        let flat_features = flat.as_ref().map(Features::of_scene);
        compile(ctx, &two, &bvh2);
        compile(ctx, &two, &cw);
        if let (Some(f), Some(ff)) = (&flat, &flat_features) {
            compile(ctx, f, ff);
        }
        let rates = alternated(rounds, [
            &|| gpu_rays_per_second(ctx, &two, &bvh2, gpu_spp),
            &|| gpu_rays_per_second(ctx, &two, &cw, gpu_spp),
            &|| flat.as_ref().zip(flat_features.as_ref()).map_or(0.0, |(f, ff)| gpu_rays_per_second(ctx, f, ff, gpu_spp)),
        ]);
        let [b2, c, fr] = best(&rates);
        let f = twin.then_some(fr);
        println!("| {name} | {:.3} | {:.3} | {} | {} | {} | {} |", b2 / 1e6, c / 1e6, rate(f), ratio(f, b2), ratio(f, c), slower(twin.then(|| median_ratio(&rates, 2, 1))));
    }
}
