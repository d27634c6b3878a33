//! Reading Mitsuba 3 XML: elements with their locations, `$param`
//! substitution from `<default>`, and typed properties (`<float>`,
//! `<rgb>`, `<transform>` …) that must each be used, so that nothing a
//! scene says is dropped without an error.

use std::cell::RefCell;
use std::collections::HashMap;
use std::path::Path;

use glam::{DMat4, DVec3};
use roxmltree::Node;

use crate::scene::SceneError;

/// The tags of properties (named values); every other element is an object.
pub const PROPERTY_TAGS: &[&str] = &["float", "integer", "boolean", "string", "rgb", "spectrum", "point", "vector", "transform"];

pub struct Xml<'a> {
    pub path: &'a Path,
    pub text: &'a str,
    pub defaults: HashMap<String, String>,
}

impl<'a> Xml<'a> {
    /// An error at `node`'s start tag.
    pub fn err(&self, node: Node, message: impl Into<String>, expected: impl Into<String>) -> SceneError {
        let start = node.range().start;
        let end = self.text[start..].find('>').map_or(node.range().end, |e| start + e + 1);
        SceneError::at(self.path, self.text, start..end, message.into()).expected(expected.into())
    }

    /// Attribute `name` of `node`, `$param`s replaced.
    pub fn attr(&self, node: Node, name: &str) -> Result<Option<String>, SceneError> {
        let Some(raw) = node.attribute(name) else { return Ok(None) };
        let mut out = String::new();
        let mut rest = raw;
        while let Some(i) = rest.find('$') {
            out += &rest[..i];
            let tail = &rest[i + 1..];
            let len = tail.find(|c: char| !(c.is_ascii_alphanumeric() || c == '_')).unwrap_or(tail.len());
            let key = &tail[..len];
            match self.defaults.get(key) {
                Some(v) => out += v,
                None => return Err(self.err(node, format!("`${key}` has no value"), format!("a <default name=\"{key}\" value=\"…\"/> before it"))),
            }
            rest = &tail[len..];
        }
        out += rest;
        Ok(Some(out))
    }

    /// Refuses any element inside `node` that is not a property (`what`:
    /// the plugin, for the message): a plugin that takes only values.
    pub fn only_properties(&self, node: Node, what: &str) -> Result<(), SceneError> {
        match elements(node).find(|c| !PROPERTY_TAGS.contains(&c.tag_name().name())) {
            Some(c) => {
                let tag = c.tag_name().name();
                let thing = if tag == "texture" { "a texture".to_string() } else { format!("<{tag}>") };
                Err(self.err(c, format!("{thing} inside {what} is not imported"), "<rgb>, <spectrum>, <float> and the other properties docs/mitsuba-import.md lists"))
            }
            None => Ok(()),
        }
    }

    pub fn required(&self, node: Node, name: &str) -> Result<String, SceneError> {
        self.attr(node, name)?.ok_or_else(|| self.err(node, format!("<{}> has no `{name}` attribute", node.tag_name().name()), format!("{name}=\"…\"")))
    }

    /// The numbers of a value ("1, 2, 3" or "1 2 3").
    pub fn numbers(&self, node: Node, text: &str) -> Result<Vec<f64>, SceneError> {
        text.split(|c: char| c == ',' || c.is_whitespace())
            .filter(|s| !s.is_empty())
            .map(|s| s.parse::<f64>().ok().filter(|x| x.is_finite()).ok_or_else(|| self.err(node, format!("`{s}` is not a number"), "finite numbers")))
            .collect()
    }

    pub fn number_attr(&self, node: Node, name: &str, default: Option<f64>) -> Result<f64, SceneError> {
        match self.attr(node, name)? {
            None => default.ok_or_else(|| self.err(node, format!("no `{name}`"), format!("{name}=\"a number\""))),
            Some(s) => match self.numbers(node, &s)?.as_slice() {
                [x] => Ok(*x),
                v => Err(self.err(node, format!("`{name}` has {} numbers", v.len()), "one number")),
            },
        }
    }

    /// A point or vector: `x`, `y`, `z` attributes, or `value="x, y, z"`.
    pub fn vec3_of(&self, node: Node, value: &str) -> Result<DVec3, SceneError> {
        if let Some(v) = self.attr(node, value)? {
            return match self.numbers(node, &v)?.as_slice() {
                [x, y, z] => Ok(DVec3::new(*x, *y, *z)),
                [x] => Ok(DVec3::splat(*x)),
                n => Err(self.err(node, format!("`{value}` has {} numbers", n.len()), "3 numbers")),
            };
        }
        Ok(DVec3::new(self.number_attr(node, "x", Some(0.0))?, self.number_attr(node, "y", Some(0.0))?, self.number_attr(node, "z", Some(0.0))?))
    }
}

