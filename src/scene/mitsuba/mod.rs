//! Mitsuba 3 XML import: `liar-gpu render scene.xml` and `liar-gpu convert
//! scene.xml`. The scene is translated into liar-gpu's TOML (which
//! `convert` prints) and parsed as any TOML scene is, so that an imported
//! scene is exactly a scene one could have written. Only what maps exactly
//! is translated; anything else is an error at the XML element
//! (file:line:col) naming the plugin or property. The subset, and the
//! few settings that are read but cannot match (the film's reconstruction
//! filter, the sampler's pattern), are in docs/mitsuba-import.md.

// A `SceneError` carries the located snippet; it is made once per failed
// import, so its size on the error path costs nothing worth boxing.
#![allow(clippy::result_large_err)]

mod emitters;
mod materials;
mod shapes;
mod xml;

use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};

use glam::{DMat4, DVec3};
use roxmltree::{Document, Node};

use super::SceneError;
use xml::{elements, Props, Step, Transform, Xml};

/// A translated scene: the TOML text and the notes for the user (settings
/// read but not reproduced exactly).
#[derive(Debug, Clone)]
pub struct Conversion {
    pub toml: String,
    pub notes: Vec<String>,
}

/// Reads a Mitsuba 3 XML scene as a liar-gpu scene (its notes on stderr).
pub fn scene_from_mitsuba(path: &Path) -> Result<super::SceneDesc, SceneError> {
    let c = convert(path, None)?;
    for n in &c.notes {
        eprintln!("note: {}: {n}", path.display());
    }
    super::parse_scene(path, &c.toml).map_err(|e| SceneError::file(path, format!("its translation to TOML (see `liar-gpu convert {}`) is refused: {e}", path.display())))
}

/// Translates the XML scene at `path` into TOML. `out_dir`: where the TOML
/// will be written (file names are made relative to it); `None`: next to
/// the XML.
pub fn convert(path: &Path, out_dir: Option<&Path>) -> Result<Conversion, SceneError> {
    let bytes = super::mesh_file::read_input(path, "scene file").map_err(|e| SceneError::file(path, e))?;
    let text = String::from_utf8(bytes).map_err(|_| SceneError::file(path, "the XML file is not valid UTF-8"))?;
    let doc = Document::parse(&text).map_err(|e| {
        let p = e.pos();
        let offset = text.split_inclusive('\n').take(p.row as usize - 1).map(str::len).sum::<usize>() + p.col as usize - 1;
        let offset = offset.min(text.len());
        SceneError::at(path, &text, offset..(offset + 1).min(text.len()), format!("not well-formed XML: {e}")).expected("a Mitsuba 3 scene")
    })?;
    let mut xml = Xml { path, text: &text, defaults: HashMap::new() };
    let root = doc.root_element();
    if root.tag_name().name() != "scene" {
        return Err(xml.err(root, format!("the root element is <{}>", root.tag_name().name()), "<scene version=\"3.0.0\">"));
    }
    for d in elements(root).filter(|n| n.tag_name().name() == "default") {
        let name = xml.required(d, "name")?;
        let value = xml.required(d, "value")?;
        xml.defaults.entry(name).or_insert(value);
    }
    let xml_dir = path.parent().unwrap_or(Path::new(""));
    let files = FileNames::new(xml_dir, out_dir);
    let mut cx = Cx { xml: &xml, files, out: Out::default(), bsdf_ids: HashMap::new(), one_sided: 0, anonymous: 0 };
    cx.scene(root)?;
    Ok(cx.finish(path))
}

/// How file names in the XML are written into the TOML.
struct FileNames {
    /// Prefix from the TOML's folder to the XML's (empty: the same folder).
    prefix: Option<PathBuf>,
}

