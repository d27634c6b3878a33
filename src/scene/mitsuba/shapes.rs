//! Mitsuba shapes → `[[shapes]]` (and `shapegroup` → `[objects.NAME]`).

use std::fmt::Write as _;

use glam::{DMat4, DVec3};
use roxmltree::Node;

use super::materials::material_line;
use super::xml::{elements, Props, PROPERTY_TAGS};
use super::{key, num, rgb, string, transform_toml, vec3, Cx};
use crate::scene::SceneError;

impl<'x> Cx<'x> {
    /// The TOML of `<shape>` `n` (empty for a shapegroup, written to the
    /// objects); `group`: the shapegroup it is in.
    pub(super) fn shape(&mut self, n: Node, group: Option<&str>) -> Result<String, SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        if kind == "shapegroup" {
            return self.shapegroup(n, group);
        }
        let p = Props::new(xml, n)?;
        let header = match group {
            Some(g) => format!("[[objects.{}.shapes]]", key(g)),
            None => "[[shapes]]".to_string(),
        };
        let mut s = format!("{header} # {} {}\n", kind, super::line_of(n));
        // Nested objects: the BSDF (a reference or inline), an area emitter.
        let mut material: Option<String> = None;
        let mut emission: Option<[f64; 3]> = None;
        let mut object: Option<String> = None;
        for c in elements(n).filter(|c| !PROPERTY_TAGS.contains(&c.tag_name().name())) {
            match c.tag_name().name() {
                "ref" => {
                    let id = xml.required(c, "id")?;
                    if kind == "instance" {
                        object = Some(id);
                        continue;
                    }
                    let Some(m) = self.bsdf_ids.get(&id) else {
                        return Err(xml.err(c, format!("no <bsdf id=\"{id}\"> before this reference"), "a top-level <bsdf> with this id, earlier in the file"));
                    };
                    if material.replace(m.clone()).is_some() {
                        return Err(xml.err(c, "a second BSDF for one shape", "one"));
                    }
                }
                "bsdf" => {
                    let id = xml.attr(c, "id")?;
                    let m = self.material(c, id.as_deref())?;
                    if material.replace(m).is_some() {
                        return Err(xml.err(c, "a second BSDF for one shape", "one"));
                    }
                }
                "emitter" => {
                    let ek = xml.required(c, "type")?;
                    if ek != "area" {
                        return Err(xml.err(c, format!("a `{ek}` emitter inside a shape"), "type=\"area\""));
                    }
                    xml.only_properties(c, "the area emitter")?;
                    let ep = Props::new(xml, c)?;
                    let radiance = ep.colour("radiance", [1.0; 3])?;
                    ep.finish("the area emitter")?;
                    if group.is_some() {
                        return Err(xml.err(c, "an emitter inside a shapegroup", "emitting shapes outside shapegroups (liar-gpu's instances do not emit)"));
                    }
                    if emission.replace(radiance).is_some() {
                        return Err(xml.err(c, "a second emitter for one shape", "one"));
                    }
                }
                other => return Err(xml.err(c, format!("<{other}> inside a shape is not imported"), "a <bsdf>, a <ref> to one, or an area <emitter>")),
            }
        }
        let to_world = p.transform("to_world")?;
        let m = to_world.as_ref().map_or(DMat4::IDENTITY, |t| t.matrix);
        let xf = to_world.as_ref().map(|t| format!("transform = {}\n", transform_toml(t)));
        let flip = p.boolean("flip_normals", false)?;
        match kind.as_str() {
            "rectangle" => {
                // The corners in f64, as Mitsuba's rectangle (z = 0, normal
                // +z, triangles 0 1 2 and 2 3 0): a mirroring transform keeps
                // the transformed normal by reversing the winding.
                let mut corners: Vec<DVec3> = [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)].iter().map(|&(x, y)| m.transform_point3(DVec3::new(x, y, 0.0))).collect();
                if m.determinant() < 0.0 {
                    corners.reverse();
                }
                // Written as the f32 our quads hold (the same bits, shorter).
                let v: Vec<String> = corners.iter().map(|c| super::vec3_f32(*c)).collect();
                let _ = writeln!(s, "type = \"quad\"\nvertices = [{}]", v.join(", "));
            }
            "cube" => {
                let _ = writeln!(s, "type = \"cube\"");
                s += xf.as_deref().unwrap_or("");
            }
            "sphere" | "disk" => {
                // The parser's own check, here to point at the XML.
                let Some(_) = crate::scene::parse::similarity(&m.as_mat4()) else {
                    let at = to_world.as_ref().map_or(n, |_| p.get("to_world").unwrap());
                    return Err(xml.err(at, format!("a {kind}'s to_world must keep it a {kind}"), "rotation, uniform scale and translation only"));
                };
                let _ = writeln!(s, "type = \"{kind}\"");
                if kind == "sphere" {
                    let _ = writeln!(s, "center = {}\nradius = {}", vec3(p.point("center", DVec3::ZERO)?), num(p.float("radius", 1.0)?));
                }
                s += xf.as_deref().unwrap_or("");
            }
            "obj" | "ply" => {
                let (file, fnode) = p.string("filename")?.ok_or_else(|| xml.err(n, format!("the {kind} shape has no filename"), "<string name=\"filename\" value=\"….obj\"/>"))?;
                let ext = std::path::Path::new(&file).extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase());
                if ext.as_deref() != Some(kind.as_str()) {
                    return Err(xml.err(fnode, format!("a {kind} shape's file `{file}` is not a .{kind}"), format!("a .{kind} file")));
                }
                let _ = writeln!(s, "type = \"mesh\"\nfile = {}", string(&self.files.name(&file)));
                if p.boolean("face_normals", false)? {
                    let _ = writeln!(s, "smooth = false");
                }
                let _ = p.get("flip_tex_coords");
                s += xf.as_deref().unwrap_or("");
            }
            "instance" => {
                let Some(obj) = object else { return Err(xml.err(n, "an instance without a <ref id=\"…\"/> to its shapegroup", "<ref id=\"GROUP\"/>")) };
                let _ = writeln!(s, "type = \"instance\"\nobject = {}", string(&obj));
                s += xf.as_deref().unwrap_or("");
                if flip {
                    return Err(xml.err(p.get("flip_normals").unwrap(), "flip_normals on an instance", "flip_normals on the group's shapes"));
                }
                p.finish("the instance shape")?;
                return Ok(s + "\n");
            }
            other => return Err(xml.err(n, format!("shape `{other}` is not imported"), "obj, ply, rectangle, cube, sphere, disk, shapegroup or instance")),
        }
        let material = match material {
            Some(m) => m,
            None => self.default_material(),
        };
        s += &material_line(&material);
        if flip {
            let _ = writeln!(s, "flip_normals = true");
        }
        if let Some(e) = emission {
            let _ = writeln!(s, "emission = {}", rgb(e));
        }
        p.finish(&format!("the {kind} shape"))?;
        Ok(s + "\n")
    }

    /// Mitsuba's BSDF for a shape without one: diffuse, reflectance 0.5.
    fn default_material(&mut self) -> String {
        let name = "mitsuba_default".to_string();
        if !self.out.materials.contains("[materials.mitsuba_default]") {
            let _ = writeln!(self.out.materials, "[materials.mitsuba_default] # Mitsuba's BSDF of a shape without one\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\n");
            self.one_sided += 1;
        }
        name
    }

    fn shapegroup(&mut self, n: Node, group: Option<&str>) -> Result<String, SceneError> {
        let xml = self.xml;
        if group.is_some() {
            return Err(xml.err(n, "a shapegroup inside a shapegroup", "shapegroups at the top level"));
        }
        let id = xml.attr(n, "id")?.ok_or_else(|| xml.err(n, "a shapegroup without an id", "id=\"…\" (instances refer to it)"))?;
        let mut body = String::new();
        for c in elements(n) {
            if c.tag_name().name() != "shape" {
                return Err(xml.err(c, format!("<{}> inside a shapegroup", c.tag_name().name()), "shapes"));
            }
            let k = xml.required(c, "type")?;
            if matches!(k.as_str(), "sphere" | "disk") {
                return Err(xml.err(c, format!("a {k} inside a shapegroup"), "triangle shapes (obj, ply, rectangle, cube): liar-gpu's objects hold triangles"));
            }
            body += &self.shape(c, Some(&id))?;
        }
        if body.is_empty() {
            return Err(xml.err(n, "an empty shapegroup", "at least one shape"));
        }
        self.out.objects += &body;
        Ok(String::new())
    }
}
