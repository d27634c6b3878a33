//! `liar-gpu converge`: what accuracy costs in time, on this machine.
//! Ladders of effort per integrator and backend against a reference; a CSV
//! row per run, a log–log SVG, the first curve to reach each target error
//! and each curve's slope (docs/accuracy.md).

use std::path::{Path, PathBuf};
use std::time::Instant;

use clap::ValueEnum;

use liar_gpu::converge::{curves, fit_slope, metrics, plot, reach_times, reference_floor, to_csv, Crop, Run, Times};
use liar_gpu::cpu::photon::{render_photon_cpu, PhotonStats};
use liar_gpu::cpu::render_cpu_exact;
use liar_gpu::film::{Accum, Film};
use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::context::adapter_filter;
use liar_gpu::gpu::path_pass::PathRenderer;
use liar_gpu::gpu::photon_pass::render_photon_gpu;
use liar_gpu::gpu::GpuContext;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::progressive::{render_progressive, StopRule};
use liar_gpu::scene::load_scene;
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::Estimate;

#[derive(clap::Args)]
pub struct ConvergeArgs {
    /// The scene file.
    scene: PathBuf,
    /// Reference image (an EXR with variance channels and an `spp` header,
    /// as liar-gpu writes). Default: a path-traced render made here on the
    /// fastest backend with a quarter of the budget, labelled as such.
    #[arg(long)]
    reference: Option<PathBuf>,
    /// Backends to measure.
    #[arg(long, value_enum, default_value = "cpu")]
    backend: BackendChoice,
    /// Integrators to measure, comma-separated.
    #[arg(long, value_delimiter = ',', default_value = "path,photon")]
    integrators: Vec<IntegratorChoice>,
    /// Seconds for everything (reference included), shared equally by the
    /// curves; a ladder stops before a rung that would exceed its share.
    #[arg(long, default_value_t = 120.0, value_parser = positive)]
    budget: f64,
    /// A crop X0:X1,Y0:Y1 (pixels) with its own relMSE column.
    #[arg(long, value_parser = Crop::parse)]
    crop: Option<Crop>,
    /// Output directory (converge.csv, converge.svg, reference.exr).
    #[arg(short, long, default_value = "converge")]
    output: PathBuf,
    /// Render at N × N instead of the scene's resolution (e.g. 64, to use
    /// the Mitsuba references in tests/references/).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=8192))]
    size: Option<u32>,
    /// CPU worker threads (default: all cores).
    #[arg(long)]
    threads: Option<usize>,
    /// GPU adapter (substring of its name; `liar-gpu info`).
    #[arg(long)]
    adapter: Option<String>,
}

fn positive(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a positive number of seconds")),
    }
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum BackendChoice {
    Cpu,
    Gpu,
    Both,
}

#[derive(Clone, Copy, PartialEq, Eq, ValueEnum)]
enum IntegratorChoice {
    Path,
    Photon,
}

/// The relMSE targets the summary names the winner of.
const TARGETS: [f64; 5] = [0.1, 0.03, 0.01, 0.003, 0.001];

struct Backend<'a> {
    name: &'static str,
    device: String,
    gpu: Option<&'a GpuContext>,
}

fn cpu_device(threads: Option<usize>) -> String {
    let t = threads.unwrap_or_else(rayon::current_num_threads);
    format!("CPU {} ({t} threads)", liar_gpu::bench_util::cpu_name())
}

/// Path tracer samples `start .. start + n`: on the GPU's renderer when
/// there is one, else on the CPU.
fn path_range(gpu: &mut Option<PathRenderer>, scene: &SceneData, start: u32, n: u32, threads: Option<usize>) -> Result<Accum, String> {
    match gpu.as_mut() {
        Some(r) => r.render(start, n, &|_| {}).map(|x| x.0).map_err(|e| e.to_string()),
        None => render_cpu_exact(scene, start, n, threads, &|_| {}).map(|x| x.0),
    }
}

