//! Environment maps: radiance from infinity looked up in an image, in the
//! lat-long mapping (Mitsuba 3's: +Y up, a direction d is at u =
//! atan2(d.x, −d.z)/2π wrapped to [0, 1), v = acos(d.y)/π, row 0 at the
//! top: the centre column lies along +Z, the seam along −Z, u = ¼ along +X)
//! or Debevec's angular light-probe mapping (the image centre looks along
//! −Z, +Y up; for (s, t) ∈ [−1, 1]² from the left/bottom, r = √(s² + t²),
//! θ = π r from −Z). Lookups are bilinear as Mitsuba's are: lat-long texel
//! centres at u = (j + ½)/W, wrapping, and rows from the top pole to the
//! bottom one (v = i/(H − 1)); probe texel centres at (j + ½)/W,
//! (i + ½)/H. Directions are
//! importance-sampled from a piecewise-constant distribution over the
//! pixels (marginal and conditional CDFs built on the host), weights the
//! largest luminance the bilinear lookup reaches in the pixel × the pixel's
//! solid angle per unit image area, and the pdf is that distribution's own
//! (MIS uses it). Twin of
//! `shaders/lights/envmap.wgsl`.
//!
//! The data is one flat block of f32 (on the GPU: appended to the light
//! CDF buffer, at the sky light's `prim`):
//!   [0..9)  world → map rotation, rows;  [9] scale;  [10] W;  [11] H;
//!   [12] mapping (0 lat-long, 1 probe);  [13..16) unused;
//!   [16..)  texels, RGB, row-major, row 0 at the top;
//!   then the marginal CDF over rows (H + 1 values, 0 … 1) and the
//!   conditional CDFs of each row (H × (W + 1) values, 0 … 1 each).

use glam::{Mat3, Vec3};
use std::f32::consts::PI;
use crate::trig::sin_cos;

pub const ENV_HEADER: usize = 16;
pub const MAPPING_LATLONG: u32 = 0;
pub const MAPPING_PROBE: u32 = 1;

/// Reads a Radiance `.hdr` or an OpenEXR `.exr` as linear RGB, row 0 at the top.
pub fn load_env_image(path: &std::path::Path) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    let hdr = match ext.as_deref() {
        Some("hdr") => true,
        Some("exr") => false,
        _ => return Err(format!("`{}`: an environment map must be a .hdr (Radiance) or .exr file", path.display())),
    };
    let bytes = crate::scene::mesh_file::read_input(path, "environment map")?;
    env_image_from_bytes(&bytes, hdr).map_err(|e| format!("cannot read `{}`: {e}", path.display()))
}

/// [`load_env_image`] of bytes (`hdr`: Radiance, else OpenEXR); the size
/// in the header is checked against `image_io::MAX_IMAGE_TEXELS` before
/// the pixels are decoded.
pub fn env_image_from_bytes(bytes: &[u8], hdr: bool) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    if !hdr {
        let (w, h, rgb, _) = crate::image_io::exr_from_bytes(bytes)?;
        return Ok((w, h, rgb));
    }
    use image::ImageDecoder;
    let decoder = image::codecs::hdr::HdrDecoder::new(std::io::Cursor::new(bytes)).map_err(|e| e.to_string())?;
    let (w, h) = decoder.dimensions();
    if w as u64 * h as u64 > crate::image_io::MAX_IMAGE_TEXELS {
        return Err(format!("the map is {w}x{h}, more than the {} texels liar-gpu reads", crate::image_io::MAX_IMAGE_TEXELS));
    }
    let img = image::DynamicImage::from_decoder(decoder).map_err(|e| e.to_string())?.into_rgb32f();
    Ok((w, h, img.pixels().map(|p| p.0).collect()))
}

/// Solid angle per unit image area at image position (x, y) ∈ [0, 1]²
/// (lat-long: 2π² sin θ; probe: 4 · π sin(π r)/r per unit of [−1, 1]²,
/// i.e. per unit of [0, 1]² four times that; 0 outside the probe's disk).
pub fn jacobian(mapping: u32, x: f32, y: f32) -> f32 {
    if mapping == MAPPING_LATLONG {
        2.0 * PI * PI * sin_cos(PI * y).0
    } else {
        let (s, t) = (2.0 * x - 1.0, 1.0 - 2.0 * y);
        let r = (s * s + t * t).sqrt();
        if r >= 1.0 {
            return 0.0;
        }
        if r < 1e-6 {
            return 4.0 * PI * PI;
        }
        4.0 * PI * sin_cos(PI * r).0 / r
    }
}

