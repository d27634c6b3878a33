//! `liar-gpu merge PART... -o OUT`: checks that the parts are shards of one
//! render and cover its samples exactly once, merges them exactly and writes
//! the image (EXR with variance channels, or PNG).

use std::path::{Path, PathBuf};

use liar_gpu::farm::merge::merge_parts;
use liar_gpu::farm::part::read_part;
use liar_gpu::image_io::write_output;

#[derive(clap::Args)]
pub struct MergeArgs {
    /// Part files written by `liar-gpu render --shard`.
    #[arg(required = true)]
    parts: Vec<PathBuf>,
    /// Output image(s): .exr or .png. Repeatable. Never one of the parts.
    #[arg(short, long = "output", required = true)]
    output: Vec<PathBuf>,
}

/// The absolute path of `p`, through symlinks, whether or not it exists yet.
fn resolved(p: &Path) -> PathBuf {
    if let Ok(c) = p.canonicalize() {
        return c;
    }
    let dir = p.parent().filter(|d| !d.as_os_str().is_empty()).unwrap_or(Path::new("."));
    match (dir.canonicalize(), p.file_name()) {
        (Ok(d), Some(n)) => d.join(n),
        _ => p.to_path_buf(),
    }
}

pub fn merge(args: MergeArgs) -> i32 {
    match run(&args) {
        Ok(()) => 0,
        Err((code, e)) => {
            eprintln!("error: {e}");
            code
        }
    }
}

fn run(args: &MergeArgs) -> Result<(), (i32, String)> {
    let inputs: Vec<PathBuf> = args.parts.iter().map(|p| resolved(p)).collect();
    for o in &args.output {
        liar_gpu::scene::check_output_ext(&o.to_string_lossy()).map_err(|e| (2, format!("{e}\n   = merge writes images: a name ending in .exr or .png")))?;
        if let Some(k) = inputs.iter().position(|i| *i == resolved(o)) {
            return Err((2, format!("-o `{}` is the input part `{}`: merge never overwrites its inputs", o.display(), args.parts[k].display())));
        }
    }
    let mut parts = Vec::with_capacity(args.parts.len());
    for p in &args.parts {
        let part = read_part(p).map_err(|e| (2, e))?;
        parts.push((p.display().to_string(), part));
    }
    let acc = merge_parts(&parts).map_err(|e| (2, e))?;
    let film = acc.to_film();
    for o in &args.output {
        write_output(o, &film).map_err(|e| (1, e))?;
    }
    let h = &parts[0].1.header;
    let seconds: f64 = parts.iter().map(|(_, p)| p.header.seconds).sum();
    let outs: Vec<String> = args.output.iter().map(|p| p.display().to_string()).collect();
    eprintln!(
        "merged {} parts of `{}`: {}x{}, {} spp, backend {}, {:.2} s of rendering in all -> {}",
        parts.len(),
        h.scene,
        h.width,
        h.height,
        h.spp,
        h.backend,
        seconds,
        outs.join(", ")
    );
    if !film.all_finite_non_negative() {
        eprintln!("warning: the image has negative values");
    }
    Ok(())
}
