//! Every user error is a `file:line:col` message, never a panic. The messages
//! are snapshot-tested against `tests/snapshots/scene_errors/*.txt`; set
//! `LIAR_TEST_UPDATE=scene_errors` to rewrite them on purpose.

use std::path::Path;
use std::process::Command;

use liar_gpu::scene::parse_scene;

use crate::common::repo;

const GOOD: &str = r#"[camera]
position = [0, 0, 3]
look_at = [0, 0, 0]
resolution = [16, 16]

[render]
spp = 4

[materials.white]
type = "diffuse"
albedo = [0.8, 0.8, 0.8]

[[shapes]]
type = "sphere"
radius = 1
material = "white"
"#;

/// (name, replace this, with this) applied to GOOD.
const CASES: &[(&str, &str, &str)] = &[
    ("syntax", "spp = 4", "spp = = 4"),
    ("unknown_render_key", "spp = 4", "sppp = 4"),
    ("unknown_top_table", "[render]", "[rendr]"),
    ("wrong_type", "spp = 4", "spp = \"four\""),
    ("spp_zero", "spp = 4", "spp = 0"),
    ("negative_seed", "spp = 4", "seed = -1"),
    ("non_finite", "radius = 1", "radius = inf"),
    ("nan_albedo", "albedo = [0.8, 0.8, 0.8]", "albedo = [0.8, nan, 0.8]"),
    ("albedo_out_of_range", "albedo = [0.8, 0.8, 0.8]", "albedo = [0.8, 1.5, 0.8]"),
    ("vector_length", "look_at = [0, 0, 0]", "look_at = [0, 0]"),
    ("resolution_cap", "resolution = [16, 16]", "resolution = [100000, 16]"),
    ("missing_material", "material = \"white\"", "material = \"whte\""),
    ("unknown_shape_type", "type = \"sphere\"", "type = \"torus\""),
    ("unknown_material_type", "type = \"diffuse\"", "type = \"velvet\""),
    ("key_for_other_material", "type = \"diffuse\"", "type = \"dielectric\""),
    ("ior_out_of_range", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"dielectric\"\nior = 0"),
    ("sky_map_missing", "[render]", "[sky]\nmap = \"no_such_map.hdr\"\n[render]"),
    ("sky_map_and_radiance", "[render]", "[sky]\nradiance = [1, 1, 1]\nmap = \"x.hdr\"\n[render]"),
    ("sky_mapping_unknown", "[render]", "[sky]\nmap = \"../scenes/maps/spruit_sunrise_1k.hdr\"\nmapping = \"cube\"\n[render]"),
    ("sky_scale_without_map", "[render]", "[sky]\nradiance = [1, 1, 1]\nscale = 2\n[render]"),
    ("unknown_light_type", "[render]", "[[lights]]\ntype = \"laser\"\n[render]"),
    ("light_key_for_other_type", "[render]", "[[lights]]\ntype = \"point\"\nposition = [0, 1, 0]\nintensity = [1, 1, 1]\nangle = 20\n[render]"),
    ("spot_without_direction", "[render]", "[[lights]]\ntype = \"spot\"\nposition = [0, 1, 0]\nintensity = [1, 1, 1]\n[render]"),
    ("spot_angle_range", "[render]", "[[lights]]\ntype = \"spot\"\nposition = [0, 1, 0]\ndirection = [0, -1, 0]\nintensity = [1, 1, 1]\nangle = 120\n[render]"),
    ("directional_zero_direction", "[render]", "[[lights]]\ntype = \"directional\"\ndirection = [0, 0, 0]\nirradiance = [1, 1, 1]\n[render]"),
    ("two_sided_without_emission", "radius = 1", "radius = 1\ntwo_sided = true"),
    ("unknown_conductor_preset", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"conductor\"\npreset = \"gold2\""),
    ("conductor_without_index", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"conductor\"\nroughness = 0.2"),
    ("conductor_preset_and_eta", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"conductor\"\npreset = \"gold\"\neta = [1, 1, 1]"),
    ("roughness_out_of_range", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"conductor\"\npreset = \"copper\"\nroughness = [0.1, -0.2]"),
    ("roughness_three_values", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"conductor\"\npreset = \"copper\"\nroughness = [0.1, 0.2, 0.3]"),
    ("misspelled_plastic_key", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"plastic\"\nalbdo = [0.8, 0.8, 0.8]"),
    ("plastic_ior_below_one", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"plastic\"\nior = 0.8"),
    ("pane_transmittance_range", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"thin_dielectric\"\ntransmittance = [1.2, 1, 1]"),
    ("zero_tangent", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"ashikhmin_shirley\"\ntangent = [0, 0, 0]"),
    ("negative_exponent", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"ashikhmin_shirley\"\nnu = -3"),
    ("unknown_integrator", "spp = 4", "integrator = \"direct\""),
    ("photons_count_zero", "[render]", "[photons]\ncount = 0\n[render]"),
    ("photons_bad_radius", "[render]", "[photons]\nradius = \"big\"\n[render]"),
    ("photons_unknown_key", "[render]", "[photons]\nmax_photons = 50\n[render]"),
    ("photons_alpha_range", "[render]", "[photons]\nalpha = 1.5\n[render]"),
    ("unknown_backend", "spp = 4", "backend = \"cuda\""),
    ("missing_mesh_file", "type = \"sphere\"\nradius = 1", "type = \"mesh\"\nfile = \"nowhere/bunny.ply\""),
    ("key_for_other_shape", "radius = 1", "radius = 1\nvertices = [[0, 0, 0]]"),
    ("bad_output_ext", "spp = 4", "output = \"image.jpg\""),
    ("camera_up_parallel", "look_at = [0, 0, 0]", "look_at = [0, 0, 0]\nup = [0, 0, 1]"),
    ("missing_key", "resolution = [16, 16]\n", ""),
    ("mesh_index_out_of_range", "type = \"sphere\"\nradius = 1", "type = \"mesh\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nindices = [[0, 1, 3]]"),
    ("empty_inline_mesh", "type = \"sphere\"\nradius = 1", "type = \"mesh\"\nvertices = []\nindices = []"),
    ("sphere_shear", "radius = 1", "radius = 1\ntransform = { scale = [1, 2, 1] }"),
    ("unknown_transform_key", "radius = 1", "radius = 1\ntransform = { translat = [1, 2, 1] }"),
    ("medium_not_defined", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"dielectric\"\nmedium = \"ink\""),
    ("medium_on_diffuse", "albedo = [0.8, 0.8, 0.8]", "albedo = [0.8, 0.8, 0.8]\nmedium = \"ink\""),
    ("medium_negative_absorption", "[render]", "[media.ink]\nabsorption = [1, -1, 1]\n[render]"),
    ("medium_phase_g_range", "[render]", "[media.fog]\nphase_g = 1\n[render]"),
    ("medium_unknown_key", "[render]", "[media.fog]\ndensity = 2\n[render]"),
    ("render_medium_not_defined", "spp = 4", "spp = 4\nmedium = \"air\""),
    ("unknown_tonemap", "spp = 4", "spp = 4\ntonemap = \"filmic\""),
    ("texture_unknown_type", "albedo = [0.8, 0.8, 0.8]", "albedo = { type = \"noise\" }"),
    ("texture_key_for_other_kind", "albedo = [0.8, 0.8, 0.8]", "albedo = { type = \"checker\", file = \"x.png\" }"),
    ("texture_missing_file", "albedo = [0.8, 0.8, 0.8]", "albedo = { type = \"image\", file = \"nowhere.png\" }"),
    ("texture_bad_wrap", "albedo = [0.8, 0.8, 0.8]", "albedo = { type = \"image\", file = \"x.png\", wrap = \"mirror\" }"),
    ("texture_zero_scale", "albedo = [0.8, 0.8, 0.8]", "albedo = { type = \"checker_volume\", scale = 0 }"),
    ("texture_on_transmittance", "type = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]", "type = \"thin_dielectric\"\ntransmittance = { type = \"checker\" }"),
    ("portal_without_sky", "[render]", "[[portals]]\nvertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]\n[render]"),
    ("portal_not_rectangle", "[render]", "[sky]\nradiance = [1, 1, 1]\n[[portals]]\nvertices = [[0, 0, 0], [1, 0, 0], [2, 1, 0], [0, 1, 0]]\n[render]"),
    ("portal_unknown_key", "[render]", "[sky]\nradiance = [1, 1, 1]\n[[portals]]\ncorners = [[0, 0, 0]]\n[render]"),
];

