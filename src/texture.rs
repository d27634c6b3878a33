//! Textures: a colour that varies over a surface. Twin of
//! `shaders/texture.wgsl`; compiled into the kernels only for scenes with
//! textures (`HAS_TEXTURES`).
//!
//! - `image`: a PNG (8-bit, decoded from sRGB), EXR or HDR (linear), looked
//!   up bilinearly at the hit's uv: u to the right, v up (texel row 0 is
//!   the image's top, at v = 1), `wrap = "repeat"` or `"clamp"`;
//! - `checker`: cells `scale` wide in uv, `even` where ⌊u/s⌋ + ⌊v/s⌋ is
//!   even, else `odd`;
//! - `checker_volume` (LiAR's CheckerVolume): cubes `scale` wide in shader
//!   space, `even` where ⌊x/s⌋ + ⌊y/s⌋ + ⌊z/s⌋ is even.
//!
//! Shader space is the object space of the shape (or CSG node) the
//! material is attached to: a hit's point goes through the inverse of that
//! node's transform ([`crate::layout::Triangle::flags`] bits 16 and up name
//! the space, `SceneData::space_words`), so a transformed shape carries its
//! pattern with it. The records, the texels and the spaces are flat words
//! of the auxiliary block (`frame.texture_base`, `frame.space_base`).

use glam::{Mat4, Vec2, Vec3};

/// A texture as the scene describes it.
#[derive(Debug, Clone, PartialEq)]
pub enum TextureDesc {
    Image { width: u32, height: u32, texels: std::sync::Arc<Vec<[f32; 3]>>, wrap: u32 },
    Checker { even: [f32; 3], odd: [f32; 3], scale: f32 },
    CheckerVolume { even: [f32; 3], odd: [f32; 3], scale: f32 },
}

/// `TextureDesc` kinds as the records hold them.
pub const TEXTURE_IMAGE: u32 = 0;
pub const TEXTURE_CHECKER: u32 = 1;
pub const TEXTURE_CHECKER_VOLUME: u32 = 2;
/// Image wrap modes.
pub const WRAP_REPEAT: u32 = 0;
pub const WRAP_CLAMP: u32 = 1;
/// Words per texture record: kind, wrap, width, height, texel offset (in
/// the auxiliary words), scale, 0, 0, even (3), 0, odd (3), 0.
pub const TEXTURE_WORDS: u32 = 16;
/// Words per shader space: the world (or object) to shader space matrix's
/// three rows.
pub const SPACE_WORDS: u32 = 12;
/// A material's texture slot that holds none (`Material::textures`, 16
/// bits per slot).
pub const NO_TEXTURE: u32 = 0xffff;
/// Most textures a scene may use (16 bits per slot, one value reserved).
pub const MAX_TEXTURES: usize = 0xffff;
/// The flags bits that name a primitive's shader space: `flags >>
/// SPACE_SHIFT` is 0 for the identity, else 1 + its index in the spaces'
/// block.
pub const SPACE_SHIFT: u32 = 16;
/// Most shader spaces (shapes beyond share the identity).
pub const MAX_SPACES: usize = 0xffff;

/// The mean colour of a texture (an image's texels; a checker's two cells
/// equally).
pub fn texture_mean(t: &TextureDesc) -> [f32; 3] {
    match t {
        TextureDesc::Image { texels, .. } => {
            let mut s = [0.0f64; 3];
            for p in texels.iter() {
                for k in 0..3 {
                    s[k] += p[k] as f64;
                }
            }
            s.map(|c| (c / texels.len().max(1) as f64) as f32)
        }
        TextureDesc::Checker { even, odd, .. } | TextureDesc::CheckerVolume { even, odd, .. } => [0, 1, 2].map(|k| 0.5 * (even[k] + odd[k])),
    }
}

/// Decodes an 8-bit sRGB value to linear (the IEC 61966-2-1 curve).
pub fn srgb_to_linear(c: u8) -> f32 {
    let x = c as f32 / 255.0;
    if x <= 0.04045 {
        x / 12.92
    } else {
        ((x + 0.055) / 1.055).powf(2.4)
    }
}

/// Reads an image texture: PNG (sRGB), EXR or HDR (linear).
pub fn load_texture_image(path: &std::path::Path) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    let ext = path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("hdr") | Some("exr") => crate::lights::envmap::load_env_image(path),
        Some("png") => {
            let bytes = crate::scene::mesh_file::read_input(path, "texture")?;
            texture_from_png(&bytes).map_err(|e| format!("cannot read `{}`: {e}", path.display()))
        }
        _ => Err(format!("`{}`: a texture image must be a .png, .exr or .hdr file", path.display())),
    }
}

/// A PNG's texels, decoded from sRGB (alpha ignored); the size is checked
/// against `image_io::MAX_IMAGE_TEXELS` before the pixels are decoded.
pub fn texture_from_png(bytes: &[u8]) -> Result<(u32, u32, Vec<[f32; 3]>), String> {
    use image::ImageDecoder;
    let decoder = image::codecs::png::PngDecoder::new(std::io::Cursor::new(bytes)).map_err(|e| e.to_string())?;
    let (w, h) = decoder.dimensions();
    if w as u64 * h as u64 > crate::image_io::MAX_IMAGE_TEXELS {
        return Err(format!("the image is {w}x{h}, more than the {} texels liar-gpu reads", crate::image_io::MAX_IMAGE_TEXELS));
    }
    let img = image::DynamicImage::from_decoder(decoder).map_err(|e| e.to_string())?.into_rgb8();
    Ok((w, h, img.pixels().map(|p| p.0.map(srgb_to_linear)).collect()))
}

