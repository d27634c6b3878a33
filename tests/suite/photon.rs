//! Photon mapping on both backends: the hash grid against brute force, the
//! same seed giving the same grids and images, CPU and GPU holding the same
//! photons, photon mapping against path tracing (stated bias bound), the
//! progressive mode's convergence rate, and caustic code only where a scene
//! can have caustics.

use glam::Vec3;
use liar_gpu::cpu::photon::{build_maps, pass_params, render_photon_cpu, trace_photons, PassStats, PhotonDriver};
use liar_gpu::cpu::thread_pool;
use liar_gpu::gpu::compose::{compose, Features};
use liar_gpu::gpu::photon_pass::{render_photon_gpu, GpuPhotonMapper};
use liar_gpu::integrator::photon::gather::PhotonMaps;
use liar_gpu::integrator::photon::grid::{cell_bucket, cell_of, PhotonGrid};
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::layout::{tags, Photon};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene_data::SceneData;
use liar_gpu::stats::{compare, rel_mse, Estimate};

use crate::common::*;
use crate::gpu::gpu;

fn settings(count: u32, passes: u32, gather_rays: u32) -> PhotonSettings {
    PhotonSettings { count, passes, gather_rays, ..Default::default() }
}

fn cpu_maps(scene: &SceneData, s: &PhotonSettings, pass: u32) -> PhotonMaps {
    let pool = thread_pool(Some(2)).unwrap();
    build_maps(scene, &pass_params(scene, s, pass), &[], &pool, &mut PassStats::default()).0
}

/// Query points: photon positions (dense regions) and uniform points in the box.
fn queries(grid: &PhotonGrid, count: u32) -> Vec<Vec3> {
    (0..count)
        .map(|i| {
            let k = rng_key(5, i, 0);
            if i % 2 == 0 && !grid.items.is_empty() {
                Vec3::from(grid.items[(rng_f32(k, 0) * grid.items.len() as f32) as usize].pos)
            } else {
                Vec3::new(rng_f32(k, 1), rng_f32(k, 2), rng_f32(k, 3)) * 2.0 - 1.0
            }
        })
        .collect()
}

/// The grid's structure: items in their buckets, ids rising within each.
fn check_structure(name: &str, g: &PhotonGrid) {
    assert_eq!(g.start.len(), g.info.buckets() + 1, "{name}");
    assert_eq!(*g.start.last().unwrap() as usize, g.items.len(), "{name}");
    for b in 0..g.info.buckets() {
        let items = &g.items[g.start[b] as usize..g.start[b + 1] as usize];
        for p in items {
            assert_eq!(cell_bucket(cell_of(Vec3::from(p.pos), g.info.inv_cell), g.info.mask) as usize, b, "{name}: photon in the wrong bucket");
            assert_ne!(p.id, tags::NONE);
        }
        assert!(items.windows(2).all(|w| w[0].id < w[1].id), "{name}: bucket {b} not ordered by id");
    }
}

/// Neighbour lists (sorted ids) by the grid and by brute force.
fn check_lookups(name: &str, g: &PhotonGrid, r: f32) -> usize {
    let mut total = 0;
    for x in queries(g, 1500) {
        let mut found = Vec::new();
        g.for_each_near(x, r, |p, _| found.push(p.id));
        let count = found.len();
        found.sort();
        found.dedup();
        assert_eq!(found.len(), count, "{name}: a photon was visited twice");
        let mut brute: Vec<u32> = g.items.iter().filter(|p| (Vec3::from(p.pos) - x).length_squared() < r * r).map(|p| p.id).collect();
        brute.sort();
        assert_eq!(found, brute, "{name}: lookup at {x} differs from brute force");
        total += count;
    }
    total
}

fn check_maps(name: &str, m: &PhotonMaps) {
    for (map, g, r) in [("caustic", &m.caustic, m.caustic_radius), ("global", &m.global, m.radius), ("records", &m.records, m.radius)] {
        check_structure(&format!("{name} {map}"), g);
        let found = check_lookups(&format!("{name} {map}"), g, r);
        assert!(g.items.is_empty() || found > 1000, "{name} {map}: the queries found only {found} neighbours");
    }
}

