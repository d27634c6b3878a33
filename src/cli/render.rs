//! `liar-gpu render`: options, backend choice, the integrators, outputs and
//! the summary.

use std::io::IsTerminal;
use std::path::{Path, PathBuf};

use clap::ValueEnum;
use indicatif::{ProgressBar, ProgressDrawTarget, ProgressStyle};

use liar_gpu::cpu::photon::{render_photon_cpu_with, PhotonStats};
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::cpu::render_cpu_exact;
use liar_gpu::farm::{
    self,
    part::{write_part, Part, PartHeader},
    shard::{parse_shard, shard_range, Shard},
};
use liar_gpu::film::{Accum, Film, SAMPLE_BLOCK};
use liar_gpu::gpu::context::{adapter_filter, best_adapter};
use liar_gpu::gpu::photon_pass::render_photon_gpu_with;
use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::path_pass::{render_gpu_exact, PathRenderer};
use liar_gpu::progressive::{render_progressive, PhotonStopper, Reached, StopReason, StopRule};
use liar_gpu::gpu::{GpuContext, GpuError};
use liar_gpu::image_io::write_output_with;
use liar_gpu::preview::{Preview, PreviewHook};
use liar_gpu::scene::{load_scene, Backend, Integrator, SceneDesc, MAX_PHOTONS, MAX_SPP};
use liar_gpu::scene_data::{build_scene, SceneData};

#[derive(clap::Args)]
pub struct RenderArgs {
    /// The scene file (see docs/scene-format.md), or a glTF 2.0 file (`.gltf`, `.glb`).
    scene: PathBuf,
    /// Output file; format from the extension (.exr, .png or .pfm). Repeatable.
    /// Overrides the scene's `render.output`.
    #[arg(short, long = "output")]
    output: Vec<PathBuf>,
    /// Samples per pixel (overrides `render.spp`; path tracer only: the
    /// photon integrator takes passes × gather rays).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_SPP as i64))]
    spp: Option<u32>,
    /// RNG seed (overrides `render.seed`).
    #[arg(long)]
    seed: Option<u32>,
    /// Integrator (overrides `render.integrator`).
    #[arg(long, value_enum)]
    integrator: Option<IntegratorArg>,
    /// Backend (overrides `render.backend`). `auto`: a hardware GPU if there
    /// is one, else the CPU; lavapipe only with `gpu` or `--adapter`.
    #[arg(long, value_enum)]
    backend: Option<BackendArg>,
    /// CPU worker threads (default: all cores).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=1024))]
    threads: Option<u32>,
    /// GPU adapter: a substring of its name (default: $LIAR_ADAPTER, else a
    /// real GPU first, then lavapipe). See `liar-gpu info`.
    #[arg(long)]
    adapter: Option<String>,
    /// Photon paths per pass (overrides `photons.count`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=MAX_PHOTONS as i64))]
    photons: Option<u32>,
    /// Progressive photon passes (overrides `photons.passes`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    passes: Option<u32>,
    /// Camera samples per pixel and pass, one gather ray each (overrides
    /// `photons.gather_rays`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(1..=65536))]
    gather_rays: Option<u32>,
    /// Importance-driven photon emission: photons steered towards what the
    /// camera sees (overrides `photons.importance`; docs/photon-mapping.md).
    #[arg(long, value_name = "on|off", value_parser = ["on", "off"])]
    photon_importance: Option<String>,
    /// Render only shard I of N (sample indices I·spp/N .. (I+1)·spp/N, in
    /// whole blocks of 16) and write a part file for `liar-gpu merge`.
    /// `auto/N` takes I from $JOB_COMPLETION_INDEX (Kubernetes Indexed Job)
    /// or $SLURM_ARRAY_TASK_ID (Slurm array). `-o` is then the part file
    /// (`.part`) or a directory for it (default: the current directory).
    #[arg(long, value_name = "I/N")]
    shard: Option<String>,
    /// Render progressively until this many seconds are spent (path
    /// tracer; whole blocks of 16 samples, none started that would overrun;
    /// --spp, if given, still bounds it). The image is the one `--spp N`
    /// gives for the N reached.
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    time: Option<f64>,
    /// Render progressively until the image's own estimated relMSE (its
    /// variance, not its bias) is at most E (path tracer; --spp, if given,
    /// still bounds it).
    #[arg(long, value_name = "E", value_parser = positive_error)]
    until_error: Option<f64>,
    /// Print the render plan and exit without rendering: the effects the
    /// scene calls for (with file:line:col), the passes that run, the
    /// compiled GPU features and CPU paths, the buffers and the memory
    /// against the device's limits. `--explain=json`: one JSON object
    /// (schema: docs/explain.md).
    #[arg(long, value_enum, value_name = "FORMAT", num_args = 0..=1, require_equals = true, default_missing_value = "text")]
    explain: Option<ExplainFormat>,
    /// Exposure of the PNG outputs in stops (the image times 2^EV; the EXR
    /// stays linear). Overrides the scene's `render.exposure`.
    #[arg(long, value_name = "EV", allow_hyphen_values = true, value_parser = exposure_stops)]
    exposure: Option<f32>,
    /// Tone curve of the PNG outputs: clamp, aces or agx (the EXR stays
    /// linear). Overrides the scene's `render.tonemap`.
    #[arg(long, value_enum, value_name = "CURVE")]
    tonemap: Option<TonemapArg>,
    /// How a camera sample's first dimensions are drawn: sobol (scrambled
    /// Sobol sequences over each pixel's samples, less noise) or
    /// independent (every dimension hashed: the image's variance estimate
    /// is then exact, for references). Overrides the scene's `render.sampler`
    #[arg(long, value_enum, value_name = "SAMPLER")]
    sampler: Option<SamplerArg>,
    /// Rewrite the PNG output every SECONDS while rendering (write, then
    /// rename), to watch the render in any image viewer: after each chunk
    /// of samples (path tracer) or each pass (photon mapper).
    #[arg(long, value_name = "SECONDS", value_parser = positive_seconds)]
    preview_every: Option<f64>,
    /// AOV layers for denoisers and compositors, comma-separated: albedo,
    /// normal, depth, position (overrides `render.aovs`). Channels of the
    /// EXR output, files next to a PFM output (docs/aovs.md).
    #[arg(long, value_delimiter = ',', value_name = "LAYERS", value_parser = aov_name)]
    aov: Option<Vec<liar_gpu::integrator::aov::AovKind>>,
}

