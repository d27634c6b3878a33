//! Portals (`[[portals]]`, `lights::portal`): the mixture's pdf integrates
//! to the solid angles it should, MIS sees the pdf the sample had, a
//! portal changes the path tracer's noise and not its mean, photons that
//! start on the portal light the room as path tracing does, and the GPU
//! stores the CPU's photons and renders the CPU's images.

use glam::Vec3;
use liar_gpu::cpu::photon::{build_maps, pass_params, render_photon_cpu, PassStats};
use liar_gpu::gpu::photon_pass::{render_photon_gpu, GpuPhotonMapper};
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::lights::{portal, sample_light, sky_light_pdf};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene::SkyDesc;
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;
use crate::gpu::gpu;

fn room(size: u32, seed: u32, portals: bool, sky: Option<SkyDesc>) -> SceneData {
    let mut desc = load("scenes/window_room.toml");
    if !portals {
        desc.portals.clear();
    }
    if let Some(s) = sky {
        desc.sky = Some(s);
    }
    small(desc, size, 1, seed).1
}

/// Solid angle of the triangle (a, b, c) seen from the origin (Van
/// Oosterom and Strackee 1983).
fn triangle_solid_angle(a: Vec3, b: Vec3, c: Vec3) -> f64 {
    let (a, b, c) = (a.as_dvec3(), b.as_dvec3(), c.as_dvec3());
    let (la, lb, lc) = (a.length(), b.length(), c.length());
    let num = a.dot(b.cross(c)).abs();
    let den = la * lb * lc + a.dot(b) * lc + a.dot(c) * lb + b.dot(c) * la;
    2.0 * num.atan2(den)
}

/// E[g/pdf] over sky samples from `x` for g = 1 and g = "leaves through
/// the window": 4π (constant sky) and the window's solid angle, and every
/// sample's pdf is the one MIS evaluates for its direction.
#[test]
fn the_portal_mixture_integrates_to_the_sphere_and_to_the_window() {
    for (name, sky) in [("constant sky", Some(SkyDesc::Constant([1.0; 3]))), ("sunrise map", None)] {
        let scene = room(8, 0, true, sky);
        let light = &scene.lights[scene.frame.sky_light as usize];
        let w = scene.portals[0];
        for x in [Vec3::new(0.0, 0.5, 0.0), Vec3::new(-1.5, 0.3, 1.2), Vec3::new(1.5, 2.0, -1.5)] {
            let (c, e1, e2) = (Vec3::from(w.corner) - x, Vec3::from(w.edge1), Vec3::from(w.edge2));
            let window = triangle_solid_angle(c, c + e1, c + e1 + e2) + triangle_solid_angle(c, c + e1 + e2, c + e2);
            let n = 400_000u32;
            let (mut all, mut all2, mut through, mut through2) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
            for i in 0..n {
                let k = rng_key(77, i, 0);
                let s = sample_light(&scene, x, rng_f32(k, 0), rng_f32(k, 1), rng_f32(k, 2));
                if !(s.pdf > 0.0) {
                    continue;
                }
                let mis = sky_light_pdf(&scene, light, x, s.wi);
                assert_eq!(s.pdf, mis, "{name}: the sample's pdf and the one MIS sees differ at {}", s.wi);
                let inv = 1.0 / s.pdf as f64;
                all += inv;
                all2 += inv * inv;
                if portal::exit_distance(&w, x, s.wi) > 0.0 {
                    through += inv;
                    through2 += inv * inv;
                }
            }
            let stat = |s: f64, s2: f64| {
                let m = s / n as f64;
                (m, ((s2 / n as f64 - m * m) / n as f64).sqrt())
            };
            let (m_all, se_all) = stat(all, all2);
            let (m_w, se_w) = stat(through, through2);
            eprintln!("{name} from {x}: E[1/pdf] = {m_all:.4} ± {se_all:.4} (4π = {:.4}); window {m_w:.5} ± {se_w:.5} (exact {window:.5})", 4.0 * std::f64::consts::PI);
            assert!((m_w - window).abs() < 5.0 * se_w + 1e-4 * window, "{name} from {x}: the window's solid angle {m_w} ± {se_w}, exact {window}");
            if name == "constant sky" {
                let sphere = 4.0 * std::f64::consts::PI;
                assert!((m_all - sphere).abs() < 5.0 * se_all, "{name} from {x}: E[1/pdf] = {m_all} ± {se_all}, not 4π");
            }
        }
    }
}

