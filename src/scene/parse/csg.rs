//! `type = "csg"`: constructive solid geometry, as LiAR's `Csg`. A node
//! names an operation (`op`: union, intersection, difference) and two
//! operands `a` and `b`, each a closed solid (sphere, cube, closed mesh) or
//! another CSG node, written as sub-tables. Operands without a `material`
//! take the node's; the node's `transform` applies after theirs. Rendered
//! by `geometry::csg` (and its WGSL twin).

use std::collections::HashMap;
use std::path::Path;

use glam::Vec3;

use super::materials::NamedMaterial;
use super::shapes::{material_index, parse_shape, Outer};
use super::super::reader::{err, Result, Table};
use super::super::transform::parse_transform;
use super::super::{CsgOp, CsgTree, Geometry, ShapeDesc};
use crate::layout::{tags, CSG_MAX_LEAVES};

pub(super) fn parse_csg(t: &Table, materials: &[NamedMaterial], dir: &Path, outer: &Outer) -> Result<ShapeDesc> {
    for key in ["emission", "two_sided", "flip_normals"] {
        if let Some(v) = t.get(key) {
            return err(v.span(), format!("`{key}` does not apply to a CSG solid"), "op, a, b, material, transform (CSG solids do not emit)");
        }
    }
    let material = if t.has("material") { Some(material_index(t, materials)?) } else { outer.material.filter(|&m| m != tags::NONE) };
    let xf = match t.get("transform") {
        Some(x) => outer.xf * parse_transform(x)?,
        None => outer.xf,
    };
    let op = match t.choice("op", None, &["union", "intersection", "difference"])?.get_ref().as_str() {
        "union" => CsgOp::Union,
        "intersection" => CsgOp::Intersection,
        _ => CsgOp::Difference,
    };
    // Operands without a material of their own get the node's, or NONE
    // (an error for a solid, checked below).
    let space = if t.has("material") { xf } else { outer.space };
    let inner = Outer { material: Some(material.unwrap_or(tags::NONE)), xf, space };
    let operand = |key: &str| -> Result<CsgTree> {
        let Some(v) = t.get(key) else {
            return err(t.span.clone(), format!("{} has no operand `{key}`", t.name), "operands `a` and `b`: sub-tables such as [shapes.a] or a = { type = \"sphere\", ... }");
        };
        let name = format!("{}.{key}", t.name);
        let ot = Table::from_value(name.clone(), v, super::keys::SHAPE)?;
        let kind = ot.choice("type", None, &["sphere", "quad", "cube", "disk", "mesh", "instance", "csg"])?;
        if !["sphere", "cube", "mesh", "csg"].contains(&kind.get_ref().as_str()) {
            return err(kind.span(), format!("a {} is not a closed solid and cannot be a CSG operand", kind.get_ref()), "sphere, cube, a closed mesh, or csg");
        }
        for k in ["emission", "two_sided", "flip_normals"] {
            if let Some(x) = ot.get(k) {
                return err(x.span(), format!("`{k}` does not apply to a CSG operand"), "a closed solid (its orientation comes from its mesh; CSG solids do not emit)");
            }
        }
        let mut shape = parse_shape(&name, v, materials, dir, None, &inner)?;
        if let Geometry::Csg(tree) = shape.geometry {
            return Ok(tree);
        }
        if let Geometry::Triangles { positions, indices, .. } = &shape.geometry {
            let span = ot.get("file").or(ot.get("vertices")).map_or(ot.span.clone(), |x| x.span());
            match closed_orientation(positions, indices) {
                Ok(inward) => shape.flip_normals = inward,
                Err(e) => return err(span, format!("{name} is not a closed solid: {e}"), "a closed, consistently oriented triangle mesh (every edge shared by exactly two faces)"),
            }
        }
        if shape.material == tags::NONE {
            return err(ot.span.clone(), format!("{name} has no material, and neither has its CSG node"), "a `material` on the operand or on the csg node");
        }
        Ok(CsgTree::Solid(Box::new(shape)))
    };
    let tree = CsgTree::Op(op, Box::new(operand("a")?), Box::new(operand("b")?));
    let n = tree.solids().len();
    if n > CSG_MAX_LEAVES as usize {
        return err(t.span.clone(), format!("this CSG solid has {n} operand solids"), format!("at most {CSG_MAX_LEAVES} spheres and meshes in one CSG tree"));
    }
    Ok(ShapeDesc { geometry: Geometry::Csg(tree), material: material.unwrap_or(0), emission: None, emission_texture: None, flip_normals: false, two_sided: false, space })
}

/// Checks that the triangles bound a solid: vertices welded by position,
/// every directed edge used once and its reverse once (closed, manifold,
/// consistently oriented; degenerate triangles are ignored). Returns
/// whether the faces point inward (negative signed volume).
pub fn closed_orientation(positions: &[Vec3], indices: &[[u32; 3]]) -> std::result::Result<bool, String> {
    let mut weld: HashMap<[u32; 3], u32> = HashMap::new();
    let ids: Vec<u32> = positions
        .iter()
        .map(|p| {
            let n = weld.len() as u32;
            *weld.entry(p.to_array().map(|c| (c + 0.0).to_bits())).or_insert(n)
        })
        .collect();
    let mut edges: HashMap<(u32, u32), u32> = HashMap::new();
    let mut volume = 0.0f64;
    for t in indices {
        let v = t.map(|i| ids[i as usize]);
        if v[0] == v[1] || v[1] == v[2] || v[0] == v[2] {
            continue;
        }
        for k in 0..3 {
            *edges.entry((v[k], v[(k + 1) % 3])).or_insert(0) += 1;
        }
        let p = t.map(|i| positions[i as usize].as_dvec3());
        volume += p[0].dot(p[1].cross(p[2])) / 6.0;
    }
    if edges.is_empty() {
        return Err("it has no faces".into());
    }
    let pos = |i: u32| positions[ids.iter().position(|&x| x == i).unwrap()];
    for (&(a, b), &n) in &edges {
        if n > 1 {
            return Err(format!("the edge {} – {} is used {n} times in the same direction (not manifold, or faces turned inconsistently)", pos(a), pos(b)));
        }
        if !edges.contains_key(&(b, a)) {
            return Err(format!("the edge {} – {} borders only one face (the mesh is open there)", pos(a), pos(b)));
        }
    }
    Ok(volume < 0.0)
}