/// The CPU's photon packets (`cpu/packet_photon.rs`: eight paths per
/// thread in stages, SIMD stages for triangle lights and diffuse flat
/// triangles) store the photons that one path at a time stores, bit for
/// bit and in the same order, and trace as many rays: on scenes whose
/// photons also meet mirrors, glass, spheres, instances, CSG solids,
/// textures, smooth (subdivided) meshes, two-sided lights, the sky through
/// portals and lights of other kinds (the lanes the SIMD stages leave to
/// the scalar code), shot uniformly and guided, in jobs whose path counts
/// are not multiples of the lanes. Scenes with media keep one path
/// at a time.
#[test]
fn photon_packets_store_the_photons_of_one_path_at_a_time() {
    use liar_gpu::integrator::photon::guide::{guide_cdf, GUIDE_BINS};
    let pool = thread_pool(Some(2)).unwrap();
    let two_sided = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap().replace("emission = [18.387, 13.9873, 6.75357]", "emission = [18.387, 13.9873, 6.75357]\ntwo_sided = true");
    assert!(two_sided.contains("two_sided = true"));
    let skewed = guide_cdf(&(0..GUIDE_BINS).map(|b| (b % 5).pow(2)).collect::<Vec<u32>>());
    let scenes = [
        ("cornell_glass", load("scenes/cornell_glass.toml"), false),
        ("cornell_glass guided", load("scenes/cornell_glass.toml"), true),
        ("cornell_lights", load("scenes/cornell_lights.toml"), false),
        ("cornell_box two-sided light", scene_from_str("two_sided", &two_sided), false),
        ("instances", load("scenes/instances.toml"), false),
        ("cornell_glass_checker", load("scenes/cornell_glass_checker.toml"), false),
        ("csg", load("scenes/csg.toml"), false),
        ("window_room", load("scenes/window_room.toml"), false),
        ("subdivision_cube", load("scenes/subdivision_cube.toml"), false),
    ];
    for (name, desc, guided) in scenes {
        let (_, scene) = small(desc, 16, 1, 5);
        assert_eq!(PhotonDriver::of(&scene), PhotonDriver::Packets, "{name}");
        let params = pass_params(&scene, &settings(20_003, 1, 1), 1);
        let cdf = if guided { skewed.clone() } else { Vec::new() };
        let one = trace_photons(&scene, &params, &cdf, &pool, PhotonDriver::OneByOne);
        let packets = trace_photons(&scene, &params, &cdf, &pool, PhotonDriver::Packets);
        assert!(one.1.len() > 500, "{name}: {} global photons", one.1.len());
        assert_eq!(one.2, packets.2, "{name}: rays");
        for (map, a, b) in [("caustic", &one.0, &packets.0), ("global", &one.1, &packets.1)] {
            assert_eq!(a.len(), b.len(), "{name}: {map} photons");
            assert!(bytemuck::cast_slice::<Photon, u8>(a) == bytemuck::cast_slice::<Photon, u8>(b), "{name}: the {map} photons differ");
        }
    }
    let (_, fog) = small(load("scenes/cornell_fog.toml"), 16, 1, 5);
    assert_eq!(PhotonDriver::of(&fog), PhotonDriver::OneByOne);
}

#[test]
fn cpu_grid_lookups_equal_brute_force() {
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 3);
    let m = cpu_maps(&scene, &settings(20_000, 1, 1), 0);
    assert!(m.caustic.items.len() > 500 && m.global.items.len() > 2000 && m.records.items.len() > 300);
    check_maps("cpu", &m);
}

