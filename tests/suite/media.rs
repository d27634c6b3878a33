//! Media (`integrator::medium` and its WGSL twin): Beer's law against
//! exp(−σ·d) through an index-matched sphere and along camera and shadow
//! rays in a medium around the camera; nested dielectrics with priorities
//! against the same scene with explicit interfaces; the photon mapper
//! against the path tracer through tinted glass; CPU against GPU.

use glam::Vec3;
use liar_gpu::film::Film;
use liar_gpu::gpu::compose::Features;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::scene::{MaterialDesc, MediumDesc};
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

/// Every pixel within 5 standard errors (plus 0.2 % for the pixel
/// integral's own grid) of the analytic value.
fn check_against(name: &str, f: &Film, want: &[[f64; 3]]) {
    assert!(f.all_finite_non_negative());
    let mut worst = 0.0f64;
    for (i, ((m, se), w)) in mean_se(f).iter().zip(want).enumerate() {
        for k in 0..3 {
            let z = (m[k] - w[k]).abs() / (5.0 * se[k] + 2e-3 * w[k] + 1e-6);
            worst = worst.max(z);
            assert!(z <= 1.0, "{name}: pixel {i} channel {k}: {} against exp(-σd) {} (se {})", m[k], w[k], se[k]);
        }
    }
    eprintln!("{name}: worst pixel at {worst:.2} of its bound");
}

const SIGMA: [f32; 3] = [0.5, 1.0, 2.0];

/// A unit sphere of index 1 in vacuum (no surface at all) holding an
/// absorbing medium, in front of a white sky: each pixel sees
/// exp(−σ · chord). `max_depth = 1` (emitters seen directly): skipped
/// interfaces take no bounce.
fn matched_sphere() -> SceneData {
    let toml = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nfov = 10\nresolution = [8, 8]\n[render]\nmax_depth = 1\nseed = 3\n[sky]\nradiance = [1, 1, 1]\n[media.ink]\nabsorption = [0.5, 1.0, 2.0]\n[materials.clear]\ntype = \"dielectric\"\nior = 1.0\nmedium = \"ink\"\n[[shapes]]\ntype = \"sphere\"\nradius = 1\nmaterial = \"clear\"\n";
    build_scene(&scene_from_str("matched_sphere.toml", toml))
}

fn chord_transmittance(ray: &liar_gpu::geometry::Ray) -> [f64; 3] {
    let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3().normalize());
    let b = o.dot(d);
    let disc = b * b - (o.length_squared() - 1.0);
    let chord = if disc > 0.0 { 2.0 * disc.sqrt() } else { 0.0 };
    SIGMA.map(|s| (-(s as f64) * chord).exp())
}

#[test]
fn beer_law_through_an_index_matched_sphere() {
    let scene = matched_sphere();
    assert!(scene.has_media);
    let want = pixel_integral(&scene, chord_transmittance);
    // The whole image lies inside the sphere's disk: every pixel is tinted.
    assert!(want.iter().all(|w| w[2] < 0.05));
    check_against("CPU", &render_cpu(&scene, 256, 2), &want);
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &scene, 0, 256, &|_| {}).unwrap();
        check_against("GPU", &g, &want);
    }
}

/// A medium around the camera (`[render] medium`) attenuates the camera ray
/// and the shadow ray alike: a diffuse quad lit by a point light at the
/// camera returns ρ/π · I cos θ / r² · exp(−2σr).
#[test]
fn beer_law_on_camera_and_shadow_rays_in_the_camera_medium() {
    let toml = "[camera]\nposition = [0, 0, 4]\nlook_at = [0, 0, 0]\nfov = 20\nresolution = [8, 8]\n[render]\nmax_depth = 2\nseed = 4\nmedium = \"ink\"\n[media.ink]\nabsorption = [0.05, 0.1, 0.2]\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]\n[[lights]]\ntype = \"point\"\nposition = [0, 0, 4]\nintensity = [10, 10, 10]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-2, -2, 0], [2, -2, 0], [2, 2, 0], [-2, 2, 0]]\n";
    let scene = build_scene(&scene_from_str("ink_room.toml", toml));
    let cam = Vec3::new(0.0, 0.0, 4.0).as_dvec3();
    let want = pixel_integral(&scene, |ray| {
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3().normalize());
        let p = o + d * (-o.z / d.z);
        let r = (cam - p).length();
        let cos = (cam - p).z / r;
        [0.05, 0.1, 0.2].map(|s: f64| 0.8 / std::f64::consts::PI * 10.0 * cos / (r * r) * (-2.0 * s * r).exp())
    });
    check_against("CPU", &render_cpu(&scene, 64, 2), &want);
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &scene, 0, 64, &|_| {}).unwrap();
        check_against("GPU", &g, &want);
    }
}

