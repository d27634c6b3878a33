//! `[objects.NAME]` (shapes defined once, in object space) and the
//! `type = "instance"` shapes that place them.

use std::path::Path;

use glam::Mat4;
use toml::de::DeValue;

use super::super::reader::{array, err, Result, Table, Value};
use super::super::transform::parse_transform;
use super::super::{Geometry, ShapeDesc};
use super::materials::NamedMaterial;
use super::shapes::{parse_shape, Outer};
use super::keys::*;

/// `[objects.NAME]` tables, each with `[[objects.NAME.shapes]]`: shapes as
/// in `[[shapes]]`, in object space, made of triangles (no spheres, no
/// analytic disks), not emitting, not instances themselves.
pub(super) fn parse_objects(v: Option<&Value>, materials: &[NamedMaterial], dir: &Path) -> Result<Vec<(String, Vec<ShapeDesc>)>> {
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

/// `type = "instance"`, `object = "NAME"`, `transform`: no material or
/// emission of its own (the object's shapes carry theirs).
pub(super) fn parse_instance(t: &Table, objects: Option<&[(String, Vec<ShapeDesc>)]>) -> Result<ShapeDesc> {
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
    Ok(ShapeDesc { geometry: Geometry::Instance { object: object as u32, to_world }, material: 0, emission: None, emission_texture: None, flip_normals: false, two_sided: false, space: Mat4::IDENTITY })
}
