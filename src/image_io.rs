//! Output files. EXR: 32-bit float, linear RGB (channels `R`, `G`, `B`) plus
//! `variance.R/G/B`, the variance of each pixel's mean, and the sample count in
//! the header attribute `spp`; the same film always gives the same bytes. PNG: 8-bit sRGB (the IEC 61966-2-1 transfer
//! curve) of the mean through the scene's exposure and tone curve
//! (`crate::tonemap`; by default values clamped to [0, 1]). PFM: the mean as
//! 32-bit float RGB, the format Open Image Denoise's `oidnDenoise` reads.
//! AOV layers (`crate::integrator::aov`) go into the EXR as more channels
//! and next to a PFM as files of their own.

use std::path::Path;

use crate::integrator::aov::{AovKind, Aovs};

use exr::prelude::*;

use crate::film::Film;

pub fn srgb_encode(x: f32) -> f32 {
    let x = x.clamp(0.0, 1.0);
    if x <= 0.0031308 {
        12.92 * x
    } else {
        1.055 * x.powf(1.0 / 2.4) - 0.055
    }
}

pub fn write_png(path: &Path, width: u32, height: u32, rgb: &[[f32; 3]]) -> std::result::Result<(), String> {
    write_png_toned(path, width, height, rgb, &crate::tonemap::ToneMap::default())
}