/// Every record holds the box estimate of both maps at its photon, each
/// map at its own radius, as a brute-force sum over all photons gives it
/// (to rounding: the sums run in another order). Caught a record whose
/// caustic part was looked up at the global radius, wider than the caustic
/// grid's cells, and missed photons.
#[test]
fn records_hold_both_maps_estimates_as_brute_force() {
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 3);
    let m = cpu_maps(&scene, &settings(20_000, 1, 1), 0);
    let brute = |g: &PhotonGrid, x: Vec3, n: Vec3, r: f32| -> Vec3 {
        let sum: Vec3 = g.items.iter().filter(|p| (Vec3::from(p.pos) - x).length_squared() < r * r && n.dot(Vec3::from(p.normal)) >= liar_gpu::integrator::photon::NORMAL_COS).map(|p| Vec3::from(p.power)).sum();
        sum / (std::f32::consts::PI * r * r)
    };
    let mut with_caustics = 0;
    for rec in &m.records.items {
        let (x, n) = (Vec3::from(rec.pos), Vec3::from(rec.normal));
        let (g, c) = (brute(&m.global, x, n, m.radius), brute(&m.caustic, x, n, m.caustic_radius));
        let e = Vec3::from(rec.power);
        assert!((e - (g + c)).abs().max_element() <= 1e-4 * (g + c).max_element() + 1e-12, "record at {x}: {e} against brute force {}", g + c);
        with_caustics += (c.max_element() > 0.0) as u32;
    }
    assert!(with_caustics > 20, "only {with_caustics} records see caustic photons");
}

#[test]
fn cpu_photon_images_are_bitwise_deterministic_for_any_thread_count() {
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 4);
    let s = settings(10_000, 2, 2);
    let a = render_photon_cpu(&scene, &s, Some(1), &|_| {}).unwrap().0;
    let b = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    let c = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    assert_eq!(a, b);
    assert_eq!(b, c);
    assert!(a.all_finite_non_negative());
}

#[test]
fn a_scene_without_specular_surfaces_stores_no_caustics_and_compiles_no_caustic_code() {
    let (_, scene) = small(load("scenes/cornell_box.toml"), 16, 1, 5);
    let m = cpu_maps(&scene, &settings(20_000, 1, 1), 0);
    assert!(m.caustic.items.is_empty() && !m.global.items.is_empty());
    let f = Features::of_scene(&scene);
    assert!(!f.0.contains("HAS_CAUSTICS"));
    for k in ["integrator/photon/gather.wgsl", "integrator/photon/records.wgsl", "integrator/photon/emit.wgsl"] {
        let wgsl = compose(k, &f).unwrap();
        assert!(!wgsl.contains("irradiance_cone") && !wgsl.contains("all_specular && bounce"), "{k} has caustic code");
    }
    let glass = liar_gpu::scene_data::build_scene(&load("scenes/cornell_glass.toml"));
    assert!(compose("integrator/photon/gather.wgsl", &Features::of_scene(&glass)).unwrap().contains("fn irradiance_cone"));
}

