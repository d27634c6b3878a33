//! `[[lights]]` (point, spot, directional) and `[sky]` (constant or an
//! environment map).

use std::path::Path;

use glam::Vec3;

use super::super::reader::{err, Result, SpanError, Table, Value};
use super::super::{LightDesc, SkyDesc};
use super::keys::*;
use super::{f32x3, COORD, RADIANCE};

/// Light types and the keys besides `type` each accepts.
const LIGHT_KEYS: &[(&str, &[&str])] = &[
    ("point", &["position", "intensity"]),
    ("spot", &["position", "look_at", "direction", "intensity", "angle", "blend", "falloff"]),
    ("directional", &["direction", "irradiance"]),
];

pub(super) fn parse_light(i: usize, v: &Value) -> Result<LightDesc> {
    let t = Table::from_value(format!("lights[{i}]"), v, LIGHT)?;
    let names: Vec<&str> = LIGHT_KEYS.iter().map(|k| k.0).collect();
    let kind = t.choice("type", None, &names)?;
    let allowed = LIGHT_KEYS.iter().find(|(k, _)| *k == kind.get_ref()).map_or(&[][..], |(_, a)| *a);
    for key in LIGHT.iter().filter(|k| **k != "type" && !allowed.contains(k)) {
        if let Some(val) = t.get(key) {
            let kind = kind.get_ref();
            return err(val.span(), format!("`{key}` does not apply to a {kind} light"), format!("the keys of {kind}: {}", allowed.join(", ")));
        }
    }
    let pos = |t: &Table| -> Result<Vec3> { Ok(Vec3::from(f32x3(t.vec3("position", None, -COORD, COORD)?))) };
    let intensity = |t: &Table| -> Result<[f32; 3]> { Ok(f32x3(t.vec3("intensity", None, 0.0, RADIANCE)?)) };
    // A unit direction from `direction`, or from `position` to `look_at`.
    let direction = |t: &Table, position: Option<Vec3>| -> Result<Vec3> {
        let (d, span) = match (t.get("direction"), t.get("look_at"), position) {
            (Some(v), None, _) => (Vec3::from(f32x3(t.vec3("direction", None, -COORD, COORD)?)), v.span()),
            (None, Some(v), Some(p)) => (Vec3::from(f32x3(t.vec3("look_at", None, -COORD, COORD)?)) - p, v.span()),
            (Some(v), Some(_), _) => return err(v.span(), "`direction` and `look_at` both given", "one of them"),
            _ => return err(t.span.clone(), format!("{} needs a direction", t.name), if position.is_some() { "direction = [x, y, z] or look_at = [x, y, z]" } else { "direction = [x, y, z]" }),
        };
        let len = d.length();
        if !(len > 0.0 && len.is_finite()) {
            return err(span, "the light's direction is the zero vector", "a non-zero direction");
        }
        Ok(d / len)
    };
    Ok(match kind.get_ref().as_str() {
        "point" => LightDesc::Point { position: pos(&t)?, intensity: intensity(&t)? },
        "spot" => {
            let position = pos(&t)?;
            let direction = direction(&t, Some(position))?;
            let angle = t.number("angle", Some(30.0), 0.01, 90.0)?;
            let blend = t.number("blend", Some(0.2), 0.0, 1.0)?;
            let outer = angle.to_radians();
            let inner = outer * (1.0 - blend);
            let linear_angle = t.choice("falloff", Some("smooth"), &["smooth", "linear_angle"])?.get_ref() == "linear_angle";
            LightDesc::Spot { position, direction, intensity: intensity(&t)?, cos_outer: outer.cos() as f32, cos_inner: inner.cos() as f32, linear_angle }
        }
        _ => LightDesc::Directional { direction: direction(&t, None)?, irradiance: f32x3(t.vec3("irradiance", None, 0.0, RADIANCE)?) },
    })
}

pub(super) fn parse_sky(v: &Value, dir: &Path) -> Result<SkyDesc> {
    let t = Table::from_value("[sky]", v, SKY)?;
    let Some(map) = t.get("map") else {
        for key in ["mapping", "rotate", "scale"] {
            if let Some(k) = t.get(key) {
                return err(k.span(), format!("`{key}` applies to an environment map"), format!("a `map` in [sky], or no `{key}`"));
            }
        }
        return Ok(SkyDesc::Constant(f32x3(t.vec3("radiance", None, 0.0, RADIANCE)?)));
    };
    if let Some(r) = t.get("radiance") {
        return err(r.span(), "`radiance` and `map` both given", "either a constant `radiance` or a `map`");
    }
    let file = t.string("map", None)?;
    let full = dir.join(file.get_ref());
    let (width, height, texels) = crate::lights::envmap::load_env_image(&full).map_err(|e| SpanError { span: map.span(), message: e, expected: Some("a readable .hdr or .exr lat-long or light-probe image".into()) })?;
    if width == 0 || height == 0 || texels.iter().any(|p| p.iter().any(|c| !c.is_finite() || *c < 0.0)) {
        return err(map.span(), format!("`{}` has non-finite or negative texels (or no pixels)", file.get_ref()), "finite, non-negative radiance");
    }
    let mapping = match t.choice("mapping", Some("latlong"), &["latlong", "probe"])?.get_ref().as_str() {
        "latlong" => crate::lights::envmap::MAPPING_LATLONG,
        _ => crate::lights::envmap::MAPPING_PROBE,
    };
    let map_to_world = match t.get("rotate") {
        None => glam::Mat3::IDENTITY,
        Some(r) => {
            let r = Table::from_value("[sky].rotate", r, ROTATE)?;
            let axis = Vec3::from(f32x3(r.vec3("axis", None, -COORD, COORD)?));
            if !(axis.length() > 0.0) {
                return err(r.get("axis").map(|a| a.span()).unwrap_or(r.span.clone()), "rotation axis has zero length", "a non-zero axis");
            }
            let angle = r.number("angle", None, -1e6, 1e6)?;
            glam::Mat3::from_axis_angle(axis.normalize(), (angle as f32).to_radians())
        }
    };
    let scale = t.number("scale", Some(1.0), 0.0, RADIANCE)? as f32;
    Ok(SkyDesc::Map { width, height, texels: std::sync::Arc::new(texels), mapping, map_to_world, scale })
}
