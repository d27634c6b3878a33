//! Command-line interface. Exit codes: 0 success, 2 user error (bad scene,
//! bad option, unavailable backend, a scene too large for the chosen GPU),
//! 1 failure while rendering or writing.

use std::io::IsTerminal;
use std::path::PathBuf;

use clap::{Parser, Subcommand, ValueEnum};
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use liar_gpu::cpu::{render_cpu, RenderStats};
use liar_gpu::gpu::context::adapter_filter;
use liar_gpu::gpu::{render_gpu, GpuContext, GpuError};
use liar_gpu::image_io::write_output;
use liar_gpu::scene::{load_scene, Backend, SceneError, MAX_SPP};
use liar_gpu::scene_data::build_scene;

#[derive(Parser)]
#[command(name = "liar-gpu", version, about = "A physically based GPU renderer with a CPU reference twin")]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand)]
enum Command {
    /// Render a TOML scene to EXR (linear float) and/or PNG (sRGB).
    Render(RenderArgs),
    /// Compare two EXRs written by liar-gpu statistically (per pixel, per
    /// tile, whole image); exit code 1 when they disagree.
    Compare {
        a: PathBuf,
        b: PathBuf,
        /// Tile side in pixels for the tile-mean test.
        #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=4096))]
        tile: u32,
    },
    /// List GPU adapters, the one that would be chosen, its limits and features.
    Info {
        /// Choose the adapter whose name contains this (case-insensitive);
        /// default: $LIAR_ADAPTER, else a real GPU first, then lavapipe.
        #[arg(long)]
        adapter: Option<String>,
    },
}

#[derive(clap::Args)]
struct RenderArgs {
    /// The scene file (see docs/scene-format.md).
    scene: PathBuf,
    /// Output file; format from the extension (.exr or .png). Repeatable.
    /// Overrides the scene's `render.output`.
    #[arg(short, long = "output")]
    output: Vec<PathBuf>,
    /// Samples per pixel (overrides `render.spp`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    spp: Option<u32>,
    /// RNG seed (overrides `render.seed`).
    #[arg(long)]
    seed: Option<u32>,
    /// Integrator (overrides `render.integrator`).
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// Backend (overrides `render.backend`).
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    /// CPU worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// GPU adapter: a substring of its name (default: $LIAR_ADAPTER, else a
    /// real GPU first, then lavapipe). See `liar-gpu info`.
    #[arg(long)]
    adapter: Option<String>,
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Path,
}

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Auto,
    Cpu,
    Gpu,
}

pub fn run() -> i32 {
    let cli = match Cli::try_parse() {
        Ok(c) => c,
        Err(e) => {
            let code = if e.use_stderr() { 2 } else { 0 };
            let _ = e.print();
            return code;
        }
    };
    match cli.command {
        Command::Render(args) => render(args),
        Command::Compare { a, b, tile } => compare(&a, &b, tile),
        Command::Info { adapter } => {
            print!("{}", liar_gpu::gpu::adapter_report(adapter_filter(adapter.as_deref()).as_deref()));
            0
        }
    }
}

fn user_error(e: &SceneError) -> i32 {
    eprintln!("{e}");
    2
}

