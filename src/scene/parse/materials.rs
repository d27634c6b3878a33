//! `[materials.NAME]`: each type and the keys it accepts.

use toml::de::DeValue;

use super::super::reader::{array, err, Result, Table, Value};
use super::super::MaterialDesc;
use super::keys::*;
use super::media::{medium_ref, NamedMedium};
use super::textures::{colour, Textures};
use super::{f32x3, COORD};

/// Material types, and the keys besides `type` that each accepts.
const MATERIAL_TYPES: &[&str] = &["diffuse", "mirror", "dielectric", "conductor", "thin_dielectric", "plastic", "ashikhmin_shirley"];
const MATERIAL_KEYS: &[(&str, &[&str])] = &[
    ("diffuse", &["albedo"]),
    ("mirror", &["reflectance"]),
    ("dielectric", &["ior", "ior_outside", "medium"]),
    ("conductor", &["eta", "k", "preset", "roughness", "tangent"]),
    ("thin_dielectric", &["ior", "transmittance"]),
    ("plastic", &["albedo", "ior", "roughness"]),
    ("ashikhmin_shirley", &["diffuse", "specular", "nu", "nv", "tangent"]),
];
/// Conductor presets: (name, η, k) in linear RGB (the values pbrt and
/// Mitsuba use for these metals' RGB approximations).
pub const CONDUCTOR_PRESETS: &[(&str, [f32; 3], [f32; 3])] = &[
    ("gold", [0.143119, 0.374957, 1.44248], [3.98316, 2.38572, 1.60322]),
    ("silver", [0.155265, 0.116723, 0.138342], [4.82835, 3.12225, 2.14696]),
    ("copper", [0.200438, 0.924033, 1.10221], [3.91295, 2.45285, 2.14219]),
    ("aluminium", [1.65746, 0.880369, 0.521229], [9.22387, 6.26952, 4.837]),
];
/// Accepted GGX α (the roughness itself) and Phong exponents.
const ALPHA_MAX: f64 = 4.0;
const EXPONENT_MAX: f64 = 1e6;
/// Accepted range of an index of refraction.
const IOR: (f64, f64) = (1e-3, 100.0);
pub(crate) type NamedMaterial = (String, Span, MaterialDesc);
type Span = std::ops::Range<usize>;

/// Each material with the textures of its two colour slots (the albedo
/// slot: diffuse albedo, mirror reflectance, plastic albedo,
/// Ashikhmin–Shirley diffuse; the second: Ashikhmin–Shirley specular).
pub(super) fn parse_materials(v: Option<&Value>, media: &[NamedMedium], textures: &mut Textures) -> Result<Vec<(NamedMaterial, [Option<u32>; 2])>> {
    let Some(v) = v else { return Ok(Vec::new()) };
    let DeValue::Table(map) = v.get_ref() else {
        return err(v.span(), "`materials` must be a table of named materials", "[materials.NAME] tables");
    };
    let mut entries: Vec<_> = map.iter().collect();
    entries.sort_by_key(|(k, _)| k.span().start);
    let mut out = Vec::new();
    for (name, m) in entries {
        let label = format!("[materials.{}]", name.get_ref());
        let t = Table::from_value(label, m, MATERIAL)?;
        let kind = t.choice("type", None, MATERIAL_TYPES)?;
        let allowed = MATERIAL_KEYS.iter().find(|(k, _)| *k == kind.get_ref()).map_or(&[][..], |(_, a)| *a);
        for key in MATERIAL.iter().filter(|k| **k != "type" && !allowed.contains(k)) {
            if let Some(val) = t.get(key) {
                let kind = kind.get_ref();
                return err(val.span(), format!("`{key}` does not apply to a {kind} material"), format!("the keys of {kind}: {}", allowed.join(", ")));
            }
        }
        let mut slots = [None, None];
        let desc = match kind.get_ref().as_str() {
            "diffuse" => {
                let (albedo, tex) = colour(&t, "albedo", [0.5; 3], textures)?;
                slots[0] = tex;
                MaterialDesc::Diffuse { albedo }
            }
            "mirror" => {
                let (reflectance, tex) = colour(&t, "reflectance", [1.0; 3], textures)?;
                slots[0] = tex;
                MaterialDesc::Mirror { reflectance }
            }
            "dielectric" => MaterialDesc::Dielectric {
                ior: t.number("ior", Some(1.5), IOR.0, IOR.1)? as f32,
                ior_outside: t.number("ior_outside", Some(1.0), IOR.0, IOR.1)? as f32,
                medium: medium_ref(&t, "medium", media)?,
            },
            "conductor" => parse_conductor(&t)?,
            "thin_dielectric" => MaterialDesc::ThinDielectric {
                ior: t.number("ior", Some(1.5), IOR.0, IOR.1)? as f32,
                transmittance: f32x3(t.vec3("transmittance", Some([1.0; 3]), 0.0, 1.0)?),
            },
            "plastic" => {
                let (albedo, tex) = colour(&t, "albedo", [0.5; 3], textures)?;
                slots[0] = tex;
                MaterialDesc::Plastic { albedo, ior: t.number("ior", Some(1.5), 1.0, IOR.1)? as f32, alpha: t.number("roughness", Some(0.0), 0.0, ALPHA_MAX)? as f32 }
            }
            _ => {
                let (diffuse, td) = colour(&t, "diffuse", [0.5; 3], textures)?;
                let (specular, ts) = colour(&t, "specular", [0.05; 3], textures)?;
                slots = [td, ts];
                MaterialDesc::AshikhminShirley {
                diffuse,
                specular,
                nu: t.number("nu", Some(100.0), 0.0, EXPONENT_MAX)? as f32,
                nv: t.number("nv", Some(100.0), 0.0, EXPONENT_MAX)? as f32,
                tangent: parse_tangent(&t)?,
                }
            }
        };
        out.push(((name.get_ref().to_string(), name.span(), desc), slots));
    }
    Ok(out)
}