/// Bias bound. A density estimate of radius r is exact where the irradiance
/// is linear across the disk; its bias is O(r²) inside a surface and O(r)
/// along its edges, where part of the disk has no photons (the Cornell
/// box's walls are L = 2 wide, so about 4r/L of a wall is within r of an
/// edge). With the default radius (r ≈ 0.031 here: 4r/L ≈ 6 %) and indirect
/// light about half of the image, the estimate may lose up to about 1.5 % of
/// the whole image's mean; we allow 2 %. The whole-image and tile tests of
/// TESTING.md must pass too: at 32 × 32 their noise is far above that bias.
#[test]
fn photon_mapping_agrees_with_path_tracing_on_the_cornell_box() {
    let (_, scene) = small(load("scenes/cornell_box.toml"), 32, 1, 6);
    let pm = render_photon_cpu(&scene, &PhotonSettings { gather_rays: 32, ..Default::default() }, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("photon {a:.5} vs path {b:.5}: relative difference {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.02, "photon mapping differs from path tracing by {:.2} % of the mean", 100.0 * rel);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
    if !c.pass() {
        dump("photon_box_pm", &pm);
        dump("photon_box_pt", &pt);
    }
    assert!(c.pass(), "photon vs path: {c}");
}

/// Progressive photon mapping (Knaus & Zwicker 2011): with r²ₖ ∝ k^(α−1)
/// the variance of the average of N passes falls as N^(−α) and the squared
/// bias as N^(−(1−α)) (edges, bias ∝ r) to N^(−2(1−α)) (interiors, ∝ r²).
/// So the log–log slope of relMSE against passes lies in [−1, −(1−α)] =
/// [−1, −0.3] for α = 0.7. We fit it over 1 … 16 passes on both Cornell
/// scenes against the independent Mitsuba references (64 × 64, 16384 spp),
/// allowing 0.2 on each side for the fit's own noise. Each point is the mean
/// relMSE of three seeds: one render's relMSE is itself heavy-tailed (a
/// single-pass caustic estimate from few photons can spike).
#[test]
fn progressive_error_falls_at_the_predicted_rate() {
    for name in ["cornell_box", "cornell_glass"] {
        let path = repo().join(format!("tests/references/{name}_64.exr"));
        let (_, _, reference, _) = liar_gpu::image_io::read_exr(&path).unwrap();
        let mut points = Vec::new();
        for passes in [1u32, 2, 4, 8, 16] {
            let s = PhotonSettings { count: 20_000, passes, gather_rays: 2, ..Default::default() };
            let mut e = 0.0;
            for seed in [7, 8, 9] {
                let (_, scene) = small(load(&format!("scenes/{name}.toml")), 64, 1, seed);
                let f = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
                assert!(f.all_finite_non_negative());
                e += rel_mse(&f.mean(), &reference) / 3.0;
            }
            eprintln!("{name}, {passes} passes: relMSE {e:.4e}");
            points.push(((passes as f64).ln(), e.ln()));
        }
        let n = points.len() as f64;
        let (mx, my) = (points.iter().map(|p| p.0).sum::<f64>() / n, points.iter().map(|p| p.1).sum::<f64>() / n);
        let slope = points.iter().map(|p| (p.0 - mx) * (p.1 - my)).sum::<f64>() / points.iter().map(|p| (p.0 - mx).powi(2)).sum::<f64>();
        eprintln!("{name}: log-log slope {slope:.3}");
        assert!((-1.2..=-0.1).contains(&slope), "{name}: relMSE falls with slope {slope:.3}, outside [-1.2, -0.1]");
        assert!(points[4].1 < points[0].1 + 0.5f64.ln(), "{name}: 16 passes should at least halve the error of 1");
    }
}

// ---- GPU ----

#[test]
fn gpu_grids_with_crowded_buckets_are_sorted_and_repeat() {
    // A radius as large as the scene puts every photon in a few cells, so
    // buckets exceed the ranking kernel's limit and take the sorting path.
    let Some(ctx) = gpu() else { return };
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 3);
    let s = PhotonSettings { radius: Some(2.0), ..settings(20_000, 1, 1) };
    let build = || {
        let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
        let mut params = pass_params(&scene, &s, 0);
        m.build_maps(&mut params, &mut PassStats::default()).unwrap();
        m.read_maps(&params).unwrap()
    };
    let (a, b) = (build(), build());
    assert_eq!((&a.global, &a.caustic), (&b.global, &b.caustic), "two GPU builds with the same seed differ");
    let largest = (0..a.global.info.buckets()).map(|k| a.global.start[k + 1] - a.global.start[k]).max().unwrap();
    assert!(largest > 512, "no crowded bucket ({largest})");
    check_structure("gpu crowded global", &a.global);
    check_structure("gpu crowded caustic", &a.caustic);
    let cpu = cpu_maps(&scene, &s, 0);
    assert_eq!(cpu.global.start, a.global.start, "bucket ranges differ from the CPU's");
}

#[test]
fn gpu_grids_equal_brute_force_and_are_the_same_run_to_run() {
    let Some(ctx) = gpu() else { return };
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 3);
    let s = settings(20_000, 1, 1);
    let build = || {
        let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
        let mut params = pass_params(&scene, &s, 0);
        m.build_maps(&mut params, &mut PassStats::default()).unwrap();
        let maps = m.read_maps(&params).unwrap();
        (m, params, maps)
    };
    let (mut mapper, params, a) = build();
    let (_, _, b) = build();
    for (x, y) in [(&a.caustic, &b.caustic), (&a.global, &b.global), (&a.records, &b.records)] {
        assert_eq!(x, y, "two GPU builds with the same seed differ");
    }
    check_maps("gpu", &a);
    // The caustic photons' neighbour counts (their own radii) as the CPU
    // counts them on the same grid.
    assert!(params.caustic_k > 0 && a.caustic.items.iter().any(|p| p.neighbours > params.caustic_k), "no caustic photon has more than k neighbours");
    let mut counted = a.caustic.clone();
    counted.items.iter_mut().for_each(|p| p.neighbours = 0);
    liar_gpu::integrator::photon::estimate::count_caustic_neighbours(&mut counted, a.caustic_radius, params.caustic_k);
    assert_eq!(counted.items, a.caustic.items, "the GPU's caustic neighbour counts differ from the CPU's");
    // The GPU's own lookup code against brute force on the GPU's grid.
    for (gi, g, r) in [(tags::GRID_CAUSTIC, &a.caustic, a.caustic_radius), (tags::GRID_GLOBAL, &a.global, a.radius)] {
        let qs: Vec<Photon> = queries(g, 2000)
            .iter()
            .map(|x| Photon { pos: (*x).into(), id: gi, power: [r, 0.0, 0.0], normal: [0.0, 1.0, 0.0], ..Default::default() })
            .collect();
        let out = mapper.lookup_test(&params, &qs).unwrap();
        for (q, o) in qs.iter().zip(&out) {
            let x = Vec3::from(q.pos);
            let near: Vec<&Photon> = g.items.iter().filter(|p| (Vec3::from(p.pos) - x).length_squared() < r * r).collect();
            let ids = near.iter().fold(0u32, |s, p| s.wrapping_add(p.id));
            assert_eq!((o[0] as usize, o[1].to_bits()), (near.len(), ids), "GPU lookup at {x} (grid {gi})");
            let e = liar_gpu::integrator::photon::estimate::irradiance_box(g, x, Vec3::Y, r).x;
            assert!((e - o[2]).abs() <= 1e-4 * e.abs().max(1e-6), "GPU box estimate {} vs CPU {e}", o[2]);
        }
    }
}