/// The element children of `node`.
pub fn elements<'a, 'i>(node: Node<'a, 'i>) -> impl Iterator<Item = Node<'a, 'i>> {
    node.children().filter(|c| c.is_element())
}

/// A plugin's properties by name; each getter marks its property used and
/// [`Props::finish`] refuses the rest.
pub struct Props<'x, 'a, 'i> {
    pub xml: &'x Xml<'x>,
    map: Vec<(String, Node<'a, 'i>)>,
    used: RefCell<Vec<String>>,
}

impl<'x, 'a, 'i> Props<'x, 'a, 'i> {
    pub fn new(xml: &'x Xml<'x>, node: Node<'a, 'i>) -> Result<Self, SceneError> {
        let mut map = Vec::new();
        for c in elements(node).filter(|c| PROPERTY_TAGS.contains(&c.tag_name().name())) {
            let name = xml.required(c, "name")?;
            if map.iter().any(|(n, _)| *n == name) {
                return Err(xml.err(c, format!("property `{name}` is given twice"), "each property once"));
            }
            map.push((name, c));
        }
        Ok(Self { xml, map, used: RefCell::new(Vec::new()) })
    }

    pub fn get(&self, name: &str) -> Option<Node<'a, 'i>> {
        let n = self.map.iter().find(|(n, _)| n == name).map(|(_, n)| *n);
        if n.is_some() {
            self.used.borrow_mut().push(name.to_string());
        }
        n
    }

    pub fn has(&self, name: &str) -> bool {
        self.map.iter().any(|(n, _)| n == name)
    }

    fn typed(&self, name: &str, tags: &[&str]) -> Result<Option<Node<'a, 'i>>, SceneError> {
        match self.get(name) {
            Some(n) if !tags.contains(&n.tag_name().name()) => {
                Err(self.xml.err(n, format!("`{name}` is a <{}>", n.tag_name().name()), format!("a <{}>", tags.join("> or <"))))
            }
            n => Ok(n),
        }
    }

    pub fn float(&self, name: &str, default: f64) -> Result<f64, SceneError> {
        match self.typed(name, &["float", "integer"])? {
            None => Ok(default),
            Some(n) => self.xml.number_attr(n, "value", None),
        }
    }

    pub fn integer(&self, name: &str, default: i64) -> Result<i64, SceneError> {
        match self.typed(name, &["integer"])? {
            None => Ok(default),
            Some(n) => {
                let s = self.xml.required(n, "value")?;
                s.trim().parse().map_err(|_| self.xml.err(n, format!("`{s}` is not an integer"), "an integer"))
            }
        }
    }

    pub fn boolean(&self, name: &str, default: bool) -> Result<bool, SceneError> {
        match self.typed(name, &["boolean"])? {
            None => Ok(default),
            Some(n) => match self.xml.required(n, "value")?.trim() {
                "true" => Ok(true),
                "false" => Ok(false),
                s => Err(self.xml.err(n, format!("`{s}` is not a boolean"), "true or false")),
            },
        }
    }

    pub fn string(&self, name: &str) -> Result<Option<(String, Node<'a, 'i>)>, SceneError> {
        match self.typed(name, &["string"])? {
            None => Ok(None),
            Some(n) => Ok(Some((self.xml.required(n, "value")?, n))),
        }
    }

    pub fn point(&self, name: &str, default: DVec3) -> Result<DVec3, SceneError> {
        match self.typed(name, &["point", "vector"])? {
            None => Ok(default),
            Some(n) => self.xml.vec3_of(n, "value"),
        }
    }

    /// A colour: `<rgb>`, a uniform `<spectrum>` or a `<float>`.
    pub fn colour(&self, name: &str, default: [f64; 3]) -> Result<[f64; 3], SceneError> {
        let Some(n) = self.typed(name, &["rgb", "spectrum", "float"])? else { return Ok(default) };
        let text = self.xml.required(n, "value")?;
        if n.tag_name().name() == "spectrum" && text.contains(':') {
            return Err(self.xml.err(n, "a sampled spectrum (wavelength:value pairs) does not map onto liar-gpu's RGB", "a uniform <spectrum value=\"v\"/> or an <rgb>"));
        }
        match self.xml.numbers(n, &text)?.as_slice() {
            [x] => Ok([*x; 3]),
            [r, g, b] if n.tag_name().name() == "rgb" => Ok([*r, *g, *b]),
            v => Err(self.xml.err(n, format!("`{name}` has {} numbers", v.len()), "one number, or three in an <rgb>")),
        }
    }

