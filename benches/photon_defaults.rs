//! Issue 24 item 5's figure in one run: the photon mapper at each scene's
//! defaults as a user runs it, whole `liar-gpu render` processes (start-up,
//! pipelines, every pass, the EXR written), the CPU backend against the GPU
//! backend, rounds alternating which goes first so that both live through
//! the same phases of the machine. Each round prints both processes' wall
//! seconds with their photon phases and the ratio CPU / GPU (at least 1:
//! the GPU backend is at least as fast). One warm-up run per scene and
//! backend comes first (the GPU's shader cache), not counted. The GPU is
//! whatever `--backend gpu` picks (set `VK_ICD_FILENAMES` for a lavapipe
//! other than the system's, as `ci/current_lavapipe.sh` does); the rows
//! name the device from the render's own summary.
//!
//! `cargo bench --bench photon_defaults [-- ROUNDS] [SCENE.toml ...]`
//! (default 3 rounds of scenes/cornell_glass.toml and
//! scenes/cornell_lights.toml).

use std::path::{Path, PathBuf};
use std::process::Command;
use std::time::Instant;

/// One render's figures.
struct Run {
    wall: f64,
    /// "photons 0.43 s, grids 0.26 s, records 0.10 s, gather 12.83 s".
    phases: String,
    gather: f64,
    device: String,
}

fn render(scene: &Path, backend: &str, out: &Path) -> Run {
    let t = Instant::now();
    let o = Command::new(env!("CARGO_BIN_EXE_liar-gpu"))
        .arg("render")
        .arg(scene)
        .args(["--integrator", "photon", "--backend", backend, "-o"])
        .arg(out)
        .output()
        .expect("liar-gpu render");
    let wall = t.elapsed().as_secs_f64();
    let text = String::from_utf8_lossy(&o.stdout).into_owned() + &String::from_utf8_lossy(&o.stderr);
    assert!(o.status.success(), "liar-gpu render {} --backend {backend} failed:\n{text}", scene.display());
    let phases = text.lines().find_map(|l| l.strip_prefix("photon passes: ")).map(|l| l.split_once("; ").map_or(l, |(_, p)| p).to_string()).unwrap_or_default();
    let gather = phases.split("gather ").nth(1).and_then(|g| g.split(' ').next()).and_then(|g| g.parse().ok()).unwrap_or(f64::NAN);
    // "... s wall on gpu (llvmpipe (...), Mesa 25.0.7 ...): 1.1 M samples/s ...":
    // what is in the parentheses after the backend.
    let device = text
        .lines()
        .find_map(|l| l.split_once(" wall on ").and_then(|(_, d)| d.split_once(" (")).and_then(|(_, d)| d.rsplit_once("): ")).map(|(d, _)| d.to_string()))
        .unwrap_or_default();
    Run { wall, phases, gather, device }
}

fn main() {
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let args: Vec<String> = std::env::args().skip(1).filter(|a| a != "--bench").collect();
    let rounds: usize = args.iter().find_map(|a| a.parse().ok()).unwrap_or(3).max(1);
    let mut scenes: Vec<PathBuf> = args.iter().filter(|a| a.ends_with(".toml")).map(PathBuf::from).collect();
    if scenes.is_empty() {
        scenes = ["scenes/cornell_glass.toml", "scenes/cornell_lights.toml"].iter().map(|s| root.join(s)).collect();
    }
    let tmp = std::env::temp_dir().join(format!("liar-photon-defaults-{}", std::process::id()));
    std::fs::create_dir_all(&tmp).unwrap();
    let cpu_name = liar_gpu::bench_util::cpu_name();
    for scene in &scenes {
        let name = scene.file_stem().unwrap().to_string_lossy();
        let out = |b: &str| tmp.join(format!("{name}_{b}.exr"));
        let warm: Vec<Run> = ["gpu", "cpu"].iter().map(|b| render(scene, b, &out(b))).collect();
        let (cpu_dev, gpu_dev) = (format!("{cpu_name} ({})", warm[1].device), &warm[0].device);
        println!("== {name}: photon mapper at the scene's defaults, whole processes, {rounds} rounds ==");
        println!("CPU: {cpu_dev}");
        println!("GPU: {gpu_dev}");
        println!("warm-up: CPU {:.2} s, GPU {:.2} s (not counted)", warm[1].wall, warm[0].wall);
        let (mut ratios, mut gather_ratios) = (Vec::new(), Vec::new());
        for r in 0..rounds {
            let order = if r % 2 == 0 { ["cpu", "gpu"] } else { ["gpu", "cpu"] };
            let runs: Vec<(&str, Run)> = order.iter().map(|b| (*b, render(scene, b, &out(b)))).collect();
            let get = |b: &str| &runs.iter().find(|(k, _)| *k == b).unwrap().1;
            let (c, g) = (get("cpu"), get("gpu"));
            let (ratio, gather_ratio) = (c.wall / g.wall, c.gather / g.gather);
            ratios.push(ratio);
            gather_ratios.push(gather_ratio);
            println!(
                "round {} ({} first): CPU {:.2} s ({}) | GPU {:.2} s ({}) | CPU/GPU {ratio:.3}, gather alone {gather_ratio:.3}",
                r + 1,
                order[0],
                c.wall,
                c.phases,
                g.wall,
                g.phases,
            );
        }
        let median = liar_gpu::bench_util::median;
        println!("{name}: median CPU/GPU {:.3} (gather alone {:.3}); item 5 asks for at least 1\n", median(&mut ratios), median(&mut gather_ratios));
    }
    let _ = std::fs::remove_dir_all(&tmp);
}