/// The texture block as the auxiliary words hold it (at
/// `frame.texture_base`): the records, then the texels, whose offsets count
/// from the block's start.
pub fn texture_words(textures: &[TextureDesc]) -> Vec<f32> {
    let mut records = Vec::new();
    let mut texels: Vec<f32> = Vec::new();
    let first_texel = TEXTURE_WORDS * textures.len() as u32;
    for t in textures {
        let (kind, wrap, w, h, offset, scale, even, odd) = match t {
            TextureDesc::Image { width, height, texels: tx, wrap } => {
                let offset = first_texel + texels.len() as u32;
                texels.extend(tx.iter().flatten());
                (TEXTURE_IMAGE, *wrap, *width, *height, offset, 1.0, [0.0; 3], [0.0; 3])
            }
            TextureDesc::Checker { even, odd, scale } => (TEXTURE_CHECKER, 0, 0, 0, 0, *scale, *even, *odd),
            TextureDesc::CheckerVolume { even, odd, scale } => (TEXTURE_CHECKER_VOLUME, 0, 0, 0, 0, *scale, *even, *odd),
        };
        let bits = |u: u32| f32::from_bits(u);
        records.extend([bits(kind), bits(wrap), bits(w), bits(h), bits(offset), scale, 0.0, 0.0, even[0], even[1], even[2], 0.0, odd[0], odd[1], odd[2], 0.0]);
    }
    records.extend(texels);
    records
}

/// The rows of a shader space: the inverse of `to_world` (the transform of
/// the node the material is attached to), 3 × 4.
pub fn space_rows(to_world: &Mat4) -> [f32; 12] {
    let m = to_world.inverse();
    let r = |i: usize| m.row(i);
    let (a, b, c) = (r(0), r(1), r(2));
    [a.x, a.y, a.z, a.w, b.x, b.y, b.z, b.w, c.x, c.y, c.z, c.w]
}

fn word(aux: &[f32], i: u32) -> f32 {
    aux[i as usize]
}

fn uword(aux: &[f32], i: u32) -> u32 {
    aux[i as usize].to_bits()
}

/// A wrapped texel index.
fn wrap_index(i: i32, n: u32, wrap: u32) -> u32 {
    if wrap == WRAP_CLAMP {
        i.clamp(0, n as i32 - 1) as u32
    } else {
        i.rem_euclid(n as i32) as u32
    }
}

fn texel(aux: &[f32], offset: u32, w: u32, x: u32, y: u32) -> Vec3 {
    let k = offset + 3 * (y * w + x);
    Vec3::new(word(aux, k), word(aux, k + 1), word(aux, k + 2))
}

/// Texture `t`'s colour at texture coordinates `uv` and shader-space point
/// `p`; `aux` is the texture block ([`texture_words`]).
pub fn texture_eval(aux: &[f32], t: u32, uv: Vec2, p: Vec3) -> Vec3 {
    let r = TEXTURE_WORDS * t;
    let kind = uword(aux, r);
    let even = Vec3::new(word(aux, r + 8), word(aux, r + 9), word(aux, r + 10));
    let odd = Vec3::new(word(aux, r + 12), word(aux, r + 13), word(aux, r + 14));
    let scale = word(aux, r + 5);
    if kind == TEXTURE_CHECKER {
        let c = (uv.x / scale).floor() + (uv.y / scale).floor();
        return if c - 2.0 * (c * 0.5).floor() == 0.0 { even } else { odd };
    }
    if kind == TEXTURE_CHECKER_VOLUME {
        let c = (p.x / scale).floor() + (p.y / scale).floor() + (p.z / scale).floor();
        return if c - 2.0 * (c * 0.5).floor() == 0.0 { even } else { odd };
    }
    let (wrap, w, h, offset) = (uword(aux, r + 1), uword(aux, r + 2), uword(aux, r + 3), uword(aux, r + 4));
    // Texel centres at half-integers; v up, row 0 at the top.
    let x = uv.x * w as f32 - 0.5;
    let y = (1.0 - uv.y) * h as f32 - 0.5;
    let (fx, fy) = (x.floor(), y.floor());
    let (tx, ty) = (x - fx, y - fy);
    let (x0, y0) = (fx as i32, fy as i32);
    let (xa, xb) = (wrap_index(x0, w, wrap), wrap_index(x0 + 1, w, wrap));
    let (ya, yb) = (wrap_index(y0, h, wrap), wrap_index(y0 + 1, h, wrap));
    let top = texel(aux, offset, w, xa, ya) * (1.0 - tx) + texel(aux, offset, w, xb, ya) * tx;
    let bottom = texel(aux, offset, w, xa, yb) * (1.0 - tx) + texel(aux, offset, w, xb, yb) * tx;
    top * (1.0 - ty) + bottom * ty
}

/// A point through the shader space named by a primitive's `flags`
/// (identity when its bits are 0); `aux` is the spaces' block (at
/// `frame.space_base`).
pub fn to_shader_space(aux: &[f32], flags: u32, p: Vec3) -> Vec3 {
    let space = flags >> SPACE_SHIFT;
    if space == 0 {
        return p;
    }
    let b = SPACE_WORDS * (space - 1);
    let row = |i: u32| Vec3::new(word(aux, b + 4 * i), word(aux, b + 4 * i + 1), word(aux, b + 4 * i + 2)).dot(p) + word(aux, b + 4 * i + 3);
    Vec3::new(row(0), row(1), row(2))
}
