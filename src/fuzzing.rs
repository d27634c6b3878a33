//! The fuzz targets' entries (`fuzz/fuzz_targets/*.rs` call these, and
//! `tests/suite/fuzz_corpus.rs` replays the committed corpus through them
//! on stable): bytes in, `Ok` or an error out, never a panic, a hang or an
//! allocation beyond the readers' stated caps (`MAX_IMAGE_TEXELS`,
//! `MAX_INPUT_BYTES`, PLY counts bounded by the file's size, the scene
//! format's ranges).

use std::path::Path;

/// A scene file's text (relative paths resolve in a directory that does
/// not exist, so a fuzzed scene reads no file beside it).
pub fn scene(bytes: &[u8]) -> Result<(), String> {
    crate::limits::with_memory_limit(FUZZ_MEMORY, || scene_in_budget(bytes))
}

/// The memory budget of every target, bytes: a scene that needs more is
/// refused (the fuzzer runs with a 2 GiB RSS limit).
pub const FUZZ_MEMORY: u64 = 256 << 20;

fn scene_in_budget(bytes: &[u8]) -> Result<(), String> {
    let text = std::str::from_utf8(bytes).map_err(|e| e.to_string())?;
    let desc = crate::scene::parse_scene(Path::new("/nonexistent-liar-fuzz/scene.toml"), text).map_err(|e| e.to_string())?;
    // Building the flat buffers must hold too, within a size the fuzzer
    // can afford (the parser's own caps allow far larger scenes).
    if desc.camera.width as u64 * desc.camera.height as u64 <= 1 << 16 {
        let _ = crate::scene_data::build_scene(&desc);
    }
    Ok(())
}

pub fn obj(bytes: &[u8]) -> Result<(), String> {
    crate::scene::mesh_file::mesh_from_bytes(bytes, false).map(|_| ())?;
    // The subdivision reader of OBJ tags reads the same files.
    let text = std::str::from_utf8(bytes).map_err(|e| e.to_string())?;
    crate::geometry::subdivision::read_obj_with_tags(text).map(|_| ())
}

pub fn ply(bytes: &[u8]) -> Result<(), String> {
    crate::scene::mesh_file::mesh_from_bytes(bytes, true).map(|_| ())
}

pub fn exr(bytes: &[u8]) -> Result<(), String> {
    crate::image_io::exr_from_bytes(bytes).map(|_| ())
}

pub fn hdr(bytes: &[u8]) -> Result<(), String> {
    crate::lights::envmap::env_image_from_bytes(bytes, true).map(|_| ())
}

pub fn part(bytes: &[u8]) -> Result<(), String> {
    crate::farm::part::decode(bytes).map(|_| ())
}

/// A target's entry: bytes in, `Ok` or an error out.
pub type Entry = fn(&[u8]) -> Result<(), String>;

/// Every target by name, as the corpus directories are named.
pub const TARGETS: &[(&str, Entry)] = &[("scene", scene), ("obj", obj), ("ply", ply), ("exr", exr), ("hdr", hdr), ("part", part)];