/// Direction in map space of image position (x, y) ∈ [0, 1]².
pub fn image_to_dir(mapping: u32, x: f32, y: f32) -> Vec3 {
    if mapping == MAPPING_LATLONG {
        let (phi, theta) = (2.0 * PI * x, PI * y);
        let ((st, ct), (sp, cp)) = (sin_cos(theta), sin_cos(phi));
        Vec3::new(st * sp, ct, -st * cp)
    } else {
        let (s, t) = (2.0 * x - 1.0, 1.0 - 2.0 * y);
        let r = (s * s + t * t).sqrt();
        if r < 1e-7 {
            return Vec3::new(0.0, 0.0, -1.0);
        }
        let theta = PI * r.min(1.0);
        let (st, ct) = sin_cos(theta);
        Vec3::new(st * s / r, st * t / r, -ct)
    }
}

/// Image position (x, y) ∈ [0, 1]² of a unit map-space direction.
pub fn dir_to_image(mapping: u32, d: Vec3) -> (f32, f32) {
    if mapping == MAPPING_LATLONG {
        let mut x = d.x.atan2(-d.z) / (2.0 * PI);
        if x < 0.0 {
            x += 1.0;
        }
        // θ by atan2, well conditioned at the poles (acos is not).
        (x.min(1.0), (d.x * d.x + d.z * d.z).sqrt().atan2(d.y) / PI)
    } else {
        let l = (d.x * d.x + d.y * d.y).sqrt();
        let theta = l.atan2(-d.z);
        let r = theta / PI;
        let (s, t) = if l > 1e-9 { (d.x / l * r, d.y / l * r) } else { (0.0, 0.0) };
        (0.5 * (s + 1.0), 0.5 * (1.0 - t))
    }
}

/// Builds the flat block from the texels (host only).
pub fn build_env_block(w: u32, h: u32, texels: &[[f32; 3]], mapping: u32, map_to_world: Mat3, scale: f32) -> Vec<f32> {
    let (wu, hu) = (w as usize, h as usize);
    let rot = map_to_world.transpose(); // world → map
    let mut b = vec![0.0f32; ENV_HEADER];
    let r = rot.to_cols_array(); // column-major: store rows
    for i in 0..3 {
        for j in 0..3 {
            b[i * 3 + j] = r[j * 3 + i];
        }
    }
    b[9] = scale;
    b[10] = w as f32;
    b[11] = h as f32;
    b[12] = mapping as f32;
    for t in texels {
        b.extend_from_slice(t);
    }
    // Weights: the largest luminance the bilinear lookup can return inside
    // the pixel (its 3 × 3 neighbourhood: the lookup blends the texels
    // around a position half a texel off), times the solid angle per image
    // area at the pixel centre. So radiance / pdf stays bounded: a dark
    // pixel next to the sun is not sampled as rarely as its own texel
    // would say (that would make fireflies).
    let lum_at = |i: usize, j: usize| {
        let t = texels[i * wu + j];
        (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]).max(0.0) as f64
    };
    let mut rows = vec![0.0f64; hu];
    let mut cond = vec![0.0f64; hu * (wu + 1)];
    for i in 0..hu {
        let mut acc = 0.0f64;
        for j in 0..wu {
            let mut lum = 0.0f64;
            for di in [-1i64, 0, 1] {
                let ii = (i as i64 + di).clamp(0, hu as i64 - 1) as usize;
                for dj in [-1i64, 0, 1] {
                    let jj = if mapping == MAPPING_LATLONG {
                        (j as i64 + dj).rem_euclid(wu as i64) as usize
                    } else {
                        (j as i64 + dj).clamp(0, wu as i64 - 1) as usize
                    };
                    lum = lum.max(lum_at(ii, jj));
                }
            }
            let jac = jacobian(mapping, (j as f32 + 0.5) / w as f32, (i as f32 + 0.5) / h as f32) as f64;
            acc += lum * jac;
            cond[i * (wu + 1) + j + 1] = acc;
        }
        rows[i] = acc;
    }
    let total: f64 = rows.iter().sum();
    let mut m = Vec::with_capacity(hu + 1);
    let mut acc = 0.0f64;
    m.push(0.0f32);
    for &r in &rows {
        acc += r;
        m.push(if total > 0.0 { (acc / total) as f32 } else { 0.0 });
    }
    if let Some(last) = m.last_mut() {
        *last = 1.0;
    }
    b.extend_from_slice(&m);
    for i in 0..hu {
        let row = &cond[i * (wu + 1)..(i + 1) * (wu + 1)];
        for j in 0..=wu {
            b.push(if rows[i] > 0.0 { (row[j] / rows[i]) as f32 } else { j as f32 / w as f32 });
        }
        let end = b.len() - 1;
        b[end] = 1.0;
    }
    b
}

/// ∫ luminance dω of the map (its radiance scale included), host only.
pub fn env_luminance_integral(block: &[f32]) -> f64 {
    let (w, h, mapping) = (block[10] as usize, block[11] as usize, block[12] as u32);
    let mut sum = 0.0f64;
    for i in 0..h {
        for j in 0..w {
            let t = &block[ENV_HEADER + 3 * (i * w + j)..];
            let lum = (0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]) as f64;
            sum += lum * jacobian(mapping, (j as f32 + 0.5) / w as f32, (i as f32 + 0.5) / h as f32) as f64 / (w * h) as f64;
        }
    }
    sum * block[9] as f64
}

