//! Throughput, CPU reference and GPU side by side in one run, with ratios:
//! samples/s and rays/s on the Cornell box (and, with ../shared/assets, the
//! Stanford bunny in it), BVH2 and CWBVH kernels, GPU time from timestamp
//! queries. Every figure names its device.
//!
//! `cargo bench --bench throughput [-- CPU_SPP [GPU_SPP]] [--cpu-only] [--rounds=R]`
//!
//! Where the `mitsuba` Python package is installed, the Cornell box also gets
//! Mitsuba 3's row of the same run (`llvm_ad_rgb`, or `LIAR_MITSUBA_VARIANT`;
//! `--no-mitsuba` leaves it out). On Debian bookworm its LLVM backend needs
//! `DRJIT_LIBLLVM_PATH` pointing at a libLLVM.so.19 (docs/performance.md).
//!
//! `--rounds=R`: every row of a scene (CPU, Mitsuba, GPU) takes its turn
//! in each of R rounds and keeps its fastest (this machine is shared;
//! best-of-R is the steadiest figure, and no row is favoured by the moment
//! it ran at).
//!
//! Each CPU row also prints the first 12 hex digits of the SHA-256 of its
//! image's mean (f32 bits): a speed change to the CPU reference must leave
//! it as it is.

use std::path::Path;

use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::path_pass::render_gpu_with;
use liar_gpu::gpu::wavefront::render_gpu_wavefront;
use liar_gpu::gpu::GpuContext;
use liar_gpu::scene_data::build_scene;

/// SHA-256 of the image's mean pixel values (f32 bits), 12 hex digits.
fn image_hash(film: &liar_gpu::film::Film) -> String {
    use sha2::Digest;
    let mut h = sha2::Sha256::new();
    for p in film.mean() {
        for c in p {
            h.update(c.to_bits().to_le_bytes());
        }
    }
    h.finalize().iter().take(6).map(|b| format!("{b:02x}")).collect()
}

/// Mitsuba 3's row for the Cornell box (its built-in `cornell_box()`, the
/// same scene, `path` with max_depth 65), or with `bunny` for the bunny
/// scene (the same box with the bunny for its two boxes), when the
/// `mitsuba` Python package is installed: `scripts/mitsuba_cornell_time.py`
/// renders it in a child process, and its render time (JIT compilation
/// included: Mitsuba compiles its kernel on the first render) gives
/// samples/s.
fn mitsuba_row(root: &Path, scene: &'static str, spp: u32, bunny: Option<&Path>) -> Result<Row, String> {
    let variant = std::env::var("LIAR_MITSUBA_VARIANT").unwrap_or_else(|_| "llvm_ad_rgb".into());
    let mut cmd = std::process::Command::new("python3");
    cmd.arg(root.join("scripts/mitsuba_cornell_time.py")).arg(spp.to_string()).arg(&variant);
    if let Some(ply) = bunny {
        cmd.arg("--bunny").arg(ply);
    }
    let out = cmd
        .output()
        .map_err(|e| format!("python3: {e}"))?;
    let text = String::from_utf8_lossy(&out.stdout);
    // Mitsuba's log lines (colour codes included) may share stdout.
    let line = text.lines().find_map(|l| l.find("mitsuba ").map(|k| &l[k..])).ok_or_else(|| {
        let err = String::from_utf8_lossy(&out.stderr);
        err.lines().rev().find(|l| !l.trim().is_empty()).unwrap_or("no output").trim().to_string()
    })?;
    let secs: f64 = line.split(" s render").next().and_then(|a| a.rsplit(' ').next()).and_then(|x| x.parse().ok()).ok_or(format!("unreadable: {line}"))?;
    let samples = 256.0 * 256.0 * spp as f64;
    Ok(Row { scene, device: format!("Mitsuba 3 {variant} (CPU, its own threads)"), spp, samples_s: samples / secs, rays_s: f64::NAN, wall: secs, gpu: None })
}

struct Row {
    scene: &'static str,
    device: String,
    spp: u32,
    samples_s: f64,
    rays_s: f64,
    wall: f64,
    gpu: Option<f64>,
}

