//! Independent references: 64 × 64 renders by Mitsuba 3 (16384 spp, built
//! from our TOML by scripts/mitsuba_reference.py, not by our code) under
//! tests/references/. CPU and GPU path tracing must agree with them by the
//! tile and whole-image tests of docs/testing.md, so that a mistake shared by
//! both twins (camera, transforms, BSDFs) is caught. A 1 % wider field of
//! view must fail the same test.

use liar_gpu::film::Film;
use liar_gpu::gpu::render_gpu;
use liar_gpu::image_io::{read_exr, read_exr_spp};
use liar_gpu::stats::{compare, Comparison, Estimate};

use crate::common::*;
use crate::gpu::gpu;

/// Scenes, samples per pixel (CPU, GPU) and the tile side of the tile test. The glass
/// scene's caustics are heavy-tailed for a path tracer (light reaches the
/// floor under the sphere only when a BSDF sample happens to refract into
/// the light): at a few hundred spp a pixel or small tile that drew none of
/// its rare bright paths has a confidently small sample variance, so there
/// the per-pixel test is not meaningful (≈2 % of pixels fail at 512 spp
/// while the 16384-spp renders agree at 100 %) and tiles are 16 × 16; the
/// whole-image test applies to every scene.
const SCENES: &[(&str, u32, u32, u32, bool)] = &[
    ("cornell_box", 128, 128, 8, true),
    ("furnace", 64, 64, 8, true),
    ("cornell_glass", 512, 512, 16, false),
    // The material and environment-map scenes: fewer samples on the GPU
    // (lavapipe is the slow backend here; the twins agree besides).
    ("metal_spheres", 256, 128, 8, true),
    ("plastic_smooth", 256, 128, 8, true),
    ("sunrise_clay", 256, 128, 8, true),
];

/// The scene a reference was rendered from: its own file, except
/// `plastic_smooth`, which is scenes/plastic_spheres.toml with both coats
/// smooth (Mitsuba's `roughplastic` tabulates its coat differently from
/// ours; docs/scene-format.md gives the measured difference), and
/// `sunrise_clay`, scenes/sunrise_glass.toml without its glass sphere (the
/// sun's caustic under it is far too heavy-tailed for path tracers at a few
/// hundred spp; the environment map itself is what this compares).
fn scene_for(name: &str) -> liar_gpu::scene::SceneDesc {
    if name == "sunrise_clay" {
        let mut d = load("scenes/sunrise_glass.toml");
        d.shapes.remove(1);
        return d;
    }
    if name == "plastic_smooth" {
        let mut d = load("scenes/plastic_spheres.toml");
        for (_, m) in d.materials.iter_mut() {
            if let liar_gpu::scene::MaterialDesc::Plastic { alpha, .. } = m {
                *alpha = 0.0;
            }
        }
        return d;
    }
    load(&format!("scenes/{name}.toml"))
}

fn reference(name: &str) -> Estimate {
    let path = repo().join(format!("tests/references/{name}_64.exr"));
    let (w, h, mean, var) = read_exr(&path).unwrap();
    Estimate { width: w, height: h, spp: read_exr_spp(&path).unwrap(), mean, var_of_mean: var.expect("reference without variance") }
}

fn against(name: &str, film: &Film, tag: &str, tile: u32) -> Comparison {
    let c = compare(&Estimate::from_film(film), &reference(name), tile);
    eprintln!("{name} ({tag}) vs Mitsuba: {c}");
    c
}

fn check(name: &str, film: &Film, tag: &str, tile: u32, pixels: bool) {
    let c = against(name, film, tag, tile);
    let ok = c.tiles_pass() && c.whole_pass() && (!pixels || c.pixels_pass());
    if !ok {
        dump(&format!("reference_{name}_{tag}"), film);
    }
    assert!(ok, "{name}: {tag} disagrees with Mitsuba: {c}");
}

#[test]
fn cpu_path_tracing_matches_mitsuba() {
    for &(name, spp, _, tile, pixels) in SCENES {
        let (_, data) = small(scene_for(name), 64, spp, 41);
        check(name, &render_cpu(&data, spp, 2), "cpu", tile, pixels);
    }
}

#[test]
fn gpu_path_tracing_matches_mitsuba() {
    let Some(ctx) = gpu() else { return };
    for &(name, _, spp, tile, pixels) in SCENES {
        let (_, data) = small(scene_for(name), 64, spp, 42);
        let (film, _) = render_gpu(ctx, &data, 0, spp, &|_| {}).unwrap();
        check(name, &film, "gpu", tile, pixels);
    }
}

#[test]
fn a_one_percent_wider_field_of_view_is_caught() {
    let mut desc = load("scenes/cornell_box.toml");
    desc.camera.fov_deg *= 1.01;
    let (_, data) = small(desc, 64, 128, 43);
    let film = render_cpu(&data, 128, 2);
    assert!(!against("cornell_box", &film, "wide", 8).pass(), "the reference test cannot see a 1 % wider field of view");
}
