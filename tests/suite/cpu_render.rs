//! CPU reference: analytic expectations and determinism.

use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

#[test]
fn furnace_sphere_reads_albedo_and_background_reads_sky() {
    let (desc, data) = small(load("scenes/furnace.toml"), 48, 64, 1);
    let film = render_cpu(&data, desc.render.spp, 2);
    assert!(film.all_finite_non_negative());
    // Expected: 0.8 where the pixel is fully on the sphere, 1 where fully off.
    // Edge pixels mix both, so they are left out using the analytic silhouette.
    let est = Estimate::from_film(&film);
    let mut expected = Estimate::constant(48, 48, [0.0; 3]);
    let mut mask = vec![false; 48 * 48];
    let f = &data.frame;
    for y in 0..48u32 {
        for x in 0..48u32 {
            // Corners of the pixel grown by half a pixel on each side, so that
            // no pixel the silhouette crosses counts as inside or outside.
            let corners = [(-0.5, -0.5), (1.5, -0.5), (-0.5, 1.5), (1.5, 1.5)]
                .map(|(dx, dy)| liar_gpu::camera::camera_ray(f, x as f32 + dx, y as f32 + dy));
            let hits = corners.map(|r| {
                let o = r.origin;
                let b = o.dot(r.dir);
                b * b - (o.dot(o) - 1.0) > 0.0
            });
            let i = (y * 48 + x) as usize;
            if hits.iter().all(|&h| h) {
                expected.mean[i] = [0.8; 3];
                mask[i] = true;
            } else if hits.iter().all(|&h| !h) {
                expected.mean[i] = [1.0; 3];
                mask[i] = true;
            }
        }
    }
    let mut masked = est.clone();
    for i in 0..mask.len() {
        if !mask[i] {
            masked.var_of_mean[i] = [0.0; 3];
            expected.mean[i] = est.mean[i];
        }
    }
    // Background pixels see the sky directly: exactly 1, zero variance.
    let c = compare(&masked, &expected, 8);
    if !c.pass() {
        dump("furnace_cpu", &film);
    }
    assert!(c.pass(), "{c}");
    let centre = est.mean[(24 * 48 + 24) as usize];
    assert!((centre[0] - 0.8).abs() < 0.1, "centre {centre:?}");
}

/// In a closed diffuse enclosure of albedo a that emits Le everywhere
/// (towards the inside), radiance is Le / (1 - a) at every point and in every
/// direction. Here: a = 0.8, Le = 0.2, so every pixel's expectation is 1
/// (pbrt's analytic sphere test, with an emitting wall instead of a point
/// light). The max_depth truncation error is 0.8^200 ≈ 4e-20.
/// (With a = 0.5 Russian roulette leaves survivors at 32× weight and the
/// estimator is so skewed that per-pixel sample variances are unreliable
/// even at 4096 spp; a = 0.8 keeps it testable at 1024 spp.)
fn enclosure(shape: &str) -> String {
    format!(
        r#"
        [camera]
        position = [0.1, -0.2, 0.3]
        look_at = [1, 0.5, -0.3]
        fov = 90
        resolution = [32, 32]
        [render]
        max_depth = 200
        [materials.half]
        type = "diffuse"
        albedo = [0.8, 0.8, 0.8]
        [[shapes]]
        {shape}
        material = "half"
        emission = [0.2, 0.2, 0.2]
        flip_normals = true
        "#
    )
}

#[test]
fn inside_an_emitting_sphere_every_pixel_is_one() {
    check_enclosure("sphere", &enclosure("type = \"sphere\"\nradius = 2"));
}

#[test]
fn inside_an_emitting_cube_every_pixel_is_one() {
    check_enclosure("cube", &enclosure("type = \"cube\"\ntransform = { scale = [2, 1.5, 1.8] }"));
}