/// The same room with and without its portal: the same image within noise
/// (per pixel, per tile, whole), and less noise with the portal.
#[test]
fn a_portal_changes_the_noise_not_the_mean() {
    let spp = 256;
    let with = render_cpu(&room(32, 1, true, None), spp, 2);
    let without = render_cpu(&room(32, 2, false, None), spp, 2);
    assert!(with.all_finite_non_negative() && without.all_finite_non_negative());
    let (a, b) = (Estimate::from_film(&with), Estimate::from_film(&without));
    let c = compare(&a, &b, 8);
    // The median pixel's variance: the glass ball's caustic, which the path
    // tracer finds by chance with or without a portal, makes a heavy tail
    // that a sum would measure instead.
    let median_var = |e: &Estimate| {
        let mut v: Vec<f64> = e.var_of_mean.iter().map(|v| (v[0] + v[1] + v[2]) as f64).collect();
        v.sort_by(f64::total_cmp);
        v[v.len() / 2]
    };
    let (va, vb) = (median_var(&a), median_var(&b));
    eprintln!("window room, portal vs none: {c}; median pixel variance {va:.4e} vs {vb:.4e} ({:.2}x lower)", vb / va);
    assert!(c.pass(), "portal vs none: {c}");
    assert!(va < vb, "the portal did not lower the noise: {va:.4e} vs {vb:.4e}");
}

fn photons(count: u32, passes: u32, gather_rays: u32) -> PhotonSettings {
    PhotonSettings { count, passes, gather_rays, ..Default::default() }
}

/// Photons from the portal against the path tracer (the photon mapper's
/// 2 % bias bound of the other scenes, and the whole-image test).
#[test]
fn portal_photons_light_the_room_as_path_tracing_does() {
    let scene = room(24, 3, true, None);
    let pm = render_photon_cpu(&scene, &photons(60_000, 2, 32), Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    eprintln!("window room: photon (portal) {a:.5} vs path {b:.5}");
    assert!(pm.all_finite_non_negative());
    assert!(((a - b) / b).abs() < 0.02, "photon {a} vs path {b}");
    assert!(compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8).whole_pass());
}

#[test]
fn gpu_portal_photons_and_images_match_the_cpu() {
    let Some(ctx) = gpu() else { return };
    let scene = room(16, 4, true, None);
    let s = photons(20_000, 1, 4);
    let pool = liar_gpu::cpu::thread_pool(Some(2)).unwrap();
    let cpu = build_maps(&scene, &pass_params(&scene, &s, 0), &[], &pool, &mut PassStats::default()).0;
    let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
    let mut params = pass_params(&scene, &s, 0);
    m.build_maps(&mut params, &mut PassStats::default()).unwrap();
    let gpu_maps = m.read_maps(&params).unwrap();
    for (name, c, g) in [("caustic", &cpu.caustic, &gpu_maps.caustic), ("global", &cpu.global, &gpu_maps.global)] {
        let frac = same_photons(&c.items, &g.items, false);
        eprintln!("window room {name}: CPU {} GPU {} photons, {:.3} % the same", c.items.len(), g.items.len(), 100.0 * frac);
        assert!(!c.items.is_empty(), "{name}: no photons came in through the portal");
        assert!(frac >= 0.99, "{name}: only {:.2} % of the CPU's photons are on the GPU", 100.0 * frac);
    }
    let g = render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
    let c = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    assert!(g.all_finite_non_negative());
    let cmp = compare(&Estimate::from_film(&c), &Estimate::from_film(&g), 8);
    assert!(cmp.pass(), "CPU vs GPU photon mapping through the portal: {cmp}");
    // The path tracer's portal NEE and MIS on the GPU.
    let path = room(24, 5, true, None);
    let (gp, _) = liar_gpu::gpu::render_gpu(ctx, &path, 0, 128, &|_| {}).unwrap();
    let cp = render_cpu(&path, 128, 2);
    let frac = agreeing_pixels(&cp, &gp);
    eprintln!("window room path tracing: {:.2} % of pixels agree to 1e-3", 100.0 * frac);
    assert!(frac >= 0.97, "path tracing through the portal: only {:.2} % of pixels agree", 100.0 * frac);
}

/// A portal needs a sky; without one the scene's portals are dropped by
/// nothing: the reader refuses them (tests/suite/scene_errors.rs), and a
/// scene built in code without a sky keeps none.
#[test]
fn portals_without_a_sky_are_not_built() {
    let mut desc = load("scenes/window_room.toml");
    desc.sky = None;
    assert!(build_scene(&desc).portals.is_empty());
}