impl FileNames {
    fn new(xml_dir: &Path, out_dir: Option<&Path>) -> Self {
        // An empty parent is the current folder.
        let canonical = |d: &Path| std::fs::canonicalize(if d.as_os_str().is_empty() { Path::new(".") } else { d }).ok();
        let xml = canonical(xml_dir);
        let prefix = match out_dir {
            Some(o) if canonical(o) != xml => Some(xml.unwrap_or_else(|| xml_dir.to_path_buf())),
            _ => None,
        };
        Self { prefix }
    }

    fn name(&self, file: &str) -> String {
        match &self.prefix {
            Some(p) if Path::new(file).is_relative() => p.join(file).display().to_string(),
            _ => file.to_string(),
        }
    }
}

/// The TOML being written, table by table.
#[derive(Default)]
struct Out {
    camera: String,
    render: String,
    materials: String,
    shapes: String,
    objects: String,
    lights: String,
    sky: Option<String>,
    notes: Vec<String>,
    /// A sensor (required) and an integrator (optional) were read.
    sensor_seen: bool,
    integrator_seen: bool,
}

struct Cx<'x> {
    xml: &'x Xml<'x>,
    files: FileNames,
    out: Out,
    /// `<bsdf id>` → material name.
    bsdf_ids: HashMap<String, String>,
    one_sided: u32,
    anonymous: u32,
}

/// A number as TOML writes it back exactly (f64 round trip).
fn num(x: f64) -> String {
    let x = if x == 0.0 { 0.0 } else { x };
    format!("{x:?}")
}

fn vec3(v: DVec3) -> String {
    format!("[{}, {}, {}]", num(v.x), num(v.y), num(v.z))
}

/// A point stored as f32 (quad corners): its f32 value, shortest.
fn vec3_f32(v: DVec3) -> String {
    let f = |x: f64| {
        let y = x as f32;
        format!("{:?}", if y == 0.0 { 0.0 } else { y })
    };
    format!("[{}, {}, {}]", f(v.x), f(v.y), f(v.z))
}

fn rgb(c: [f64; 3]) -> String {
    format!("[{}, {}, {}]", num(c[0]), num(c[1]), num(c[2]))
}

/// A TOML string (basic, escaped).
fn string(s: &str) -> String {
    let mut o = String::from("\"");
    for c in s.chars() {
        match c {
            '"' => o += "\\\"",
            '\\' => o += "\\\\",
            c if (c as u32) < 0x20 => o += &format!("\\u{:04x}", c as u32),
            c => o.push(c),
        }
    }
    o + "\""
}

/// A TOML key: bare where it can be.
fn key(s: &str) -> String {
    if !s.is_empty() && s.chars().all(|c| c.is_ascii_alphanumeric() || c == '_' || c == '-') {
        s.to_string()
    } else {
        string(s)
    }
}

/// Where an element is, for the comments of the TOML.
fn line_of(node: Node) -> String {
    format!("line {}", node.document().text_pos_at(node.range().start).row)
}

/// A transform as our `transform = { … }`: the structured form where the
/// XML wrote scale, rotate, translate (each at most once, in that order),
/// which our parser composes the same way; else the matrix.
fn transform_toml(t: &Transform) -> String {
    let rank = |s: &Step| match s {
        Step::Scale(_) => 0,
        Step::Rotate(..) => 1,
        Step::Translate(_) => 2,
        _ => 9,
    };
    let ordered = t.steps.windows(2).all(|w| rank(&w[0]) < rank(&w[1])) && t.steps.iter().all(|s| rank(s) < 9);
    if ordered {
        let mut parts = Vec::new();
        for s in &t.steps {
            match s {
                Step::Scale(v) => parts.push(format!("scale = {}", vec3(*v))),
                Step::Rotate(axis, angle) => parts.push(format!("rotate = {{ axis = {}, angle = {} }}", vec3(*axis), num(*angle))),
                Step::Translate(v) => parts.push(format!("translate = {}", vec3(*v))),
                _ => unreachable!(),
            }
        }
        return format!("{{ {} }}", parts.join(", "));
    }
    matrix_toml(&t.matrix)
}