fn check_enclosure(name: &str, toml: &str) {
    let desc = scene_from_str(name, toml);
    let (desc, data) = small(desc, 16, 1024, 3);
    let film = render_cpu(&data, desc.render.spp, 2);
    assert!(film.all_finite_non_negative());
    let est = Estimate::from_film(&film);
    let c = compare(&est, &Estimate::constant(16, 16, [1.0; 3]), 4);
    if !c.pass() {
        dump(&format!("enclosure_{name}_cpu"), &film);
    }
    assert!(c.pass(), "{c}");
    // The test has power: a 3% error in the expectation is caught.
    let wrong = compare(&est, &Estimate::constant(16, 16, [1.03; 3]), 4);
    assert!(!wrong.pass(), "a 3% bias went unnoticed: {wrong}");
}

#[test]
fn same_seed_gives_bitwise_identical_images_for_any_thread_count() {
    let (desc, data) = small(load("scenes/cornell_box.toml"), 32, 4, 9);
    let a = render_cpu(&data, desc.render.spp, 1);
    let b = render_cpu(&data, desc.render.spp, 2);
    let c = render_cpu(&data, desc.render.spp, 2);
    assert_eq!(a, b, "1 vs 2 threads");
    assert_eq!(b, c, "two runs");
    let (_, other) = small(load("scenes/cornell_box.toml"), 32, 4, 10);
    assert_ne!(a, render_cpu(&other, 4, 2), "another seed must give another image");
}

#[test]
fn cornell_box_independent_seeds_agree() {
    let (_, a) = small(load("scenes/cornell_box.toml"), 32, 32, 1);
    let (_, b) = small(load("scenes/cornell_box.toml"), 32, 32, 2);
    let fa = render_cpu(&a, 32, 2);
    let fb = render_cpu(&b, 32, 2);
    assert!(fa.all_finite_non_negative() && fb.all_finite_non_negative());
    let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&fb), 8);
    assert!(c.pass(), "{c}");
}

/// The packet driver (paths advanced stage by stage, `cpu/packet.rs`, and
/// its SIMD stages for diffuse triangle scenes, `cpu/packet_diffuse.rs`)
/// gives the same bits as tracing each path on its own with `trace_path`,
/// the kernel's twin: on the Cornell box (SIMD stages) and on the glass
/// box (scalar stages: dielectric and a sphere). (Without AVX2, the same
/// stages: `cli_render::avx2_off_gives_the_same_image`.)
#[test]
fn the_packet_driver_gives_the_bits_of_one_path_at_a_time() {
    use liar_gpu::cpu::{render_tile_sums, render_tiles, thread_pool, Tile};
    use liar_gpu::film::Accum;
    use liar_gpu::integrator::path::trace_path;
    let check = |name: &str, simd: bool| {
        let mut desc = load(name);
        desc.camera.width = 40;
        desc.camera.height = 24;
        let scene = liar_gpu::scene_data::build_scene(&desc);
        assert_eq!(liar_gpu::cpu::packet_applies(&scene), simd, "{name}");
        let pool = thread_pool(Some(2)).unwrap();
        let (w, h) = (scene.frame.width, scene.frame.height);
        let mut one = Accum::new(w, h, 0, 20);
        render_tiles(&scene, &mut one, 0, 20, &pool, &|_| {}, &|x, y, s| trace_path(&scene, x, y, s));
        let mut packets = Accum::new(w, h, 0, 20);
        render_tile_sums(&scene, &mut packets, 0, 20, &pool, &|_| {}, &|t: Tile, s0, n| liar_gpu::cpu::path_tile(&scene, simd, t, s0, n));
        assert_eq!(one.to_film().mean(), packets.to_film().mean(), "{name}");
        let default = liar_gpu::cpu::render_cpu(&scene, 0, 20, Some(2), &|_| {}).unwrap().0;
        assert_eq!(default.mean(), one.to_film().mean(), "{name}: render_cpu is the packet driver");
    };
    check("scenes/cornell_box.toml", true);
    check("scenes/cornell_glass.toml", false);
}