/// Path tracer samples `0 .. spp` into `acc`, continuing from what it holds.
fn path_more(scene: &SceneData, gpu: &mut Option<PathRenderer>, acc: &mut Accum, spp: u32, threads: Option<usize>) -> Result<(), String> {
    let (start, n) = (acc.sample_end, spp - acc.sample_end);
    if n == 0 {
        return Ok(());
    }
    let part = path_range(gpu, scene, start, n, threads)?;
    if acc.sample_end == acc.sample_start {
        *acc = part;
    } else {
        acc.merge(&part);
    }
    Ok(())
}

fn photon_run(b: &Backend, scene: &SceneData, s: &PhotonSettings, threads: Option<usize>) -> Result<(Film, PhotonStats), String> {
    match b.gpu {
        Some(ctx) => render_photon_gpu(ctx, scene, s, &|_| {}).map_err(|e| e.to_string()),
        None => render_photon_cpu(scene, s, threads, &|_| {}),
    }
}

fn photon_times(st: &PhotonStats) -> Times {
    let sum = |f: fn(&liar_gpu::cpu::photon::PassStats) -> f64| st.passes.iter().map(f).sum::<f64>();
    Times { camera: 0.0, photon_trace: sum(|p| p.trace_seconds), grids: sum(|p| p.grid_seconds), records: sum(|p| p.record_seconds), gather: sum(|p| p.gather_seconds), total: st.seconds }
}

fn load_reference(path: &Path, w: u32, h: u32) -> Result<Estimate, String> {
    let r = liar_gpu::image_io::read_estimate(path).map_err(|e| format!("--reference: {e}"))?;
    if (r.width, r.height) != (w, h) {
        return Err(format!("the reference is {}x{}, the scene renders {w}x{h} (--size N sets the render's)", r.width, r.height));
    }
    Ok(r)
}

pub fn converge(args: ConvergeArgs) -> i32 {
    match run(args) {
        Ok(()) => 0,
        Err((code, e)) => {
            eprintln!("{e}");
            code
        }
    }
}