/// A glass shell (outer sphere, inner cavity flipped) holding water, under
/// a sky, on a floor: the water sphere is larger than the cavity and reaches
/// into the glass, where the glass's higher priority wins.
fn water_glass(explicit: bool, seed: u32) -> SceneData {
    // Explicit interfaces need no priorities (the shapes do not overlap).
    let (pg, pw) = if explicit { (0, 0) } else { (2, 1) };
    let head = format!("[camera]\nposition = [0, 0.6, 3.2]\nlook_at = [0, 0, 0]\nfov = 45\nresolution = [32, 32]\n[render]\nseed = {seed}\n[sky]\nradiance = [1, 1, 1]\n[media.glass]\nabsorption = [0.05, 0.05, 0.05]\npriority = {pg}\n[media.water]\nabsorption = [1.2, 0.4, 0.1]\npriority = {pw}\n[materials.floor]\ntype = \"diffuse\"\nalbedo = [0.6, 0.6, 0.6]\n[materials.glass]\ntype = \"dielectric\"\nior = 1.5\nmedium = \"glass\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"floor\"\nvertices = [[-4, -1, 4], [4, -1, 4], [4, -1, -4], [-4, -1, -4]]\n[[shapes]]\ntype = \"sphere\"\nradius = 0.95\nmaterial = \"glass\"\n");
    let rest = if explicit {
        // The water's surface is the cavity itself: an interface from glass
        // (outside, 1.5) to water (inside, 1.33).
        "[materials.glass_water]\ntype = \"dielectric\"\nior = 1.33\nior_outside = 1.5\nmedium = \"water\"\n[[shapes]]\ntype = \"sphere\"\nradius = 0.8\nmaterial = \"glass_water\"\n"
    } else {
        "[materials.water]\ntype = \"dielectric\"\nior = 1.33\nmedium = \"water\"\n[[shapes]]\ntype = \"sphere\"\nradius = 0.8\nmaterial = \"glass\"\nflip_normals = true\n[[shapes]]\ntype = \"sphere\"\nradius = 0.88\nmaterial = \"water\"\n"
    };
    build_scene(&scene_from_str("water_glass.toml", &format!("{head}{rest}")))
}

#[test]
fn water_in_glass_with_priorities_matches_explicit_interfaces() {
    let (a, b) = (water_glass(false, 21), water_glass(true, 22));
    let fa = render_cpu(&a, 64, 2);
    let fb = render_cpu(&b, 64, 2);
    let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&fb), 8);
    if !c.pass() {
        dump("water_priorities", &fa);
        dump("water_explicit", &fb);
    }
    assert!(c.pass(), "priorities vs explicit interfaces: {c}");
    // The water shows: it absorbs red most, so what is seen through it is
    // blue.
    let m = fa.mean();
    let centre = m[(16 * 32 + 16) as usize];
    assert!(centre[2] > 1.5 * centre[0], "the water does not tint the centre: {centre:?}");
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &water_glass(false, 23), 0, 64, &|_| {}).unwrap();
        let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "priorities, CPU vs GPU: {c}");
    }
}

/// The Cornell glass scene with a coloured Beer interior: the photon
/// mapper (caustic and global photons attenuated inside the glass) agrees
/// with the path tracer within the bias bound of the plain Cornell box
/// test (2 % of the mean), and the GPU photon mapper with the CPU's.
#[test]
fn photon_mapping_agrees_with_path_tracing_through_tinted_glass() {
    let mut desc = load("scenes/cornell_glass.toml");
    desc.media.push(("tint".into(), MediumDesc { absorption: [0.2, 1.0, 3.0], scattering: [0.0; 3], phase_g: 0.0, priority: 0 }));
    for (name, m) in &mut desc.materials {
        if name == "glass" {
            *m = MaterialDesc::Dielectric { ior: 1.5, ior_outside: 1.0, medium: Some(0) };
        }
    }
    let (_, scene) = small(desc, 32, 1, 6);
    assert!(scene.has_media);
    let s = PhotonSettings { gather_rays: 32, passes: 2, ..Default::default() };
    let pm = liar_gpu::cpu::photon::render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("tinted glass: photon {a:.5} vs path {b:.5}: {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.02, "photon mapping differs from path tracing by {:.2} % of the mean", 100.0 * rel);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
    if !c.pass() {
        dump("tinted_pm", &pm);
        dump("tinted_pt", &pt);
    }
    assert!(c.pass(), "photon vs path through tinted glass: {c}");
    // The tint is there: the untinted scene is brighter in blue.
    let (_, plain) = small(load("scenes/cornell_glass.toml"), 32, 1, 6);
    let blue = |f: &Film| f.mean().iter().map(|p| p[2] as f64).sum::<f64>();
    assert!(blue(&pt) < 0.97 * blue(&path_reference(&plain, 256)));
    if let Some(ctx) = crate::gpu::gpu() {
        let g = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
        let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "tinted glass, CPU vs GPU photon mapping: {c}");
    }
}

