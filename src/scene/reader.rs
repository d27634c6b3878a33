//! Typed, span-aware access to a parsed TOML document.
//!
//! The scene parser walks toml's spanned tree (`DeTable`) instead of going
//! through serde so that every error can point at the exact key or value, say
//! what was expected, and so that unknown keys are always errors.

use std::ops::Range;

use toml::de::{DeTable, DeValue};
use toml::Spanned;

pub type Span = Range<usize>;

/// An error at a byte span of the scene source; the parser adds the path.
#[derive(Debug, Clone)]
pub struct SpanError {
    pub span: Span,
    pub message: String,
    pub expected: Option<String>,
}

pub type Result<T> = std::result::Result<T, SpanError>;

pub fn err<T>(span: Span, message: impl Into<String>, expected: impl Into<String>) -> Result<T> {
    Err(SpanError { span, message: message.into(), expected: Some(expected.into()) })
}

pub type Value<'i> = Spanned<DeValue<'i>>;

/// One TOML table with the keys it accepts.
pub struct Table<'t, 'i> {
    /// How the table is named in messages, e.g. `[camera]` or `shapes[3]`.
    pub name: String,
    pub span: Span,
    map: &'t DeTable<'i>,
}

impl<'t, 'i> Table<'t, 'i> {
    /// Wraps `map` and rejects any key not in `allowed`.
    pub fn new(name: impl Into<String>, span: Span, map: &'t DeTable<'i>, allowed: &[&str]) -> Result<Self> {
        let name = name.into();
        let mut unknown: Vec<_> = map.keys().filter(|k| !allowed.contains(&k.get_ref().as_ref())).collect();
        unknown.sort_by_key(|k| k.span().start);
        if let Some(k) = unknown.first() {
            return err(
                k.span(),
                format!("unknown key `{}` in {name}", k.get_ref()),
                format!("one of: {}", allowed.join(", ")),
            );
        }
        Ok(Self { name, span, map })
    }

    /// Wraps a value that must be a table.
    pub fn from_value(name: impl Into<String>, value: &'t Value<'i>, allowed: &[&str]) -> Result<Self> {
        let name = name.into();
        match value.get_ref() {
            DeValue::Table(t) => Self::new(name, value.span(), t, allowed),
            other => err(value.span(), format!("{name} must be a table, found {}", other.type_str()), "a table"),
        }
    }

    pub fn get(&self, key: &str) -> Option<&'t Value<'i>> {
        self.map.iter().find(|(k, _)| k.get_ref().as_ref() == key).map(|(_, v)| v)
    }

    pub fn has(&self, key: &str) -> bool {
        self.get(key).is_some()
    }

    fn required(&self, key: &str, what: &str) -> Result<&'t Value<'i>> {
        self.get(key).ok_or_else(|| SpanError {
            span: self.span.clone(),
            message: format!("missing key `{key}` in {}", self.name),
            expected: Some(format!("`{key} = <{what}>`")),
        })
    }

    /// A finite number in `[min, max]`; `default` when absent (`None`: required).
    pub fn number(&self, key: &str, default: Option<f64>, min: f64, max: f64) -> Result<f64> {
        match (self.get(key), default) {
            (None, Some(d)) => Ok(d),
            (None, None) => number(self.required(key, "number")?, key, min, max),
            (Some(v), _) => number(v, key, min, max),
        }
    }

    pub fn integer(&self, key: &str, default: Option<i64>, min: i64, max: i64) -> Result<i64> {
        match (self.get(key), default) {
            (None, Some(d)) => Ok(d),
            (None, None) => integer(self.required(key, "integer")?, key, min, max),
            (Some(v), _) => integer(v, key, min, max),
        }
    }

    pub fn boolean(&self, key: &str, default: bool) -> Result<bool> {
        match self.get(key) {
            None => Ok(default),
            Some(v) => match v.get_ref() {
                DeValue::Boolean(b) => Ok(*b),
                other => err(v.span(), format!("`{key}` must be a boolean, found {}", other.type_str()), "`true` or `false`"),
            },
        }
    }

    /// A string; `default` when absent (`None`: required).
    pub fn string(&self, key: &str, default: Option<&str>) -> Result<Spanned<String>> {
        let v = match (self.get(key), default) {
            (None, Some(d)) => return Ok(Spanned::new(self.span.clone(), d.to_string())),
            (None, None) => self.required(key, "string")?,
            (Some(v), _) => v,
        };
        string(v, key)
    }