    /// `<transform name>`: its matrix and the steps it was written as.
    pub fn transform(&self, name: &str) -> Result<Option<Transform>, SceneError> {
        match self.typed(name, &["transform"])? {
            None => Ok(None),
            Some(n) => Ok(Some(transform(self.xml, n)?)),
        }
    }

    /// Refuses the properties no getter asked for.
    pub fn finish(&self, plugin: &str) -> Result<(), SceneError> {
        let used = self.used.borrow();
        match self.map.iter().find(|(n, _)| !used.contains(n)) {
            Some((name, n)) => Err(self.xml.err(*n, format!("`{name}` of {plugin} is not imported"), "the properties docs/mitsuba-import.md lists for it")),
            None => Ok(()),
        }
    }
}

/// One step of a `<transform>`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum Step {
    Scale(DVec3),
    Rotate(DVec3, f64),
    Translate(DVec3),
    Matrix(DMat4),
    LookAt { origin: DVec3, target: DVec3, up: DVec3 },
}

#[derive(Debug, Clone, PartialEq)]
pub struct Transform {
    pub matrix: DMat4,
    pub steps: Vec<Step>,
}

/// Mitsuba's look-at frame: columns left, up, forward, origin.
pub fn look_at(origin: DVec3, target: DVec3, up: DVec3) -> Option<DMat4> {
    let dir = (target - origin).try_normalize()?;
    let left = up.cross(dir).try_normalize()?;
    let new_up = dir.cross(left);
    Some(DMat4::from_cols(left.extend(0.0), new_up.extend(0.0), dir.extend(0.0), origin.extend(1.0)))
}

fn transform(xml: &Xml, node: Node) -> Result<Transform, SceneError> {
    let mut matrix = DMat4::IDENTITY;
    let mut steps = Vec::new();
    for op in elements(node) {
        let step = match op.tag_name().name() {
            "translate" => Step::Translate(xml.vec3_of(op, "value")?),
            "scale" => {
                let s = if op.attribute("value").is_some() {
                    xml.vec3_of(op, "value")?
                } else {
                    DVec3::new(xml.number_attr(op, "x", Some(1.0))?, xml.number_attr(op, "y", Some(1.0))?, xml.number_attr(op, "z", Some(1.0))?)
                };
                if s.x * s.y * s.z == 0.0 {
                    return Err(xml.err(op, "a scale by zero", "non-zero scale factors"));
                }
                Step::Scale(s)
            }
            "rotate" => {
                let axis = xml.vec3_of(op, "value")?;
                let angle = xml.number_attr(op, "angle", None)?;
                if axis.length() == 0.0 {
                    return Err(xml.err(op, "the rotation axis has zero length", "x=\"1\", y=\"1\" or z=\"1\" (or value=\"x, y, z\")"));
                }
                Step::Rotate(axis.normalize(), angle)
            }
            "matrix" => {
                let v = xml.numbers(op, &xml.required(op, "value")?)?;
                let m = match v.len() {
                    16 => DMat4::from_cols_slice(&v).transpose(),
                    9 => DMat4::from_mat3(glam::DMat3::from_cols_slice(&v).transpose()),
                    n => return Err(xml.err(op, format!("a matrix of {n} numbers"), "16 (or 9) numbers, row by row")),
                };
                Step::Matrix(m)
            }
            "lookat" => {
                let p = |name: &str| -> Result<DVec3, SceneError> { xml.vec3_of(op, name) };
                let (origin, target) = (p("origin")?, p("target")?);
                let up = if op.attribute("up").is_some() { p("up")? } else { DVec3::Y };
                Step::LookAt { origin, target, up }
            }
            other => return Err(xml.err(op, format!("<{other}> in a <transform> is not imported"), "<translate>, <rotate>, <scale>, <matrix> or <lookat>")),
        };
        let m = match step {
            Step::Translate(t) => DMat4::from_translation(t),
            Step::Scale(s) => DMat4::from_scale(s),
            Step::Rotate(axis, angle) => DMat4::from_axis_angle(axis, angle.to_radians()),
            Step::Matrix(m) => m,
            Step::LookAt { origin, target, up } => look_at(origin, target, up).ok_or_else(|| xml.err(op, "a degenerate look-at (target = origin, or up along the view)", "distinct origin and target, up not along the view"))?,
        };
        matrix = m * matrix;
        steps.push(step);
    }
    let det = matrix.determinant();
    if !det.is_finite() || det.abs() < 1e-30 {
        return Err(xml.err(node, "the transform is singular", "an invertible transform"));
    }
    Ok(Transform { matrix, steps })
}