fn main() {
    let args: Vec<u32> = std::env::args().skip(1).filter_map(|a| a.parse().ok()).collect();
    let cpu_only = std::env::args().any(|a| a == "--cpu-only");
    let cpu_only_liar = std::env::args().any(|a| a == "--no-mitsuba");
    let rounds: usize = std::env::args().find_map(|a| a.strip_prefix("--rounds=").and_then(|r| r.parse().ok())).unwrap_or(1).max(1);
    let cpu_spp = args.first().copied().unwrap_or(32);
    let gpu_spp = args.get(1).copied().unwrap_or(4);
    let root = Path::new(env!("CARGO_MANIFEST_DIR"));
    let cornell = build_scene(&liar_gpu::scene::load_scene(&root.join("scenes/cornell_box.toml")).expect("cornell box"));
    let mut scenes = vec![("cornell box", cornell)];
    match liar_gpu::bench_util::bunny_in_cornell_box() {
        Some(b) => scenes.push(("bunny (69k tris)", b)),
        None => println!("(bunny scene skipped: ../shared/assets not found)"),
    }
    let cpu = format!("CPU {} ({} threads)", liar_gpu::bench_util::cpu_name(), rayon::current_num_threads());
    let gpu = if cpu_only { None } else { GpuContext::new(None).map_err(|e| println!("(GPU rows skipped: {e})")).ok() };
    let mut rows = Vec::new();
    for (name, scene) in &scenes {
        let with_cw = scene.clone().with_cwbvh();
        let bvh2 = scene.clone().without_wide_bvh();
        let bvh4 = scene.clone().without_bvh8();
        let default = if scene.bvh8.is_some() { "BVH8 (AVX2)" } else { "BVH4" };
        let mut configs = vec![(default, scene), ("BVH2", &bvh2), ("CWBVH", &with_cw)];
        if scene.bvh8.is_some() {
            configs.insert(1, ("BVH4", &bvh4));
        }
        let bunny = if *name == "cornell box" { None } else { liar_gpu::bench_util::shared_bunny() };
        let gpu_configs = [("megakernel", "BVH2"), ("megakernel", "CWBVH"), ("wavefront", "CWBVH")];
        // The machine is shared: every row of a scene (CPU, Mitsuba, GPU)
        // takes its turn in each of `rounds` rounds and keeps its fastest.
        let mut best: Vec<Option<Row>> = Vec::new();
        let mut keep = |k: usize, row: Row| {
            if best.len() <= k {
                best.resize_with(k + 1, || None);
            }
            if best[k].as_ref().is_none_or(|b| row.samples_s > b.samples_s) {
                best[k] = Some(row);
            }
        };
        for _ in 0..rounds {
            for (k, (bvh, s)) in configs.iter().enumerate() {
                let _ = liar_gpu::cpu::render_cpu(s, 0, 1, None, &|_| {});
                let (film, st) = liar_gpu::cpu::render_cpu(s, 0, cpu_spp, None, &|_| {}).expect("cpu render");
                keep(
                    k,
                    Row {
                        scene: name,
                        device: format!("{cpu} {bvh} [{}]", image_hash(&film)),
                        spp: cpu_spp,
                        samples_s: st.samples as f64 / st.seconds,
                        rays_s: st.rays as f64 / st.seconds,
                        wall: st.seconds,
                        gpu: None,
                    },
                );
            }
            let k = configs.len();
            if !cpu_only_liar {
                match mitsuba_row(root, name, cpu_spp, bunny.as_deref()) {
                    Ok(r) => keep(k, r),
                    Err(e) => println!("(Mitsuba row skipped: {e})"),
                }
            }
            let Some(ctx) = &gpu else { continue };
            for (j, (kind, bvh)) in gpu_configs.iter().enumerate() {
                let mut f = Features::of_scene(&with_cw);
                if *bvh == "BVH2" {
                    f.0.remove("BVH_CWBVH");
                }
                let render = |spp| {
                    if *kind == "wavefront" {
                        render_gpu_wavefront(ctx, &with_cw, &f, 0, spp, &|_| {})
                    } else {
                        render_gpu_with(ctx, &with_cw, &f, 0, spp, &|_| {})
                    }
                };
                let _ = render(1);
                let (_, s) = render(gpu_spp).expect("gpu render");
                keep(
                    k + 1 + j,
                    Row {
                        scene: name,
                        device: format!("GPU {} {kind} {bvh}", ctx.device_label()),
                        spp: gpu_spp,
                        samples_s: s.samples as f64 / s.seconds,
                        rays_s: s.rays as f64 / s.seconds,
                        wall: s.seconds,
                        gpu: s.gpu_seconds,
                    },
                );
            }
        }
        rows.extend(best.into_iter().flatten());
    }
    println!("{:<18} {:<62} {:>5} {:>12} {:>12} {:>8} {:>8} {:>8}", "scene", "device", "spp", "samples/s", "rays/s", "wall s", "GPU s", "vs CPU");
    // Ratios are against the first CPU row of each scene (the default: the BVH8 with AVX2, else the BVH4).
    let mut base = 0.0;
    let mut last_scene = "";
    for r in &rows {
        if r.scene != last_scene {
            base = r.samples_s;
            last_scene = r.scene;
        }
        println!(
            "{:<18} {:<62} {:>5} {:>10.3} M {:>12} {:>8.2} {:>8} {:>7.2}x",
            r.scene,
            r.device,
            r.spp,
            r.samples_s / 1e6,
            if r.rays_s.is_finite() { format!("{:.3} M", r.rays_s / 1e6) } else { "-".into() },
            r.wall,
            r.gpu.map(|g| format!("{g:.2}")).unwrap_or_else(|| "-".into()),
            r.samples_s / base
        );
    }
}
