//! A colour that may be a texture: `[r, g, b]`, or an inline table
//! `{ type = "image" | "checker" | "checker_volume", ... }` (the kinds and
//! their lookup are in `crate::texture`).

use std::path::Path;

use toml::de::DeValue;

use super::super::reader::{err, Result, SpanError, Table, Value};
use super::f32x3;
use crate::texture::{TextureDesc, MAX_TEXTURES, WRAP_CLAMP, WRAP_REPEAT};

/// The keys of a texture table.
pub const TEXTURE: &[&str] = &["type", "file", "wrap", "even", "odd", "scale"];
const TEXTURE_KEYS: &[(&str, &[&str])] = &[("image", &["file", "wrap"]), ("checker", &["even", "odd", "scale"]), ("checker_volume", &["even", "odd", "scale"])];

/// Where the scene's textures are collected while its materials are read.
pub(crate) struct Textures<'a> {
    pub list: Vec<TextureDesc>,
    pub dir: &'a Path,
}

/// `key` of `t`: a colour in [0, 1] (`default` when absent), or a texture
/// table, whose index is returned with the colour `default` (unused).
pub(super) fn colour(t: &Table, key: &str, default: [f64; 3], textures: &mut Textures) -> Result<([f32; 3], Option<u32>)> {
    let Some(v) = t.get(key) else { return Ok((f32x3(default), None)) };
    if !matches!(v.get_ref(), DeValue::Table(_)) {
        return Ok((f32x3(t.vec3(key, None, 0.0, 1.0)?), None));
    }
    let tex = parse_texture(&format!("{}.{key}", t.name), v, textures.dir, 1.0)?;
    if textures.list.len() >= MAX_TEXTURES {
        return err(v.span(), "too many textures", format!("at most {MAX_TEXTURES} texture tables per scene"));
    }
    textures.list.push(tex);
    Ok((f32x3(default), Some(textures.list.len() as u32 - 1)))
}

/// A texture table; `max` bounds the checkers' colours (1 for
/// reflectances, more for emission).
pub(super) fn parse_texture(name: &str, v: &Value, dir: &Path, max: f64) -> Result<TextureDesc> {
    let t = Table::from_value(name.to_string(), v, TEXTURE)?;
    let names: Vec<&str> = TEXTURE_KEYS.iter().map(|k| k.0).collect();
    let kind = t.choice("type", None, &names)?;
    let allowed = TEXTURE_KEYS.iter().find(|(k, _)| *k == kind.get_ref()).map_or(&[][..], |(_, a)| *a);
    for key in TEXTURE.iter().filter(|k| **k != "type" && !allowed.contains(k)) {
        if let Some(val) = t.get(key) {
            let kind = kind.get_ref();
            return err(val.span(), format!("`{key}` does not apply to a {kind} texture"), format!("the keys of {kind}: {}", allowed.join(", ")));
        }
    }
    if kind.get_ref() == "image" {
        let wrap = match t.choice("wrap", Some("repeat"), &["repeat", "clamp"])?.get_ref().as_str() {
            "clamp" => WRAP_CLAMP,
            _ => WRAP_REPEAT,
        };
        let file = t.string("file", None)?;
        let span = t.get("file").unwrap().span();
        let (width, height, texels) = crate::texture::load_texture_image(&dir.join(file.get_ref())).map_err(|e| SpanError { span: span.clone(), message: e, expected: Some("a readable .png, .exr or .hdr image".into()) })?;
        if width == 0 || height == 0 || texels.iter().any(|p| p.iter().any(|c| !c.is_finite() || *c < 0.0)) {
            return err(span, format!("`{}` has non-finite or negative texels (or no pixels)", file.get_ref()), "finite, non-negative colours");
        }
        return Ok(TextureDesc::Image { width, height, texels: std::sync::Arc::new(texels), wrap });
    }
    let even = f32x3(t.vec3("even", Some([0.8; 3]), 0.0, max)?);
    let odd = f32x3(t.vec3("odd", Some([0.2; 3]), 0.0, max)?);
    let scale = t.number("scale", Some(1.0), 1e-30, 1e18)? as f32;
    Ok(if kind.get_ref() == "checker" { TextureDesc::Checker { even, odd, scale } } else { TextureDesc::CheckerVolume { even, odd, scale } })
}
