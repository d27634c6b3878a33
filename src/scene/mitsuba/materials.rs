//! Mitsuba BSDFs → `[materials.NAME]`.

use std::fmt::Write as _;

use roxmltree::Node;

use super::xml::Props;
use super::{key, num, rgb, string, Cx};
use crate::scene::SceneError;

/// Mitsuba's named indices of refraction (its `ior` table).
const IORS: &[(&str, f64)] = &[
    ("vacuum", 1.0),
    ("helium", 1.000036),
    ("hydrogen", 1.000132),
    ("air", 1.000277),
    ("carbon dioxide", 1.00045),
    ("water", 1.3330),
    ("acetone", 1.36),
    ("ethanol", 1.361),
    ("carbon tetrachloride", 1.461),
    ("glycerol", 1.4729),
    ("benzene", 1.501),
    ("silicone oil", 1.52045),
    ("bromine", 1.661),
    ("water ice", 1.31),
    ("fused quartz", 1.458),
    ("pyrex", 1.470),
    ("acrylic glass", 1.49),
    ("polypropylene", 1.49),
    ("bk7", 1.5046),
    ("sodium chloride", 1.544),
    ("amber", 1.55),
    ("pet", 1.5750),
    ("diamond", 2.419),
];

/// Mitsuba's conductor names that match liar-gpu's presets.
const CONDUCTORS: &[(&str, &str)] = &[("Au", "gold"), ("Ag", "silver"), ("Cu", "copper"), ("Al", "aluminium")];

impl<'x> Cx<'x> {
    /// Translates `<bsdf>` `n` into a material and returns its name.
    pub(super) fn material(&mut self, n: Node, id: Option<&str>) -> Result<String, SceneError> {
        let xml = self.xml;
        let name = match id {
            Some(i) => i.to_string(),
            None => {
                self.anonymous += 1;
                format!("bsdf_{}", self.anonymous)
            }
        };
        if let Some(i) = id {
            if self.bsdf_ids.contains_key(i) {
                return Err(xml.err(n, format!("a second <bsdf id=\"{i}\">"), "unique ids"));
            }
        }
        let body = self.material_body(n, false)?;
        let _ = writeln!(self.out.materials, "[materials.{}] # {}\n{body}", key(&name), super::line_of(n));
        if let Some(i) = id {
            self.bsdf_ids.insert(i.to_string(), name.clone());
        }
        Ok(name)
    }

