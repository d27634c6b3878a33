//! TOML scene → [`SceneDesc`]. Each table's accepted keys are listed where it
//! is read; `docs/scene-format.md` documents the same keys (a test checks that
//! every key named here appears there).

use std::collections::HashSet;
use std::path::{Path, PathBuf};

use glam::{Mat4, Vec3};
use toml::de::{DeTable, DeValue};

use super::mesh_file::{load_mesh, MeshData};
use super::reader::{array, err, integer, vec3, Result, SpanError, Table, Value};
use super::transform::parse_transform;
use super::*;

/// Largest accepted image side, pixels.
pub const MAX_RESOLUTION: u32 = 8192;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;
/// Most triangles one mesh may subdivide into (12 levels of a cube are 201 M).
pub const MAX_SUBDIVIDED_TRIANGLES: u64 = 1 << 25;
/// Largest accepted `max_depth`.
pub const MAX_DEPTH: u32 = 1024;

const COORD: f64 = 1e18;
const RADIANCE: f64 = 1e12;

/// The keys each table accepts (also checked against docs/scene-format.md).
pub mod keys {
    pub const TOP: &[&str] = &["camera", "render", "materials", "shapes", "objects", "lights", "sky", "photons"];
    pub const LIGHT: &[&str] = &["type", "position", "look_at", "direction", "intensity", "irradiance", "angle", "blend"];
    pub const PHOTONS: &[&str] =
        &["count", "caustic_quality", "radius", "gather_rays", "irradiance_fraction", "passes", "alpha", "final_gather"];
    pub const CAMERA: &[&str] = &["position", "look_at", "up", "fov", "resolution"];
    pub const RENDER: &[&str] = &["spp", "max_depth", "seed", "integrator", "backend", "output"];
    pub const MATERIAL: &[&str] = &[
        "type",
        "albedo",
        "reflectance",
        "ior",
        "ior_outside",
        "eta",
        "k",
        "preset",
        "roughness",
        "tangent",
        "transmittance",
        "diffuse",
        "specular",
        "nu",
        "nv",
    ];
    pub const SHAPE: &[&str] =
        &["type", "material", "emission", "two_sided", "transform", "flip_normals", "center", "radius", "normal", "segments", "vertices", "indices", "file", "smooth", "max_angle", "subdivision", "object", "uvs", "op", "a", "b"];
    pub const SKY: &[&str] = &["radiance", "map", "mapping", "rotate", "scale"];
    pub const TRANSFORM: &[&str] = &["scale", "rotate", "translate", "matrix"];
    pub const ROTATE: &[&str] = &["axis", "angle"];
}
use keys::*;

/// Material types, and the keys besides `type` that each accepts.
const MATERIAL_TYPES: &[&str] = &["diffuse", "mirror", "dielectric", "conductor", "thin_dielectric", "plastic", "ashikhmin_shirley"];
const MATERIAL_KEYS: &[(&str, &[&str])] = &[
    ("diffuse", &["albedo"]),
    ("mirror", &["reflectance"]),
    ("dielectric", &["ior", "ior_outside"]),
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
const INTEGRATORS: &[&str] = &["path", "photon"];
/// Most photon paths per pass.
pub const MAX_PHOTONS: u32 = 1 << 26;

/// Parses scene text; `path` names the file in messages and anchors mesh paths.
pub fn parse_scene(path: &Path, source: &str) -> std::result::Result<SceneDesc, SceneError> {
    let locate = |e: SpanError| {
        let mut s = SceneError::at(path, source, e.span, e.message);
        s.expected = e.expected;
        s
    };
    let doc = DeTable::parse(source).map_err(|e| {
        let span = e.span().unwrap_or(0..0);
        let msg = e.message().lines().next().unwrap_or("invalid TOML").trim().to_string();
        SceneError::at(path, source, span, format!("TOML syntax error: {msg}"))
    })?;
    parse_doc(path, &doc).map_err(locate)
}

fn parse_doc(path: &Path, doc: &toml::Spanned<DeTable>) -> Result<SceneDesc> {
    let top = Table::new("the top level", doc.span(), doc.get_ref(), TOP)?;
    let camera = match top.get("camera") {
        Some(v) => parse_camera(v)?,
        None => return err(0..0, "missing table [camera]", "a [camera] table"),
    };
    let render = parse_render(top.get("render"), path)?;
    let materials = parse_materials(top.get("materials"))?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let objects = parse_objects(top.get("objects"), &materials, dir)?;
    let shapes = match top.get("shapes") {
        None => Vec::new(),
        Some(v) => {
            let a = array(v, "shapes", "an array of tables: [[shapes]]")?;
            a.iter().enumerate().map(|(i, s)| parse_shape(&format!("shapes[{i}]"), s, &materials, dir, Some(&objects), &Outer::WORLD)).collect::<Result<_>>()?
        }
    };
    let sky = match top.get("sky") {
        None => None,
        Some(v) => Some(parse_sky(v, path.parent().unwrap_or(Path::new(".")))?),
    };
    let photons = parse_photons(top.get("photons"))?;
    let lights = match top.get("lights") {
        None => Vec::new(),
        Some(v) => {
            let a = array(v, "lights", "an array of tables: [[lights]]")?;
            a.iter().enumerate().map(|(i, l)| parse_light(i, l)).collect::<Result<_>>()?
        }
    };
    let materials = materials.into_iter().map(|(n, _, m)| (n, m)).collect();
    Ok(SceneDesc { path: path.to_path_buf(), camera, render, materials, shapes, objects, sky, lights, photons })
}

/// Light types and the keys besides `type` each accepts.
const LIGHT_KEYS: &[(&str, &[&str])] = &[
    ("point", &["position", "intensity"]),
    ("spot", &["position", "look_at", "direction", "intensity", "angle", "blend"]),
    ("directional", &["direction", "irradiance"]),
];

fn parse_light(i: usize, v: &Value) -> Result<LightDesc> {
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
            LightDesc::Spot { position, direction, intensity: intensity(&t)?, cos_outer: outer.cos() as f32, cos_inner: inner.cos() as f32 }
        }
        _ => LightDesc::Directional { direction: direction(&t, None)?, irradiance: f32x3(t.vec3("irradiance", None, 0.0, RADIANCE)?) },
    })
}