fn header(b: &[f32]) -> (Mat3, f32, u32, u32, u32) {
    let rows = Mat3::from_cols_array(&[b[0], b[3], b[6], b[1], b[4], b[7], b[2], b[5], b[8]]);
    (rows, b[9], b[10] as u32, b[11] as u32, b[12] as u32)
}

fn texel(b: &[f32], w: u32, i: u32, j: u32) -> Vec3 {
    let k = ENV_HEADER + 3 * (i * w + j) as usize;
    Vec3::new(b[k], b[k + 1], b[k + 2])
}

/// Radiance arriving from world direction `dir` (bilinear, scaled).
pub fn env_eval(b: &[f32], dir: Vec3) -> Vec3 {
    let (rot, scale, w, h, mapping) = header(b);
    let (x, y) = dir_to_image(mapping, (rot * dir).normalize());
    // Columns: texel centres at (j + ½)/W, wrapping. Rows (lat-long, as
    // Mitsuba 3 does): the first at the top pole, the last at the bottom
    // one, v = i/(H − 1). Probe: texel centres on both axes.
    let px = x * w as f32 - 0.5;
    let py = if mapping == MAPPING_LATLONG { y * (h - 1) as f32 } else { (y * h as f32 - 0.5).clamp(0.0, h as f32 - 1.0) };
    let (x0, y0) = (px.floor(), py.floor());
    let (fx, fy) = (px - x0, py - y0);
    let col = |c: f32| -> u32 {
        if mapping == MAPPING_LATLONG {
            (c as i32).rem_euclid(w as i32) as u32
        } else {
            (c.max(0.0) as u32).min(w - 1)
        }
    };
    let (j0, j1) = (col(x0), col(x0 + 1.0));
    let (i0, i1) = (y0 as u32, (y0 as u32 + 1).min(h - 1));
    let top = texel(b, w, i0, j0) * (1.0 - fx) + texel(b, w, i0, j1) * fx;
    let bottom = texel(b, w, i1, j0) * (1.0 - fx) + texel(b, w, i1, j1) * fx;
    (top * (1.0 - fy) + bottom * fy) * scale
}

fn offsets(w: u32, h: u32) -> (usize, usize) {
    let m = ENV_HEADER + 3 * (w * h) as usize;
    (m, m + h as usize + 1)
}

/// Index k with cdf[k] ≤ u < cdf[k + 1] among `n` intervals.
fn find_interval(cdf: &[f32], n: u32, u: f32) -> u32 {
    let (mut lo, mut hi) = (0u32, n - 1);
    while lo < hi {
        let mid = (lo + hi).div_ceil(2);
        if cdf[mid as usize] <= u {
            lo = mid;
        } else {
            hi = mid - 1;
        }
    }
    lo
}

/// A world direction drawn from the map's distribution, and its pdf per
/// unit solid angle (0 when the sample is degenerate).
pub fn env_sample(b: &[f32], u: f32, v: f32) -> (Vec3, f32) {
    let (rot, _, w, h, mapping) = header(b);
    let (mo, co) = offsets(w, h);
    let m = &b[mo..mo + h as usize + 1];
    let i = find_interval(m, h, u);
    let pr = m[i as usize + 1] - m[i as usize];
    let c = &b[co + (i * (w + 1)) as usize..co + ((i + 1) * (w + 1)) as usize];
    let j = find_interval(c, w, v);
    let pc = c[j as usize + 1] - c[j as usize];
    if !(pr > 0.0 && pc > 0.0) {
        return (Vec3::Z, 0.0);
    }
    let fy = ((u - m[i as usize]) / pr).clamp(0.0, 1.0);
    let fx = ((v - c[j as usize]) / pc).clamp(0.0, 1.0);
    let (x, y) = ((j as f32 + fx) / w as f32, (i as f32 + fy) / h as f32);
    let jac = jacobian(mapping, x, y);
    if !(jac > 0.0) {
        return (Vec3::Z, 0.0);
    }
    let pdf = pr * pc * (w * h) as f32 / jac;
    (rot.transpose() * image_to_dir(mapping, x, y), pdf)
}

/// The pdf per unit solid angle with which [`env_sample`] returns `dir`.
pub fn env_pdf(b: &[f32], dir: Vec3) -> f32 {
    let (rot, _, w, h, mapping) = header(b);
    let (x, y) = dir_to_image(mapping, (rot * dir).normalize());
    let jac = jacobian(mapping, x, y);
    if !(jac > 0.0) {
        return 0.0;
    }
    let (mo, co) = offsets(w, h);
    let i = ((y * h as f32) as u32).min(h - 1);
    let j = ((x * w as f32) as u32).min(w - 1);
    let pr = b[mo + i as usize + 1] - b[mo + i as usize];
    let c = co + (i * (w + 1)) as usize;
    let pc = b[c + j as usize + 1] - b[c + j as usize];
    pr * pc * (w * h) as f32 / jac
}
