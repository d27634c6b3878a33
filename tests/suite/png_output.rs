//! PNG output: exposure and tone curves (the EXR stays linear), and the
//! live preview that rewrites the PNG while a render runs.

use std::path::PathBuf;
use std::time::{Duration, Instant, SystemTime};

use crate::common::*;

fn scene(name: &str, size: u32, extra: &str) -> PathBuf {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap().replace("resolution = [256, 256]", &format!("resolution = [{size}, {size}]")).replace("spp = 256", &format!("spp = 16{extra}"));
    let path = output_dir().join(format!("{name}.toml"));
    std::fs::write(&path, text).unwrap();
    path
}

#[test]
fn tone_curves_change_the_png_and_never_the_exr() {
    let path = scene("tone", 24, "");
    let out = |tag: &str| (output_dir().join(format!("tone_{tag}.exr")), output_dir().join(format!("tone_{tag}.png")));
    let mut pngs = Vec::new();
    let plain = out("plain");
    for (tag, args) in [("plain", vec![]), ("aces", vec!["--tonemap", "aces", "--exposure", "1.5"]), ("agx", vec!["--tonemap", "agx"]), ("dark", vec!["--exposure", "-2"])] {
        let (exr, png) = out(tag);
        let mut a = vec!["render", path.to_str().unwrap(), "--backend", "cpu", "-o", exr.to_str().unwrap(), "-o", png.to_str().unwrap()];
        a.extend(args);
        let (code, err) = cli(&a, &[]);
        assert_eq!(code, Some(0), "{err}");
        assert_eq!(std::fs::read(&exr).unwrap(), std::fs::read(&plain.0).unwrap(), "{tag}: the EXR changed");
        pngs.push(image::open(&png).unwrap().into_rgb8());
    }
    for i in 1..pngs.len() {
        assert_ne!(pngs[0], pngs[i], "curve {i} left the PNG as it was");
    }
    // Two stops down is darker everywhere it is not black.
    let sum = |p: &image::RgbImage| p.pixels().map(|q| q.0.iter().map(|&c| c as u64).sum::<u64>()).sum::<u64>();
    assert!(sum(&pngs[3]) < sum(&pngs[0]) / 2);
    // The scene's keys do what the options do.
    let keyed = scene("tone_keys", 24, "\ntonemap = \"aces\"\nexposure = 1.5");
    let png = output_dir().join("tone_keys.png");
    let (code, err) = cli(&["render", keyed.to_str().unwrap(), "--backend", "cpu", "-o", png.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert_eq!(image::open(&png).unwrap().into_rgb8(), pngs[1]);
}

/// Runs a render of about `seconds` with `--preview-every 1` and watches
/// its PNG: it must appear and change while the process runs.
fn watch_preview(name: &str, args: &[&str]) {
    let path = scene(name, 32, "");
    let png = output_dir().join(format!("{name}.png"));
    let _ = std::fs::remove_file(&png);
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_liar-gpu"));
    cmd.args(["render", path.to_str().unwrap(), "-o", png.to_str().unwrap(), "--preview-every", "1"]).args(args).env_remove("LIAR_ADAPTER");
    cmd.stdout(std::process::Stdio::null()).stderr(std::process::Stdio::piped());
    let mut child = cmd.spawn().unwrap();
    let start = Instant::now();
    let mut seen: Vec<SystemTime> = Vec::new();
    let status = loop {
        if let Ok(m) = std::fs::metadata(&png).and_then(|m| m.modified()) {
            if seen.last() != Some(&m) {
                // A preview must be a whole PNG whenever it is there.
                if let Err(e) = image::open(&png) {
                    panic!("{name}: a half-written preview: {e}");
                }
                seen.push(m);
            }
        }
        if let Some(s) = child.try_wait().unwrap() {
            break s;
        }
        assert!(start.elapsed() < Duration::from_secs(300), "{name}: the render does not end");
        std::thread::sleep(Duration::from_millis(50));
    };
    let mut err = String::new();
    std::io::Read::read_to_string(child.stderr.as_mut().unwrap(), &mut err).unwrap();
    assert!(status.success(), "{name}: {err}");
    assert!(seen.len() >= 2, "{name}: the PNG was rewritten {} times while rendering ({err})", seen.len());
    assert!(err.contains("previews written"), "{err}");
    let leftovers: Vec<_> = std::fs::read_dir(output_dir()).unwrap().filter_map(|e| e.ok()).filter(|e| e.file_name().to_string_lossy().contains(&format!(".{name}.png.partial"))).collect();
    assert!(leftovers.is_empty(), "{name}: a partial preview was left behind");
}

#[test]
fn the_preview_rewrites_the_png_while_rendering() {
    watch_preview("preview_cpu_path", &["--backend", "cpu", "--time", "4"]);
    watch_preview("preview_cpu_photon", &["--backend", "cpu", "--integrator", "photon", "--photons", "20000", "--gather-rays", "4", "--time", "4"]);
    if crate::gpu::gpu().is_some() {
        watch_preview("preview_gpu_path", &["--backend", "gpu", "--time", "4"]);
        watch_preview("preview_gpu_photon", &["--backend", "gpu", "--integrator", "photon", "--photons", "20000", "--gather-rays", "4", "--time", "4"]);
    }
    let (code, err) = cli(&["render", scene("preview_exr", 8, "").to_str().unwrap(), "-o", output_dir().join("p.exr").to_str().unwrap(), "--preview-every", "1"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("add -o NAME.png"), "{err}");
}
