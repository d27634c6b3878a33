//! `[[shapes]]`: the keys every shape shares (material, emission,
//! transform …) and the analytic and built-in geometry (sphere, quad, cube,
//! disk); meshes are read in `mesh.rs`, CSG in `csg.rs`, instances in
//! `objects.rs`.

use std::path::Path;

use glam::{Mat4, Vec3};

use super::super::reader::{err, vec3, Result, Table, Value};
use super::super::transform::parse_transform;
use super::super::{Geometry, ShapeDesc};
use super::materials::NamedMaterial;
use super::objects::parse_instance;
use crate::geometry::mesh::{disk, unit_cube};
use super::keys::*;
use super::{f32x3, v3, COORD, RADIANCE};

/// What an enclosing CSG node hands its operands: the material of those
/// that name none, and its transform (applied after theirs).
pub(crate) struct Outer {
    pub material: Option<u32>,
    pub xf: Mat4,
    /// The transform of the node that gave `material` (its shader space).
    pub space: Mat4,
}

impl Outer {
    pub const WORLD: Outer = Outer { material: None, xf: Mat4::IDENTITY, space: Mat4::IDENTITY };
}

/// A `type = "gltf"` shape table.
pub(crate) fn is_gltf(v: &Value) -> bool {
    matches!(v.get_ref(), toml::de::DeValue::Table(t) if t.get("type").is_some_and(|k| matches!(k.get_ref(), toml::de::DeValue::String(s) if s.as_ref() == "gltf")))
}

/// `type = "gltf"`: a glTF file (`file`, relative to the scene) placed by
/// `transform`; its shapes, materials and lights (`scene::gltf`).
pub(crate) fn parse_gltf(ctx: &str, v: &Value, dir: &Path, at: crate::scene::gltf::Offsets) -> Result<crate::scene::gltf::GltfImport> {
    let t = Table::from_value(ctx.to_string(), v, &["type", "file", "transform"])?;
    let file = t.string("file", None)?;
    let xf = match t.get("transform") {
        Some(x) => parse_transform(x)?,
        None => Mat4::IDENTITY,
    };
    crate::scene::gltf::import(&dir.join(file.get_ref()), xf, at).map_err(|e| super::super::reader::SpanError { span: file.span(), message: e, expected: None })
}

/// Index of the material named by `t`'s `material` key (required).
pub(crate) fn material_index(t: &Table, materials: &[NamedMaterial]) -> Result<u32> {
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

pub(crate) fn parse_shape(ctx: &str, v: &Value, materials: &[NamedMaterial], dir: &Path, objects: Option<&[(String, Vec<ShapeDesc>)]>, outer: &Outer) -> Result<ShapeDesc> {
    let t = Table::from_value(ctx.to_string(), v, SHAPE)?;
    let kind = t.choice("type", None, &["sphere", "quad", "cube", "disk", "mesh", "instance", "csg", "gltf"])?;
    if kind.get_ref() == "gltf" {
        // (Top-level glTF shapes are read by `parse_gltf` before this.)
        return err(kind.span(), "a glTF file can only be placed at the top level of [[shapes]]", "another shape type here");
    }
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
    let (material, inherited) = match outer.material {
        Some(m) if !t.has("material") => (m, true),
        _ => (material_index(&t, materials)?, false),
    };
    // A texture for `emission`: its mean stands for it where a constant
    // is needed (the light's share of the light sampling).
    let emission_texture = match t.get("emission").filter(|e| matches!(e.get_ref(), toml::de::DeValue::Table(_))) {
        Some(e) => Some(super::textures::parse_texture(&format!("{ctx}.emission"), e, dir, RADIANCE)?),
        None => None,
    };
    let emission = match &emission_texture {
        Some(tex) => Some(crate::texture::texture_mean(tex)),
        None if t.has("emission") => Some(f32x3(t.vec3("emission", None, 0.0, RADIANCE)?)),
        None => None,
    };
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
        _ => super::mesh::mesh(&t, dir, &xf)?,
    };
    // Under a mirroring transform a triangle's winding, and so its
    // geometric normal, would turn to the other side: the flag turns it
    // back, so that a mirrored shape keeps its sides (a closed mesh stays
    // outward-facing, an emitter emits on the image of its emitting side),
    // as an instance's triangles do (their normals go through the inverse
    // transpose). Analytic shapes keep theirs by construction.
    let flip_normals = flip_normals ^ (matches!(geometry, Geometry::Triangles { .. }) && mirrors(&xf));
    // Shader space: the transform where the material was attached.
    let space = if inherited { outer.space } else { xf };
    Ok(ShapeDesc { geometry, material, emission, emission_texture, flip_normals, two_sided, space })
}

pub(super) fn sphere(t: &Table, xf: &Mat4) -> Result<Geometry> {
    let center = v3(t.vec3("center", Some([0.0; 3]), -COORD, COORD)?);
    let radius = t.number("radius", Some(1.0), 1e-30, COORD)? as f32;
    let s = similarity_scale(t, xf, "a sphere's transform must keep it a sphere", "uniform scale, rotation and translation only")?;
    Ok(Geometry::Sphere { center: xf.transform_point3(center), radius: radius * s })
}

/// The scale of `xf` when it is a similarity (uniform scale, rotation,
/// translation): analytic spheres and disks stay what they are only under
/// those; else an error at the shape's `transform`.
pub(super) fn similarity_scale(t: &Table, xf: &Mat4, message: &str, expected: &str) -> Result<f32> {
    let Some(s) = similarity(xf) else {
        // Its own transform, or (inside a CSG node) the enclosing one's.
        let span = t.get("transform").map_or(t.span.clone(), |x| x.span());
        return err(span, message, expected);
    };
    Ok(s)
}

/// The scale of `xf` when it is a similarity (uniform scale, rotation,
/// translation), else `None` (also the Mitsuba import's check).
pub(crate) fn similarity(xf: &Mat4) -> Option<f32> {
    let cols = [xf.x_axis.truncate(), xf.y_axis.truncate(), xf.z_axis.truncate()];
    let s = cols[0].length();
    let similar = cols.iter().all(|c| (c.length() - s).abs() <= 1e-4 * s)
        && cols[0].dot(cols[1]).abs() <= 1e-4 * s * s
        && cols[0].dot(cols[2]).abs() <= 1e-4 * s * s
        && cols[1].dot(cols[2]).abs() <= 1e-4 * s * s
        && xf.row(3).abs_diff_eq(glam::Vec4::W, 1e-6);
    similar.then_some(s)
}

pub(super) fn triangles(positions: Vec<Vec3>, indices: Vec<[u32; 3]>, xf: &Mat4) -> Geometry {
    let positions = positions.into_iter().map(|p| xf.transform_point3(p)).collect();
    Geometry::Triangles { positions, indices, normals: None, uvs: None }
}

/// Whether `xf` mirrors (its linear part has a negative determinant).
fn mirrors(xf: &Mat4) -> bool {
    glam::Mat3::from_mat4(*xf).determinant() < 0.0
}
