//! Shape transforms: `transform = { scale, rotate, translate, matrix }`.
//!
//! A point p goes to `matrix · translate · rotate · scale · p`: scale first,
//! then rotate about an axis through the origin, then translate, then the
//! optional full matrix. Rotation follows the right-hand rule (for +Y:
//! R_y(a) = [[cos a, 0, sin a], [0, 1, 0], [-sin a, 0, cos a]]).

use glam::{DMat4, DVec3, DVec4, Mat4};

use super::reader::{err, number, Result, Table, Value};
use toml::de::DeValue;

const LIMIT: f64 = 1e18;

pub fn parse_transform(v: &Value) -> Result<Mat4> {
    let t = Table::from_value("transform", v, super::parse::keys::TRANSFORM)?;
    let scale = match t.get("scale") {
        None => DVec3::ONE,
        Some(s) if matches!(s.get_ref(), DeValue::Array(_)) => DVec3::from(t.vec3("scale", None, -LIMIT, LIMIT)?),
        Some(s) => DVec3::splat(number(s, "scale", -LIMIT, LIMIT)?),
    };
    if scale.x * scale.y * scale.z == 0.0 {
        return err(t.get("scale").unwrap().span(), "`scale` has a zero component", "non-zero scale factors");
    }
    let rotate = match t.get("rotate") {
        None => DMat4::IDENTITY,
        Some(r) => {
            let r = Table::from_value("transform.rotate", r, super::parse::keys::ROTATE)?;
            let axis = DVec3::from(r.vec3("axis", None, -LIMIT, LIMIT)?);
            if axis.length() == 0.0 {
                return err(r.get("axis").unwrap().span(), "rotation axis has zero length", "a non-zero axis");
            }
            let angle = r.number("angle", None, -1e6, 1e6)?;
            DMat4::from_axis_angle(axis.normalize(), angle.to_radians())
        }
    };
    let translate = DVec3::from(t.vec3("translate", Some([0.0; 3]), -LIMIT, LIMIT)?);
    let matrix = match t.get("matrix") {
        None => DMat4::IDENTITY,
        Some(m) => parse_matrix(m)?,
    };
    let m = matrix * DMat4::from_translation(translate) * rotate * DMat4::from_scale(scale);
    let det = m.determinant();
    if !det.is_finite() || det.abs() < 1e-30 {
        return err(v.span(), "transform is singular", "an invertible transform");
    }
    Ok(m.as_mat4())
}

/// `matrix = [[m00, m01, m02, m03], [..], [..], [..]]`, rows, acting on column vectors.
fn parse_matrix(v: &Value) -> Result<DMat4> {
    let rows = super::reader::array(v, "matrix", "4 rows of 4 numbers")?;
    if rows.len() != 4 {
        return err(v.span(), format!("`matrix` has {} rows", rows.len()), "4 rows of 4 numbers");
    }
    let mut r = [DVec4::ZERO; 4];
    for (i, row) in rows.iter().enumerate() {
        let a = super::reader::array(row, "matrix", "a row of 4 numbers")?;
        if a.len() != 4 {
            return err(row.span(), format!("`matrix` row {i} has {} elements", a.len()), "4 numbers");
        }
        for j in 0..4 {
            r[i][j] = number(&a[j], "matrix", -LIMIT, LIMIT)?;
        }
    }
    Ok(DMat4::from_cols_array_2d(&[r[0].to_array(), r[1].to_array(), r[2].to_array(), r[3].to_array()]).transpose())
}