    /// The TOML keys of `<bsdf>` `n` (`two_sided`: inside a twosided).
    fn material_body(&mut self, n: Node, two_sided: bool) -> Result<String, SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        let p = Props::new(xml, n)?;
        let inner: Vec<Node> = super::elements(n).filter(|c| !super::xml::PROPERTY_TAGS.contains(&c.tag_name().name())).collect();
        if kind != "twosided" {
            xml.only_properties(n, &format!("a {kind} BSDF"))?;
        }
        let one_sided = matches!(kind.as_str(), "diffuse" | "conductor" | "roughconductor" | "plastic" | "roughplastic");
        if one_sided && !two_sided {
            self.one_sided += 1;
        }
        let mut b = String::new();
        match kind.as_str() {
            "twosided" => {
                if two_sided {
                    return Err(xml.err(n, "a twosided inside a twosided", "one level"));
                }
                let [c] = inner.as_slice() else {
                    return Err(xml.err(n, format!("a twosided BSDF with {} nested BSDFs", inner.len()), "exactly one nested <bsdf> (the same on both sides)"));
                };
                if c.tag_name().name() != "bsdf" {
                    return Err(xml.err(*c, format!("<{}> inside a twosided", c.tag_name().name()), "a nested <bsdf>"));
                }
                p.finish("twosided")?;
                return self.material_body(*c, true);
            }
            "diffuse" => {
                let _ = writeln!(b, "type = \"diffuse\"\nalbedo = {}", rgb(p.colour("reflectance", [0.5; 3])?));
            }
            "dielectric" | "thindielectric" => {
                let int = self.ior(&p, "int_ior", 1.5046)?;
                let ext = self.ior(&p, "ext_ior", 1.000277)?;
                self.unit_colour(&p, "specular_reflectance")?;
                self.unit_colour(&p, "specular_transmittance")?;
                if kind == "dielectric" {
                    let _ = writeln!(b, "type = \"dielectric\"\nior = {}\nior_outside = {}", num(int), num(ext));
                } else {
                    let _ = writeln!(b, "type = \"thin_dielectric\"\nior = {}\ntransmittance = [1.0, 1.0, 1.0]", num(int / ext));
                }
            }
            "conductor" | "roughconductor" => {
                self.unit_colour(&p, "specular_reflectance")?;
                let rough = kind == "roughconductor";
                let alpha = if rough { self.alpha(&p, n)? } else { None };
                let preset = p.string("material")?;
                let explicit = p.has("eta") || p.has("k");
                match (preset, explicit) {
                    (Some((_, m)), true) => return Err(xml.err(m, "both `material` and eta/k", "one of them")),
                    (Some((name, m)), false) if name == "none" => {
                        if rough {
                            return Err(xml.err(m, "a rough conductor of material `none` (a perfect reflector) is not imported", "a material preset (Au, Ag, Cu, Al) or eta and k"));
                        }
                        let _ = writeln!(b, "type = \"mirror\"\nreflectance = [1.0, 1.0, 1.0]");
                    }
                    (Some((name, m)), false) => {
                        let Some((_, ours)) = CONDUCTORS.iter().find(|c| c.0 == name) else {
                            let names: Vec<&str> = CONDUCTORS.iter().map(|c| c.0).collect();
                            return Err(xml.err(m, format!("conductor material `{name}` has no liar-gpu preset"), format!("one of {}, none, or eta and k", names.join(", "))));
                        };
                        let _ = writeln!(b, "type = \"conductor\"\npreset = \"{ours}\"");
                    }
                    (None, true) => {
                        let (eta, k) = (p.colour("eta", [0.0; 3])?, p.colour("k", [1.0; 3])?);
                        if eta.iter().any(|&e| e < 1e-4) {
                            return Err(xml.err(p.get("eta").unwrap_or(n), "a conductor with η below 1e-4", "η ≥ 1e-4 per channel"));
                        }
                        let _ = writeln!(b, "type = \"conductor\"\neta = {}\nk = {}", rgb(eta), rgb(k));
                    }
                    (None, false) if !rough => {
                        let _ = writeln!(b, "type = \"mirror\"\nreflectance = [1.0, 1.0, 1.0]");
                    }
                    (None, false) => return Err(xml.err(n, "a rough conductor of Mitsuba's default material (`none`, a perfect reflector) is not imported", "<string name=\"material\" value=\"Au\"/> (Au, Ag, Cu, Al) or eta and k")),
                }
                if let Some((a, _)) = alpha {
                    let _ = writeln!(b, "roughness = {}", num(a));
                }
            }
            "plastic" | "roughplastic" => {
                let int = self.ior(&p, "int_ior", 1.49)?;
                let ext = self.ior(&p, "ext_ior", 1.000277)?;
                self.unit_colour(&p, "specular_reflectance")?;
                if p.boolean("nonlinear", false)? {
                    return Err(xml.err(p.get("nonlinear").unwrap(), "nonlinear = true is not imported", "false (liar-gpu's plastic is Mitsuba's linear one)"));
                }
                let albedo = p.colour("diffuse_reflectance", [0.5; 3])?;
                let alpha = if kind == "roughplastic" { self.alpha(&p, n)? } else { None };
                let _ = writeln!(b, "type = \"plastic\"\nalbedo = {}\nior = {}", rgb(albedo), num(int / ext));
                if let Some((a, _)) = alpha {
                    let _ = writeln!(b, "roughness = {}", num(a));
                }
            }
            other => {
                return Err(xml.err(n, format!("BSDF `{other}` is not imported"), "diffuse, twosided, dielectric, thindielectric, conductor, roughconductor, plastic or roughplastic"));
            }
        }
        p.finish(&format!("the {kind} BSDF"))?;
        Ok(b)
    }

    /// An index of refraction: a number or one of Mitsuba's names.
    fn ior(&self, p: &Props, name: &str, default: f64) -> Result<f64, SceneError> {
        let xml = self.xml;
        let Some(node) = p.get(name) else { return Ok(default) };
        let v = xml.required(node, "value")?;
        if node.tag_name().name() == "string" {
            return IORS.iter().find(|(n, _)| *n == v.as_str()).map(|(_, x)| *x).ok_or_else(|| {
                let names: Vec<&str> = IORS.iter().map(|i| i.0).collect();
                xml.err(node, format!("unknown index of refraction `{v}`"), format!("a number or one of {}", names.join(", ")))
            });
        }
        let x = xml.number_attr(node, "value", None)?;
        if !(1e-3..=100.0).contains(&x) {
            return Err(xml.err(node, format!("{name} = {x}"), "1e-3 ..= 100"));
        }
        Ok(x)
    }

    /// A colour property liar-gpu has only at 1 (a scale of the lobe).
    fn unit_colour(&self, p: &Props, name: &str) -> Result<(), SceneError> {
        if p.colour(name, [1.0; 3])? != [1.0; 3] {
            return Err(self.xml.err(p.get(name).unwrap(), format!("{name} other than 1 is not imported"), "1 (the default)"));
        }
        Ok(())
    }

    /// GGX α (αu, αv); Beckmann is refused.
    fn alpha(&self, p: &Props, n: Node) -> Result<Option<(f64, f64)>, SceneError> {
        let xml = self.xml;
        match p.string("distribution")? {
            Some((d, _)) if d == "ggx" => {}
            Some((d, node)) => return Err(xml.err(node, format!("microfacet distribution `{d}` is not imported"), "ggx (liar-gpu's microfacets are GGX)")),
            None => return Err(xml.err(n, "Mitsuba's default microfacet distribution is Beckmann, which liar-gpu does not have", "<string name=\"distribution\" value=\"ggx\"/>")),
        }
        let _ = p.get("sample_visible");
        let a = p.float("alpha", 0.1)?;
        let (au, av) = (p.float("alpha_u", a)?, p.float("alpha_v", a)?);
        for (x, k) in [(au, "alpha_u"), (av, "alpha_v")] {
            if !(0.0..=4.0).contains(&x) {
                return Err(xml.err(p.get(k).or(p.get("alpha")).unwrap_or(n), format!("α = {x}"), "0 ..= 4"));
            }
        }
        if au != av {
            // Mitsuba's tangent is the shape's dp/du from its uvs; liar-gpu's
            // a shape's own edge or axis: the lobes would turn differently.
            return Err(xml.err(p.get("alpha_u").unwrap_or(n), "an anisotropic microfacet BSDF is not imported (the tangent frames differ)", "one `alpha`"));
        }
        Ok(Some((au, av)))
    }
}

/// The `material = …` line of a shape.
pub(super) fn material_line(name: &str) -> String {
    format!("material = {}\n", string(name))
}