#[test]
fn cpu_and_gpu_store_the_same_photons() {
    let Some(ctx) = gpu() else { return };
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 16, 1, 8);
    let s = settings(20_000, 1, 1);
    let cpu = cpu_maps(&scene, &s, 0);
    let mut m = GpuPhotonMapper::new(ctx, &scene, &s).unwrap();
    let mut params = pass_params(&scene, &s, 0);
    m.build_maps(&mut params, &mut PassStats::default()).unwrap();
    let gpu = m.read_maps(&params).unwrap();
    for (name, c, g) in [("caustic", &cpu.caustic, &gpu.caustic), ("global", &cpu.global, &gpu.global)] {
        let frac = same_photons(&c.items, &g.items, false);
        eprintln!("{name}: CPU {} GPU {} photons, {:.3} % the same", c.items.len(), g.items.len(), 100.0 * frac);
        assert!(frac >= 0.99, "{name}: only {:.2} % of the CPU's photons are on the GPU", 100.0 * frac);
        let diff = (c.items.len() as f64 - g.items.len() as f64).abs();
        assert!(diff <= 0.01 * c.items.len() as f64, "{name}: {} vs {} photons", c.items.len(), g.items.len());
    }
}

#[test]
fn gpu_photon_images_match_the_cpu_and_repeat_bit_for_bit() {
    let Some(ctx) = gpu() else { return };
    let (_, scene) = small(load("scenes/cornell_glass.toml"), 24, 1, 9);
    let s = settings(20_000, 2, 8);
    let g1 = render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
    let g2 = render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
    assert_eq!(g1, g2, "same seed, same GPU: bitwise identical");
    assert!(g1.all_finite_non_negative());
    let c = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    let frac = agreeing_pixels(&c, &g1);
    eprintln!("{:.2} % of pixels agree to 1e-3", 100.0 * frac);
    assert!(frac >= 0.97, "only {:.2} % of pixels agree", 100.0 * frac);
    let cmp = compare(&Estimate::from_film(&c), &Estimate::from_film(&g1), 8);
    assert!(cmp.pass(), "CPU vs GPU photon mapping: {cmp}");
}