fn matrix_toml(m: &DMat4) -> String {
    let rows: Vec<String> = (0..4).map(|i| {
        let r = m.row(i);
        format!("[{}, {}, {}, {}]", num(r.x), num(r.y), num(r.z), num(r.w))
    }).collect();
    format!("{{ matrix = [{}] }}", rows.join(", "))
}

impl<'x> Cx<'x> {
    fn scene(&mut self, root: Node) -> Result<(), SceneError> {
        let xml = self.xml;
        for n in elements(root) {
            match n.tag_name().name() {
                "default" => {}
                "integrator" => self.integrator(n)?,
                "sensor" => self.sensor(n)?,
                "bsdf" => {
                    let id = xml.attr(n, "id")?.ok_or_else(|| xml.err(n, "a top-level <bsdf> has no id", "id=\"…\" (shapes refer to it with <ref id=\"…\"/>)"))?;
                    self.material(n, Some(&id))?;
                }
                "shape" => {
                    let s = self.shape(n, None)?;
                    self.out.shapes += &s;
                }
                "emitter" => self.emitter(n)?,
                "texture" | "medium" | "volume" | "include" | "phase" => {
                    return Err(xml.err(n, format!("<{}> is not imported", n.tag_name().name()), "the elements docs/mitsuba-import.md lists"));
                }
                other => return Err(xml.err(n, format!("<{other}> is not a Mitsuba scene element liar-gpu imports"), "integrator, sensor, bsdf, shape, emitter or default")),
            }
        }
        if !self.out.sensor_seen {
            return Err(xml.err(root, "the scene has no <sensor>", "a <sensor type=\"perspective\"> with a film"));
        }
        Ok(())
    }

