//! Mitsuba emitters that are not shapes → `[[lights]]` and `[sky]`.

use std::fmt::Write as _;

use glam::{DMat3, DMat4, DQuat, DVec3};
use roxmltree::Node;

use super::xml::{Props, Step};
use super::{num, rgb, string, vec3, Cx};
use crate::scene::SceneError;

impl<'x> Cx<'x> {
    pub(super) fn emitter(&mut self, n: Node) -> Result<(), SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        xml.only_properties(n, &format!("the {kind} emitter"))?;
        let p = Props::new(xml, n)?;
        let to_world = p.transform("to_world")?;
        let m = to_world.as_ref().map_or(DMat4::IDENTITY, |t| t.matrix);
        let line = super::line_of(n);
        match kind.as_str() {
            "point" => {
                let at = if p.has("position") { p.point("position", DVec3::ZERO)? } else { m.transform_point3(DVec3::ZERO) };
                let i = p.colour("intensity", [1.0; 3])?;
                let _ = writeln!(self.out.lights, "[[lights]] # point {line}\ntype = \"point\"\nposition = {}\nintensity = {}\n", vec3(at), rgb(i));
            }
            "spot" => {
                let cutoff = p.float("cutoff_angle", 20.0)?;
                let beam = p.float("beam_width", cutoff * 0.75)?;
                if !(cutoff > 0.01 && cutoff <= 90.0) {
                    return Err(xml.err(p.get("cutoff_angle").unwrap_or(n), format!("cutoff_angle = {cutoff}"), "0.01 ..= 90 degrees"));
                }
                if !(beam > 0.0 && beam <= cutoff) {
                    return Err(xml.err(p.get("beam_width").unwrap_or(n), format!("beam_width = {beam}° with cutoff_angle {cutoff}°"), "0 < beam_width ≤ cutoff_angle"));
                }
                let i = p.colour("intensity", [1.0; 3])?;
                let at = m.transform_point3(DVec3::ZERO);
                let dir = m.transform_vector3(DVec3::Z).normalize();
                // Mitsuba's edge: linear in angle from beam_width to cutoff.
                let _ = writeln!(
                    self.out.lights,
                    "[[lights]] # spot {line}\ntype = \"spot\"\nposition = {}\ndirection = {}\nintensity = {}\nangle = {}\nblend = {}\nfalloff = \"linear_angle\"\n",
                    vec3(at),
                    vec3(dir),
                    rgb(i),
                    num(cutoff),
                    num(1.0 - beam / cutoff)
                );
            }
            "directional" => {
                let dir = if p.has("direction") { p.point("direction", DVec3::Z)? } else { m.transform_vector3(DVec3::Z) };
                if !(dir.length() > 0.0) {
                    return Err(xml.err(p.get("direction").unwrap_or(n), "the direction is the zero vector", "a non-zero direction"));
                }
                let e = p.colour("irradiance", [1.0; 3])?;
                let _ = writeln!(self.out.lights, "[[lights]] # directional {line}\ntype = \"directional\"\ndirection = {}\nirradiance = {}\n", vec3(dir.normalize()), rgb(e));
            }
            "constant" | "envmap" => {
                if self.out.sky.is_some() {
                    return Err(xml.err(n, "a second environment emitter", "one constant or envmap emitter (liar-gpu has one sky)"));
                }
                let mut s = format!("# {kind} {line}\n");
                if kind == "constant" {
                    if to_world.is_some() {
                        return Err(xml.err(p.get("to_world").unwrap(), "a to_world on a constant emitter", "none"));
                    }
                    let _ = writeln!(s, "radiance = {}", rgb(p.colour("radiance", [1.0; 3])?));
                } else {
                    let (file, _) = p.string("filename")?.ok_or_else(|| xml.err(n, "an envmap without a filename", "<string name=\"filename\" value=\"….exr\"/>"))?;
                    let _ = writeln!(s, "map = {}", string(&self.files.name(&file)));
                    if let Some(t) = &to_world {
                        let (axis, angle) = match t.steps.as_slice() {
                            [Step::Rotate(axis, angle)] => (*axis, *angle),
                            _ => {
                                let r = DMat3::from_mat4(t.matrix);
                                let orthonormal = (r.transpose() * r).abs_diff_eq(DMat3::IDENTITY, 1e-9) && r.determinant() > 0.0;
                                if !orthonormal {
                                    return Err(xml.err(p.get("to_world").unwrap(), "an envmap's to_world that is not a rotation", "a rotation (translation is ignored; no scale or mirror)"));
                                }
                                let (axis, angle) = DQuat::from_mat3(&r).to_axis_angle();
                                (axis, angle.to_degrees())
                            }
                        };
                        if angle != 0.0 {
                            let _ = writeln!(s, "rotate = {{ axis = {}, angle = {} }}", vec3(axis), num(angle));
                        }
                    }
                    let _ = writeln!(s, "scale = {}", num(p.float("scale", 1.0)?));
                    if let Some((f, node)) = p.string("filter_type")? {
                        if f != "bilinear" {
                            return Err(xml.err(node, format!("filter_type `{f}` is not imported"), "bilinear (liar-gpu's lookups are bilinear)"));
                        }
                    }
                }
                self.out.sky = Some(s);
            }
            "area" => return Err(xml.err(n, "an area emitter outside a shape", "an area <emitter> inside the <shape> that emits")),
            other => return Err(xml.err(n, format!("emitter `{other}` is not imported"), "point, spot, directional, constant or envmap (area inside a shape)")),
        }
        p.finish(&format!("the {kind} emitter"))
    }
}