/// Only scenes with media compile the medium code.
#[test]
fn only_scenes_with_media_compile_the_medium_code() {
    let box_ = build_scene(&load("scenes/cornell_box.toml"));
    let glass = build_scene(&load("scenes/cornell_glass.toml"));
    for s in [&box_, &glass] {
        assert!(!s.has_media && !Features::of_scene(s).0.contains("HAS_MEDIA"));
        let wgsl = liar_gpu::gpu::compose::compose(liar_gpu::gpu::kernels::PATH.0, &Features::of_scene(s)).unwrap();
        assert!(!wgsl.contains("fn trace_media"));
    }
    let m = matched_sphere();
    let wgsl = liar_gpu::gpu::compose::compose(liar_gpu::gpu::kernels::PATH.0, &Features::of_scene(&m)).unwrap();
    assert!(wgsl.contains("fn trace_media"));
}

/// The stack's rules on their own: the highest priority fills the space,
/// the latest among equals; leaving takes the latest entry of that
/// material; a full stack drops what enters next.
#[test]
fn the_medium_stack_follows_priorities() {
    use liar_gpu::integrator::medium::*;
    let a = water_glass(false, 1);
    // Materials: floor 0, glass 1 (priority 2), water 2 (priority 1).
    let mut s = MediumStack::EMPTY;
    stack_push(&mut s, 1);
    stack_push(&mut s, 2);
    assert_eq!(stack_top(&a, &s), 1, "glass outranks water");
    assert!(crossing(&a, &MediumStack([1, u32::MAX, u32::MAX, u32::MAX]), 2, true).skip, "entering water inside glass is a false interface");
    let c = crossing(&a, &s, 1, false);
    assert_eq!((c.skip, c.eta_i, c.eta_t), (false, 1.5, 1.33), "leaving glass into water");
    stack_remove(&mut s, 1);
    assert_eq!(s, MediumStack([2, u32::MAX, u32::MAX, u32::MAX]));
    assert_eq!(current_medium(&a, &s), 1, "the water's medium");
    for _ in 0..5 {
        stack_push(&mut s, 2);
    }
    assert_eq!(s, MediumStack([2; 4]));
}

const PHASE_G: [f32; 4] = [-0.7, 0.0, 0.3, 0.9];
const PHASE_D: Vec3 = Vec3::new(0.48, -0.6, 0.64);

