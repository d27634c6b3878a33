//! Importance-driven photon emission (`integrator::photon::guide`): the
//! guided mixture's weights are its density's inverse, guided and uniform
//! shooting give the same image within noise on the three scenes,
//! and a guided pass stores the same photons on the GPU as on the CPU.

use glam::Vec3;
use liar_gpu::cpu::photon::{build_maps, pass_params, render_photon_cpu, PassStats};
use liar_gpu::gpu::photon_pass::GpuPhotonMapper;
use liar_gpu::integrator::photon::guide::{bin_of, guide_cdf, guided_numbers, ImportanceMap, GUIDE_BINS};
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::rng::{photon_path_key, QMC_DIMS};
use liar_gpu::scene_data::SceneData;
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;
use crate::gpu::gpu;

/// A lopsided guide: bin b counts (b mod 7)³, so some bins are never drawn
/// by the guided half.
fn skewed_cdf() -> Vec<f32> {
    let counts: Vec<u32> = (0..GUIDE_BINS).map(|b| (b % 7).pow(3)).collect();
    guide_cdf(&counts)
}

/// E[w] = 1 and E[w · 1{bin b}] = 1/bins: the weight is 1 / p(u) of the
/// numbers the mixture draws, so a guided pass estimates what a uniform
/// one does.
#[test]
fn guided_weights_are_the_inverse_density() {
    let cdf = skewed_cdf();
    let n = 2_000_000u32;
    let (mut sum, mut sum2) = (0.0f64, 0.0f64);
    let mut per_bin = vec![0.0f64; GUIDE_BINS as usize];
    for i in 0..n {
        let (u, w) = guided_numbers(photon_path_key(3, 1, i, QMC_DIMS), &cdf);
        assert!(u.iter().all(|&x| (0.0..1.0).contains(&x)), "numbers out of [0, 1): {u:?}");
        sum += w as f64;
        sum2 += (w * w) as f64;
        per_bin[bin_of(&u) as usize] += w as f64;
    }
    let m = sum / n as f64;
    let se = ((sum2 / n as f64 - m * m) / n as f64).sqrt();
    eprintln!("E[w] = {m:.5} ± {se:.5}");
    assert!((m - 1.0).abs() < 5.0 * se, "E[w] = {m} ± {se}");
    // Groups of bins by their count class: each class holds 1/7 of the
    // unit cube, guided or not.
    let mut class = [0.0f64; 7];
    for (b, s) in per_bin.iter().enumerate() {
        class[b % 7] += s / n as f64;
    }
    for (k, c) in class.iter().enumerate() {
        let want = (0..GUIDE_BINS).filter(|b| (b % 7) as usize == k).count() as f64 / GUIDE_BINS as f64;
        eprintln!("class {k}: {c:.5} vs {want:.5}");
        assert!((c - want).abs() < 0.004, "bins of class {k}: {c} vs {want}");
    }
}

fn settings(importance: bool) -> PhotonSettings {
    PhotonSettings { count: 100_000, passes: 3, gather_rays: 48, importance, ..Default::default() }
}

/// Guided and uniform shooting: the same image within noise (whole image
/// and 2 % of the mean, the photon mapper's bound elsewhere).
#[test]
fn importance_and_uniform_shooting_agree() {
    for (name, size) in [("scenes/window_room.toml", 24), ("scenes/sunrise_glass.toml", 24), ("scenes/cornell_glass.toml", 24)] {
        let (_, scene) = small(load(name), size, 1, 21);
        let on = render_photon_cpu(&scene, &settings(true), Some(2), &|_| {}).unwrap().0;
        let mut other = scene.clone();
        other.frame.seed ^= 0x77;
        let off = render_photon_cpu(&other, &settings(false), Some(2), &|_| {}).unwrap().0;
        let (a, b) = (mean_luminance(&on), mean_luminance(&off));
        let c = compare(&Estimate::from_film(&on), &Estimate::from_film(&off), 8);
        eprintln!("{name}: importance {a:.5} vs uniform {b:.5}; {c}");
        assert!(on.all_finite_non_negative());
        assert!(((a - b) / b).abs() < 0.02, "{name}: importance {a} vs uniform {b}");
        assert!(c.whole_pass(), "{name}: {c}");
    }
}

/// The camera's importance marks the cells it looks at: the floor in front
/// of the spheres, not the floor behind the camera.
#[test]
fn the_importance_map_marks_what_the_camera_sees() {
    let (_, scene) = small(load("scenes/sunrise_glass.toml"), 32, 1, 0);
    let imp = ImportanceMap::build(&scene, 0.05, false);
    assert!(imp.marked > 100, "{} cells", imp.marked);
    assert!(imp.contains(Vec3::new(0.0, 0.0, 1.0)), "the floor before the spheres");
    assert!(!imp.contains(Vec3::new(0.0, 0.0, 3.9)), "the floor under the camera");
}

fn guided_pass_cpu(scene: &SceneData, s: &PhotonSettings, cdf: &[f32]) -> liar_gpu::integrator::photon::gather::PhotonMaps {
    let pool = liar_gpu::cpu::thread_pool(Some(2)).unwrap();
    build_maps(scene, &pass_params(scene, s, 1), cdf, &pool, &mut PassStats::default()).0
}

#[test]
fn a_guided_pass_stores_the_same_photons_on_the_gpu() {
    let Some(ctx) = gpu() else { return };
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 22);
    let s = PhotonSettings { count: 20_000, ..Default::default() };
    let cdf = skewed_cdf();
    let cpu = guided_pass_cpu(&scene, &s, &cdf);
    let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
    let mut params = pass_params(&scene, &s, 1);
    m.set_guide(&mut params, &cdf).unwrap();
    m.build_maps(&mut params, &mut PassStats::default()).unwrap();
    let gpu_maps = m.read_maps(&params).unwrap();
    for (name, c, g) in [("caustic", &cpu.caustic, &gpu_maps.caustic), ("global", &cpu.global, &gpu_maps.global)] {
        let frac = same_photons(&c.items, &g.items, true);
        eprintln!("guided {name}: CPU {} GPU {} photons, {:.3} % the same", c.items.len(), g.items.len(), 100.0 * frac);
        assert!(frac >= 0.99, "{name}: only {:.2} % of the CPU's guided photons are on the GPU", 100.0 * frac);
    }
}