fn parse_sky(v: &Value, dir: &Path) -> Result<SkyDesc> {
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

fn f32x3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn v3(v: [f64; 3]) -> Vec3 {
    Vec3::from(f32x3(v))
}

fn parse_camera(v: &Value) -> Result<CameraDesc> {
    let t = Table::from_value("[camera]", v, CAMERA)?;
    let position = v3(t.vec3("position", None, -COORD, COORD)?);
    let look_at = v3(t.vec3("look_at", None, -COORD, COORD)?);
    let up = v3(t.vec3("up", Some([0.0, 1.0, 0.0]), -COORD, COORD)?);
    let fov_deg = t.number("fov", Some(40.0), 1e-3, 179.0)? as f32;
    let res = t.array("resolution", "[width, height]")?;
    let res_span = t.get("resolution").unwrap().span();
    if res.len() != 2 {
        return err(res_span, format!("`resolution` has {} elements", res.len()), "[width, height]");
    }
    let max = MAX_RESOLUTION as i64;
    let width = integer(&res[0], "resolution", 1, max)? as u32;
    let height = integer(&res[1], "resolution", 1, max)? as u32;
    let dir = look_at - position;
    if dir.length() < 1e-12 * position.length().max(1.0) {
        return err(t.get("look_at").unwrap().span(), "`look_at` equals `position`", "a point away from the camera");
    }
    if dir.normalize().cross(up).length() < 1e-6 {
        let span = t.get("up").map_or(t.span.clone(), |u| u.span());
        return err(span, "`up` is parallel to the viewing direction", "an up vector not along look_at - position");
    }
    Ok(CameraDesc { position, look_at, up, fov_deg, width, height })
}

fn parse_render(v: Option<&Value>, scene: &Path) -> Result<RenderSettings> {
    let empty = DeTable::new();
    let t = match v {
        Some(v) => Table::from_value("[render]", v, RENDER)?,
        None => Table::new("[render]", 0..0, &empty, RENDER)?,
    };
    let spp = t.integer("spp", Some(64), 1, MAX_SPP as i64)? as u32;
    let max_depth = t.integer("max_depth", Some(65), 1, MAX_DEPTH as i64)? as u32;
    let seed = t.integer("seed", Some(0), 0, u32::MAX as i64)? as u32;
    let integrator = t.choice("integrator", Some("path"), INTEGRATORS)?;
    let integrator = match integrator.get_ref().as_str() {
        "path" => Integrator::Path,
        _ => Integrator::Photon,
    };
    let backend = match t.choice("backend", Some("auto"), &["auto", "cpu", "gpu"])?.get_ref().as_str() {
        "cpu" => Backend::Cpu,
        "gpu" => Backend::Gpu,
        _ => Backend::Auto,
    };
    let outputs = match t.get("output") {
        None => {
            let stem = scene.file_stem().and_then(|s| s.to_str()).unwrap_or("render");
            vec![PathBuf::from(format!("{stem}.exr")), PathBuf::from(format!("{stem}.png"))]
        }
        Some(v) => {
            let items: Vec<&Value> = match v.get_ref() {
                DeValue::Array(a) => a.iter().collect(),
                _ => vec![v],
            };
            let mut out = Vec::new();
            for item in items {
                let s = super::reader::string(item, "output")?;
                if let Err(e) = check_output_ext(s.get_ref()) {
                    return err(s.span(), e, "a file name ending in .exr or .png");
                }
                out.push(PathBuf::from(s.into_inner()));
            }
            if out.is_empty() {
                return err(v.span(), "`output` is empty", "at least one .exr or .png path");
            }
            out
        }
    };
    Ok(RenderSettings { spp, max_depth, seed, integrator, backend, outputs })
}

fn parse_photons(v: Option<&Value>) -> Result<crate::integrator::photon::PhotonSettings> {
    let d = crate::integrator::photon::PhotonSettings::default();
    let Some(v) = v else { return Ok(d) };
    let t = Table::from_value("[photons]", v, PHOTONS)?;
    let radius = match t.get("radius") {
        None => None,
        Some(r) => match r.get_ref() {
            DeValue::String(s) if s.as_ref() == "auto" => None,
            DeValue::String(_) => return err(r.span(), "`radius` must be a length or \"auto\"", "a number > 0 or \"auto\""),
            _ => Some(super::reader::number(r, "radius", 1e-30, COORD)? as f32),
        },
    };
    if radius == Some(0.0) {
        return err(t.get("radius").unwrap().span(), "`radius` must be > 0", "a number > 0 or \"auto\"");
    }
    let s = crate::integrator::photon::PhotonSettings {
        count: t.integer("count", Some(d.count as i64), 1, MAX_PHOTONS as i64)? as u32,
        caustic_quality: t.number("caustic_quality", Some(d.caustic_quality as f64), 1.0, 1e6)? as f32,
        radius,
        gather_rays: t.integer("gather_rays", Some(d.gather_rays as i64), 1, 65536)? as u32,
        irradiance_fraction: t.number("irradiance_fraction", Some(d.irradiance_fraction as f64), 0.0, 1.0)? as f32,
        passes: t.integer("passes", Some(d.passes as i64), 1, 65536)? as u32,
        alpha: t.number("alpha", Some(d.alpha as f64), 1e-3, 1.0)? as f32,
        final_gather: t.boolean("final_gather", d.final_gather)?,
    };
    if s.passes as u64 * s.gather_rays as u64 > MAX_SPP as u64 {
        let span = t.get("passes").or(t.get("gather_rays")).unwrap().span();
        return err(span, format!("passes × gather_rays = {} samples per pixel is too many", s.passes as u64 * s.gather_rays as u64), format!("at most {MAX_SPP}"));
    }
    Ok(s)
}

/// Checks an output file name's extension (shared with the CLI's `-o`).
pub fn check_output_ext(path: &str) -> std::result::Result<(), String> {
    let ext = Path::new(path).extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
    match ext.as_deref() {
        Some("exr") | Some("png") => Ok(()),
        _ => Err(format!("output `{path}` has an unknown format")),
    }
}

pub(super) type NamedMaterial = (String, Span, MaterialDesc);
type Span = std::ops::Range<usize>;

fn parse_materials(v: Option<&Value>) -> Result<Vec<NamedMaterial>> {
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
        let desc = match kind.get_ref().as_str() {
            "diffuse" => MaterialDesc::Diffuse { albedo: f32x3(t.vec3("albedo", Some([0.5; 3]), 0.0, 1.0)?) },
            "mirror" => MaterialDesc::Mirror { reflectance: f32x3(t.vec3("reflectance", Some([1.0; 3]), 0.0, 1.0)?) },
            "dielectric" => MaterialDesc::Dielectric {
                ior: t.number("ior", Some(1.5), IOR.0, IOR.1)? as f32,
                ior_outside: t.number("ior_outside", Some(1.0), IOR.0, IOR.1)? as f32,
            },
            "conductor" => parse_conductor(&t)?,
            "thin_dielectric" => MaterialDesc::ThinDielectric {
                ior: t.number("ior", Some(1.5), IOR.0, IOR.1)? as f32,
                transmittance: f32x3(t.vec3("transmittance", Some([1.0; 3]), 0.0, 1.0)?),
            },
            "plastic" => MaterialDesc::Plastic {
                albedo: f32x3(t.vec3("albedo", Some([0.5; 3]), 0.0, 1.0)?),
                ior: t.number("ior", Some(1.5), 1.0, IOR.1)? as f32,
                alpha: t.number("roughness", Some(0.0), 0.0, ALPHA_MAX)? as f32,
            },
            _ => MaterialDesc::AshikhminShirley {
                diffuse: f32x3(t.vec3("diffuse", Some([0.5; 3]), 0.0, 1.0)?),
                specular: f32x3(t.vec3("specular", Some([0.05; 3]), 0.0, 1.0)?),
                nu: t.number("nu", Some(100.0), 0.0, EXPONENT_MAX)? as f32,
                nv: t.number("nv", Some(100.0), 0.0, EXPONENT_MAX)? as f32,
                tangent: parse_tangent(&t)?,
            },
        };
        out.push((name.get_ref().to_string(), name.span(), desc));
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
                let n = |x: &Value| super::reader::number(x, "roughness", 0.0, ALPHA_MAX).map(|x| x as f32);
                [n(&a[0])?, n(&a[1])?]
            }
            _ => {
                let a = super::reader::number(v, "roughness", 0.0, ALPHA_MAX)? as f32;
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

/// `[objects.NAME]` tables, each with `[[objects.NAME.shapes]]`: shapes as
/// in `[[shapes]]`, in object space, made of triangles (no spheres, no
/// analytic disks), not emitting, not instances themselves.
fn parse_objects(v: Option<&Value>, materials: &[NamedMaterial], dir: &Path) -> Result<Vec<(String, Vec<ShapeDesc>)>> {
    let Some(v) = v else { return Ok(Vec::new()) };
    let DeValue::Table(names) = v.get_ref() else {
        return err(v.span(), "`objects` must be a table", "[objects.NAME] tables with [[objects.NAME.shapes]]");
    };
    let mut out = Vec::new();
    for (name, body) in names {
        let ctx = format!("objects.{}", name.get_ref());
        let t = Table::from_value(ctx.clone(), body, &["shapes"])?;
        let Some(sv) = t.get("shapes") else {
            return err(body.span(), format!("object `{}` has no shapes", name.get_ref()), format!("[[{ctx}.shapes]] tables"));
        };
        let a = array(sv, "shapes", "an array of tables")?;
        if a.is_empty() {
            return err(sv.span(), format!("object `{}` has no shapes", name.get_ref()), format!("[[{ctx}.shapes]] tables"));
        }
        let mut shapes = Vec::new();
        for (i, s) in a.iter().enumerate() {
            let shape = parse_shape(&format!("{ctx}.shapes[{i}]"), s, materials, dir, None, &Outer::WORLD)?;
            let st = Table::from_value(format!("{ctx}.shapes[{i}]"), s, SHAPE)?;
            if shape.emission.is_some() {
                return err(st.get("emission").unwrap().span(), "shapes inside an object cannot emit yet", "emitting shapes placed directly in [[shapes]]");
            }
            if !matches!(shape.geometry, Geometry::Triangles { .. }) {
                return err(st.get("type").unwrap().span(), "an object holds triangle shapes only (mesh, quad, cube, or disk with `segments`)", "a triangle shape; spheres and analytic disks go directly in [[shapes]]");
            }
            shapes.push(shape);
        }
        out.push((name.get_ref().to_string(), shapes));
    }
    Ok(out)
}

/// What an enclosing CSG node hands its operands: the material of those
/// that name none, and its transform (applied after theirs).
pub(super) struct Outer {
    pub material: Option<u32>,
    pub xf: Mat4,
}

impl Outer {
    pub const WORLD: Outer = Outer { material: None, xf: Mat4::IDENTITY };
}

/// Index of the material named by `t`'s `material` key (required).
pub(super) fn material_index(t: &Table, materials: &[NamedMaterial]) -> Result<u32> {
    let mat = t.string("material", None)?;
    match materials.iter().position(|(n, _, _)| n == mat.get_ref()) {
        Some(m) => Ok(m as u32),
        None => {
            let names: Vec<_> = materials.iter().map(|(n, _, _)| n.as_str()).collect();
            let exp = if names.is_empty() { "a [materials.NAME] table (none defined)".into() } else { format!("one of: {}", names.join(", ")) };
            err(mat.span(), format!("material `{}` is not defined", mat.get_ref()), exp)
        }
    }
}

pub(super) fn parse_shape(ctx: &str, v: &Value, materials: &[NamedMaterial], dir: &Path, objects: Option<&[(String, Vec<ShapeDesc>)]>, outer: &Outer) -> Result<ShapeDesc> {
    let t = Table::from_value(ctx.to_string(), v, SHAPE)?;
    let kind = t.choice("type", None, &["sphere", "quad", "cube", "disk", "mesh", "instance", "csg"])?;
    let allowed: &[&str] = match kind.get_ref().as_str() {
        "sphere" => &["center", "radius"],
        "quad" => &["vertices"],
        "cube" => &[],
        "disk" => &["center", "radius", "normal", "segments"],
        "instance" => &["object"],
        "csg" => &["op", "a", "b"],
        _ => &["vertices", "indices", "uvs", "file", "smooth", "max_angle", "subdivision"],
    };
    for key in ["center", "radius", "vertices", "indices", "uvs", "file", "smooth", "max_angle", "normal", "segments", "subdivision", "object", "op", "a", "b"] {
        if let (Some(val), false) = (t.get(key), allowed.contains(&key)) {
            let exp = if allowed.is_empty() { "no geometry keys".to_string() } else { allowed.join(", ") };
            return err(val.span(), format!("`{key}` does not apply to a {}", kind.get_ref()), exp);
        }
    }
    if kind.get_ref() == "instance" {
        return parse_instance(&t, objects);
    }
    if kind.get_ref() == "csg" {
        return super::csg::parse_csg(&t, materials, dir, outer);
    }
    let material = match outer.material {
        Some(m) if !t.has("material") => m,
        _ => material_index(&t, materials)?,
    };
    let emission = if t.has("emission") { Some(f32x3(t.vec3("emission", None, 0.0, RADIANCE)?)) } else { None };
    let flip_normals = t.boolean("flip_normals", false)?;
    let two_sided = t.boolean("two_sided", false)?;
    if let (Some(v), None) = (t.get("two_sided"), &emission) {
        return err(v.span(), "`two_sided` applies to emitting shapes", "an `emission` on this shape, or no `two_sided`");
    }
    let xf = match t.get("transform") {
        Some(x) => outer.xf * parse_transform(x)?,
        None => outer.xf,
    };
    let geometry = match kind.get_ref().as_str() {
        "sphere" => sphere(&t, &xf)?,
        "quad" => {
            let a = t.array("vertices", "4 points [[x, y, z], ...]")?;
            if a.len() != 4 {
                return err(t.get("vertices").unwrap().span(), format!("a quad needs 4 vertices, found {}", a.len()), "4 points");
            }
            let p: Vec<Vec3> = a.iter().map(|p| vec3(p, "vertices", -COORD, COORD).map(v3)).collect::<Result<_>>()?;
            triangles(p, vec![[0, 1, 2], [0, 2, 3]], &xf)
        }
        "cube" => {
            let (p, idx) = unit_cube();
            triangles(p, idx, &xf)
        }
        "disk" => {
            let center = v3(t.vec3("center", Some([0.0; 3]), -COORD, COORD)?);
            let radius = t.number("radius", Some(1.0), 1e-30, COORD)? as f32;
            let normal = v3(t.vec3("normal", Some([0.0, 0.0, 1.0]), -COORD, COORD)?);
            if !(normal.length() > 0.0) {
                return err(t.get("normal").map(|n| n.span()).unwrap_or(t.span.clone()), "the disk's normal is the zero vector", "a non-zero direction");
            }
            if t.has("segments") {
                // A polygon instead (any transform applies to its vertices).
                let segments = t.integer("segments", None, 3, 65536)? as u32;
                let (p, idx) = disk(center, radius, normal.normalize(), segments);
                triangles(p, idx, &xf)
            } else {
                let s = similarity_scale(&t, &xf, "a disk's transform must keep it a disk", "uniform scale, rotation and translation only (or `segments` for a polygon)")?;
                let n = xf.transform_vector3(normal.normalize()).normalize();
                Geometry::Disk { center: xf.transform_point3(center), radius: radius * s, normal: n }
            }
        }
        _ => mesh(&t, dir, &xf)?,
    };
    Ok(ShapeDesc { geometry, material, emission, flip_normals, two_sided })
}

/// `type = "instance"`, `object = "NAME"`, `transform`: no material or
/// emission of its own (the object's shapes carry theirs).
fn parse_instance(t: &Table, objects: Option<&[(String, Vec<ShapeDesc>)]>) -> Result<ShapeDesc> {
    let Some(objects) = objects else {
        return err(t.get("type").unwrap().span(), "an object cannot contain instances", "triangle shapes");
    };
    for key in ["material", "emission", "two_sided", "flip_normals"] {
        if let Some(v) = t.get(key) {
            return err(v.span(), format!("`{key}` does not apply to an instance"), "object, transform (the object's shapes carry their materials)");
        }
    }
    let name = t.string("object", None)?;
    let Some(object) = objects.iter().position(|(n, _)| n == name.get_ref()) else {
        let names: Vec<_> = objects.iter().map(|(n, _)| n.as_str()).collect();
        let exp = if names.is_empty() { "an [objects.NAME] table (none defined)".into() } else { format!("one of: {}", names.join(", ")) };
        return err(name.span(), format!("object `{}` is not defined", name.get_ref()), exp);
    };
    let to_world = match t.get("transform") {
        Some(x) => parse_transform(x)?,
        None => Mat4::IDENTITY,
    };
    if !(to_world.determinant().abs() > 0.0) || !to_world.is_finite() {
        return err(t.get("transform").unwrap().span(), "the instance's transform is singular", "an invertible transform");
    }
    if !to_world.row(3).abs_diff_eq(glam::Vec4::W, 1e-6) {
        return err(t.get("transform").unwrap().span(), "the instance's transform is not affine", "a last row of [0, 0, 0, 1]");
    }
    Ok(ShapeDesc { geometry: Geometry::Instance { object: object as u32, to_world }, material: 0, emission: None, flip_normals: false, two_sided: false })
}

fn sphere(t: &Table, xf: &Mat4) -> Result<Geometry> {
    let center = v3(t.vec3("center", Some([0.0; 3]), -COORD, COORD)?);
    let radius = t.number("radius", Some(1.0), 1e-30, COORD)? as f32;
    let s = similarity_scale(t, xf, "a sphere's transform must keep it a sphere", "uniform scale, rotation and translation only")?;
    Ok(Geometry::Sphere { center: xf.transform_point3(center), radius: radius * s })
}

/// The scale of `xf` when it is a similarity (uniform scale, rotation,
/// translation): analytic spheres and disks stay what they are only under
/// those; else an error at the shape's `transform`.
fn similarity_scale(t: &Table, xf: &Mat4, message: &str, expected: &str) -> Result<f32> {
    let cols = [xf.x_axis.truncate(), xf.y_axis.truncate(), xf.z_axis.truncate()];
    let s = cols[0].length();
    let similar = cols.iter().all(|c| (c.length() - s).abs() <= 1e-4 * s)
        && cols[0].dot(cols[1]).abs() <= 1e-4 * s * s
        && cols[0].dot(cols[2]).abs() <= 1e-4 * s * s
        && cols[1].dot(cols[2]).abs() <= 1e-4 * s * s
        && xf.row(3).abs_diff_eq(glam::Vec4::W, 1e-6);
    if !similar {
        // Its own transform, or (inside a CSG node) the enclosing one's.
        let span = t.get("transform").map_or(t.span.clone(), |x| x.span());
        return err(span, message, expected);
    }
    Ok(s)
}

fn mesh(t: &Table, dir: &Path, xf: &Mat4) -> Result<Geometry> {
    let data = if let Some(f) = t.get("file") {
        if t.has("vertices") || t.has("indices") {
            return err(f.span(), "a mesh takes either `file` or `vertices`/`indices`, not both", "one of them");
        }
        let name = super::reader::string(f, "file")?;
        let full = dir.join(name.get_ref());
        load_mesh(&full).map_err(|e| SpanError { span: f.span(), message: e, expected: Some("a readable .ply or .obj file".into()) })?
    } else {
        inline_mesh(t)?
    };
    let (data, sharp) = match t.get("subdivision") {
        None => (data, HashSet::new()),
        Some(sv) => subdivide_mesh(t, sv, dir, data)?,
    };
    // Shading normals: the file's, unless `smooth = false`; with `smooth =
    // true` and none in the file, angle-weighted ones, split along edges
    // that are still creases after subdivision and where faces meet at more
    // than `max_angle`.
    let smooth = if t.has("smooth") { Some(t.boolean("smooth", false)?) } else { None };
    if let (Some(v), false) = (t.get("max_angle"), smooth == Some(true)) {
        return err(v.span(), "`max_angle` applies to computed smooth normals", "smooth = true, or no `max_angle`");
    }
    let max_angle = (t.number("max_angle", Some(180.0), 0.0, 180.0)? as f32).to_radians();
    let normals: Option<Vec<[Vec3; 3]>> = match (smooth, data.normals) {
        (Some(false), _) => None,
        (_, Some(n)) => Some(data.indices.iter().map(|tri| tri.map(|i| n[i as usize])).collect()),
        (Some(true), None) => Some(smooth_corner_normals(&data.positions, &data.indices, max_angle, &sharp)),
        (None, None) => None,
    };
    let uvs = data.uvs.map(|uv| data.indices.iter().map(|tri| tri.map(|i| uv[i as usize])).collect());
    let Geometry::Triangles { positions, indices, .. } = triangles(data.positions, data.indices, xf) else { unreachable!() };
    // Normals transform by the inverse transpose.
    let nm = glam::Mat3::from_mat4(*xf).inverse().transpose();
    let normals = normals.map(|ns| ns.into_iter().map(|c| c.map(|n| (nm * n).normalize_or(Vec3::Z))).collect());
    Ok(Geometry::Triangles { positions, indices, normals, uvs })
}


/// `subdivision = { levels, creases = [[v0, v1, level], …], auto_crease =
/// { level, max_angle }, boundary }`: Loop subdivision on the host, creases
/// also from an OBJ file's `t crease` / `t corner` / `t interpolateboundary`
/// tags. A file's vertex normals are carried through with the same masks
/// (the stencils depend only on topology and sharpness), then normalised.
/// Also returns the edges still sharp after the last step (their crease
/// level exceeded `levels`), where computed smooth normals split.
fn subdivide_mesh(t: &Table, sv: &Value, dir: &Path, data: MeshData) -> Result<(MeshData, HashSet<(u32, u32)>)> {
    use crate::geometry::subdivision::{read_obj_with_tags, subdivide, Boundary, SubdivMesh};
    let st = Table::from_value("subdivision", sv, &["levels", "creases", "auto_crease", "boundary"])?;
    let levels = st.integer("levels", None, 0, 12)? as u32;
    // Each step makes four triangles of one.
    let out = data.indices.len() as u64 * 4u64.pow(levels);
    if out > MAX_SUBDIVIDED_TRIANGLES {
        return err(st.get("levels").unwrap().span(), format!("{levels} levels make {out} triangles of {}", data.indices.len()), format!("fewer levels: at most {MAX_SUBDIVIDED_TRIANGLES} triangles per mesh"));
    }
    // Refused before subdividing when the machine cannot hold the result.
    if let Err(e) = crate::limits::check(&format!("{levels} levels of subdivision ({out} triangles)"), out * crate::limits::BYTES_PER_TRIANGLE) {
        return err(st.get("levels").unwrap().span(), e, "fewer levels");
    }
    let file_normals = data.normals;
    let file_uvs = data.uvs;
    let mut m = SubdivMesh { positions: data.positions, triangles: data.indices, creases: Default::default(), corners: Default::default(), boundary: Boundary::EdgeOnly };
    // An OBJ's own tags (its vertex order, not tobj's).
    if let Some(f) = t.get("file") {
        let name = super::reader::string(f, "file")?;
        if name.get_ref().to_ascii_lowercase().ends_with(".obj") {
            let text = super::mesh_file::read_input(&dir.join(name.get_ref()), "mesh file")
                .and_then(|b| String::from_utf8(b).map_err(|_| format!("`{}` is not UTF-8 text", name.get_ref())))
                .map_err(|e| SpanError { span: f.span(), message: e, expected: None })?;
            m = read_obj_with_tags(&text).map_err(|e| SpanError { span: f.span(), message: format!("{}: {e}", name.get_ref()), expected: Some("a triangle mesh for Loop subdivision".into()) })?;
        }
    }
    if st.has("boundary") {
        m.boundary = match st.choice("boundary", None, &["edge_only", "edge_and_corner"])?.get_ref().as_str() {
            "edge_only" => Boundary::EdgeOnly,
            _ => Boundary::EdgeAndCorner,
        };
    }
    let n = m.positions.len() as i64;
    if let Some(c) = st.get("creases") {
        for item in array(c, "creases", "[[v0, v1, level], ...]")? {
            let e = array(item, "creases", "[v0, v1, level]")?;
            if e.len() != 3 {
                return err(item.span(), format!("a crease has {} numbers", e.len()), "[v0, v1, level]: two vertex indices and a crease level");
            }
            let (a, b) = (integer(&e[0], "creases", 0, n - 1)? as u32, integer(&e[1], "creases", 0, n - 1)? as u32);
            let level = super::reader::number(&e[2], "creases", 0.0, 1e3)? as f32;
            let key = (a.min(b), a.max(b));
            if !m.triangles.iter().any(|t| (0..3).any(|k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])) == key)) {
                return err(item.span(), format!("vertices {a} and {b} share no edge"), "two vertices of one triangle edge");
            }
            m.creases.insert(key, level);
        }
    }
    if let Some(ac) = st.get("auto_crease") {
        let at = Table::from_value("subdivision.auto_crease", ac, &["level", "max_angle"])?;
        let level = at.number("level", None, 0.0, 1e3)? as f32;
        let max_angle = (at.number("max_angle", None, 0.0, 180.0)? as f32).to_radians();
        for k in crate::geometry::subdivision::dihedral_edges(&m, max_angle) {
            m.creases.entry(k).or_insert(level);
        }
    }
    let s = subdivide(&m, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: Some("a manifold triangle mesh".into()) })?;
    // Vertex normals through the same stencils (the OBJ reread above keeps
    // the file's vertex order only when tobj did not split vertices).
    let normals = match file_normals.filter(|n| n.len() == m.positions.len()) {
        Some(n) => {
            let carried = subdivide(&SubdivMesh { positions: n, ..m.clone() }, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: None })?;
            Some(carried.positions.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect())
        }
        None => None,
    };
    let sharp = s.creases.keys().copied().collect();
    // Texture coordinates too (as points of the plane z = 0).
    let uvs = match file_uvs.filter(|u| u.len() == m.positions.len()) {
        Some(u) => {
            let pts = u.iter().map(|t| Vec3::new(t[0], t[1], 0.0)).collect();
            let carried = subdivide(&SubdivMesh { positions: pts, ..m.clone() }, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: None })?;
            Some(carried.positions.into_iter().map(|p| [p.x, p.y]).collect())
        }
        None => None,
    };
    Ok((MeshData { positions: s.positions, indices: s.triangles, normals, uvs }, sharp))
}