/// Henyey–Greenstein sampling against its own pdf (chi-square on the
/// equal-area grid about the direction of travel), on the CPU and, from
/// the test kernel, on the GPU; the GPU's values equal the CPU's.
#[test]
fn henyey_greenstein_sampling_fits_its_pdf_on_both_backends() {
    use crate::chi2::{alpha, bin, chi2_pvalue, expected_counts};
    use liar_gpu::bsdf::phase::{hg_phase, hg_sample};
    use liar_gpu::rng::{rng_f32, rng_key};
    let per = 100_000u32;
    let runs = 2 * PHASE_G.len();
    let check = |label: &str, g: f32, dirs: &mut dyn Iterator<Item = Vec3>| {
        let mut observed = vec![0.0; crate::chi2::THETA_BINS * crate::chi2::PHI_BINS];
        for d in dirs {
            observed[bin(PHASE_D, d)] += 1.0;
        }
        // Fine sub-sampling: at g = 0.9 the lobe varies a hundredfold across
        // the first ring of bins.
        let expected = expected_counts(PHASE_D, |w| hg_phase(g, PHASE_D.dot(w)) as f64, per, 16);
        let p = chi2_pvalue(&observed, &expected);
        eprintln!("{label} g = {g}: p = {p:.4}");
        assert!(p > alpha(runs), "{label} HG g = {g}: chi-square p = {p:.2e}");
    };
    for (c, &g) in PHASE_G.iter().enumerate() {
        // HG's mean cosine is g (forward for g > 0).
        let mean_cos = (0..per).map(|s| {
            let key = rng_key(5, c as u32 * per + s, 0);
            PHASE_D.dot(hg_sample(g, PHASE_D, rng_f32(key, 0), rng_f32(key, 1)).0) as f64
        }).sum::<f64>() / per as f64;
        assert!((mean_cos - g as f64).abs() < 0.01, "g {g}: mean cosine {mean_cos}");
        let mut cpu = (0..per).map(|s| {
            let key = rng_key(5, c as u32 * per + s, 0);
            let (wi, pdf) = hg_sample(g, PHASE_D, rng_f32(key, 0), rng_f32(key, 1));
            assert!((pdf - hg_phase(g, PHASE_D.dot(wi))).abs() <= 1e-4 * pdf.max(1.0), "pdf of the sample");
            wi
        });
        check("CPU", g, &mut cpu);
    }
    let Some(ctx) = crate::gpu::gpu() else { return };
    let data = matched_sphere();
    let total = per * PHASE_G.len() as u32;
    let mut frame = data.frame;
    frame.width = total;
    frame.height = per;
    frame.seed = 5;
    let out = crate::gpu::run(ctx, &data, liar_gpu::gpu::kernels::PHASE_TEST, frame, total as u64 * 32, (total.div_ceil(64), 1));
    let r: &[[f32; 4]] = bytemuck::cast_slice(&out);
    for (c, &g) in PHASE_G.iter().enumerate() {
        let base = c * per as usize;
        for s in 0..per as usize {
            let key = rng_key(5, (base + s) as u32, 0);
            let (wi, pdf) = hg_sample(g, PHASE_D, rng_f32(key, 0), rng_f32(key, 1));
            let gw = r[2 * (base + s)];
            assert!((Vec3::new(gw[0], gw[1], gw[2]) - wi).length() < 1e-3, "g {g} sample {s}: GPU {gw:?} vs CPU {wi}");
            assert!((gw[3] - pdf).abs() <= 1e-3 * pdf.max(1.0), "g {g} sample {s}: pdf GPU {} vs CPU {pdf}", gw[3]);
            let d = liar_gpu::sampling::uniform_sphere(rng_f32(key, 2), rng_f32(key, 3));
            let want = hg_phase(g, PHASE_D.dot(d));
            assert!((r[2 * (base + s) + 1][0] - want).abs() <= 1e-3 * want.max(1.0), "g {g}: phase value");
        }
        check("GPU", g, &mut (0..per as usize).map(|s| Vec3::new(r[2 * (base + s)][0], r[2 * (base + s)][1], r[2 * (base + s)][2])));
    }
}

/// A purely scattering ball (albedo 1, chromatic σs, forward-scattering
/// g) inside a white furnace vanishes: free-flight and phase sampling
/// conserve energy, so every pixel is 1 in expectation.
fn furnace_fog(seed: u32) -> SceneData {
    let toml = format!("[camera]\nposition = [0, 0, 4]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [16, 16]\n[render]\nmax_depth = 1024\nseed = {seed}\n[sky]\nradiance = [1, 1, 1]\n[media.fog]\nscattering = [0.5, 1.0, 2.0]\nphase_g = 0.6\n[materials.clear]\ntype = \"dielectric\"\nior = 1.0\nmedium = \"fog\"\n[[shapes]]\ntype = \"sphere\"\nradius = 1\nmaterial = \"clear\"\n");
    build_scene(&scene_from_str("furnace_fog.toml", &toml))
}

/// Every 4 × 4 tile within 5 standard errors of 1, and the whole image
/// within 4. Not every pixel: deep in the ball (blue: σs = 2, up to 1024
/// bounces) a pixel's mean of 128 samples is skewed, and a 5-se test over
/// its 768 pixel-channels failed for 6 of 20 seeds with independent
/// samples and 7 of 20 with Sobol's (CPU, seeds 20–39), where 16-pixel
/// tiles stayed below 4.5 in all 40.
fn check_white(name: &str, f: &Film) {
    assert!(f.all_finite_non_negative());
    let ms = mean_se(f);
    let (mut sum, mut var) = ([0.0f64; 3], [0.0f64; 3]);
    let (w, h) = (f.width as usize, f.height as usize);
    for (ty, tx) in (0..h.div_ceil(4)).flat_map(|ty| (0..w.div_ceil(4)).map(move |tx| (ty, tx))) {
        let (mut tm, mut tv, mut n) = ([0.0f64; 3], [0.0f64; 3], 0.0);
        for y in 4 * ty..(4 * ty + 4).min(h) {
            for x in 4 * tx..(4 * tx + 4).min(w) {
                let (m, se) = &ms[y * w + x];
                for k in 0..3 {
                    tm[k] += m[k];
                    tv[k] += se[k] * se[k];
                }
                n += 1.0;
            }
        }
        for k in 0..3 {
            let (m, se) = (tm[k] / n, tv[k].sqrt() / n);
            assert!((m - 1.0).abs() <= 5.0 * se + 1e-4, "{name}: tile ({tx}, {ty}) is {m} (se {se}), not 1");
        }
    }
    for (m, se) in &ms {
        for k in 0..3 {
            sum[k] += m[k];
            var[k] += se[k] * se[k];
        }
    }
    let n = ms.len() as f64;
    for k in 0..3 {
        let (mean, se) = (sum[k] / n, var[k].sqrt() / n);
        eprintln!("{name}: channel {k} mean {mean:.5} ± {se:.5}");
        assert!((mean - 1.0).abs() <= 4.0 * se + 1e-4, "{name}: channel {k}: the fog ball does not vanish: {mean} ± {se}");
    }
}

