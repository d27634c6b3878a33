//! `liar-gpu render` as a user runs it: the backend `auto` picks, refusals
//! before any rendering, and the photon integrator's summary.

use crate::common::*;

fn furnace() -> String {
    repo().join("scenes/furnace.toml").to_string_lossy().into_owned()
}

#[test]
fn an_unwritable_output_is_refused_before_rendering() {
    let (code, err) = cli(&["render", &furnace(), "-o", "no_such_dir/x.exr", "--backend", "cpu"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no_such_dir") && err.contains("does not exist") && !err.contains("samples/s"), "{err}");
}

#[test]
fn a_named_adapter_that_does_not_exist_is_a_user_error_under_auto() {
    let out = output_dir().join("adapter.png");
    let (code, err) = cli(&["render", &furnace(), "-o", out.to_str().unwrap(), "--spp", "1", "--adapter", "no-such-gpu"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no-such-gpu"), "{err}");
}

#[test]
fn auto_renders_on_the_cpu_when_the_only_adapter_is_software() {
    let out = output_dir().join("auto.png");
    let (code, err) = cli(&["render", &furnace(), "-o", out.to_str().unwrap(), "--spp", "1"], &[]);
    assert_eq!(code, Some(0), "{err}");
    let software_only = liar_gpu::gpu::context::best_adapter().is_none_or(|a| a.device_type == wgpu::DeviceType::Cpu);
    if software_only {
        assert!(err.contains("on cpu"), "auto should render on the CPU backend here: {err}");
    } else {
        assert!(err.contains("on gpu"), "auto should render on the hardware GPU: {err}");
    }
}

#[test]
fn the_photon_integrator_prints_its_passes() {
    let out = output_dir().join("photon_cli.exr");
    let scene = repo().join("scenes/cornell_glass.toml");
    let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--integrator", "photon", "--backend", "cpu", "--photons", "5000", "--passes", "2", "--gather-rays", "1"];
    let (code, err) = cli(&args, &[]);
    assert_eq!(code, Some(0), "{err}");
    for want in ["pass 0: photons", "pass 1: photons", "grids", "records", "gather", "caustic", "MiB", "2 spp"] {
        assert!(err.contains(want), "no `{want}` in: {err}");
    }
}

#[test]
fn a_photon_pass_too_large_for_the_device_is_refused_with_the_numbers() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let out = output_dir().join("photon_big.exr");
    let scene = repo().join("scenes/cornell_glass.toml");
    let args = ["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--integrator", "photon", "--backend", "gpu", "--adapter", &ctx.info.name, "--photons", "1000000", "--passes", "1", "--gather-rays", "1"];
    let (code, err) = cli(&args, &[("LIAR_MAX_STORAGE_BINDING", "4000000")]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("4000000 bytes") && err.contains("photons") && err.contains("raise passes"), "{err}");
}

/// `LIAR_NO_AVX2` turns the AVX2 traversal and packet stages off (for
/// processors without it, the same code runs); the image is the same bits.
#[test]
fn avx2_off_gives_the_same_image() {
    let scene = repo().join("scenes/cornell_box.toml");
    let (a, b) = (output_dir().join("avx2_on.exr"), output_dir().join("avx2_off.exr"));
    for (out, env) in [(&a, vec![]), (&b, vec![("LIAR_NO_AVX2", "1")])] {
        let (code, err) = cli(&["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--spp", "2", "--backend", "cpu"], &env);
        assert_eq!(code, Some(0), "{err}");
    }
    assert_eq!(std::fs::read(&a).unwrap(), std::fs::read(&b).unwrap());
}

/// Checking that an output can be written never creates it, not even for
/// a moment (a viewer watching for the PNG would read an empty file). The
/// output here is a dangling symbolic link: a check that created the file
/// and removed it again would leave the link's target behind. The render
/// then fails on its adapter, before it writes anything.
#[cfg(unix)]
#[test]
fn checking_an_output_creates_nothing() {
    let dir = output_dir().join("output_check");
    let _ = std::fs::remove_dir_all(&dir);
    std::fs::create_dir_all(&dir).unwrap();
    let (target, link) = (dir.join("target.png"), dir.join("out.png"));
    std::os::unix::fs::symlink(&target, &link).unwrap();
    let scene = repo().join("scenes/cornell_box.toml");
    let (code, err) = cli(&["render", scene.to_str().unwrap(), "-o", link.to_str().unwrap(), "--backend", "gpu", "--adapter", "no-such-adapter-anywhere"], &[]);
    assert_ne!(code, Some(0), "{err}");
    assert!(err.contains("adapter"), "{err}");
    assert!(!target.exists(), "the output check created the output ({err})");
}