fn inline_mesh(t: &Table) -> Result<MeshData> {
    let vs = t.array("vertices", "[[x, y, z], ...]")?;
    if vs.is_empty() {
        return err(t.get("vertices").unwrap().span(), "the mesh has no vertices", "at least three points [[x, y, z], ...]");
    }
    let positions = vs.iter().map(|p| vec3(p, "vertices", -COORD, COORD).map(v3)).collect::<Result<Vec<_>>>()?;
    let idx = t.array("indices", "[[i, j, k], ...] or a flat list of indices")?;
    let max = positions.len() as i64 - 1;
    let mut flat = Vec::new();
    for item in idx {
        match item.get_ref() {
            DeValue::Array(tri) => {
                if tri.len() != 3 {
                    return err(item.span(), format!("a triangle needs 3 indices, found {}", tri.len()), "[i, j, k]");
                }
                for x in tri.iter() {
                    flat.push(integer(x, "indices", 0, max)? as u32);
                }
            }
            _ => flat.push(integer(item, "indices", 0, max)? as u32),
        }
    }
    if flat.is_empty() {
        return err(t.get("indices").unwrap().span(), "the mesh has no triangles", "at least one triangle [i, j, k]");
    }
    if flat.len() % 3 != 0 {
        return err(t.get("indices").unwrap().span(), format!("{} indices is not a whole number of triangles", flat.len()), "a multiple of 3");
    }
    // Indices were range-checked and vertices finite-checked above.
    let uvs = match t.get("uvs") {
        None => None,
        Some(u) => {
            let a = array(u, "uvs", "[[u, v], ...], one per vertex")?;
            if a.len() != positions.len() {
                return err(u.span(), format!("{} texture coordinates for {} vertices", a.len(), positions.len()), "one [u, v] per vertex");
            }
            let mut out = Vec::with_capacity(a.len());
            for item in a {
                let p = array(item, "uvs", "[u, v]")?;
                if p.len() != 2 {
                    return err(item.span(), format!("texture coordinates have {} numbers", p.len()), "[u, v]");
                }
                out.push([super::reader::number(&p[0], "uvs", -COORD, COORD)? as f32, super::reader::number(&p[1], "uvs", -COORD, COORD)? as f32]);
            }
            Some(out)
        }
    };
    let m = MeshData { positions, indices: flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(), normals: None, uvs };
    Ok(m)
}