#[test]
fn a_scattering_ball_vanishes_in_a_white_furnace() {
    let scene = furnace_fog(7);
    assert!(scene.has_fog && Features::of_scene(&scene).0.contains("HAS_FOG"));
    check_white("CPU", &render_cpu(&scene, 128, 2));
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &furnace_fog(8), 0, 128, &|_| {}).unwrap();
        check_white("GPU", &g);
    }
}

/// Fog seen against a dark background: single and multiple scattering of
/// a small spherical light (a point light's 1/r² near it makes the path
/// tracer's reference heavy-tailed), CPU against GPU (independent seeds);
/// and photon-mapped (volume photons, ray marching) against path-traced
/// (4096 spp, whose mean is good to about 1.5 %), on both backends. The
/// volume estimate's stated bias: its sphere kernel is cut by the
/// surfaces a ray ends on (no photons behind them), which darkens the last
/// radius r of each march, about r/L of it (here −1.5 % of the mean, most
/// on the long rays to the floor's far side). So the means agree within
/// 3 %, every pixel and the whole image within noise; the 8 × 8 tiles,
/// which resolve that bias, are not asked to.
#[test]
fn fog_renders_the_same_on_both_backends_and_photon_mapped() {
    let toml = |seed: u32| format!("[camera]\nposition = [0, 0, 4]\nlook_at = [0, 0, 0]\nfov = 50\nresolution = [24, 24]\n[render]\nseed = {seed}\nmedium = \"fog\"\n[media.fog]\nabsorption = [0.05, 0.1, 0.2]\nscattering = [0.3, 0.3, 0.3]\nphase_g = 0.3\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.5, 0.8, 0]\nradius = 0.15\nmaterial = \"white\"\nemission = [15, 15, 15]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-2, -1, 2], [2, -1, 2], [2, -1, -2], [-2, -1, -2]]\n");
    let a = build_scene(&scene_from_str("fog_room.toml", &toml(11)));
    let fa = render_cpu(&a, 4096, 2);
    assert!(fa.all_finite_non_negative() && mean_luminance(&fa) > 0.0);
    let s = PhotonSettings { count: 200_000, gather_rays: 8, passes: 8, ..Default::default() };
    let pm = liar_gpu::cpu::photon::render_photon_cpu(&a, &s, Some(2), &|_| {}).unwrap().0;
    let (x, y) = (mean_luminance(&pm), mean_luminance(&fa));
    eprintln!("fog: photon {x:.5} vs path {y:.5}: {:.3} %", 100.0 * (x - y) / y);
    assert!(((x - y) / y).abs() < 0.03, "the photon-mapped fog differs from the path-traced by {:.2} % of the mean", 100.0 * (x - y) / y);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&fa), 8);
    if !(c.pixels_pass() && c.whole_pass()) {
        dump("fog_pm", &pm);
        dump("fog_pt", &fa);
    }
    assert!(c.pixels_pass() && c.whole_pass(), "fog, photon vs path: {c}");
    if let Some(ctx) = crate::gpu::gpu() {
        let b = build_scene(&scene_from_str("fog_room.toml", &toml(12)));
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &b, 0, 512, &|_| {}).unwrap();
        let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "fog, CPU vs GPU: {c}");
        // Fewer photons and gather rays: the GPU's gather marches slowly
        // on llvmpipe.
        let s2 = PhotonSettings { count: 100_000, gather_rays: 4, passes: 2, ..Default::default() };
        let cp = liar_gpu::cpu::photon::render_photon_cpu(&a, &s2, Some(2), &|_| {}).unwrap().0;
        let gp = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &a, &s2, &|_| {}).unwrap().0;
        let c = compare(&Estimate::from_film(&cp), &Estimate::from_film(&gp), 8);
        assert!(c.pass(), "fog, CPU vs GPU photon mapping: {c}");
    }
}
