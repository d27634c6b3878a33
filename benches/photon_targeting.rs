//! Issue 23's measurements on `scenes/cornell_glass.toml` at 64×64 against
//! the Mitsuba 3 reference (tests/references/cornell_glass_64.exr, 16 384
//! spp), CPU rows and GPU rows in one run, every figure labelled with its
//! device:
//! 1. the caustic under the glass sphere (the crop of benches/photon.rs):
//!    relMSE with the fixed caustic radius (`caustic_neighbours = 0`)
//!    against the adaptive one (the default, k = 16), at the same photon
//!    counts;
//! 2. importance-driven against uniform shooting: seconds and relMSE
//!    (whole image and caustic crop), same photons, passes, gather rays.
//!
//! `cargo bench --bench photon_targeting [-- PASSES [GATHER] [cpu]]`
//! `k=N` sets the adaptive radius's neighbours (default 16; 4 passes; part 1 takes GATHER gather rays a pass, default
//! 128, so that the gather's noise does not hide the caustic estimate's
//! error; `cpu`: no GPU rows). The sky-lit scenes need references of their
//! own: scripts/importance_ab.sh.

use std::path::Path;
use std::time::Instant;

use liar_gpu::cpu::photon::render_photon_cpu;
use liar_gpu::gpu::photon_pass::render_photon_gpu;
use liar_gpu::gpu::GpuContext;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{rel_mse, rel_mse_where};

/// The caustic under the glass sphere in the 64×64 image (x0, y0, x1, y1).
const CAUSTIC: (u32, u32, u32, u32) = (38, 50, 55, 63);

fn load(root: &Path) -> SceneData {
    let mut d = liar_gpu::scene::load_scene(&root.join("scenes/cornell_glass.toml")).expect("cornell_glass");
    d.camera.width = 64;
    d.camera.height = 64;
    build_scene(&d)
}

fn main() {
    let nums: Vec<u32> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let passes = nums.first().copied().unwrap_or(4);
    let gather = nums.get(1).copied().unwrap_or(128);
    let cpu_only = std::env::args().any(|a| a == "cpu");
    // `k=N`: the adaptive radius's neighbours (default: the default setting).
    let k = std::env::args().find_map(|a| a.strip_prefix("k=").and_then(|v| v.parse().ok())).unwrap_or(16);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let ctx = if cpu_only { None } else { GpuContext::new(None).map_err(|e| println!("(GPU rows skipped: {e})")).ok() };
    let gpu = ctx.as_ref().map(|c| format!("GPU {}", c.device_label()));
    let scene = load(root);
    let (rw, _, reference, ref_var) = liar_gpu::image_io::read_exr(&root.join("tests/references/cornell_glass_64.exr")).expect("reference");
    let in_crop = |i: usize| {
        let (x, y) = ((i as u32) % rw, (i as u32) / rw);
        x >= CAUSTIC.0 && x < CAUSTIC.2 && y >= CAUSTIC.1 && y < CAUSTIC.3
    };
    let render = |s: &PhotonSettings, on_gpu: bool| -> (f64, Vec<[f32; 3]>) {
        let t = Instant::now();
        let film = if on_gpu { render_photon_gpu(ctx.as_ref().unwrap(), &scene, s, &|_| {}).expect("gpu").0 } else { render_photon_cpu(&scene, s, None, &|_| {}).expect("cpu").0 };
        (t.elapsed().as_secs_f64(), film.mean())
    };
    let devices: Vec<(&str, bool)> = std::iter::once((cpu.as_str(), false)).chain(gpu.as_deref().map(|g| (g, true))).collect();

    // The reference's own noise in the crop: the floor of any relMSE there.
    if let Some(v) = &ref_var {
        let (mut sum, mut n) = (0.0f64, 0);
        for (i, (m, v)) in reference.iter().zip(v).enumerate().filter(|(i, _)| in_crop(*i)) {
            let _ = i;
            for c in 0..3 {
                sum += v[c] as f64 / (m[c] as f64 * m[c] as f64 + 0.01);
                n += 1;
            }
        }
        println!("(the Mitsuba reference's own variance in the crop, as a relMSE: {:.4e})", sum / n as f64);
    }
    println!("== 1. caustic crop {CAUSTIC:?}: fixed vs adaptive radius (k = {k}), {passes} passes, {gather} gather rays, importance off ==");
    println!("{:<44} {:>9} {:>16} {:>16} {:>8}", "device", "photons", "fixed relMSE", "adaptive relMSE", "ratio");
    for &(device, on_gpu) in &devices {
        for count in [50_000u32, 200_000, 800_000] {
            let base = PhotonSettings { count, passes, gather_rays: gather, importance: false, ..Default::default() };
            let (_, fixed) = render(&PhotonSettings { caustic_neighbours: 0, ..base }, on_gpu);
            let (_, adaptive) = render(&PhotonSettings { caustic_neighbours: k, ..base }, on_gpu);
            let (ef, ea) = (rel_mse_where(&fixed, &reference, in_crop), rel_mse_where(&adaptive, &reference, in_crop));
            println!("{device:<44} {count:>9} {ef:>16.4e} {ea:>16.4e} {:>7.2}x", ef / ea);
        }
    }

    println!("== 2. importance vs uniform shooting: 200000 photons, {passes} passes, 32 gather rays ==");
    println!("{:<44} {:>11} {:>9} {:>14} {:>14}", "device", "shooting", "seconds", "relMSE", "crop relMSE");
    for &(device, on_gpu) in &devices {
        for importance in [false, true] {
            let s = PhotonSettings { count: 200_000, passes, gather_rays: 32, importance, ..Default::default() };
            let (secs, img) = render(&s, on_gpu);
            let label = if importance { "importance" } else { "uniform" };
            println!("{device:<44} {label:>11} {secs:>9.2} {:>14.4e} {:>14.4e}", rel_mse(&img, &reference), rel_mse_where(&img, &reference, in_crop));
        }
    }
}