/// Angle-weighted normals per triangle corner: at each corner, the faces
/// around its vertex whose normals are within `max_angle` of this face's
/// (π: all of them, plain smooth vertex normals) and that are reached from
/// it around the vertex without crossing a `sharp` edge (vertex pairs,
/// smaller first).
pub fn smooth_corner_normals(positions: &[Vec3], indices: &[[u32; 3]], max_angle: f32, sharp: &HashSet<(u32, u32)>) -> Vec<[Vec3; 3]> {
    let face: Vec<Vec3> = indices.iter().map(|t| {
        let p = t.map(|i| positions[i as usize]);
        (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
    }).collect();
    // Faces around each vertex with the corner angle there.
    let mut around: Vec<Vec<(u32, f32)>> = vec![Vec::new(); positions.len()];
    for (f, t) in indices.iter().enumerate() {
        let p = t.map(|i| positions[i as usize]);
        for k in 0..3 {
            let (a, b) = ((p[(k + 1) % 3] - p[k]).normalize_or_zero(), (p[(k + 2) % 3] - p[k]).normalize_or_zero());
            around[t[k] as usize].push((f as u32, a.dot(b).clamp(-1.0, 1.0).acos()));
        }
    }
    // Around each vertex, faces joined by a shared non-sharp edge through
    // the vertex form one fan (union-find over the faces around it).
    let fan: Vec<Vec<u32>> = if sharp.is_empty() {
        around.iter().map(|a| vec![0; a.len()]).collect()
    } else {
        around
            .iter()
            .enumerate()
            .map(|(v, a)| {
                let mut parent: Vec<usize> = (0..a.len()).collect();
                fn root(p: &mut [usize], mut i: usize) -> usize {
                    while p[i] != i {
                        p[i] = p[p[i]];
                        i = p[i];
                    }
                    i
                }
                let others = |f: u32| indices[f as usize].into_iter().filter(move |&w| w as usize != v);
                for i in 0..a.len() {
                    for j in i + 1..a.len() {
                        let shared = others(a[i].0).find(|w| others(a[j].0).any(|x| x == *w));
                        if let Some(w) = shared {
                            let e = ((v as u32).min(w), (v as u32).max(w));
                            if !sharp.contains(&e) {
                                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                                parent[ri] = rj;
                            }
                        }
                    }
                }
                (0..a.len()).map(|i| root(&mut parent, i) as u32).collect()
            })
            .collect()
    };
    let cos_max = max_angle.cos();
    indices
        .iter()
        .enumerate()
        .map(|(f, t)| {
            t.map(|v| {
                let mut n = Vec3::ZERO;
                let me = around[v as usize].iter().position(|&(g, _)| g as usize == f).map(|i| fan[v as usize][i]);
                for (i, &(g, angle)) in around[v as usize].iter().enumerate() {
                    if Some(fan[v as usize][i]) != me {
                        continue;
                    }
                    if max_angle >= std::f32::consts::PI || face[g as usize].dot(face[f]) >= cos_max {
                        n += face[g as usize] * angle;
                    }
                }
                n.normalize_or(face[f])
            })
        })
        .collect()
}

/// Angle-weighted vertex normals (Thürmer and Wüthrich 1998).
pub fn smooth_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in indices {
        let p = t.map(|i| positions[i as usize]);
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        if face.length_squared() == 0.0 {
            continue;
        }
        let face = face.normalize();
        for k in 0..3 {
            let (a, b) = ((p[(k + 1) % 3] - p[k]).normalize_or_zero(), (p[(k + 2) % 3] - p[k]).normalize_or_zero());
            n[t[k] as usize] += face * a.dot(b).clamp(-1.0, 1.0).acos();
        }
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect()
}

fn triangles(positions: Vec<Vec3>, indices: Vec<[u32; 3]>, xf: &Mat4) -> Geometry {
    let positions = positions.into_iter().map(|p| xf.transform_point3(p)).collect();
    Geometry::Triangles { positions, indices, normals: None, uvs: None }
}

/// A disk as a regular polygon of `segments` sides inscribed in the circle
/// (a fan about the centre), its geometric normal `normal`.
pub fn disk(center: Vec3, radius: f32, normal: Vec3, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (t, b) = crate::sampling::onb(normal);
    let mut p = vec![center];
    for k in 0..segments {
        let a = 2.0 * std::f32::consts::PI * k as f32 / segments as f32;
        let (sin, cos) = crate::trig::sin_cos(a);
        p.push(center + (t * cos + b * sin) * radius);
    }
    let idx = (0..segments).map(|k| [0, 1 + k, 1 + (k + 1) % segments]).collect();
    (p, idx)
}

/// The cube [-1, 1]³ with outward-facing triangles.
pub fn unit_cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let u = Vec3::AXES[(axis + 1) % 3];
            let v = n.cross(u);
            let b = p.len() as u32;
            for (a, c) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                p.push(n + u * a + v * c);
            }
            idx.push([b, b + 1, b + 2]);
            idx.push([b, b + 2, b + 3]);
        }
    }
    (p, idx)
}
