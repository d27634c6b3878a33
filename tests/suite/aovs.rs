//! AOV layers (`integrator::aov`): exact values where the answer is known,
//! CPU = GPU, and the files the CLI writes.

use liar_gpu::integrator::aov::{aov_sums_cpu, AovSums, Aovs};

use crate::common::*;
use crate::gpu::gpu;

/// A camera looking at a mirror at 45° that shows a diffuse wall.
const MIRROR_WALL: &str = r#"
[camera]
position = [0, 0, 3]
look_at = [0, 0, 0]
fov = 20
resolution = [16, 16]
[sky]
radiance = [1, 1, 1]
[materials.mirror]
type = "mirror"
reflectance = [0.5, 0.5, 0.5]
[materials.wall]
type = "diffuse"
albedo = [0.8, 0.6, 0.4]
[[shapes]] # the plane x + z = 0, facing the camera
type = "quad"
material = "mirror"
vertices = [[-1, -1, 1], [1, -1, -1], [1, 1, -1], [-1, 1, 1]]
[[shapes]] # x = 2, facing -x
type = "quad"
material = "wall"
vertices = [[2, -3, -3], [2, -3, 3], [2, 3, 3], [2, 3, -3]]
"#;

#[test]
fn albedo_and_normal_are_seen_through_a_mirror_depth_and_position_are_the_mirrors() {
    let scene = liar_gpu::scene_data::build_scene(&scene_from_str("mirror_wall.toml", MIRROR_WALL));
    let a = Aovs::from_sums(&aov_sums_cpu(&scene, 4), 4);
    for i in 0..a.albedo.len() {
        assert_eq!(a.albedo[i], [0.4f32, 0.3, 0.2], "pixel {i}: albedo = mirror reflectance × wall albedo");
        assert!((a.normal[i][0] + 1.0).abs() < 1e-6 && a.normal[i][1].abs() < 1e-6 && a.normal[i][2].abs() < 1e-6, "pixel {i}: normal {:?} is not the wall's", a.normal[i]);
        let p = a.position[i];
        assert!((p[0] + p[2]).abs() < 1e-5, "pixel {i}: position {p:?} is not on the mirror");
        assert!((a.depth[i] - (3.0 - p[2])).abs() < 1e-5, "pixel {i}: depth {} is not the distance along the view axis", a.depth[i]);
    }
    // Nothing hit: depth ∞, the rest 0.
    let mut empty = scene.clone();
    empty.frame.cam_forward = [0.0, 0.0, 1.0, 0.0];
    empty.frame.cam_pos = [0.0, 0.0, 4.0, empty.frame.cam_pos[3]];
    let e = Aovs::from_sums(&aov_sums_cpu(&empty, 4), 4);
    assert!(e.depth.iter().all(|d| *d == f32::INFINITY) && e.albedo.iter().chain(&e.normal).chain(&e.position).all(|v| *v == [0.0; 3]));
}

fn agreeing(cpu: &[AovSums], gpu: &[AovSums]) -> f64 {
    let flat = |s: &AovSums| [s.albedo[0], s.albedo[1], s.albedo[2], s.hits, s.normal[0], s.normal[1], s.normal[2], s.depth, s.position[0], s.position[1], s.position[2]];
    let close = cpu.iter().zip(gpu).filter(|(c, g)| flat(c).iter().zip(flat(g)).all(|(x, y)| (x - y).abs() <= 1e-4 * x.abs().max(1.0))).count();
    close as f64 / cpu.len() as f64
}

#[test]
fn gpu_aovs_agree_with_the_cpu_twin() {
    let Some(ctx) = gpu() else { return };
    // Glass, a mirror and textures; rough and smooth conductors.
    for name in ["scenes/cornell_glass_checker.toml", "scenes/metal_spheres.toml"] {
        let (_, scene) = small(load(name), 32, 16, 7);
        let cpu = aov_sums_cpu(&scene, 16);
        let gpu = liar_gpu::gpu::aov_pass::aov_sums_gpu(ctx, &scene, 16).unwrap();
        let share = agreeing(&cpu, &gpu);
        eprintln!("{name}: {:.4} of pixels agree", share);
        assert!(share >= 0.995, "{name}: only {share:.4} of AOV pixels agree between CPU and GPU");
        // Something other than the background was seen.
        assert!(cpu.iter().filter(|s| s.hits > 0.0 && s.albedo.iter().any(|&c| c > 0.0)).count() > cpu.len() / 2);
    }
}