fn aov_name(s: &str) -> Result<liar_gpu::integrator::aov::AovKind, String> {
    use liar_gpu::integrator::aov::AovKind;
    AovKind::from_name(s).ok_or_else(|| format!("unknown AOV `{s}`: one of {}", AovKind::NAMES.join(", ")))
}

#[derive(Clone, Copy, ValueEnum)]
enum TonemapArg {
    Clamp,
    Aces,
    Agx,
}

#[derive(Clone, Copy, ValueEnum)]
enum SamplerArg {
    Sobol,
    Independent,
}

fn exposure_stops(s: &str) -> Result<f32, String> {
    match s.parse::<f32>() {
        Ok(v) if v.is_finite() && v.abs() <= 64.0 => Ok(v),
        _ => Err(format!("`{s}` is not a number of stops in [-64, 64]")),
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum ExplainFormat {
    Text,
    Json,
}

fn positive_seconds(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 && v <= 1e7 => Ok(v),
        _ => Err(format!("`{s}` is not a number of seconds in (0, 1e7]")),
    }
}

fn positive_error(s: &str) -> Result<f64, String> {
    match s.parse::<f64>() {
        Ok(v) if v.is_finite() && v > 0.0 => Ok(v),
        _ => Err(format!("`{s}` is not a relMSE > 0 (e.g. 0.002)")),
    }
}

#[derive(Clone, Copy, ValueEnum)]
enum IntegratorArg {
    Path,
    Photon,
}

#[derive(Clone, Copy, ValueEnum)]
enum BackendArg {
    Auto,
    Cpu,
    Gpu,
}

/// Applies the command line's overrides to the scene's settings.
fn apply(args: &RenderArgs, desc: &mut SceneDesc) -> Result<(), String> {
    if let Some(s) = args.spp {
        desc.render.spp = s;
    }
    if let Some(s) = args.seed {
        desc.render.seed = s;
    }
    if let Some(e) = args.exposure {
        desc.render.tone.exposure = e;
    }
    if let Some(a) = &args.aov {
        let mut a = a.clone();
        a.sort();
        a.dedup();
        desc.render.aovs = a;
    }
    if let Some(s) = args.sampler {
        desc.render.sampler = match s {
            SamplerArg::Sobol => liar_gpu::scene::Sampler::Sobol,
            SamplerArg::Independent => liar_gpu::scene::Sampler::Independent,
        };
    }
    if let Some(t) = args.tonemap {
        desc.render.tone.curve = match t {
            TonemapArg::Clamp => liar_gpu::tonemap::Curve::Clamp,
            TonemapArg::Aces => liar_gpu::tonemap::Curve::Aces,
            TonemapArg::Agx => liar_gpu::tonemap::Curve::Agx,
        };
    }
    match args.integrator {
        Some(IntegratorArg::Path) => desc.render.integrator = Integrator::Path,
        Some(IntegratorArg::Photon) => desc.render.integrator = Integrator::Photon,
        None => {}
    }
    if let Some(b) = args.backend {
        desc.render.backend = match b {
            BackendArg::Auto => Backend::Auto,
            BackendArg::Cpu => Backend::Cpu,
            BackendArg::Gpu => Backend::Gpu,
        };
    }
    let p = &mut desc.photons;
    p.count = args.photons.unwrap_or(p.count);
    p.passes = args.passes.unwrap_or(p.passes);
    p.gather_rays = args.gather_rays.unwrap_or(p.gather_rays);
    if let Some(on) = &args.photon_importance {
        p.importance = on == "on";
    }
    if p.passes as u64 * p.gather_rays as u64 > MAX_SPP as u64 {
        return Err(format!("error: --passes × --gather-rays = {} samples per pixel; at most {MAX_SPP}", p.passes as u64 * p.gather_rays as u64));
    }
    if (args.time.is_some() || args.until_error.is_some()) && args.shard.is_some() {
        return Err("error: --time and --until-error do not apply to a shard: a shard renders its exact range of samples".into());
    }
    if args.shard.is_some() {
        return Ok(());
    }
    if !args.output.is_empty() {
        for o in &args.output {
            liar_gpu::scene::check_output_ext(&o.to_string_lossy()).map_err(|e| format!("error: {e}\n   = expected a file name ending in .exr, .png or .pfm"))?;
        }
        desc.render.outputs = args.output.clone();
    }
    let from_scene = args.output.is_empty();
    for o in &desc.render.outputs {
        if let Err(e) = check_writable(o) {
            // The scene's own `render.output`: point at it in the file.
            if let Some(located) = from_scene.then(|| locate_output(&args.scene, o, &e)).flatten() {
                return Err(located);
            }
            return Err(format!("error: {e}"));
        }
    }
    Ok(())
}

/// `message` as a located scene error at the string `path` in the scene
/// file's `output` (None when it cannot be found there).
fn locate_output(scene: &Path, path: &Path, message: &str) -> Option<String> {
    let text = std::fs::read_to_string(scene).ok()?;
    let key = text.find("output")?;
    let name = path.to_string_lossy();
    let at = ["\"", "'"].iter().filter_map(|q| text[key..].find(&format!("{q}{name}{q}")).map(|i| key + i)).min()?;
    let e = liar_gpu::scene::SceneError::at(scene, &text, at..at + name.len() + 2, message).expected("a file in an existing, writable directory (or -o)");
    Some(e.to_string())
}

/// Refuses a scene whose buffers and film the host cannot hold, before
/// building them (its meshes are read by now: each was checked as it was).
fn check_memory(desc: &SceneDesc) -> Result<(), String> {
    use liar_gpu::limits::{check, human, BYTES_PER_PIXEL, BYTES_PER_TRIANGLE};
    use liar_gpu::scene::Geometry;
    let tris = |shapes: &[liar_gpu::scene::ShapeDesc]| -> u64 {
        shapes.iter().map(|s| if let Geometry::Triangles { indices, .. } = &s.geometry { indices.len() as u64 } else { 1 }).sum()
    };
    let triangles = tris(&desc.shapes) + desc.objects.iter().map(|(_, s)| tris(s)).sum::<u64>();
    let pixels = desc.camera.width as u64 * desc.camera.height as u64;
    let photons = if desc.render.integrator == Integrator::Photon {
        desc.photons.count as u64 * liar_gpu::plan::PHOTON_STORES_PER_PATH * liar_gpu::gpu::photon_buffers::PHOTON_BYTES * 3
    } else {
        0
    };
    let need = triangles * BYTES_PER_TRIANGLE + pixels * BYTES_PER_PIXEL + photons;
    check(&format!("rendering it ({triangles} triangles: {}; {}x{} pixels: {}; photons: {})", human(triangles * BYTES_PER_TRIANGLE), desc.camera.width, desc.camera.height, human(pixels * BYTES_PER_PIXEL), human(photons)), need)
}

/// Refuses an output that cannot be written, before any rendering.
fn check_writable(path: &Path) -> Result<(), String> {
    let dir = path.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    if !dir.is_dir() {
        return Err(format!("cannot write `{}`: directory `{}` does not exist", path.display(), dir.display()));
    }
    if path.is_dir() {
        return Err(format!("cannot write `{}`: it is a directory", path.display()));
    }
    // An output that is not there yet is never created here, not even for
    // a moment: a viewer (or a test) watching for it would read an empty
    // file. A probe beside it asks the directory instead.
    let probe = if path.exists() {
        path.to_path_buf()
    } else {
        path.with_file_name(format!(".{}.probe", path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_default()))
    };
    match std::fs::OpenOptions::new().append(true).create(true).open(&probe) {
        Ok(_) => {
            if probe != path {
                let _ = std::fs::remove_file(&probe);
            }
            Ok(())
        }
        Err(e) => Err(format!("cannot write `{}`: {e}", path.display())),
    }
}

/// The GPU to render on, or `None` for the CPU backend (with the note to print).
fn choose_gpu(backend: Backend, filter: Option<&str>) -> Result<(Option<GpuContext>, Option<String>), String> {
    match backend {
        Backend::Cpu => Ok((None, None)),
        Backend::Gpu => GpuContext::new(filter).map(|c| (Some(c), None)).map_err(|e| format!("--backend gpu: {e}")),
        // A named adapter is asked for: it must exist.
        Backend::Auto if filter.is_some() => GpuContext::new(filter).map(|c| (Some(c), None)).map_err(|e| format!("--adapter: {e}")),
        Backend::Auto => match best_adapter() {
            None => Ok((None, Some(format!("rendering on the CPU: {}", GpuError::NoAdapter)))),
            Some(info) if info.device_type == wgpu::DeviceType::Cpu => Ok((
                None,
                Some(format!("rendering on the CPU backend: the only GPU adapter is a software one ({}), slower than the CPU backend on the same cores; --backend gpu uses it", info.name)),
            )),
            Some(_) => match GpuContext::new(None) {
                Ok(c) => Ok((Some(c), None)),
                Err(e) => Ok((None, Some(format!("rendering on the CPU: {e}")))),
            },
        },
    }
}

struct Rendered {
    film: Film,
    /// The exact sums (path tracer), for part files.
    accum: Option<Accum>,
    /// The backend as part files name it.
    backend: String,
    samples: u64,
    rays: u64,
    seconds: f64,
    device: String,
    photons: Option<PhotonStats>,
    /// What a progressive render reached (`--time`, `--until-error`, Ctrl-C).
    reached: Option<Reached>,
}

fn progressive_result(acc: Accum, reached: Reached, backend: String, device: String) -> Rendered {
    let (w, h) = (acc.width as u64, acc.height as u64);
    let rays = acc.total_rays();
    Rendered { film: acc.to_film(), accum: Some(acc), backend, samples: w * h * reached.spp as u64, rays, seconds: reached.seconds, device, photons: None, reached: Some(reached) }
}

/// Renders path-tracer samples `range.0 .. range.1` (the whole image
/// without `--shard`) or the photon integrator.
fn run_cpu(desc: &SceneDesc, scene: &SceneData, range: (u32, u32), stop: Option<StopRule>, threads: Option<usize>, bar: &ProgressBar, preview: &mut Option<Preview>) -> Result<Rendered, (i32, String)> {
    let t = threads.unwrap_or_else(rayon::current_num_threads);
    let device = format!("cpu ({t} threads)");
    let backend = farm::cpu_backend_name();
    match (desc.render.integrator, stop) {
        (Integrator::Path, Some(rule)) => {
            let (acc, reached) = render_progressive(scene.frame.width, scene.frame.height, range.0, rule, &mut |s0, n| {
                let part = render_cpu_exact(scene, s0, n, threads, &|k| bar.inc(k)).map(|r| r.0)?;
                if let Some(p) = preview.as_mut() {
                    p.add_chunk(&part);
                }
                Ok(part)
            })
            .map_err(|e| (1, e))?;
            Ok(progressive_result(acc, reached, backend, device))
        }
        (Integrator::Path, None) => {
            let (acc, s) = render_cpu_exact(scene, range.0, range.1 - range.0, threads, &|n| bar.inc(n)).map_err(|e| (1, e))?;
            Ok(Rendered { film: acc.to_film(), accum: Some(acc), backend, samples: s.samples, rays: s.rays, seconds: s.seconds, device, photons: None, reached: None })
        }
        // Never a shard (plan_shard refuses it), so always under a rule.
        (Integrator::Photon, rule) => {
            let rule = rule.unwrap_or(StopRule { max_spp: desc.photons.passes, seconds: None, rel_mse: None });
            let settings = PhotonSettings { passes: rule.max_spp, ..desc.photons.clone() };
            let mut stopper = PhotonStopper::new(rule);
            let (film, s) = match preview.as_mut() {
                Some(p) => render_photon_cpu_with(scene, &settings, threads, &|n| bar.inc(n), Some(&mut PreviewHook { inner: &mut stopper, preview: p })),
                None => render_photon_cpu_with(scene, &settings, threads, &|n| bar.inc(n), Some(&mut stopper)),
            }
            .map_err(|e| (1, e))?;
            let reached = stopper.reached(&film, s.seconds);
            Ok(Rendered { film, accum: None, backend, samples: s.samples, rays: s.rays, seconds: s.seconds, device, photons: Some(s), reached: Some(reached) })
        }
    }
}

fn run_gpu(desc: &SceneDesc, scene: &SceneData, range: (u32, u32), stop: Option<StopRule>, ctx: &GpuContext, bar: &ProgressBar, preview: &mut Option<Preview>) -> Result<Rendered, GpuError> {
    let backend = farm::gpu_backend_name(&ctx.info);
    match (desc.render.integrator, stop) {
        (Integrator::Path, Some(rule)) => {
            let mut renderer = PathRenderer::new(ctx, scene, &Features::of_scene(scene))?;
            let (acc, reached) = render_progressive(scene.frame.width, scene.frame.height, range.0, rule, &mut |s0, n| {
                let part = renderer.render(s0, n, &|k| bar.inc(k)).map(|r| r.0)?;
                if let Some(p) = preview.as_mut() {
                    p.add_chunk(&part);
                }
                Ok(part)
            })?;
            Ok(progressive_result(acc, reached, backend, format!("gpu ({})", ctx.device_label())))
        }
        (Integrator::Path, None) => {
            let (acc, s) = render_gpu_exact(ctx, scene, &Features::of_scene(scene), range.0, range.1 - range.0, &|n| bar.inc(n))?;
            let gpu_time = s.gpu_seconds.map(|g| format!(", {g:.2} s GPU time")).unwrap_or_default();
            let device = format!("gpu ({}{gpu_time}, {} dispatches)", ctx.device_label(), s.dispatches);
            Ok(Rendered { film: acc.to_film(), accum: Some(acc), backend, samples: s.samples, rays: s.rays, seconds: s.seconds, device, photons: None, reached: None })
        }
        (Integrator::Photon, rule) => {
            let rule = rule.unwrap_or(StopRule { max_spp: desc.photons.passes, seconds: None, rel_mse: None });
            let settings = PhotonSettings { passes: rule.max_spp, ..desc.photons.clone() };
            let mut stopper = PhotonStopper::new(rule);
            let (film, s) = match preview.as_mut() {
                Some(p) => render_photon_gpu_with(ctx, scene, &settings, &|n| bar.inc(n), Some(&mut PreviewHook { inner: &mut stopper, preview: p })),
                None => render_photon_gpu_with(ctx, scene, &settings, &|n| bar.inc(n), Some(&mut stopper)),
            }?;
            let reached = stopper.reached(&film, s.seconds);
            let device = format!("gpu ({})", ctx.device_label());
            Ok(Rendered { film, accum: None, backend, samples: s.samples, rays: s.rays, seconds: s.seconds, device, photons: Some(s), reached: Some(reached) })
        }
    }
}

/// The shard to render and the part file to write, checked before rendering.
struct ShardPlan {
    shard: Shard,
    range: (u32, u32),
    path: PathBuf,
}

fn plan_shard(args: &RenderArgs, desc: &SceneDesc, spec: &str) -> Result<ShardPlan, String> {
    let shard = parse_shard(spec, &|k| std::env::var(k).ok())?;
    if desc.render.integrator == Integrator::Photon {
        return Err("--shard: the photon integrator cannot be sharded yet (its progressive passes would be the shards, and their merge is not built); render it on one machine, or shard the path tracer".into());
    }
    if !desc.render.aovs.is_empty() {
        return Err("--shard: AOV layers are not written to part files; render them without --shard (they take one short pass of camera rays)".into());
    }
    let range = shard_range(desc.render.spp, shard.index, shard.count)?;
    let stem = args.scene.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_else(|| "scene".into());
    let default_name = format!("{stem}.shard-{}-of-{}.part", shard.index, shard.count);
    let path = match args.output.as_slice() {
        [] => PathBuf::from(default_name),
        [o] if o.is_dir() => o.join(default_name),
        // A directory that does not exist yet (`-o parts/`, or a name
        // without an extension): made, as a farm's first shard needs it.
        [o] if !o.exists() && (o.to_string_lossy().ends_with('/') || o.extension().is_none()) => {
            std::fs::create_dir_all(o).map_err(|e| format!("cannot create the directory `{}` for the part file: {e}", o.display()))?;
            o.join(default_name)
        }
        [o] if o.extension().is_some_and(|e| e == "part") => o.clone(),
        [o] => return Err(format!("--shard writes a part file: `-o {}` must end in .part or be an existing directory", o.display())),
        _ => return Err("--shard writes one part file: give at most one -o".into()),
    };
    check_writable(&path)?;
    Ok(ShardPlan { shard, range, path })
}

pub fn render(args: RenderArgs) -> i32 {
    let mut desc = match load_scene(&args.scene) {
        Ok(d) => d,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    if let Err(e) = apply(&args, &mut desc) {
        eprintln!("{e}");
        return 2;
    }
    let plan = match args.shard.as_deref().map(|spec| plan_shard(&args, &desc, spec)).transpose() {
        Ok(p) => p,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if let Some(p) = &plan {
        eprintln!(
            "shard {}/{} (index from {}): samples {} .. {} of {} -> {}",
            p.shard.index,
            p.shard.count,
            p.shard.source.describe(),
            p.range.0,
            p.range.1,
            desc.render.spp,
            p.path.display()
        );
    }
    if args.spp.is_some() && desc.render.integrator == Integrator::Photon {
        eprintln!("note: --spp does not apply to the photon integrator: it takes passes × gather rays samples per pixel (--passes, --gather-rays)");
    }
    let filter = adapter_filter(args.adapter.as_deref());
    if let Err(e) = check_memory(&desc) {
        eprintln!("error: `{}`: {e}", args.scene.display());
        return 2;
    }
    if let Some(format) = args.explain {
        let scene = build_scene(&desc);
        let source = std::fs::read_to_string(&args.scene).unwrap_or_default();
        // The device to check the plan against: the one --backend gpu
        // would use, when there is an adapter at all.
        let ctx = if desc.render.backend == Backend::Cpu { None } else { GpuContext::new(filter.as_deref()).ok() };
        let plan = liar_gpu::plan::plan(&desc, &scene, &source, ctx.as_ref());
        use std::io::Write;
        let text = match format {
            ExplainFormat::Text => plan.to_string(),
            ExplainFormat::Json => serde_json::to_string_pretty(&plan).expect("a plan serialises") + "\n",
        };
        let _ = std::io::stdout().lock().write_all(text.as_bytes());
        return 0;
    }
    let (gpu, note) = match choose_gpu(desc.render.backend, filter.as_deref()) {
        Ok(g) => g,
        Err(e) => {
            eprintln!("error: {e}");
            return 2;
        }
    };
    if let Some(n) = note {
        eprintln!("note: {n}");
    }
    let scene = build_scene(&desc);
    if scene.lights.is_empty() {
        eprintln!(
            "error: `{}` has no emitter and no sky, so it would render black: give a shape `emission = [r, g, b]`, add a [[lights]] entry or a [sky] (docs/scene-format.md)",
            args.scene.display()
        );
        return 2;
    }
    let (w, h) = (desc.camera.width, desc.camera.height);
    let range = plan.as_ref().map(|p| p.range).unwrap_or((0, desc.render.spp));
    let spp = match desc.render.integrator {
        Integrator::Path => range.1 - range.0,
        Integrator::Photon => desc.photons.passes * desc.photons.gather_rays,
    };
    // The path tracer renders progressively (whole blocks of samples, the
    // same bits as one pass), so that --time, --until-error and Ctrl-C can
    // stop it; shards render their exact range.
    let open_ended = args.time.is_some() || args.until_error.is_some();
    // The photon integrator stops after whole passes; its `max_spp` is
    // the number of passes.
    let most = match desc.render.integrator {
        Integrator::Path if open_ended && args.spp.is_none() => MAX_SPP,
        Integrator::Path => desc.render.spp,
        Integrator::Photon if open_ended && args.passes.is_none() => (MAX_SPP / desc.photons.gather_rays.max(1)).clamp(1, 65536),
        Integrator::Photon => desc.photons.passes,
    };
    let stop = plan.is_none().then_some(StopRule { max_spp: most, seconds: args.time, rel_mse: args.until_error });
    // The live preview rewrites the first PNG output.
    let mut preview = match args.preview_every {
        None => None,
        Some(every) => match desc.render.outputs.iter().find(|o| o.extension().is_some_and(|e| e.eq_ignore_ascii_case("png"))) {
            Some(png) if plan.is_none() => Some(Preview::new(png.clone(), every, desc.render.tone)),
            Some(_) => {
                eprintln!("error: --preview-every does not apply to a shard (it writes a part file)");
                return 2;
            }
            None => {
                eprintln!("error: --preview-every rewrites the PNG output, and this render writes none: add -o NAME.png");
                return 2;
            }
        },
    };
    liar_gpu::progressive::set_cancellable(stop.is_some());
    // Ctrl-C or SIGTERM: a progressive render stops after the chunk in
    // progress and writes what it has (exit 130); anything else, or a
    // second signal, exits at once.
    let _ = ctrlc::set_handler(|| {
        if !liar_gpu::progressive::request_cancel() {
            eprintln!("\ninterrupted");
            std::process::exit(130);
        }
        eprintln!("\ninterrupted: stopping after the samples in progress (again to quit at once)");
    });
    let bar = if open_ended { spinner() } else { progress_bar(w as u64 * h as u64 * spp as u64) };
    let threads = args.threads.map(|t| t as usize);
    let result = match &gpu {
        None => run_cpu(&desc, &scene, range, stop, threads, &bar, &mut preview),
        Some(ctx) => match run_gpu(&desc, &scene, range, stop, ctx, &bar, &mut preview) {
            Ok(r) => Ok(r),
            // With --backend auto, a scene the device cannot hold goes to the CPU.
            Err(e @ (GpuError::TooLarge { .. } | GpuError::TooLargeSplit { .. } | GpuError::PhotonsTooLarge { .. })) if desc.render.backend == Backend::Auto => {
                bar.suspend(|| eprintln!("note: rendering on the CPU: {e}"));
                bar.reset();
                run_cpu(&desc, &scene, range, stop, threads, &bar, &mut preview)
            }
            Err(e @ (GpuError::TooLarge { .. } | GpuError::TooLargeSplit { .. } | GpuError::PhotonsTooLarge { .. })) => Err((2, format!("--backend gpu: {e}; or use --backend cpu"))),
            Err(e) => Err((1, format!("GPU render failed: {e}"))),
        },
    };
    bar.finish_and_clear();
    let mut r = match result {
        Ok(r) => r,
        Err((code, e)) => {
            eprintln!("error: {e}");
            return code;
        }
    };
    let outputs: Vec<PathBuf> = match &plan {
        Some(p) => {
            let accum = r.accum.take().expect("the path tracer keeps exact sums");
            let header = PartHeader {
                renderer: format!("liar-gpu {}", env!("CARGO_PKG_VERSION")),
                scene: args.scene.display().to_string(),
                scene_hash: farm::scene_hash(&scene, "path"),
                integrator: "path".into(),
                backend: r.backend.clone(),
                seed: desc.render.seed,
                width: w,
                height: h,
                max_depth: scene.frame.max_depth,
                spp: desc.render.spp,
                block: SAMPLE_BLOCK,
                shard_index: p.shard.index,
                shard_count: p.shard.count,
                shard_source: p.shard.source.describe().into(),
                sample_start: p.range.0,
                sample_end: p.range.1,
                seconds: r.seconds,
            };
            if let Err(e) = write_part(&p.path, &Part { header, accum }) {
                eprintln!("error: {e}");
                return 1;
            }
            vec![p.path.clone()]
        }
        None => {
            let aovs = match render_aovs(&desc, &scene, &gpu, spp) {
                Ok(a) => a,
                Err(e) => {
                    eprintln!("error: the AOV layers: {e}");
                    return 1;
                }
            };
            for out in &desc.render.outputs {
                if let Err(e) = write_output_with(out, &r.film, &desc.render.tone, aovs.as_ref().map(|a| (a, desc.render.aovs.as_slice()))) {
                    eprintln!("error: {e}");
                    return 1;
                }
            }
            desc.render.outputs.clone()
        }
    };
    if let Some(p) = &r.photons {
        print_passes(p);
    }
    if let Some(p) = &preview {
        eprintln!("preview: {} previews written", p.written);
    }
    let outs: Vec<String> = outputs.iter().map(|p| p.display().to_string()).collect();
    let spp = r.reached.map_or(spp, |x| x.spp);
    if let Some(x) = r.reached.filter(|x| open_ended || x.reason == StopReason::Cancelled) {
        let (what, noise) = match desc.render.integrator {
            Integrator::Path => (format!("{} spp", x.spp), "the image's variance, not its bias"),
            Integrator::Photon => (format!("{} passes ({} spp)", x.chunks, x.spp), "the spread between passes, not the bias of the radius"),
        };
        // A photon render stopped by Ctrl-C alone kept no per-pass images.
        let estimate = if x.rel_mse.is_finite() { format!(", estimated relMSE {:.3e} ({noise})", x.rel_mse) } else { String::new() };
        eprintln!("stopped by {}: {what}{estimate}, {:.2} s", x.reason.describe(), x.seconds);
    }
    eprintln!(
        "{w}x{h}, {spp} spp, {:.2} s wall on {}: {:.3} M samples/s, {:.3} M rays/s -> {}",
        r.seconds,
        r.device,
        r.samples as f64 / r.seconds / 1e6,
        r.rays as f64 / r.seconds / 1e6,
        outs.join(", ")
    );
    if !r.film.all_finite_non_negative() {
        eprintln!("warning: the image has non-finite or negative values");
    }
    if r.reached.is_some_and(|x| x.reason == StopReason::Cancelled) {
        return 130;
    }
    0
}

/// The AOV layers the scene asks for (none: `None`), on the render's
/// backend, from `spp` samples' worth of camera rays (`aov::aov_samples`).
fn render_aovs(desc: &SceneDesc, scene: &SceneData, gpu: &Option<GpuContext>, spp: u32) -> Result<Option<liar_gpu::integrator::aov::Aovs>, String> {
    use liar_gpu::integrator::aov::{aov_samples, aov_sums_cpu, Aovs};
    if desc.render.aovs.is_empty() {
        return Ok(None);
    }
    if !desc.render.outputs.iter().any(|o| o.extension().is_some_and(|e| e.eq_ignore_ascii_case("exr") || e.eq_ignore_ascii_case("pfm"))) {
        eprintln!("warning: AOV layers go into .exr and .pfm outputs, and this render writes neither");
        return Ok(None);
    }
    let n = aov_samples(spp as u64);
    let sums = match gpu {
        Some(ctx) => match liar_gpu::gpu::aov_pass::aov_sums_gpu(ctx, scene, n) {
            Ok(s) => s,
            // The render went to the CPU for the same reason (--backend auto).
            Err(GpuError::TooLarge { .. } | GpuError::TooLargeSplit { .. }) if desc.render.backend == Backend::Auto => aov_sums_cpu(scene, n),
            Err(e) => return Err(e.to_string()),
        },
        None => aov_sums_cpu(scene, n),
    };
    Ok(Some(Aovs::from_sums(&sums, n)))
}

/// A progress display for open-ended renders (`--time`, `--until-error`).
fn spinner() -> ProgressBar {
    let target = if std::io::stderr().is_terminal() { ProgressDrawTarget::stderr() } else { ProgressDrawTarget::hidden() };
    let bar = ProgressBar::with_draw_target(None, target);
    bar.set_style(ProgressStyle::with_template("{spinner} {human_pos} pixel-samples, {elapsed} elapsed").unwrap_or_else(|_| ProgressStyle::default_spinner()));
    bar
}

/// One line per photon pass (the first and last few when there are many).
fn print_passes(s: &PhotonStats) {
    let n = s.passes.len();
    for (k, p) in s.passes.iter().enumerate() {
        if n > 8 && (3..n - 2).contains(&k) {
            if k == 3 {
                eprintln!("  ... {} more passes", n - 5);
            }
            continue;
        }
        eprintln!(
            "pass {k}: photons {:.3} s, grids {:.3} s, records {:.3} s, gather {:.3} s; caustic {}, global {}, records {}; {:.1} MiB; r = {:.4}, caustic r = {:.4}",
            p.trace_seconds,
            p.grid_seconds,
            p.record_seconds,
            p.gather_seconds,
            p.caustic_photons,
            p.global_photons,
            p.records,
            p.bytes as f64 / (1 << 20) as f64,
            p.radius,
            p.caustic_radius
        );
    }
    let sum = |f: fn(&liar_gpu::cpu::photon::PassStats) -> f64| s.passes.iter().map(f).sum::<f64>();
    eprintln!(
        "photon passes: {n}; photons {:.2} s, grids {:.2} s, records {:.2} s, gather {:.2} s",
        sum(|p| p.trace_seconds),
        sum(|p| p.grid_seconds),
        sum(|p| p.record_seconds),
        sum(|p| p.gather_seconds)
    );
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