fn render(args: RenderArgs) -> i32 {
    let mut desc = match load_scene(&args.scene) {
        Ok(d) => d,
        Err(e) => return user_error(&e),
    };
    if let Some(s) = args.spp {
        desc.render.spp = s;
    }
    if let Some(s) = args.seed {
        desc.render.seed = s;
    }
    if let Some(IntegratorArg::Path) = args.integrator {
        desc.render.integrator = liar_gpu::scene::Integrator::Path;
    }
    if let Some(b) = args.backend {
        desc.render.backend = match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
        };
    }
    if !args.output.is_empty() {
        for o in &args.output {
            if let Err(e) = liar_gpu::scene::check_output_ext(&o.to_string_lossy()) {
                eprintln!("error: {e}\n   = expected a file name ending in .exr or .png");
                return 2;
            }
        }
        desc.render.outputs = args.output.clone();
    }
    let filter = adapter_filter(args.adapter.as_deref());
    let gpu = match desc.render.backend {
        Backend::Cpu => None,
        Backend::Gpu => match GpuContext::new(filter.as_deref()) {
            Ok(ctx) => Some(ctx),
            Err(e) => {
                eprintln!("error: --backend gpu: {e}");
                return 2;
            }
        },
        Backend::Auto => match GpuContext::new(filter.as_deref()) {
            Ok(ctx) => Some(ctx),
            Err(e) => {
                eprintln!("note: rendering on the CPU: {e}");
                None
            }
        },
    };
    let scene = build_scene(&desc);
    let (w, h, spp) = (desc.camera.width, desc.camera.height, desc.render.spp);
    let bar = progress_bar(w as u64 * h as u64 * spp as u64);
    let threads = args.threads.map(|t| t as usize);
    let cpu = |bar: &ProgressBar| match render_cpu(&scene, 0, spp, threads, &|n| bar.inc(n)) {
        Ok((f, s)) => {
            let t = threads.unwrap_or_else(rayon::current_num_threads);
            Ok((f, RenderStats { samples: s.samples, rays: s.rays, seconds: s.seconds }, format!("cpu ({t} threads)")))
        }
        Err(e) => Err((1, e)),
    };
    let result = match &gpu {
        None => cpu(&bar),
        Some(ctx) => match render_gpu(ctx, &scene, 0, spp, &|n| bar.inc(n)) {
            Ok((f, s)) => {
                let gpu_time = s.gpu_seconds.map(|g| format!(", {g:.2} s GPU time")).unwrap_or_default();
                let dev = format!("gpu ({}{gpu_time}, {} dispatches)", ctx.info.name, s.dispatches);
                Ok((f, RenderStats { samples: s.samples, rays: s.rays, seconds: s.seconds }, dev))
            }
            // With --backend auto, a scene the device cannot hold goes to the CPU.
            Err(e @ GpuError::TooLarge { .. }) if desc.render.backend == Backend::Auto => {
                bar.suspend(|| eprintln!("note: rendering on the CPU: {e}"));
                bar.reset();
                cpu(&bar)
            }
            Err(e @ GpuError::TooLarge { .. }) => Err((2, format!("--backend gpu: {e}; use --backend cpu or auto"))),
            Err(e) => Err((1, format!("GPU render failed: {e}"))),
        },
    };
    let (film, stats, device) = match result {
        Ok(r) => r,
        Err((code, e)) => {
            bar.finish_and_clear();
            eprintln!("error: {e}");
            return code;
        }
    };
    bar.finish_and_clear();
    for out in &desc.render.outputs {
        if let Err(e) = write_output(out, &film) {
            eprintln!("error: {e}");
            return 1;
        }
    }
    let outs: Vec<String> = desc.render.outputs.iter().map(|p| p.display().to_string()).collect();
    eprintln!(
        "{w}x{h}, {spp} spp, {:.2} s wall on {device}: {:.3} M samples/s, {:.3} M rays/s -> {}",
        stats.seconds,
        stats.samples as f64 / stats.seconds / 1e6,
        stats.rays as f64 / stats.seconds / 1e6,
        outs.join(", ")
    );
    if !film.all_finite_non_negative() {
        eprintln!("warning: the image has non-finite or negative values");
    }
    0
}

fn progress_bar(total: u64) -> ProgressBar {
    let target = if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
    let bar = ProgressBar::with_draw_target(Some(total), target);
    bar.set_style(
        ProgressStyle::with_template("{bar:40} {percent:>3}% {human_pos}/{human_len} samples, {elapsed} elapsed, ETA {eta}")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    bar
}

fn compare(a: &std::path::Path, b: &std::path::Path, tile: u32) -> i32 {
    let load = |p: &std::path::Path| -> Result<liar_gpu::stats::Estimate, String> {
        let (w, h, mean, var) = liar_gpu::image_io::read_exr(p)?;
        let var = var.ok_or_else(|| format!("`{}` has no variance channels (not written by liar-gpu?)", p.display()))?;
        let spp = liar_gpu::image_io::read_exr_spp(p).unwrap_or(0);
        Ok(liar_gpu::stats::Estimate { width: w, height: h, spp, mean, var_of_mean: var })
    };
    let (ea, eb) = match (load(a), load(b)) {
        (Ok(x), Ok(y)) => (x, y),
        (Err(e), _) | (_, Err(e)) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if (ea.width, ea.height) != (eb.width, eb.height) {
        eprintln!("error: image sizes differ: {}x{} vs {}x{}", ea.width, ea.height, eb.width, eb.height);
        return 2;
    }
    let c = liar_gpu::stats::compare(&ea, &eb, tile);
    println!("{c}");
    println!("{}", if c.pass() { "agree" } else { "DISAGREE" });
    if c.pass() { 0 } else { 1 }
}