fn message(name: &str, source: &str) -> String {
    let path = Path::new("scenes").join(format!("{name}.toml"));
    match parse_scene(&path, source) {
        Ok(_) => panic!("{name}: expected an error"),
        Err(e) => e.to_string(),
    }
}

#[test]
fn good_scene_parses() {
    parse_scene(Path::new("good.toml"), GOOD).unwrap();
}

#[test]
fn error_messages_match_snapshots() {
    let dir = repo().join("tests/snapshots/scene_errors");
    let update = std::env::var("LIAR_TEST_UPDATE").is_ok_and(|v| v == "scene_errors");
    let mut failures = Vec::new();
    for (name, from, to) in CASES {
        assert!(GOOD.contains(from), "{name}: case does not apply");
        let msg = message(name, &GOOD.replacen(from, to, 1));
        let file = dir.join(format!("{name}.txt"));
        if update {
            std::fs::create_dir_all(&dir).unwrap();
            std::fs::write(&file, format!("{msg}\n")).unwrap();
            continue;
        }
        let want = std::fs::read_to_string(&file).unwrap_or_else(|_| format!("<missing {}>", file.display()));
        if want.trim_end() != msg {
            failures.push(format!("--- {name}: expected\n{want}\n--- got\n{msg}\n"));
        }
        // Whatever the wording, every message is located.
        assert!(msg.contains(&format!("scenes/{name}.toml:")), "{name}: no location in\n{msg}");
    }
    assert!(failures.is_empty(), "{}\n(LIAR_TEST_UPDATE=scene_errors rewrites the snapshots)", failures.join("\n"));
}