/// A sphere on a floor under the sky: photons from the sky's disk light the
/// floor, whose light reaches the sphere only through the photon maps.
const SKY_SCENE: &str = r#"
[camera]
position = [0, 1, 4]
look_at = [0, 0, 0]
resolution = [24, 24]
[materials.grey]
type = "diffuse"
albedo = [0.8, 0.8, 0.8]
[materials.floor]
type = "diffuse"
albedo = [0.5, 0.6, 0.7]
[[shapes]]
type = "sphere"
radius = 1
material = "grey"
[[shapes]]
type = "quad"
material = "floor"
vertices = [[-3, -1, 3], [3, -1, 3], [3, -1, -3], [-3, -1, -3]]
[sky]
radiance = [1, 1, 1]
"#;

#[test]
fn sky_photons_light_the_scene_as_path_tracing_does() {
    let desc = scene_from_str("sky.toml", SKY_SCENE);
    let (_, scene) = small(desc, 24, 1, 10);
    let pm = render_photon_cpu(&scene, &settings(50_000, 2, 32), Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    eprintln!("sky scene: photon {a:.5} vs path {b:.5}");
    assert!(((a - b) / b).abs() < 0.02, "photon {a} vs path {b}");
    assert!(compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8).whole_pass());
}

#[test]
fn gpu_sky_photons_and_the_debug_view_match_the_cpu() {
    let Some(ctx) = gpu() else { return };
    let desc = scene_from_str("sky.toml", SKY_SCENE);
    let (_, scene) = small(desc, 24, 1, 11);
    for final_gather in [true, false] {
        let s = PhotonSettings { final_gather, ..settings(20_000, 1, 4) };
        let g = render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
        let c = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
        assert!(g.all_finite_non_negative());
        let frac = agreeing_pixels(&c, &g);
        eprintln!("sky scene, final_gather {final_gather}: {:.2} % of pixels agree to 1e-3", 100.0 * frac);
        assert!(frac >= 0.97, "final_gather {final_gather}: only {:.2} % of pixels agree", 100.0 * frac);
    }
}

