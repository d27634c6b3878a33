//! TOML scene → [`SceneDesc`]. Each table's accepted keys are listed where it
//! is read; `docs/scene-format.md` documents the same keys (a test checks that
//! every key named here appears there).
//!
//! One module per table: `render` ([camera], [render], [photons]),
//! `materials`, `shapes` ([[shapes]] and their geometry keys), `mesh`
//! (mesh shapes: files, inline triangles, subdivision, shading normals),
//! `csg`, `objects` ([objects.NAME] and instances), `lights` ([[lights]]
//! and [sky]), `portals` ([[portals]]). Geometry that is not TOML reading (smooth normals, the disk
//! polygon, the unit cube) lives in `crate::geometry::mesh`.

mod csg;
mod lights;
mod materials;
mod media;
mod mesh;
mod objects;
mod portals;
mod render;
mod shapes;
mod textures;

use std::path::Path;

use glam::Vec3;
use toml::de::DeTable;

use super::reader::{array, err, Result, SpanError, Table};
use super::*;

pub use materials::CONDUCTOR_PRESETS;
pub use render::check_output_ext;
pub(crate) use shapes::similarity;
use shapes::Outer;

/// Largest accepted image side, pixels.
pub const MAX_RESOLUTION: u32 = 8192;
/// Largest accepted samples per pixel.
pub const MAX_SPP: u32 = 1 << 20;
/// Largest accepted `max_depth`.
pub const MAX_DEPTH: u32 = 1024;

const COORD: f64 = 1e18;
const RADIANCE: f64 = 1e12;

/// The keys each table accepts (also checked against docs/scene-format.md).
pub mod keys {
    pub const TOP: &[&str] = &["camera", "render", "media", "materials", "shapes", "objects", "lights", "sky", "portals", "photons"];
    pub const LIGHT: &[&str] = &["type", "position", "look_at", "direction", "intensity", "irradiance", "angle", "blend", "falloff"];
    pub const PHOTONS: &[&str] =
        &["count", "caustic_quality", "radius", "gather_rays", "irradiance_fraction", "passes", "alpha", "final_gather", "importance", "caustic_neighbours"];
    pub const CAMERA: &[&str] = &["position", "look_at", "up", "fov", "resolution"];
    pub const RENDER: &[&str] = &["spp", "max_depth", "seed", "integrator", "backend", "output", "medium", "exposure", "tonemap", "aovs", "sampler"];
    pub const MEDIUM: &[&str] = &["absorption", "scattering", "phase_g", "priority"];
    pub const TEXTURE: &[&str] = super::textures::TEXTURE;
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
        "medium",
    ];
    pub const SHAPE: &[&str] =
        &["type", "material", "emission", "two_sided", "transform", "flip_normals", "center", "radius", "normal", "segments", "vertices", "indices", "file", "smooth", "max_angle", "subdivision", "object", "uvs", "op", "a", "b"];
    pub const PORTAL: &[&str] = &["vertices"];
    pub const SKY: &[&str] = &["radiance", "map", "mapping", "rotate", "scale"];
    pub const TRANSFORM: &[&str] = &["scale", "rotate", "translate", "matrix"];
    pub const ROTATE: &[&str] = &["axis", "angle"];
}
use keys::*;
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
        Some(v) => render::parse_camera(v)?,
        None => return err(0..0, "missing table [camera]", "a [camera] table"),
    };
    let media = media::parse_media(top.get("media"))?;
    let render = render::parse_render(top.get("render"), path, &media)?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let mut textures = textures::Textures { list: Vec::new(), dir };
    let with_textures = materials::parse_materials(top.get("materials"), &media, &mut textures)?;
    let material_textures: Vec<[Option<u32>; 2]> = with_textures.iter().map(|(_, s)| *s).collect();
    let materials: Vec<_> = with_textures.into_iter().map(|(m, _)| m).collect();
    let objects = objects::parse_objects(top.get("objects"), &materials, dir)?;
    let mut shapes = Vec::new();
    // glTF files placed by `type = "gltf"`: their materials, textures and
    // objects go after the TOML ones.
    let mut imports: Vec<super::gltf::GltfImport> = Vec::new();
    if let Some(v) = top.get("shapes") {
        let a = array(v, "shapes", "an array of tables: [[shapes]]")?;
        for (i, s) in a.iter().enumerate() {
            if shapes::is_gltf(s) {
                let at = super::gltf::Offsets {
                    materials: (materials.len() + imports.iter().map(|g| g.materials.len()).sum::<usize>()) as u32,
                    textures: (textures.list.len() + imports.iter().map(|g| g.textures.len()).sum::<usize>()) as u32,
                    objects: (objects.len() + imports.iter().map(|g| g.objects.len()).sum::<usize>()) as u32,
                };
                let mut g = shapes::parse_gltf(&format!("shapes[{i}]"), s, dir, at)?;
                shapes.append(&mut g.shapes);
                imports.push(g);
            } else {
                shapes.push(shapes::parse_shape(&format!("shapes[{i}]"), s, &materials, dir, Some(&objects), &Outer::WORLD)?);
            }
        }
    }
    let sky = match top.get("sky") {
        None => None,
        Some(v) => Some(lights::parse_sky(v, path.parent().unwrap_or(Path::new(".")))?),
    };
    let portals = portals::parse_portals(top.get("portals"), sky.is_some())?;
    let photons = render::parse_photons(top.get("photons"))?;
    let lights = match top.get("lights") {
        None => Vec::new(),
        Some(v) => {
            let a = array(v, "lights", "an array of tables: [[lights]]")?;
            a.iter().enumerate().map(|(i, l)| lights::parse_light(i, l)).collect::<Result<_>>()?
        }
    };
    let materials = materials.into_iter().map(|(n, _, m)| (n, m)).collect();
    let mut desc = SceneDesc { path: path.to_path_buf(), camera, render, media, materials, material_textures, textures: textures.list, shapes, objects, sky, portals, lights, photons };
    for g in imports {
        super::gltf::merge(&mut desc, g);
    }
    Ok(desc)
}

/// Shared by the table readers: TOML numbers are f64, the scene is f32.
fn f32x3(v: [f64; 3]) -> [f32; 3] {
    [v[0] as f32, v[1] as f32, v[2] as f32]
}

fn v3(v: [f64; 3]) -> Vec3 {
    Vec3::from(f32x3(v))
}