fn parse_conductor(t: &Table) -> Result<MaterialDesc> {
    let (eta, k);
    if t.has("preset") {
        for key in ["eta", "k"] {
            if let Some(v) = t.get(key) {
                return err(v.span(), format!("`{key}` and `preset` both given"), "either `preset` or `eta` and `k`");
            }
        }
        let names: Vec<&str> = CONDUCTOR_PRESETS.iter().map(|p| p.0).collect();
        let name = t.choice("preset", None, &names)?;
        let (_, e, kk) = CONDUCTOR_PRESETS.iter().find(|p| p.0 == name.get_ref()).expect("a listed preset");
        (eta, k) = (*e, *kk);
    } else if t.has("eta") || t.has("k") {
        eta = f32x3(t.vec3("eta", None, 1e-4, IOR.1)?);
        k = f32x3(t.vec3("k", None, 0.0, 1e3)?);
    } else {
        return err(t.span.clone(), format!("{} needs `preset` or both `eta` and `k`", t.name), "preset = \"gold\" | \"silver\" | \"copper\" | \"aluminium\", or eta = [r, g, b] and k = [r, g, b]");
    }
    let alpha = match t.get("roughness") {
        None => [0.0, 0.0],
        Some(v) => match v.get_ref() {
            toml::de::DeValue::Array(_) => {
                let a = array(v, "roughness", "a number or [αu, αv]")?;
                if a.len() != 2 {
                    return err(v.span(), format!("`roughness` has {} elements", a.len()), "a number, or 2 numbers: [αu, αv]");
                }
                let n = |x: &Value| super::super::reader::number(x, "roughness", 0.0, ALPHA_MAX).map(|x| x as f32);
                [n(&a[0])?, n(&a[1])?]
            }
            _ => {
                let a = super::super::reader::number(v, "roughness", 0.0, ALPHA_MAX)? as f32;
                [a, a]
            }
        },
    };
    Ok(MaterialDesc::Conductor { eta, k, alpha, tangent: parse_tangent(t)? })
}

fn parse_tangent(t: &Table) -> Result<Option<[f32; 3]>> {
    let Some(v) = t.get("tangent") else { return Ok(None) };
    let d = f32x3(t.vec3("tangent", None, -COORD, COORD)?);
    if d.iter().map(|x| x * x).sum::<f32>() <= 0.0 {
        return err(v.span(), "`tangent` is the zero vector", "a non-zero direction [x, y, z]");
    }
    Ok(Some(d))
}