/// The thin pane is a delta material, so photons through it land in the
/// caustic map: photon mapping lights the floor in the pane's shadow as path
/// tracing does (within the same 2 % bound as the Cornell box), and the
/// tile and whole-image tests pass.
#[test]
fn photon_mapping_agrees_with_path_tracing_through_a_thin_pane() {
    let (_, scene) = small(load("scenes/cornell_pane.toml"), 32, 1, 8);
    let pm = render_photon_cpu(&scene, &PhotonSettings { gather_rays: 32, ..Default::default() }, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("pane: photon {a:.5} vs path {b:.5}: relative difference {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.02, "photon mapping differs from path tracing by {:.2} % of the mean", 100.0 * rel);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
    if !c.pass() {
        dump("photon_pane_pm", &pm);
        dump("photon_pane_pt", &pt);
    }
    assert!(c.whole_pass() && c.tiles_pass(), "photon vs path: {c}");
}

/// Glossy and layered materials in the photon integrator: at a vertex that
/// is not Lambertian, the estimates weight each photon by the BSDF at its
/// own arrival direction. On the conductor, plastic and Ashikhmin–Shirley
/// scenes photon mapping agrees with path tracing within the 2 % bound of
/// the Cornell box test, and the whole-image and tile tests pass.
#[test]
fn photon_mapping_agrees_with_path_tracing_on_glossy_materials() {
    for (k, name) in ["metal_spheres", "plastic_spheres", "anisotropic_spheres"].iter().enumerate() {
        let (_, scene) = small(load(&format!("scenes/{name}.toml")), 32, 1, 30 + k as u32);
        let pm = render_photon_cpu(&scene, &PhotonSettings { gather_rays: 32, ..Default::default() }, Some(2), &|_| {}).unwrap().0;
        let pt = path_reference(&scene, 512);
        let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
        let rel = (a - b) / b;
        eprintln!("{name}: photon {a:.5} vs path {b:.5}: relative difference {:.3} %", 100.0 * rel);
        assert!(rel.abs() < 0.02, "{name}: photon mapping differs from path tracing by {:.2} % of the mean", 100.0 * rel);
        let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
        if !c.pass() {
            dump(&format!("photon_{name}_pm"), &pm);
            dump(&format!("photon_{name}_pt"), &pt);
        }
        assert!(c.whole_pass() && c.tiles_pass(), "{name}: photon vs path: {c}");
    }
}

/// The GPU twin of the photon integrator on the new lights (spot, point,
/// two-sided, an environment map) and on glossy materials: same seed, the images
/// agree pixel for pixel to 1e-3 (≥ 97 %) and statistically.
#[test]
fn gpu_photon_mapping_of_new_lights_and_glossy_materials_matches_the_cpu() {
    let Some(ctx) = gpu() else { return };
    let mut lights = load("scenes/cornell_lights.toml");
    // Make one wall quad a two-sided emitter as well.
    lights.shapes[2].emission = Some([0.2, 0.2, 0.2]);
    lights.shapes[2].two_sided = true;
    let mut sun = load("scenes/sunrise_glass.toml");
    sun.shapes.remove(1);
    for (name, desc) in [("cornell_lights", lights), ("metal_spheres", load("scenes/metal_spheres.toml")), ("sunrise", sun)] {
        let (_, scene) = small(desc, 24, 1, 10);
        let s = settings(20_000, 2, 8);
        let g = render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
        let c = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
        let frac = agreeing_pixels(&c, &g);
        eprintln!("{name}: {:.2} % of pixels agree to 1e-3", 100.0 * frac);
        assert!(frac >= 0.97, "{name}: only {:.2} % of pixels agree", 100.0 * frac);
        let cmp = compare(&Estimate::from_film(&c), &Estimate::from_film(&g), 8);
        assert!(cmp.pass(), "{name}: CPU vs GPU photon mapping: {cmp}");
    }
}

/// Direct light at the first diffuse vertex is light sampling MIS-weighted
/// against the gather ray (the power heuristic, as the path tracer does).
/// Light sampling alone under a map with a low sun (sunrise_glass's, the
/// glass left out) put 10× the path tracer's per-sample variance on the
/// floor: the bright sky overhead, where the cosine is largest, is where the
/// map's pdf (the sun's) is smallest. Each camera sample's variance, both
/// integrators at 16 samples a pixel, relative to the pixel's squared mean.
#[test]
fn the_photon_mappers_direct_light_is_no_noisier_than_the_path_tracers() {
    let mut desc = load("scenes/sunrise_glass.toml");
    let glass = desc.materials.iter().position(|(name, _)| name == "glass").unwrap() as u32;
    desc.shapes.retain(|s| s.material != glass);
    let (_, scene) = small(desc, 32, 16, 3);
    let pm = render_photon_cpu(&scene, &settings(20_000, 1, 16), Some(2), &|_| {}).unwrap().0;
    let pt = render_cpu(&scene, 16, 2);
    // Each image's variance of the mean against its own values.
    let rel_var = |f: &liar_gpu::film::Film| liar_gpu::converge::reference_floor(&Estimate::from_film(f), |_, _| true);
    let (a, b) = (rel_var(&pm), rel_var(&pt));
    eprintln!("relative variance at 16 samples: photon {a:.4e}, path {b:.4e}");
    assert!(a < 1.5 * b, "photon mapper {a:e} against path tracer {b:e}");
}
