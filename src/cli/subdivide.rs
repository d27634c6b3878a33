//! `liar-gpu subdivide MESH --levels N [-o OUT]`: Loop subdivision of a
//! triangle mesh (creases, corners and the boundary rule from an OBJ's
//! OpenSubdiv tags), written as OBJ or ASCII PLY (the final level only).

use std::path::PathBuf;

use liar_gpu::geometry::subdivision::{check_size, read_obj_with_tags, subdivide, write_obj, Boundary, SubdivMesh, MAX_LEVELS};

#[derive(clap::Args)]
pub struct SubdivideArgs {
    /// A triangle mesh: .obj (with `t crease`, `t corner`,
    /// `t interpolateboundary` tags) or .ply.
    mesh: PathBuf,
    /// Subdivision steps (at most 12, as a scene's `levels`).
    #[arg(long, value_parser = clap::value_parser!(u32).range(0..=MAX_LEVELS as i64))]
    levels: u32,
    /// Output .obj or .ply (default: OBJ on standard output).
    #[arg(short, long)]
    output: Option<PathBuf>,
}

fn write_ply(m: &SubdivMesh) -> String {
    let mut s = format!(
        "ply\nformat ascii 1.0\ncomment liar-gpu subdivide\nelement vertex {}\nproperty float x\nproperty float y\nproperty float z\nelement face {}\nproperty list uchar int vertex_indices\nend_header\n",
        m.positions.len(),
        m.triangles.len()
    );
    for p in &m.positions {
        s += &format!("{} {} {}\n", p.x, p.y, p.z);
    }
    for t in &m.triangles {
        s += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    s
}

pub fn subdivide_cmd(args: SubdivideArgs) -> i32 {
    let ext = args.mesh.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let mesh = match ext.as_deref() {
        Some("obj") => std::fs::read_to_string(&args.mesh).map_err(|e| e.to_string()).and_then(|t| read_obj_with_tags(&t)),
        Some("ply") => liar_gpu::scene::mesh_file::load_mesh(&args.mesh).map(|d| SubdivMesh {
            positions: d.positions,
            triangles: d.indices,
            creases: Default::default(),
            corners: Default::default(),
            boundary: Boundary::EdgeOnly,
        }),
        _ => Err("the mesh must be a .obj or .ply file".into()),
    };
    let mesh = match mesh {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: `{}`: {e}", args.mesh.display());
            return 2;
        }
    };
    // The scene reader's limits: refused before subdividing.
    if let Err((message, hint)) = check_size(mesh.triangles.len(), args.levels) {
        eprintln!("error: `{}`: {message} ({hint})", args.mesh.display());
        return 2;
    }
    let out = match subdivide(&mesh, args.levels) {
        Ok(m) => m,
        Err(e) => {
            eprintln!("error: `{}`: cannot subdivide: {e}", args.mesh.display());
            return 2;
        }
    };
    let (text, dest) = match &args.output {
        None => (write_obj(&out), None),
        Some(p) => match p.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
            Some("obj") => (write_obj(&out), Some(p)),
            Some("ply") => (write_ply(&out), Some(p)),
            _ => {
                eprintln!("error: `{}`: the output must end in .obj or .ply", p.display());
                return 2;
            }
        },
    };
    match dest {
        None => print!("{text}"),
        Some(p) => {
            if let Err(e) = std::fs::write(p, text) {
                eprintln!("error: cannot write `{}`: {e}", p.display());
                return 1;
            }
        }
    }
    eprintln!("{} levels: {} vertices, {} triangles", args.levels, out.positions.len(), out.triangles.len());
    0
}
