//! Effects on demand and `--explain` (issue 21, item 3): the plan names
//! what a scene calls for with its location, a diffuse-only scene compiles
//! no dielectric, conductor or environment code and runs no caustic pass,
//! and compiling a feature a scene does not use never changes its image.

use liar_gpu::gpu::compose::{compose, Features};
use liar_gpu::gpu::kernels;
use liar_gpu::gpu::path_pass::render_gpu_with;
use liar_gpu::plan::plan;
use liar_gpu::scene::Integrator;

use crate::common::*;
use crate::gpu::gpu;

fn plan_of(path: &str, integrator: Integrator) -> liar_gpu::plan::Plan {
    let mut desc = load(path);
    desc.render.integrator = integrator;
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let source = std::fs::read_to_string(repo().join(path)).unwrap();
    plan(&desc, &scene, &source, None)
}

#[test]
fn a_diffuse_scene_compiles_no_dielectric_conductor_or_environment_code_and_runs_no_caustic_pass() {
    let p = plan_of("scenes/cornell_box.toml", Integrator::Photon);
    for f in ["MAT_DIELECTRIC", "MAT_CONDUCTOR", "MAT_THIN_DIELECTRIC", "MAT_MIRROR", "HAS_ENVMAP", "HAS_SKY", "HAS_CAUSTICS"] {
        assert!(!p.features.iter().any(|x| x == f), "{f} compiled for a diffuse scene: {:?}", p.features);
    }
    let caustic = p.passes.iter().find(|x| x.name == "caustic map").unwrap();
    assert!(!caustic.runs, "{caustic:?}");
    assert!(p.effects.iter().all(|e| e.name != "caustics"));
    // The composed kernels themselves hold none of that code.
    let desc = load("scenes/cornell_box.toml");
    let scene = liar_gpu::scene_data::build_scene(&desc);
    for k in [kernels::PATH.0, kernels::GATHER.0, kernels::EMIT.0] {
        let wgsl = compose(k, &Features::of_scene(&scene)).unwrap();
        for f in ["fn dielectric_sample", "fn conductor_eval", "fn env_header", "fn irradiance_cone"] {
            assert!(!wgsl.contains(f), "{k} contains `{f}` for a diffuse scene");
        }
    }
}

#[test]
fn the_glass_scene_names_its_glass_as_the_cause_of_caustics() {
    let p = plan_of("scenes/cornell_glass.toml", Integrator::Photon);
    let text = std::fs::read_to_string(repo().join("scenes/cornell_glass.toml")).unwrap();
    let line = text.lines().position(|l| l.starts_with("[materials.glass]")).unwrap() + 1;
    let glass = p.effects.iter().find(|e| e.name == "caustics" && e.reason.contains("`glass`")).unwrap_or_else(|| panic!("no caustics effect from the glass: {:?}", p.effects));
    let expected = format!("{}:{line}:1", repo().join("scenes/cornell_glass.toml").display());
    assert_eq!(glass.at.as_deref(), Some(expected.as_str()), "{glass:?}");
    assert!(p.passes.iter().any(|x| x.name == "caustic map" && x.runs));
    assert!(p.features.iter().any(|x| x == "HAS_CAUSTICS") && p.features.iter().any(|x| x == "MAT_DIELECTRIC"));
}

#[test]
fn explain_json_has_the_documented_keys_and_renders_nothing() {
    let out = output_dir().join("explain_should_not_exist.png");
    let _ = std::fs::remove_file(&out);
    let scene = repo().join("scenes/cornell_glass.toml");
    let (code, text) = cli(&["render", scene.to_str().unwrap(), "--explain=json", "--backend", "cpu", "-o", out.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{text}");
    let v: serde_json::Value = serde_json::from_str(&text).unwrap_or_else(|e| panic!("{e}: {text}"));
    for key in ["effects", "passes", "features", "buffers", "memory"] {
        assert!(v.get(key).is_some(), "no `{key}` in {v}");
    }
    assert!(v["features"].as_array().unwrap().iter().all(|f| f.is_string()));
    assert!(v["buffers"].as_array().unwrap().iter().all(|b| b["bytes"].is_u64() && b["name"].is_string()));
    assert!(!out.exists(), "--explain rendered an image");
    let (code, text) = cli(&["render", scene.to_str().unwrap(), "--explain", "--backend", "cpu"], &[]);
    assert_eq!(code, Some(0), "{text}");
    assert!(text.contains("caustics") && text.contains("passes:") && text.contains("buffers:"), "{text}");
}

/// Every feature a scene does not use, compiled in anyway, gives the same
/// image bit for bit (lavapipe): materials, sky and lights code that the
/// scene's tags never reach.
#[test]
fn compiling_unused_features_never_changes_the_image() {
    let Some(ctx) = gpu() else { return };
    for path in ["scenes/cornell_box.toml", "scenes/cornell_glass.toml"] {
        let (_, scene) = small(load(path), 16, 16, 3);
        let own = Features::of_scene(&scene);
        let all = own.with_all_tag_features();
        assert_ne!(own, all);
        let a = render_gpu_with(ctx, &scene, &own, 0, 16, &|_| {}).unwrap().0;
        let b = render_gpu_with(ctx, &scene, &all, 0, 16, &|_| {}).unwrap().0;
        assert!(a.sum == b.sum && a.sum_sq == b.sum_sq, "{path}: unused features changed the image");
    }
}
