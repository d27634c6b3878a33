//! Helpers shared by the integration tests.

use std::path::{Path, PathBuf};

use liar_gpu::film::Film;
use liar_gpu::scene::{parse_scene, SceneDesc};
use liar_gpu::scene_data::{build_scene, SceneData};

pub fn repo() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
}

/// The shared test assets (../shared/assets), if this checkout has them.
pub fn shared_assets() -> Option<PathBuf> {
    let p = repo().join("../shared/assets");
    p.exists().then_some(p)
}

/// Where failing image tests leave their artefacts.
pub fn output_dir() -> PathBuf {
    let d = repo().join("target/test-output");
    std::fs::create_dir_all(&d).unwrap();
    d
}

pub fn scene_from_str(name: &str, toml: &str) -> SceneDesc {
    parse_scene(Path::new(name), toml).unwrap_or_else(|e| panic!("{e}"))
}

pub fn load(path: &str) -> SceneDesc {
    liar_gpu::scene::load_scene(&repo().join(path)).unwrap_or_else(|e| panic!("{e}"))
}

/// A scene file with its resolution and settings replaced (for fast tests).
pub fn small(mut desc: SceneDesc, size: u32, spp: u32, seed: u32) -> (SceneDesc, SceneData) {
    desc.camera.width = size;
    desc.camera.height = size;
    desc.render.spp = spp;
    desc.render.seed = seed;
    let data = build_scene(&desc);
    (desc, data)
}

pub fn render_cpu(data: &SceneData, spp: u32, threads: usize) -> Film {
    liar_gpu::cpu::render_cpu(data, 0, spp, Some(threads), &|_| {}).unwrap().0
}

/// Path-traced reference of `scene` (CPU, `spp` samples, its own seed), for
/// comparisons with photon mapping.
pub fn path_reference(scene: &SceneData, spp: u32) -> Film {
    let mut s = scene.clone();
    s.frame.seed ^= 0x5eed;
    render_cpu(&s, spp, 2)
}

/// Mean luminance of an image.
pub fn mean_luminance(f: &Film) -> f64 {
    f.mean().iter().map(|p| liar_gpu::scene_data::luminance(*p) as f64).sum::<f64>() / (f.width * f.height) as f64
}

/// Writes the actual image of a failed comparison for inspection.
pub fn dump(name: &str, film: &Film) {
    let path = output_dir().join(format!("{name}.exr"));
    let _ = liar_gpu::image_io::write_exr(&path, film);
    eprintln!("wrote {}", path.display());
}

/// Runs the liar-gpu binary with `args` and extra environment (with
/// LIAR_ADAPTER removed unless given); returns the exit code and
/// stderr + stdout.
pub fn cli(args: &[&str], env: &[(&str, &str)]) -> (Option<i32>, String) {
    let mut cmd = std::process::Command::new(env!("CARGO_BIN_EXE_liar-gpu"));
    cmd.args(args).env_remove("LIAR_ADAPTER");
    for (k, v) in env {
        cmd.env(k, v);
    }
    let out = cmd.output().unwrap();
    (out.status.code(), String::from_utf8_lossy(&out.stderr).into_owned() + &String::from_utf8_lossy(&out.stdout))
}

/// Each pixel's mean and standard error.
pub fn mean_se(f: &liar_gpu::film::Film) -> Vec<([f64; 3], [f64; 3])> {
    let n = f.spp as f64;
    f.sum
        .iter()
        .zip(&f.sum_sq)
        .map(|(s, q)| {
            let m = [0, 1, 2].map(|k| s[k] as f64 / n);
            let se = [0, 1, 2].map(|k| ((q[k] as f64 / n - m[k] * m[k]).max(0.0) / n).sqrt());
            (m, se)
        })
        .collect()
}

/// The pixel integral of `f(ray)` over a 16 × 16 grid of positions inside
/// each pixel (the camera jitters uniformly within it).
pub fn pixel_integral(scene: &liar_gpu::scene_data::SceneData, f: impl Fn(&liar_gpu::geometry::Ray) -> [f64; 3]) -> Vec<[f64; 3]> {
    let (w, h) = (scene.frame.width, scene.frame.height);
    let mut out = Vec::new();
    for py in 0..h {
        for px in 0..w {
            let mut acc = [0.0; 3];
            for j in 0..16 {
                for i in 0..16 {
                    let ray = liar_gpu::camera::camera_ray(&scene.frame, px as f32 + (i as f32 + 0.5) / 16.0, py as f32 + (j as f32 + 0.5) / 16.0);
                    let v = f(&ray);
                    for k in 0..3 {
                        acc[k] += v[k] / 256.0;
                    }
                }
            }
            out.push(acc);
        }
    }
    out
}

/// The share of `b`'s pixels that agree with `a`'s in every channel to
/// 1e-3 (relative, of at least 1e-2): how CPU and GPU renders of the same
/// seed compare where their floating point may differ.
pub fn agreeing_pixels(a: &Film, b: &Film) -> f64 {
    let (ma, mb) = (a.mean(), b.mean());
    let close = ma.iter().zip(&mb).filter(|(x, y)| (0..3).all(|k| (x[k] - y[k]).abs() <= 1e-3 * x[k].abs().max(1e-2))).count();
    close as f64 / ma.len() as f64
}

/// The share of the CPU's photons `cpu` that the GPU's `gpu` holds with
/// the same id within 1e-4 of the same position (and with `power`, the
/// same flux to 1e-4 of its largest channel).
pub fn same_photons(cpu: &[liar_gpu::layout::Photon], gpu: &[liar_gpu::layout::Photon], power: bool) -> f64 {
    use glam::Vec3;
    let by_id: std::collections::HashMap<u32, &liar_gpu::layout::Photon> = gpu.iter().map(|p| (p.id, p)).collect();
    let same = cpu
        .iter()
        .filter(|p| {
            by_id.get(&p.id).is_some_and(|q| {
                (Vec3::from(p.pos) - Vec3::from(q.pos)).abs().max_element() <= 1e-4 && (!power || (Vec3::from(p.power) - Vec3::from(q.power)).abs().max_element() <= 1e-4 * Vec3::from(p.power).max_element())
            })
        })
        .count();
    same as f64 / cpu.len().max(1) as f64
}
