//! The part file a shard writes (`.part`): a small binary format holding a
//! shard's exact per-pixel sums, so that merging loses nothing.
//!
//! ```text
//! "LIARPART"                 8 bytes
//! version                    u32 LE (1)
//! header length H            u32 LE
//! header                     H bytes of JSON ([`PartHeader`])
//! window sums                pixels × 6 × i128 LE: sum r, g, b, sum of squares r, g, b, units of 2^-80
//! rays                       pixels × u64 LE
//! wide entries               u32 LE count, then per entry: u32 pixel, u32 channel, 5 × u64 LE
//!                            (320-bit two's complement, units of 2^-149, least significant limb first)
//! non-finite pixels          u32 LE count, then u32 LE pixel indices
//! checksum                   SHA-256 of every byte before it
//! ```
//! Pixels are row-major, row 0 at the top. A channel's exact value is its
//! window sum plus its wide entry, if any (see `film::exact`).

use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};
use sha2::{Digest, Sha256};

use crate::film::exact::WIDE_LIMBS;
use crate::film::{accum::CHANNELS, Accum};

pub const MAGIC: &[u8; 8] = b"LIARPART";
pub const VERSION: u32 = 1;

/// What a part is a part of. Parts merge only when every field but the
/// shard's own (`scene`, `shard_*`, `sample_*`, `seconds`) agrees.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct PartHeader {
    /// The liar-gpu build that rendered it.
    pub renderer: String,
    /// The scene file as given on the command line (informational).
    pub scene: String,
    /// [`super::scene_hash`] of the scene as rendered.
    pub scene_hash: String,
    pub integrator: String,
    pub backend: String,
    pub seed: u32,
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    /// Samples per pixel of the whole render.
    pub spp: u32,
    /// Samples per exact block.
    pub block: u32,
    pub shard_index: u32,
    pub shard_count: u32,
    /// Where the shard index came from (`--shard`, `JOB_COMPLETION_INDEX`, …).
    pub shard_source: String,
    /// The samples of every pixel this part holds: `sample_start .. sample_end`.
    pub sample_start: u32,
    pub sample_end: u32,
    /// Wall time of the shard's render, seconds (informational).
    pub seconds: f64,
}

impl PartHeader {
    /// The fields that must agree between parts of one render, by name.
    pub fn identity(&self) -> Vec<(&'static str, String)> {
        vec![
            ("renderer", self.renderer.clone()),
            ("integrator", self.integrator.clone()),
            ("backend", self.backend.clone()),
            ("seed", self.seed.to_string()),
            ("width", self.width.to_string()),
            ("height", self.height.to_string()),
            ("max_depth", self.max_depth.to_string()),
            ("spp", self.spp.to_string()),
            ("block", self.block.to_string()),
            // Last: the settings above, when they differ, are named instead.
            ("scene_hash", self.scene_hash.clone()),
        ]
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct Part {
    pub header: PartHeader,
    pub accum: Accum,
}

fn encode(part: &Part) -> Result<Vec<u8>, String> {
    let a = &part.accum;
    let header = serde_json::to_vec_pretty(&part.header).map_err(|e| format!("cannot encode the part header: {e}"))?;
    let mut out = Vec::with_capacity(16 + header.len() + a.pixels() * (CHANNELS * 16 + 8) + 64);
    out.extend_from_slice(MAGIC);
    out.extend_from_slice(&VERSION.to_le_bytes());
    out.extend_from_slice(&(header.len() as u32).to_le_bytes());
    out.extend_from_slice(&header);
    for p in &a.window {
        for v in p {
            out.extend_from_slice(&v.to_le_bytes());
        }
    }
    for r in &a.rays {
        out.extend_from_slice(&r.to_le_bytes());
    }
    out.extend_from_slice(&(a.wide.len() as u32).to_le_bytes());
    for (&(pixel, channel), limbs) in &a.wide {
        out.extend_from_slice(&pixel.to_le_bytes());
        out.extend_from_slice(&(channel as u32).to_le_bytes());
        for l in limbs {
            out.extend_from_slice(&l.to_le_bytes());
        }
    }
    out.extend_from_slice(&(a.non_finite.len() as u32).to_le_bytes());
    for p in &a.non_finite {
        out.extend_from_slice(&p.to_le_bytes());
    }
    let sum = Sha256::digest(&out);
    out.extend_from_slice(&sum);
    Ok(out)
}

/// Writes `part` to `path` through a temporary file in the same directory
/// and a rename: a shard that dies leaves no part behind, only a `.tmp`.
pub fn write_part(path: &Path, part: &Part) -> Result<(), String> {
    let bytes = encode(part)?;
    let name = path.file_name().ok_or_else(|| format!("`{}` is not a file name", path.display()))?;
    let tmp = path.with_file_name(format!("{}.tmp-{}", name.to_string_lossy(), std::process::id()));
    let write = || -> std::io::Result<()> {
        let mut f = std::fs::File::create(&tmp)?;
        f.write_all(&bytes)?;
        f.sync_all()?;
        std::fs::rename(&tmp, path)
    };
    write().map_err(|e| {
        let _ = std::fs::remove_file(&tmp);
        format!("cannot write `{}`: {e}", path.display())
    })
}

/// A cursor that names what is missing when the file ends early.
struct Reader<'a> {
    bytes: &'a [u8],
    at: usize,
}

impl<'a> Reader<'a> {
    fn take(&mut self, n: usize, what: &str) -> Result<&'a [u8], String> {
        if self.bytes.len() - self.at < n {
            return Err(format!("truncated: the file ends at byte {} inside {what} (a shard that was killed while writing? render it again)", self.bytes.len()));
        }
        let s = &self.bytes[self.at..self.at + n];
        self.at += n;
        Ok(s)
    }
    fn u32(&mut self, what: &str) -> Result<u32, String> {
        Ok(u32::from_le_bytes(self.take(4, what)?.try_into().unwrap()))
    }
    fn u64(&mut self, what: &str) -> Result<u64, String> {
        Ok(u64::from_le_bytes(self.take(8, what)?.try_into().unwrap()))
    }
}