    fn integrator(&mut self, n: Node) -> Result<(), SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        if kind != "path" {
            return Err(xml.err(n, format!("integrator `{kind}` is not imported"), "type=\"path\" (liar-gpu's path tracer; its photon mapper is chosen in the TOML)"));
        }
        if self.out.integrator_seen {
            return Err(xml.err(n, "a second <integrator>", "one"));
        }
        self.out.integrator_seen = true;
        let p = Props::new(xml, n)?;
        let depth = p.integer("max_depth", -1)?;
        let depth = match depth {
            -1 => {
                self.out.notes.push(format!("max_depth = -1 (unbounded) is liar-gpu's largest, {}", super::MAX_DEPTH));
                super::MAX_DEPTH as i64
            }
            d if (1..=super::MAX_DEPTH as i64).contains(&d) => d,
            d => return Err(xml.err(p.get("max_depth").unwrap_or(n), format!("max_depth = {d}"), format!("-1 or 1 ..= {}", super::MAX_DEPTH))),
        };
        let _ = writeln!(self.out.render, "max_depth = {depth}");
        if p.has("rr_depth") {
            let rr = p.integer("rr_depth", 5)?;
            self.out.notes.push(format!("rr_depth = {rr}: liar-gpu's Russian roulette starts at its own depth (it changes the noise, not the mean)"));
        }
        if p.boolean("hide_emitters", false)? {
            return Err(xml.err(p.get("hide_emitters").unwrap(), "hide_emitters = true is not imported", "false"));
        }
        p.finish("the path integrator")
    }

    fn sensor(&mut self, n: Node) -> Result<(), SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        if kind != "perspective" {
            return Err(xml.err(n, format!("sensor `{kind}` is not imported"), "type=\"perspective\" (a pinhole camera)"));
        }
        if self.out.sensor_seen {
            return Err(xml.err(n, "a second <sensor>", "one sensor"));
        }
        self.out.sensor_seen = true;
        let p = Props::new(xml, n)?;
        let fov = p.float("fov", f64::NAN)?;
        if p.has("focal_length") {
            return Err(xml.err(p.get("focal_length").unwrap(), "focal_length is not imported", "fov (degrees)"));
        }
        if !(fov > 0.0 && fov < 180.0) {
            return Err(xml.err(p.get("fov").unwrap_or(n), "the sensor needs a fov in (0, 180) degrees", "<float name=\"fov\" value=\"…\"/>"));
        }
        let axis = p.string("fov_axis")?;
        for k in ["near_clip", "far_clip", "focus_distance"] {
            // A pinhole camera: no depth of field; clipping planes are not
            // used by liar-gpu (a note where they could matter).
            if p.has(k) {
                let v = p.float(k, 0.0)?;
                if k == "near_clip" && v > 0.01 {
                    self.out.notes.push(format!("near_clip = {v} is not reproduced (liar-gpu does not clip)"));
                }
            }
        }
        for k in ["principal_point_offset_x", "principal_point_offset_y"] {
            if p.float(k, 0.0)? != 0.0 {
                return Err(xml.err(p.get(k).unwrap(), format!("{k} is not imported"), "0"));
            }
        }
        let to_world = p.transform("to_world")?;
        p.finish("the perspective sensor")?;
        let (mut width, mut height, mut spp, mut seed) = (768i64, 576i64, 4i64, 0i64);
        let mut film_seen = false;
        for c in elements(n).filter(|c| !xml::PROPERTY_TAGS.contains(&c.tag_name().name())) {
            match c.tag_name().name() {
                "film" => {
                    film_seen = true;
                    (width, height) = self.film(c)?;
                }
                "sampler" => {
                    let kind = xml.required(c, "type")?;
                    let sp = Props::new(xml, c)?;
                    spp = sp.integer("sample_count", 4)?;
                    seed = sp.integer("seed", 0)?;
                    for k in ["jitter", "scramble_type", "dimension"] {
                        let _ = sp.get(k);
                    }
                    sp.finish(&format!("the {kind} sampler"))?;
                    if kind != "independent" {
                        self.out.notes.push(format!("the `{kind}` sampler's pattern is not reproduced: liar-gpu draws independent samples ({spp} per pixel)"));
                    }
                    if !(1..=super::MAX_SPP as i64).contains(&spp) {
                        return Err(xml.err(c, format!("sample_count = {spp}"), format!("1 ..= {}", super::MAX_SPP)));
                    }
                    if !(0..=u32::MAX as i64).contains(&seed) {
                        return Err(xml.err(c, format!("seed = {seed}"), "0 ..= 4294967295"));
                    }
                }
                other => return Err(xml.err(c, format!("<{other}> in a sensor is not imported"), "<film>, <sampler> or properties")),
            }
        }
        if !film_seen {
            self.out.notes.push("no <film>: Mitsuba's default 768 x 576".into());
        }
        // The vertical field of view from the axis Mitsuba measures it on.
        let (w, h) = (width as f64, height as f64);
        let half = (fov.to_radians() / 2.0).tan();
        let axis_name = axis.as_ref().map_or("x".to_string(), |a| a.0.clone());
        let vertical = match axis_name.as_str() {
            "x" => 2.0 * (half * h / w).atan(),
            "y" => fov.to_radians(),
            "smaller" if w > h => fov.to_radians(),
            "smaller" => 2.0 * (half * h / w).atan(),
            "larger" if w > h => 2.0 * (half * h / w).atan(),
            "larger" => fov.to_radians(),
            "diagonal" => 2.0 * (half * h / (w * w + h * h).sqrt()).atan(),
            other => return Err(xml.err(axis.unwrap().1, format!("fov_axis `{other}`"), "x, y, smaller, larger or diagonal")),
        }
        .to_degrees();
        let m = to_world.as_ref().map_or(DMat4::IDENTITY, |t| t.matrix);
        let origin = m.transform_point3(DVec3::ZERO);
        let forward = m.transform_vector3(DVec3::Z);
        let up = m.transform_vector3(DVec3::Y);
        let left = m.transform_vector3(DVec3::X);
        if up.cross(forward).dot(left) <= 0.0 {
            return Err(xml.err(n, "the sensor's to_world mirrors the image", "a look-at or rotation (liar-gpu's camera cannot mirror)"));
        }
        // A look-at is written as one (the same numbers, the same camera
        // bits); any other transform through its frame.
        let (position, look_at, up) = match to_world.as_ref().map(|t| t.steps.as_slice()) {
            Some([Step::LookAt { origin, target, up }]) => (*origin, *target, *up),
            _ => (origin, origin + forward.normalize(), up.normalize()),
        };
        let c = &mut self.out.camera;
        let _ = writeln!(c, "position = {}", vec3(position));
        let _ = writeln!(c, "look_at = {}", vec3(look_at));
        let _ = writeln!(c, "up = {}", vec3(up));
        let _ = writeln!(c, "fov = {}", num(vertical));
        let _ = writeln!(c, "resolution = [{width}, {height}]");
        let r = &mut self.out.render;
        let _ = writeln!(r, "spp = {spp}");
        let _ = writeln!(r, "seed = {seed}");
        Ok(())
    }

    fn film(&mut self, n: Node) -> Result<(i64, i64), SceneError> {
        let xml = self.xml;
        let kind = xml.required(n, "type")?;
        if kind != "hdrfilm" {
            return Err(xml.err(n, format!("film `{kind}` is not imported"), "type=\"hdrfilm\""));
        }
        let p = Props::new(xml, n)?;
        let (w, h) = (p.integer("width", 768)?, p.integer("height", 576)?);
        let max = super::MAX_RESOLUTION as i64;
        if !(1..=max).contains(&w) || !(1..=max).contains(&h) {
            return Err(xml.err(n, format!("a {w} x {h} film"), format!("1 ..= {max} pixels a side")));
        }
        for k in ["crop_offset_x", "crop_offset_y", "crop_width", "crop_height"] {
            if p.has(k) {
                return Err(xml.err(p.get(k).unwrap(), format!("{k} is not imported"), "the whole film"));
            }
        }
        // Storage formats: liar-gpu's EXR is float RGB.
        for k in ["pixel_format", "component_format", "file_format", "sample_border", "compensate", "banner", "high_quality_edges"] {
            let _ = p.get(k);
        }
        p.finish("hdrfilm")?;
        let mut filter = "gaussian".to_string();
        for c in elements(n).filter(|c| !xml::PROPERTY_TAGS.contains(&c.tag_name().name())) {
            if c.tag_name().name() != "rfilter" {
                return Err(xml.err(c, format!("<{}> in a film is not imported", c.tag_name().name()), "<rfilter>"));
            }
            filter = xml.required(c, "type")?;
            let fp = Props::new(xml, c)?;
            let _ = fp.get("stddev");
            let _ = fp.get("radius");
            fp.finish("the rfilter")?;
        }
        if filter != "box" {
            self.out.notes.push(format!("the film's `{filter}` reconstruction filter is not reproduced: liar-gpu averages samples over each pixel's square (a box filter)"));
        }
        Ok((w, h))
    }

    fn finish(self, path: &Path) -> Conversion {
        let mut t = String::new();
        let _ = writeln!(t, "# Translated from the Mitsuba 3 scene `{}` by liar-gpu convert.", path.display());
        let _ = writeln!(t, "# Comments name the XML line of each element.\n");
        let _ = writeln!(t, "[camera]\n{}", self.out.camera);
        let _ = writeln!(t, "[render]\n{}", self.out.render);
        if let Some(s) = &self.out.sky {
            let _ = writeln!(t, "[sky]\n{s}");
        }
        t += &self.out.materials;
        t += &self.out.objects;
        t += &self.out.shapes;
        t += &self.out.lights;
        let mut notes = self.out.notes;
        if self.one_sided > 0 {
            notes.push(format!(
                "{} one-sided BSDF(s) imported as liar-gpu's, which reflect on both sides (Mitsuba's are black from behind; wrap them in <bsdf type=\"twosided\"> to say so): the images differ only where such a surface is seen from behind",
                self.one_sided
            ));
        }
        Conversion { toml: t, notes }
    }
}