#[test]
fn arbitrary_input_never_panics() {
    // Every prefix of a valid scene, and byte-mangled variants of it.
    for end in 0..GOOD.len() {
        let _ = parse_scene(Path::new("prefix.toml"), &GOOD[..end]);
    }
    let mut x = 12345u32;
    for i in 0..2000 {
        let mut bytes = GOOD.as_bytes().to_vec();
        for _ in 0..1 + i % 5 {
            x = liar_gpu::rng::pcg_hash(x);
            let at = x as usize % bytes.len();
            bytes[at] = b"[]{}=\"0.-,\n#xe9"[(x >> 20) as usize % 15];
        }
        if let Ok(s) = String::from_utf8(bytes) {
            let _ = parse_scene(Path::new("mangled.toml"), &s);
        }
    }
}

#[test]
fn cli_exits_2_with_location_for_a_broken_scene() {
    let dir = crate::common::output_dir();
    let path = dir.join("broken.toml");
    std::fs::write(&path, GOOD.replace("spp = 4", "sppp = 4")).unwrap();
    let out = Command::new(env!("CARGO_BIN_EXE_liar-gpu")).args(["render"]).arg(&path).output().unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert_eq!(out.status.code(), Some(2), "{err}");
    assert!(err.contains("broken.toml:7:1"), "{err}");
    assert!(err.contains("unknown key `sppp`"), "{err}");
    assert!(!err.contains("panicked"));
    let out = Command::new(env!("CARGO_BIN_EXE_liar-gpu")).args(["render", "no/such/scene.toml"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
    let out = Command::new(env!("CARGO_BIN_EXE_liar-gpu")).arg("render").arg(&path).args(["--spp", "0"]).output().unwrap();
    assert_eq!(out.status.code(), Some(2));
}

#[test]
fn cli_renders_a_tiny_scene_to_exr_and_png() {
    let dir = crate::common::output_dir();
    let scene = dir.join("tiny.toml");
    // Lit: a scene with no emitter and no sky is refused (it renders black).
    std::fs::write(&scene, format!("{GOOD}\n[sky]\nradiance = [1, 1, 1]\n")).unwrap();
    let exr = dir.join("tiny.exr");
    let png = dir.join("tiny.png");
    let out = Command::new(env!("CARGO_BIN_EXE_liar-gpu"))
        .arg("render")
        .arg(&scene)
        .arg("-o")
        .arg(&exr)
        .arg("-o")
        .arg(&png)
        .args(["--spp", "2", "--backend", "cpu", "--threads", "1"])
        .output()
        .unwrap();
    let err = String::from_utf8_lossy(&out.stderr);
    assert!(out.status.success(), "{err}");
    assert!(err.contains("16x16, 2 spp") && err.contains("samples/s") && err.contains("rays/s"), "{err}");
    assert!(exr.exists() && png.exists());
}

#[test]
fn every_scene_key_is_documented() {
    use liar_gpu::scene::keys;
    let doc = std::fs::read_to_string(repo().join("docs/scene-format.md")).unwrap();
    for k in keys::TOP {
        assert!(doc.contains(&format!("[{k}")), "docs/scene-format.md has no section for [{k}]");
    }
    for k in keys::ROTATE {
        assert!(doc.contains(&format!("{k} =")), "docs/scene-format.md does not document rotate's `{k}`");
    }
    for list in [keys::CAMERA, keys::RENDER, keys::MEDIUM, keys::TEXTURE, keys::MATERIAL, keys::SHAPE, keys::LIGHT, keys::SKY, keys::TRANSFORM, keys::PHOTONS] {
        for k in list {
            assert!(doc.contains(&format!("`{k}`")), "docs/scene-format.md does not document `{k}`");
        }
    }
}