/// Reads and checks a part file. Errors say what is wrong with it.
pub fn read_part(path: &Path) -> Result<Part, String> {
    let bytes = crate::scene::mesh_file::read_input(path, "part file")?;
    decode(&bytes).map_err(|e| format!("`{}`: {e}", path.display()))
}

pub fn decode(bytes: &[u8]) -> Result<Part, String> {
    let mut r = Reader { bytes, at: 0 };
    if r.take(8, "the magic number").ok() != Some(&MAGIC[..]) {
        return Err("not a liar-gpu part file (it does not start with LIARPART)".into());
    }
    let version = r.u32("the version")?;
    if version != VERSION {
        return Err(format!("part format version {version}; this liar-gpu reads version {VERSION}"));
    }
    let hlen = r.u32("the header length")? as usize;
    let header_bytes = r.take(hlen, "the header")?;
    let header: PartHeader = serde_json::from_slice(header_bytes).map_err(|e| format!("bad part header: {e}"))?;
    let pixels = header.width as usize * header.height as usize;
    if header.width == 0 || header.height == 0 || pixels > (1 << 26) {
        return Err(format!("bad part header: image size {}x{}", header.width, header.height));
    }
    if header.sample_start >= header.sample_end || header.sample_end > header.spp {
        return Err(format!("bad part header: samples {} .. {} of {} spp", header.sample_start, header.sample_end, header.spp));
    }
    let mut accum = Accum::new(header.width, header.height, header.sample_start, header.sample_end);
    let win = r.take(pixels * CHANNELS * 16, "the pixel sums")?;
    for (i, chunk) in win.chunks_exact(16).enumerate() {
        accum.window[i / CHANNELS][i % CHANNELS] = i128::from_le_bytes(chunk.try_into().unwrap());
    }
    let rays = r.take(pixels * 8, "the ray counts")?;
    for (i, chunk) in rays.chunks_exact(8).enumerate() {
        accum.rays[i] = u64::from_le_bytes(chunk.try_into().unwrap());
    }
    let n_wide = r.u32("the wide-entry count")? as usize;
    for _ in 0..n_wide {
        let pixel = r.u32("a wide entry")?;
        let channel = r.u32("a wide entry")?;
        let mut limbs = [0u64; WIDE_LIMBS];
        for l in limbs.iter_mut() {
            *l = r.u64("a wide entry")?;
        }
        if pixel as usize >= pixels || channel as usize >= CHANNELS {
            return Err(format!("corrupt: wide entry for pixel {pixel}, channel {channel}"));
        }
        accum.wide.insert((pixel, channel as u8), limbs);
    }
    let n_bad = r.u32("the non-finite count")? as usize;
    for _ in 0..n_bad {
        let p = r.u32("the non-finite pixels")?;
        if p as usize >= pixels {
            return Err(format!("corrupt: non-finite pixel {p}"));
        }
        accum.non_finite.insert(p);
    }
    let body = r.at;
    let sum = r.take(32, "the checksum")?;
    if r.at != bytes.len() {
        return Err(format!("corrupt: {} bytes after the checksum", bytes.len() - r.at));
    }
    if Sha256::digest(&bytes[..body]).as_slice() != sum {
        return Err("corrupt: the checksum does not match the contents".into());
    }
    Ok(Part { header, accum })
}
