//! `[media.NAME]`: participating media, referenced by name from a
//! dielectric's `medium` (its interior) and from `[render] medium` (the
//! space the camera starts in).

use toml::de::DeValue;

use super::super::reader::{err, Result, Table, Value};
use super::super::MediumDesc;
use super::f32x3;
use super::keys::MEDIUM;

/// Largest accepted absorption or scattering coefficient, per unit length.
const SIGMA_MAX: f64 = 1e9;
/// Largest accepted |priority|.
const PRIORITY_MAX: i64 = 1 << 20;

pub(crate) type NamedMedium = (String, MediumDesc);

pub(super) fn parse_media(v: Option<&Value>) -> Result<Vec<NamedMedium>> {
    let Some(v) = v else { return Ok(Vec::new()) };
    let DeValue::Table(map) = v.get_ref() else {
        return err(v.span(), "`media` must be a table of named media", "[media.NAME] tables");
    };
    let mut entries: Vec<_> = map.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    let mut out = Vec::new();
    for (name, m) in entries {
        let t = Table::from_value(format!("[media.{}]", name.get_ref()), m, MEDIUM)?;
        let absorption = f32x3(t.vec3("absorption", Some([0.0; 3]), 0.0, SIGMA_MAX)?);
        let scattering = f32x3(t.vec3("scattering", Some([0.0; 3]), 0.0, SIGMA_MAX)?);
        let phase_g = t.number("phase_g", Some(0.0), -1.0, 1.0)?;
        if phase_g.abs() >= 1.0 {
            return err(t.get("phase_g").unwrap().span(), format!("`phase_g` = {phase_g} is not in (-1, 1)"), "a Henyey-Greenstein asymmetry strictly between -1 and 1");
        }
        let priority = t.integer("priority", Some(0), -PRIORITY_MAX, PRIORITY_MAX)? as i32;
        out.push((name.get_ref().to_string(), MediumDesc { absorption, scattering, phase_g: phase_g as f32, priority }));
    }
    Ok(out)
}

/// The index of the medium named by `t`'s `key` (absent: `None`).
pub(super) fn medium_ref(t: &Table, key: &str, media: &[NamedMedium]) -> Result<Option<u32>> {
    if !t.has(key) {
        return Ok(None);
    }
    let name = t.string(key, None)?;
    match media.iter().position(|(n, _)| n == name.get_ref()) {
        Some(i) => Ok(Some(i as u32)),
        None => {
            let names: Vec<_> = media.iter().map(|(n, _)| n.as_str()).collect();
            let exp = if names.is_empty() { "a [media.NAME] table (none defined)".into() } else { format!("one of: {}", names.join(", ")) };
            err(name.span(), format!("medium `{}` is not defined", name.get_ref()), exp)
        }
    }
}
