//! Command-line interface. Exit codes: 0 success, 2 user error (bad scene,
//! bad option, unavailable backend, a scene too large for the chosen GPU),
//! 1 failure while rendering or writing.

mod converge;
mod merge;
mod render;
mod subdivide;

use std::path::PathBuf;

use clap::{Parser, Subcommand};

use liar_gpu::gpu::context::adapter_filter;
use converge::{converge, ConvergeArgs};
use merge::{merge, MergeArgs};
use render::{render, RenderArgs};
use subdivide::{subdivide_cmd, SubdivideArgs};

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
    /// What accuracy costs in time: ladders of effort per integrator and
    /// backend against a reference; writes converge.csv and converge.svg
    /// and names the first to reach each error (docs/accuracy.md).
    Converge(ConvergeArgs),
    /// Merge the part files of a sharded render (`render --shard I/N`) into
    /// the image one machine would have made, bit for bit.
    Merge(MergeArgs),
    /// Translate a Mitsuba 3 XML scene into liar-gpu's TOML (what `render
    /// scene.xml` renders), printed or written with -o (docs/mitsuba-import.md).
    Convert {
        /// The Mitsuba 3 scene (`.xml`).
        scene: PathBuf,
        /// Write the TOML here instead of printing it (file names in it are
        /// made to work from there).
        #[arg(short, long)]
        output: Option<PathBuf>,
    },
    /// Loop-subdivide a triangle mesh (creases from an OBJ's OpenSubdiv
    /// tags) and write the final level as OBJ or PLY.
    Subdivide(SubdivideArgs),
    /// Compare two EXRs written by liar-gpu statistically (per pixel, per
    /// tile, whole image); exit code 1 when they disagree.
    Compare {
        /// First image (an EXR with variance channels, as liar-gpu writes).
        a: PathBuf,
        /// Second image, same size.
        b: PathBuf,
        /// Tile side in pixels for the tile-mean test.
        #[arg(long, default_value_t = 16, value_parser = clap::value_parser!(u32).range(1..=4096))]
        tile: u32,
        /// Also write a PNG of the signed relative difference (A − B)/(B + 0.01)
        /// of the luminance: red where A is brighter, blue where darker,
        /// full intensity at ±25 %.
        #[arg(long)]
        diff: Option<PathBuf>,
    },
    /// List GPU adapters, the one that would be chosen, its limits and
    /// features. `--backend auto` renders on a hardware GPU when there is
    /// one and on the CPU backend otherwise; a software adapter (lavapipe)
    /// only when asked for (`--backend gpu`, `--adapter`, $LIAR_ADAPTER).
    Info {
        /// Choose the adapter whose name contains this (case-insensitive);
        /// default: $LIAR_ADAPTER, else a real GPU first, then lavapipe.
        #[arg(long)]
        adapter: Option<String>,
    },
}

fn convert(scene: &std::path::Path, output: Option<&std::path::Path>) -> i32 {
    let out_dir = output.map(|o| o.parent().unwrap_or(std::path::Path::new("")));
    let c = match liar_gpu::scene::mitsuba::convert(scene, out_dir) {
        Ok(c) => c,
        Err(e) => {
            eprintln!("{e}");
            return 2;
        }
    };
    for n in &c.notes {
        eprintln!("note: {}: {n}", scene.display());
    }
    match output {
        None => {
            print!("{}", c.toml);
            0
        }
        Some(o) => match std::fs::write(o, &c.toml) {
            Ok(()) => {
                eprintln!("wrote {}", o.display());
                0
            }
            Err(e) => {
                eprintln!("error: cannot write `{}`: {e}", o.display());
                1
            }
        },
    }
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
        Command::Merge(args) => merge(args),
        Command::Converge(args) => converge(args),
        Command::Subdivide(args) => subdivide_cmd(args),
        Command::Convert { scene, output } => convert(&scene, output.as_deref()),
        Command::Compare { a, b, tile, diff } => compare(&a, &b, tile, diff.as_deref()),
        Command::Info { adapter } => {
            use std::io::Write;
            let _ = write!(std::io::stdout().lock(), "{}", liar_gpu::gpu::adapter_report(adapter_filter(adapter.as_deref()).as_deref()));
            0
        }
    }
}

fn compare(a: &std::path::Path, b: &std::path::Path, tile: u32, diff: Option<&std::path::Path>) -> i32 {
    let load = |p: &std::path::Path| liar_gpu::image_io::read_estimate(p).map_err(|e| format!("compare reads EXR files written by liar-gpu; {e}"));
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
    if let Some(d) = diff {
        let lum = |p: &[f32; 3]| liar_gpu::scene_data::luminance(*p);
        let rgb: Vec<[f32; 3]> = ea
            .mean
            .iter()
            .zip(&eb.mean)
            .map(|(x, y)| {
                let r = (lum(x) - lum(y)) / (lum(y) + 0.01) * 4.0;
                [r.max(0.0), 0.0, (-r).max(0.0)]
            })
            .collect();
        if let Err(e) = liar_gpu::image_io::write_png(d, ea.width, ea.height, &rgb) {
            eprintln!("error: {e}");
            return 1;
        }
    }
    let c = liar_gpu::stats::compare(&ea, &eb, tile);
    // A closed pipe (`| head`) is not an error worth a panic.
    use std::io::Write;
    let mut out = std::io::stdout().lock();
    let _ = writeln!(out, "{c}");
    let _ = writeln!(out, "relMSE of A against B: {:.4e}", liar_gpu::stats::rel_mse(&ea.mean, &eb.mean));
    // With B a reference: A's error against the truth, B's own noise (its
    // variance of the mean) taken out, as `converge` measures it.
    let _ = writeln!(out, "relMSE of A against B, B's variance removed: {:.4e}", liar_gpu::converge::metrics(&ea.mean, &eb, None).rel_mse);
    let _ = writeln!(out, "{}", if c.pass() { "agree" } else { "DISAGREE" });
    if c.pass() { 0 } else { 1 }
}