fn run(args: ConvergeArgs) -> Result<(), (i32, String)> {
    let user = |e: String| (2, format!("error: {e}"));
    let mut desc = load_scene(&args.scene).map_err(|e| (2, e.to_string()))?;
    if let Some(n) = args.size {
        desc.camera.width = n;
        desc.camera.height = n;
    }
    let scene = build_scene(&desc);
    let (w, h) = (scene.frame.width, scene.frame.height);
    if let Some(c) = args.crop {
        if !c.fits(w, h) {
            return Err(user(format!("--crop {}:{},{}:{} is outside the {w}x{h} image", c.x0, c.x1, c.y0, c.y1)));
        }
    }
    if scene.lights.is_empty() {
        return Err(user("the scene has no emitter and no sky: every image is black".into()));
    }
    std::fs::create_dir_all(&args.output).map_err(|e| user(format!("cannot create `{}`: {e}", args.output.display())))?;
    let filter = adapter_filter(args.adapter.as_deref());
    let ctx = match args.backend {
        BackendChoice::Cpu => None,
        _ => Some(GpuContext::new(filter.as_deref()).map_err(|e| user(format!("--backend gpu: {e}")))?),
    };
    let mut backends = Vec::new();
    if args.backend != BackendChoice::Gpu {
        backends.push(Backend { name: "cpu", device: cpu_device(args.threads), gpu: None });
    }
    if let Some(c) = &ctx {
        backends.push(Backend { name: "gpu", device: format!("GPU {}", c.device_label()), gpu: Some(c) });
    }
    let start = Instant::now();
    let integrators: Vec<IntegratorChoice> = args.integrators.clone();
    let n_curves = backends.len() * integrators.iter().map(|i| if *i == IntegratorChoice::Photon { 2 } else { 1 }).sum::<usize>();

    // The reference: given, or a long path-traced render on the fastest
    // backend here (a hardware GPU if there is one, else the CPU).
    let (reference, label) = match &args.reference {
        Some(p) => (load_reference(p, w, h).map_err(user)?, format!("reference {}", p.display())),
        None => {
            let share = args.budget * 0.25;
            let hardware = ctx.as_ref().filter(|c| c.info.device_type != wgpu::DeviceType::Cpu);
            let b = match hardware {
                Some(c) => Backend { name: "gpu", device: format!("GPU {}", c.device_label()), gpu: Some(c) },
                None => Backend { name: "cpu", device: cpu_device(args.threads), gpu: None },
            };
            let mut s = scene.clone();
            s.frame.seed ^= 0x5eed_5eed;
            // Independent samples, whose s²/n is the variance that the
            // errors below take out (Sobol's would overstate it).
            s.frame.qmc_dims = 0;
            eprintln!("reference: path tracer on {} for {share:.1} s (seed {})", b.device, s.frame.seed);
            let mut renderer = match b.gpu {
                Some(c) => Some(PathRenderer::new(c, &s, &Features::of_scene(&s)).map_err(|e| (1, e.to_string()))?),
                None => None,
            };
            let rule = StopRule { max_spp: 1 << 20, seconds: Some(share), rel_mse: None };
            let (acc, reached) = render_progressive(w, h, 0, rule, &mut |s0, n| path_range(&mut renderer, &s, s0, n, args.threads)).map_err(|e| (1, e))?;
            let film = acc.to_film();
            let path = args.output.join("reference.exr");
            liar_gpu::image_io::write_exr(&path, &film).map_err(|e| (1, e))?;
            let label = format!("reference: path tracer, {} spp on {}, {:.1} s ({})", reached.spp, b.device, reached.seconds, path.display());
            (Estimate::from_film(&film), label)
        }
    };
    let floor = reference_floor(&reference, |_, _| true);
    let spent = start.elapsed().as_secs_f64();
    let share = ((args.budget - spent) / n_curves as f64).max(0.0);
    eprintln!("{label}; its noise floor relMSE {floor:.3e}; {n_curves} curves, {share:.1} s each");

    let mut runs: Vec<Run> = Vec::new();
    let base = desc.photons.clone();
    // llvmpipe compiles a kernel at its first dispatch: a small render of
    // each integrator first, so that no rung's seconds include it.
    for b in backends.iter().filter(|b| b.gpu.is_some()) {
        let ctx = b.gpu.expect("a GPU backend");
        if integrators.contains(&IntegratorChoice::Path) {
            let mut r = PathRenderer::new(ctx, &scene, &Features::of_scene(&scene)).map_err(|e| (1, e.to_string()))?;
            r.render(0, 1, &|_| {}).map_err(|e| (1, e.to_string()))?;
        }
        if integrators.contains(&IntegratorChoice::Photon) {
            let s = PhotonSettings { passes: 1, count: 1000, gather_rays: 1, ..base.clone() };
            render_photon_gpu(ctx, &scene, &s, &|_| {}).map_err(|e| (1, e.to_string()))?;
        }
    }
    for b in &backends {
        for &integ in &integrators {
            match integ {
                IntegratorChoice::Path => {
                    let mut gpu = match b.gpu {
                        Some(c) => Some(PathRenderer::new(c, &scene, &Features::of_scene(&scene)).map_err(|e| (1, e.to_string()))?),
                        None => None,
                    };
                    let mut acc = Accum::new(w, h, 0, 0);
                    let t = Instant::now();
                    let mut spp = 16u32;
                    loop {
                        path_more(&scene, &mut gpu, &mut acc, spp, args.threads).map_err(|e| (1, e))?;
                        let total = t.elapsed().as_secs_f64();
                        let film = acc.to_film();
                        let m = metrics(&film.mean(), &reference, args.crop);
                        eprintln!("  path tracer, {}: {spp} spp, {total:.2} s, relMSE {:.3e}", b.name, m.rel_mse);
                        runs.push(Run {
                            integrator: "path",
                            backend: b.name,
                            device: b.device.clone(),
                            ladder: "spp".into(),
                            spp,
                            passes: 0,
                            photons_per_pass: 0,
                            gather_rays: 0,
                            seed: scene.frame.seed,
                            times: Times { camera: total, total, ..Default::default() },
                            metrics: m,
                        });
                        // The next rung doubles the samples: about twice the time.
                        if 2.0 * total > share || spp >= 1 << 19 {
                            break;
                        }
                        spp *= 2;
                    }
                }
                IntegratorChoice::Photon => {
                    for (ladder, factor) in [("passes", 1u32), ("passes, 4x photons", 4)] {
                        let curve_start = Instant::now();
                        let mut passes = 1u32;
                        loop {
                            let s = PhotonSettings { passes, count: base.count.saturating_mul(factor), ..base.clone() };
                            let (film, st) = photon_run(b, &scene, &s, args.threads).map_err(|e| (1, e))?;
                            let m = metrics(&film.mean(), &reference, args.crop);
                            let times = photon_times(&st);
                            eprintln!("  photon mapper ({ladder}), {}: {passes} passes of {} photons, {:.2} s, relMSE {:.3e}", b.name, s.count, times.total, m.rel_mse);
                            runs.push(Run {
                                integrator: "photon",
                                backend: b.name,
                                device: b.device.clone(),
                                ladder: ladder.into(),
                                spp: passes * s.gather_rays,
                                passes,
                                photons_per_pass: s.count,
                                gather_rays: s.gather_rays,
                                seed: scene.frame.seed,
                                times,
                                metrics: m,
                            });
                            // The next rung (twice the passes) takes about twice this one.
                            let used = curve_start.elapsed().as_secs_f64();
                            if used + 2.0 * times.total > share || passes >= 1 << 12 {
                                break;
                            }
                            passes *= 2;
                        }
                    }
                }
            }
        }
    }

    let csv = args.output.join("converge.csv");
    std::fs::write(&csv, to_csv(&runs, &label)).map_err(|e| (1, format!("cannot write `{}`: {e}", csv.display())))?;
    let svg = args.output.join("converge.svg");
    let devices: Vec<String> = backends.iter().map(|b| format!("{}: {}", b.name, b.device)).collect();
    let against = match &args.reference {
        Some(p) => format!("against {}", p.display()),
        None => "against a path-traced reference made here".into(),
    };
    let title = format!("{} at {w}x{h}: relMSE {against}", args.scene.display());
    plot::write_svg(&svg, &runs, floor, &title, &devices.join("; ")).map_err(|e| (1, e))?;

    println!("{label}");
    println!("noise floor of the reference: relMSE {floor:.3e}");
    for t in TARGETS {
        let all = reach_times(&runs, t);
        if all.is_empty() {
            println!("relMSE {t}: not reached within the budget");
        } else {
            println!("relMSE {t}: {}", all.iter().map(|(c, s)| format!("{c} in {s:.2} s")).collect::<Vec<_>>().join(", "));
        }
    }
    for c in &curves(&runs) {
        let pts: Vec<(f64, f64)> = runs.iter().filter(|r| &r.curve() == c).map(|r| (r.times.total, r.metrics.rel_mse)).collect();
        match fit_slope(&pts) {
            Some(k) => println!("slope of {c}: error ∝ time^{k:.2} (−1 unbiased; shallower where bias dominates)"),
            None => println!("slope of {c}: fewer than two runs with positive error"),
        }
    }
    println!("wrote {}, {} ({} runs, {:.1} s in all)", csv.display(), svg.display(), runs.len(), start.elapsed().as_secs_f64());
    Ok(())
}
