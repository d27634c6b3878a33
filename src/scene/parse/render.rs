//! `[camera]`, `[render]` and `[photons]`.

use std::path::{Path, PathBuf};

use toml::de::{DeTable, DeValue};

use super::super::reader::{err, integer, Result, Table, Value};
use super::super::{Backend, CameraDesc, Integrator, RenderSettings, Sampler};
use super::{MAX_PHOTONS, MAX_RESOLUTION, MAX_SPP, MAX_DEPTH};
use super::keys::*;
use super::media::{medium_ref, NamedMedium};
use super::{v3, COORD};

const INTEGRATORS: &[&str] = &["path", "photon"];

pub(super) fn parse_camera(v: &Value) -> Result<CameraDesc> {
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

pub(super) fn parse_render(v: Option<&Value>, scene: &Path, media: &[NamedMedium]) -> Result<RenderSettings> {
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
                let s = super::super::reader::string(item, "output")?;
                if let Err(e) = check_output_ext(s.get_ref()) {
                    return err(s.span(), e, "a file name ending in .exr, .png or .pfm");
                }
                out.push(PathBuf::from(s.into_inner()));
            }
            if out.is_empty() {
                return err(v.span(), "`output` is empty", "at least one .exr or .png path");
            }
            out
        }
    };
    let medium = medium_ref(&t, "medium", media)?;
    let exposure = t.number("exposure", Some(0.0), -64.0, 64.0)? as f32;
    let curve = t.choice("tonemap", Some("clamp"), crate::tonemap::Curve::NAMES)?;
    let tone = crate::tonemap::ToneMap { exposure, curve: crate::tonemap::Curve::from_name(curve.get_ref()).expect("a listed curve") };
    let aovs = parse_aovs(&t)?;
    let sampler = match t.choice("sampler", Some("sobol"), &["sobol", "independent"])?.get_ref().as_str() {
        "independent" => Sampler::Independent,
        _ => Sampler::Sobol,
    };
    Ok(RenderSettings { spp, max_depth, seed, integrator, backend, outputs, medium, tone, aovs, sampler })
}

/// `aovs = ["albedo", "normal", …]`: each layer at most once.
fn parse_aovs(t: &Table) -> Result<Vec<crate::integrator::aov::AovKind>> {
    use crate::integrator::aov::AovKind;
    let Some(v) = t.get("aovs") else { return Ok(Vec::new()) };
    let want = format!("an array of layer names: {}", AovKind::NAMES.join(", "));
    let DeValue::Array(items) = v.get_ref() else { return err(v.span(), "`aovs` is not an array", want) };
    let mut out = Vec::new();
    for item in items {
        let s = super::super::reader::string(item, "aovs")?;
        let Some(k) = AovKind::from_name(s.get_ref()) else { return err(s.span(), format!("unknown AOV `{}`", s.get_ref()), want) };
        if out.contains(&k) {
            return err(s.span(), format!("AOV `{}` is listed twice", s.get_ref()), "each layer once");
        }
        out.push(k);
    }
    out.sort();
    Ok(out)
}

pub(super) fn parse_photons(v: Option<&Value>) -> Result<crate::integrator::photon::PhotonSettings> {
    let d = crate::integrator::photon::PhotonSettings::default();
    let Some(v) = v else { return Ok(d) };
    let t = Table::from_value("[photons]", v, PHOTONS)?;
    let radius = match t.get("radius") {
        None => None,
        Some(r) => match r.get_ref() {
            DeValue::String(s) if s.as_ref() == "auto" => None,
            DeValue::String(_) => return err(r.span(), "`radius` must be a length or \"auto\"", "a number > 0 or \"auto\""),
            _ => Some(super::super::reader::number(r, "radius", 1e-30, COORD)? as f32),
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
        importance: t.boolean("importance", d.importance)?,
        caustic_neighbours: t.integer("caustic_neighbours", Some(d.caustic_neighbours as i64), 0, 4096)? as u32,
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
        Some("exr") | Some("png") | Some("pfm") => Ok(()),
        _ => Err(format!("output `{path}` has an unknown format")),
    }
}