    /// One of `choices`; `default` when absent.
    pub fn choice(&self, key: &str, default: Option<&str>, choices: &[&str]) -> Result<Spanned<String>> {
        let s = self.string(key, default)?;
        if !choices.contains(&s.get_ref().as_str()) {
            return err(
                s.span(),
                format!("unknown {key} `{}`", s.get_ref()),
                format!("one of: {}", choices.join(", ")),
            );
        }
        Ok(s)
    }

    /// A 3-vector of finite numbers, each in `[min, max]`.
    pub fn vec3(&self, key: &str, default: Option<[f64; 3]>, min: f64, max: f64) -> Result<[f64; 3]> {
        match (self.get(key), default) {
            (None, Some(d)) => Ok(d),
            (None, None) => vec3(self.required(key, "[x, y, z]")?, key, min, max),
            (Some(v), _) => vec3(v, key, min, max),
        }
    }

    /// An array value (required).
    pub fn array(&self, key: &str, what: &str) -> Result<&'t [Value<'i>]> {
        let v = self.required(key, what)?;
        array(v, key, what)
    }
}

pub fn number(v: &Value, key: &str, min: f64, max: f64) -> Result<f64> {
    let x = match v.get_ref() {
        DeValue::Integer(i) => i64::from_str_radix(i.as_str(), i.radix()).map(|i| i as f64).ok(),
        DeValue::Float(f) => parse_float(f.as_str()),
        other => return err(v.span(), format!("`{key}` must be a number, found {}", other.type_str()), "a number"),
    };
    match x {
        Some(x) if !x.is_finite() => err(v.span(), format!("`{key}` must be finite"), "a finite number"),
        Some(x) if x < min || x > max => err(
            v.span(),
            format!("`{key}` = {x} is out of range"),
            format!("a number in [{}, {}]", bound(min), bound(max)),
        ),
        Some(x) => Ok(x),
        None => err(v.span(), format!("`{key}` is not a valid number"), "a number"),
    }
}

/// A range bound as docs/scene-format.md writes it: 1e-30 and 1e18, not
/// thirty zeros.
fn bound(x: f64) -> String {
    if x != 0.0 && (x.abs() < 1e-4 || x.abs() >= 1e7) {
        format!("{x:e}")
    } else {
        format!("{x}")
    }
}

fn parse_float(s: &str) -> Option<f64> {
    let s: String = s.chars().filter(|&c| c != '_').collect();
    match s.as_str() {
        "inf" | "+inf" => Some(f64::INFINITY),
        "-inf" => Some(f64::NEG_INFINITY),
        "nan" | "+nan" | "-nan" => Some(f64::NAN),
        _ => s.parse().ok(),
    }
}

pub fn integer(v: &Value, key: &str, min: i64, max: i64) -> Result<i64> {
    match v.get_ref() {
        DeValue::Integer(i) => match i64::from_str_radix(&i.as_str().replace('_', ""), i.radix()) {
            Ok(x) if x >= min && x <= max => Ok(x),
            Ok(x) => err(v.span(), format!("`{key}` = {x} is out of range"), format!("an integer in [{min}, {max}]")),
            Err(_) => err(v.span(), format!("`{key}` is too large"), format!("an integer in [{min}, {max}]")),
        },
        other => err(
            v.span(),
            format!("`{key}` must be an integer, found {}", other.type_str()),
            format!("an integer in [{min}, {max}]"),
        ),
    }
}

pub fn string(v: &Value, key: &str) -> Result<Spanned<String>> {
    match v.get_ref() {
        DeValue::String(s) => Ok(Spanned::new(v.span(), s.to_string())),
        other => err(v.span(), format!("`{key}` must be a string, found {}", other.type_str()), "a quoted string"),
    }
}

pub fn array<'t, 'i>(v: &'t Value<'i>, key: &str, what: &str) -> Result<&'t [Value<'i>]> {
    match v.get_ref() {
        DeValue::Array(a) => Ok(a),
        other => err(v.span(), format!("`{key}` must be an array, found {}", other.type_str()), what.to_string()),
    }
}

pub fn vec3(v: &Value, key: &str, min: f64, max: f64) -> Result<[f64; 3]> {
    let a = array(v, key, "[x, y, z]")?;
    if a.len() != 3 {
        return err(v.span(), format!("`{key}` has {} elements", a.len()), "3 numbers: [x, y, z]");
    }
    Ok([number(&a[0], key, min, max)?, number(&a[1], key, min, max)?, number(&a[2], key, min, max)?])
}