/// A PNG of `rgb` (scene-linear) through `tone`.
pub fn write_png_toned(path: &Path, width: u32, height: u32, rgb: &[[f32; 3]], tone: &crate::tonemap::ToneMap) -> std::result::Result<(), String> {
    let mut img = image::RgbImage::new(width, height);
    for (i, p) in img.pixels_mut().enumerate() {
        let c = tone.apply(rgb[i]);
        *p = image::Rgb([0, 1, 2].map(|k| (srgb_encode(c[k]) * 255.0 + 0.5) as u8));
    }
    img.save(path).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// [`write_png_toned`] written beside `path` first and then renamed over
/// it, so that a viewer never reads half a file (the live preview, and the
/// final PNG after it).
pub fn write_png_atomic(path: &Path, width: u32, height: u32, rgb: &[[f32; 3]], tone: &crate::tonemap::ToneMap) -> std::result::Result<(), String> {
    let name = path.file_name().map(|n| n.to_string_lossy().into_owned()).unwrap_or_else(|| "preview.png".into());
    let tmp = path.with_file_name(format!(".{name}.partial.png"));
    write_png_toned(&tmp, width, height, rgb, tone)?;
    std::fs::rename(&tmp, path).map_err(|e| format!("cannot move the PNG to `{}`: {e}", path.display()))
}

pub fn write_exr(path: &Path, film: &Film) -> std::result::Result<(), String> {
    write_exr_with(path, film, None)
}

/// AOV layers to add to an output: the values and which layers.
pub type AovLayers<'a> = (&'a Aovs, &'a [AovKind]);

/// [`write_exr`] with the AOV layers `aovs` as more channels
/// (`albedo.R` …, [`AovKind::channels`]).
pub fn write_exr_with(path: &Path, film: &Film, aovs: Option<AovLayers>) -> std::result::Result<(), String> {
    let (w, h) = (film.width as usize, film.height as usize);
    let mean = film.mean();
    let var = film.variance_of_mean();
    let channel = |name: &str, data: &[[f32; 3]], c: usize| {
        AnyChannel::new(name, FlatSamples::F32(data.iter().map(|p| p[c]).collect()))
    };
    let mut list = vec![
        channel("R", &mean, 0),
        channel("G", &mean, 1),
        channel("B", &mean, 2),
        channel("variance.R", &var, 0),
        channel("variance.G", &var, 1),
        channel("variance.B", &var, 2),
    ];
    if let Some((layers, kinds)) = aovs {
        for &kind in kinds {
            for (name, values) in kind.channels().iter().zip(layers.channels(kind)) {
                list.push(AnyChannel::new(*name, FlatSamples::F32(values)));
            }
        }
    }
    let channels = AnyChannels::sort(SmallVec::from_vec(list));
    // Chunks in increasing order: the same film gives the same bytes (with
    // the default, unspecified order, parallel compression shuffles them).
    let encoding = Encoding { line_order: LineOrder::Increasing, ..Encoding::FAST_LOSSLESS };
    let mut layer = Layer::new((w, h), LayerAttributes::named("liar-gpu"), encoding, channels);
    layer.attributes.other.insert(Text::from("spp"), AttributeValue::I32(film.spp as i32));
    Image::from_layer(layer).write().to_file(path).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// Width, height, mean RGB and (where present) the variance of the mean.
pub type ExrImage = (u32, u32, Vec<[f32; 3]>, Option<Vec<[f32; 3]>>);

/// Reads an EXR written by [`write_exr`] (or any RGB EXR): mean RGB, and the
/// variance of the mean where present.
pub fn read_exr(path: &Path) -> std::result::Result<ExrImage, String> {
    let bytes = crate::scene::mesh_file::read_input(path, "image")?;
    exr_from_bytes(&bytes).map_err(|e| format!("cannot read `{}`: {e}", path.display()))
}

/// The most texels an image liar-gpu reads may have (an 8192 × 8192 map):
/// larger headers are refused before anything is allocated for them.
pub const MAX_IMAGE_TEXELS: u64 = 1 << 26;

/// [`read_exr`] of bytes. The header's size is checked against
/// [`MAX_IMAGE_TEXELS`] before the pixels are decoded.
pub fn exr_from_bytes(bytes: &[u8]) -> std::result::Result<ExrImage, String> {
    let meta = exr::meta::MetaData::read_from_buffered(std::io::Cursor::new(bytes), false).map_err(|e| e.to_string())?;
    let header = meta.headers.first().ok_or("EXR has no layer")?;
    let size = header.layer_size;
    let texels = size.width() as u64 * size.height() as u64;
    let channels = header.channels.list.len() as u64;
    if texels > MAX_IMAGE_TEXELS || texels.saturating_mul(channels) > 8 * MAX_IMAGE_TEXELS || meta.headers.len() > 64 {
        return Err(format!("the EXR is {}x{} with {channels} channels in {} layers, more than liar-gpu reads ({MAX_IMAGE_TEXELS} texels)", size.width(), size.height(), meta.headers.len()));
    }
    let img = exr::prelude::read()
        .no_deep_data()
        .largest_resolution_level()
        .all_channels()
        .all_layers()
        .all_attributes()
        .non_parallel()
        .from_buffered(std::io::Cursor::new(bytes))
        .map_err(|e| e.to_string())?;
    let layer = img.layer_data.first().ok_or("EXR has no layer")?;
    let (w, h) = (layer.size.width(), layer.size.height());
    let get = |name: &str| -> Option<Vec<f32>> {
        layer.channel_data.list.iter().find(|c| c.name.to_string() == name).map(|c| c.sample_data.values_as_f32().collect())
    };
    let zip3 = |r: Vec<f32>, g: Vec<f32>, b: Vec<f32>| -> Vec<[f32; 3]> {
        r.into_iter().zip(g).zip(b).map(|((r, g), b)| [r, g, b]).collect()
    };
    let (r, g, b) = (get("R").ok_or("no R channel")?, get("G").ok_or("no G channel")?, get("B").ok_or("no B channel")?);
    let var = match (get("variance.R"), get("variance.G"), get("variance.B")) {
        (Some(r), Some(g), Some(b)) => Some(zip3(r, g, b)),
        _ => None,
    };
    Ok((w as u32, h as u32, zip3(r, g, b), var))
}

/// A PFM image (the format Open Image Denoise's `oidnDenoise` reads):
/// `values` holds `channels` (1 or 3) floats per pixel, row 0 at the top.
pub fn write_pfm(path: &Path, width: u32, height: u32, channels: usize, values: &[f32]) -> std::result::Result<(), String> {
    let mut bytes = format!("{}\n{width} {height}\n-1.0\n", if channels == 1 { "Pf" } else { "PF" }).into_bytes();
    // Little-endian (scale −1), rows bottom to top.
    let row = width as usize * channels;
    for y in (0..height as usize).rev() {
        for v in &values[y * row..(y + 1) * row] {
            bytes.extend_from_slice(&v.to_le_bytes());
        }
    }
    std::fs::write(path, bytes).map_err(|e| format!("cannot write `{}`: {e}", path.display()))
}

/// The file next to `path` that holds AOV layer `kind` of a PFM output:
/// `beauty.pfm` → `beauty.albedo.pfm`.
pub fn pfm_layer_path(path: &Path, kind: AovKind) -> std::path::PathBuf {
    let stem = path.file_stem().map(|s| s.to_string_lossy().into_owned()).unwrap_or_default();
    path.with_file_name(format!("{stem}.{}.pfm", kind.name()))
}

fn write_pfm_with(path: &Path, film: &Film, aovs: Option<AovLayers>) -> std::result::Result<(), String> {
    let flat = |v: &[[f32; 3]]| v.iter().flatten().copied().collect::<Vec<f32>>();
    write_pfm(path, film.width, film.height, 3, &flat(&film.mean()))?;
    let Some((layers, kinds)) = aovs else { return Ok(()) };
    for &kind in kinds {
        let channels = layers.channels(kind);
        let n = (film.width * film.height) as usize;
        let values: Vec<f32> = (0..n).flat_map(|i| channels.iter().map(move |c| c[i])).collect();
        write_pfm(&pfm_layer_path(path, kind), film.width, film.height, channels.len(), &values)?;
    }
    Ok(())
}

/// Writes the film to `path`, choosing the format from the extension.
pub fn write_output(path: &Path, film: &Film) -> std::result::Result<(), String> {
    write_output_toned(path, film, &crate::tonemap::ToneMap::default())
}

/// [`write_output`], a PNG through `tone` (the EXR stays linear).
pub fn write_output_toned(path: &Path, film: &Film, tone: &crate::tonemap::ToneMap) -> std::result::Result<(), String> {
    write_output_with(path, film, tone, None)
}

/// [`write_output_toned`] with AOV layers: channels of an EXR, files next
/// to a PFM ([`pfm_layer_path`]); a PNG has none.
pub fn write_output_with(path: &Path, film: &Film, tone: &crate::tonemap::ToneMap, aovs: Option<AovLayers>) -> std::result::Result<(), String> {
    match path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref() {
        Some("exr") => write_exr_with(path, film, aovs),
        Some("pfm") => write_pfm_with(path, film, aovs),
        // Atomically: a viewer watching the live preview never reads the
        // final image half written either.
        Some("png") => write_png_atomic(path, film.width, film.height, &film.mean(), tone),
        _ => Err(format!("`{}`: unknown output format (expected .exr, .png or .pfm)", path.display())),
    }
}

/// An EXR written by liar-gpu as an estimate: its mean, its variance of the
/// mean and its sample count (`compare`, `converge --reference`). Without
/// the variance or the `spp` header the image's noise is unknown, and
/// counting it as zero would report false disagreements, so those are
/// refused, as is a file that is not an EXR at all (a PNG, say).
pub fn read_estimate(path: &Path) -> std::result::Result<crate::stats::Estimate, String> {
    let mut magic = [0u8; 4];
    let is_exr = std::fs::File::open(path).and_then(|mut f| std::io::Read::read_exact(&mut f, &mut magic)).map(|_| magic == [0x76, 0x2f, 0x31, 0x01]);
    match is_exr {
        Err(e) => return Err(format!("cannot read `{}`: {e}", path.display())),
        Ok(false) => return Err(format!("`{}` is not an EXR", path.display())),
        Ok(true) => {}
    }
    let (width, height, mean, var) = read_exr(path)?;
    let var_of_mean = var.ok_or_else(|| format!("`{}` has no variance channels (variance.R/G/B), so its noise is unknown (not written by liar-gpu?)", path.display()))?;
    let spp = read_exr_spp(path).ok_or_else(|| format!("`{}` has no `spp` header attribute, so its noise cannot be weighed (not written by liar-gpu?)", path.display()))?;
    Ok(crate::stats::Estimate { width, height, spp, mean, var_of_mean })
}

/// The `spp` header attribute of an EXR written by [`write_exr`].
pub fn read_exr_spp(path: &Path) -> Option<u32> {
    let meta = exr::meta::MetaData::read_from_file(path, false).ok()?;
    let header = meta.headers.first()?;
    match header.own_attributes.other.get(&Text::from("spp")) {
        Some(AttributeValue::I32(n)) if *n >= 0 => Some(*n as u32),
        _ => None,
    }
}