#[test]
fn render_writes_the_layers_asked_for_into_the_exr_and_next_to_a_pfm() {
    let dir = output_dir();
    let text = std::fs::read_to_string(repo().join("scenes/cornell_glass.toml")).unwrap().replace("resolution = [256, 256]", "resolution = [20, 16]");
    let path = dir.join("aov_glass.toml");
    std::fs::write(&path, &text).unwrap();
    let (exr, pfm) = (dir.join("aov.exr"), dir.join("aov.pfm"));
    let (code, err) = cli(&["render", path.to_str().unwrap(), "--backend", "cpu", "--spp", "8", "--aov", "depth,albedo", "-o", exr.to_str().unwrap(), "-o", pfm.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{err}");
    let img = exr::prelude::read_all_flat_layers_from_file(&exr).unwrap();
    let names: Vec<String> = img.layer_data[0].channel_data.list.iter().map(|c| c.name.to_string()).collect();
    for want in ["R", "G", "B", "variance.R", "albedo.R", "albedo.G", "albedo.B", "depth.Z"] {
        assert!(names.iter().any(|n| n == want), "no channel {want} in {names:?}");
    }
    assert!(!names.iter().any(|n| n.starts_with("normal") || n.starts_with("position")), "layers not asked for: {names:?}");
    // The values are the CPU twin's (8 rays per pixel: the render's spp).
    let desc = liar_gpu::scene::load_scene(&path).unwrap();
    let want = Aovs::from_sums(&aov_sums_cpu(&liar_gpu::scene_data::build_scene(&desc), 8), 8);
    let channel = |n: &str| img.layer_data[0].channel_data.list.iter().find(|c| c.name.to_string() == n).unwrap().sample_data.values_as_f32().collect::<Vec<f32>>();
    assert_eq!(channel("albedo.G"), want.albedo.iter().map(|p| p[1]).collect::<Vec<_>>());
    assert_eq!(channel("depth.Z"), want.depth);
    // PFM: the beauty and one file per layer, rows bottom to top.
    for (file, magic, channels) in [(pfm.clone(), "PF", 3), (dir.join("aov.albedo.pfm"), "PF", 3), (dir.join("aov.depth.pfm"), "Pf", 1)] {
        let bytes = std::fs::read(&file).unwrap_or_else(|e| panic!("{}: {e}", file.display()));
        let header = format!("{magic}\n20 16\n-1.0\n");
        assert!(bytes.starts_with(header.as_bytes()), "{}: header", file.display());
        assert_eq!(bytes.len(), header.len() + 20 * 16 * channels * 4);
    }
    // The photon mapper writes the same layers, from passes × gather rays.
    let exr2 = dir.join("aov_photon.exr");
    let (code, err) = cli(&["render", path.to_str().unwrap(), "--backend", "cpu", "--integrator", "photon", "--photons", "2000", "--passes", "1", "--gather-rays", "4", "--aov", "albedo", "-o", exr2.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{err}");
    let img2 = exr::prelude::read_all_flat_layers_from_file(&exr2).unwrap();
    let albedo_g: Vec<f32> = img2.layer_data[0].channel_data.list.iter().find(|c| c.name.to_string() == "albedo.G").unwrap().sample_data.values_as_f32().collect();
    let want4 = Aovs::from_sums(&aov_sums_cpu(&liar_gpu::scene_data::build_scene(&desc), 4), 4);
    assert_eq!(albedo_g, want4.albedo.iter().map(|p| p[1]).collect::<Vec<_>>());
    let bytes = std::fs::read(dir.join("aov.depth.pfm")).unwrap();
    let first_row_last = f32::from_le_bytes(bytes[bytes.len() - 4..].try_into().unwrap());
    assert_eq!(first_row_last, want.depth[19], "the PFM's last value is the top row's last pixel");
}

#[test]
fn a_bad_aov_list_is_a_located_error() {
    let dir = output_dir();
    for (aovs, says) in [(r#"["albedo", "glow"]"#, "unknown AOV `glow`"), (r#"["depth", "depth"]"#, "listed twice"), (r#""albedo""#, "not an array")] {
        let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap().replace("seed = 0\n", &format!("seed = 0\naovs = {aovs}\n"));
        let path = dir.join("aov_bad.toml");
        std::fs::write(&path, &text).unwrap();
        let e = liar_gpu::scene::load_scene(&path).unwrap_err().to_string();
        assert!(e.contains(says) && e.contains("aov_bad.toml:"), "{aovs}: {e}");
    }
    // --explain lists the pass.
    let (code, out) = cli(&["render", "scenes/cornell_box.toml", "--aov", "normal,albedo", "--explain=json", "--backend", "cpu"], &[]);
    assert_eq!(code, Some(0), "{out}");
    let plan: serde_json::Value = serde_json::from_str(&out[out.find('{').unwrap()..]).unwrap();
    let pass = plan["passes"].as_array().unwrap().iter().find(|p| p["name"] == "AOV layers").expect("an AOV pass");
    assert_eq!(pass["runs"], true, "{pass}");
    assert!(pass["reason"].as_str().unwrap().starts_with("albedo, normal"), "{pass}");
    let (code, err) = cli(&["render", "scenes/cornell_box.toml", "--aov", "albedo,glow"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("unknown AOV `glow`"), "{err}");
}
