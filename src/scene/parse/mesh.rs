//! `type = "mesh"`: a mesh file or inline triangles, optional Loop
//! subdivision, and shading normals.

use std::collections::HashSet;
use std::path::Path;

use glam::{Mat4, Vec3};
use toml::de::DeValue;

use super::super::mesh_file::{load_mesh, MeshData};
use super::super::reader::{array, err, integer, vec3, Result, SpanError, Table, Value};
use super::super::Geometry;
use super::shapes::triangles;
use crate::geometry::mesh::smooth_corner_normals;
use super::{v3, COORD};

pub(super) fn mesh(t: &Table, dir: &Path, xf: &Mat4) -> Result<Geometry> {
    let data = if let Some(f) = t.get("file") {
        if t.has("vertices") || t.has("indices") {
            return err(f.span(), "a mesh takes either `file` or `vertices`/`indices`, not both", "one of them");
        }
        let name = super::super::reader::string(f, "file")?;
        let full = dir.join(name.get_ref());
        load_mesh(&full).map_err(|e| SpanError { span: f.span(), message: e, expected: Some("a readable .ply or .obj file".into()) })?
    } else {
        inline_mesh(t)?
    };
    let (data, sharp) = match t.get("subdivision") {
        None => (data, HashSet::new()),
        Some(sv) => subdivide_mesh(t, sv, dir, data)?,
    };
    // Shading normals: the file's, unless `smooth = false`; with `smooth =
    // true` and none in the file, angle-weighted ones, split along edges
    // that are still creases after subdivision and where faces meet at more
    // than `max_angle`.
    let smooth = if t.has("smooth") { Some(t.boolean("smooth", false)?) } else { None };
    if let (Some(v), false) = (t.get("max_angle"), smooth == Some(true)) {
        return err(v.span(), "`max_angle` applies to computed smooth normals", "smooth = true, or no `max_angle`");
    }
    let max_angle = (t.number("max_angle", Some(180.0), 0.0, 180.0)? as f32).to_radians();
    let normals: Option<Vec<[Vec3; 3]>> = match (smooth, data.normals) {
        (Some(false), _) => None,
        (_, Some(n)) => Some(data.indices.iter().map(|tri| tri.map(|i| n[i as usize])).collect()),
        (Some(true), None) => Some(smooth_corner_normals(&data.positions, &data.indices, max_angle, &sharp)),
        (None, None) => None,
    };
    let uvs = data.uvs.map(|uv| data.indices.iter().map(|tri| tri.map(|i| uv[i as usize])).collect());
    let Geometry::Triangles { positions, indices, .. } = triangles(data.positions, data.indices, xf) else { unreachable!() };
    // Normals transform by the inverse transpose.
    let nm = glam::Mat3::from_mat4(*xf).inverse().transpose();
    let normals = normals.map(|ns| ns.into_iter().map(|c| c.map(|n| (nm * n).normalize_or(Vec3::Z))).collect());
    Ok(Geometry::Triangles { positions, indices, normals, uvs })
}


/// `subdivision = { levels, creases = [[v0, v1, level], …], auto_crease =
/// { level, max_angle }, boundary }`: Loop subdivision on the host, creases
/// also from an OBJ file's `t crease` / `t corner` / `t interpolateboundary`
/// tags. A file's vertex normals are carried through with the same masks
/// (the stencils depend only on topology and sharpness), then normalised.
/// Also returns the edges still sharp after the last step (their crease
/// level exceeded `levels`), where computed smooth normals split.
fn subdivide_mesh(t: &Table, sv: &Value, dir: &Path, data: MeshData) -> Result<(MeshData, HashSet<(u32, u32)>)> {
    use crate::geometry::subdivision::{check_size, read_obj_with_tags, subdivide, Boundary, SubdivMesh, MAX_LEVELS};
    let st = Table::from_value("subdivision", sv, &["levels", "creases", "auto_crease", "boundary"])?;
    let levels = st.integer("levels", None, 0, MAX_LEVELS as i64)? as u32;
    // Refused before subdividing when the result is too large.
    if let Err((message, expected)) = check_size(data.indices.len(), levels) {
        return err(st.get("levels").unwrap().span(), message, expected);
    }
    let file_normals = data.normals;
    let file_uvs = data.uvs;
    let mut m = SubdivMesh { positions: data.positions, triangles: data.indices, creases: Default::default(), corners: Default::default(), boundary: Boundary::EdgeOnly };
    // An OBJ's own tags (its vertex order, not tobj's).
    if let Some(f) = t.get("file") {
        let name = super::super::reader::string(f, "file")?;
        if name.get_ref().to_ascii_lowercase().ends_with(".obj") {
            let text = super::super::mesh_file::read_input(&dir.join(name.get_ref()), "mesh file")
                .and_then(|b| String::from_utf8(b).map_err(|_| format!("`{}` is not UTF-8 text", name.get_ref())))
                .map_err(|e| SpanError { span: f.span(), message: e, expected: None })?;
            m = read_obj_with_tags(&text).map_err(|e| SpanError { span: f.span(), message: format!("{}: {e}", name.get_ref()), expected: Some("a triangle mesh for Loop subdivision".into()) })?;
        }
    }
    if st.has("boundary") {
        m.boundary = match st.choice("boundary", None, &["edge_only", "edge_and_corner"])?.get_ref().as_str() {
            "edge_only" => Boundary::EdgeOnly,
            _ => Boundary::EdgeAndCorner,
        };
    }
    let n = m.positions.len() as i64;
    if let Some(c) = st.get("creases") {
        for item in array(c, "creases", "[[v0, v1, level], ...]")? {
            let e = array(item, "creases", "[v0, v1, level]")?;
            if e.len() != 3 {
                return err(item.span(), format!("a crease has {} numbers", e.len()), "[v0, v1, level]: two vertex indices and a crease level");
            }
            let (a, b) = (integer(&e[0], "creases", 0, n - 1)? as u32, integer(&e[1], "creases", 0, n - 1)? as u32);
            let level = super::super::reader::number(&e[2], "creases", 0.0, 1e3)? as f32;
            let key = (a.min(b), a.max(b));
            if !m.triangles.iter().any(|t| (0..3).any(|k| (t[k].min(t[(k + 1) % 3]), t[k].max(t[(k + 1) % 3])) == key)) {
                return err(item.span(), format!("vertices {a} and {b} share no edge"), "two vertices of one triangle edge");
            }
            m.creases.insert(key, level);
        }
    }
    if let Some(ac) = st.get("auto_crease") {
        let at = Table::from_value("subdivision.auto_crease", ac, &["level", "max_angle"])?;
        let level = at.number("level", None, 0.0, 1e3)? as f32;
        let max_angle = (at.number("max_angle", None, 0.0, 180.0)? as f32).to_radians();
        for k in crate::geometry::subdivision::dihedral_edges(&m, max_angle) {
            m.creases.entry(k).or_insert(level);
        }
    }
    let s = subdivide(&m, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: Some("a manifold triangle mesh".into()) })?;
    // Vertex normals through the same stencils (the OBJ reread above keeps
    // the file's vertex order only when tobj did not split vertices).
    let normals = match file_normals.filter(|n| n.len() == m.positions.len()) {
        Some(n) => {
            let carried = subdivide(&SubdivMesh { positions: n, ..m.clone() }, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: None })?;
            Some(carried.positions.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect())
        }
        None => None,
    };
    let sharp = s.creases.keys().copied().collect();
    // Texture coordinates too (as points of the plane z = 0).
    let uvs = match file_uvs.filter(|u| u.len() == m.positions.len()) {
        Some(u) => {
            let pts = u.iter().map(|t| Vec3::new(t[0], t[1], 0.0)).collect();
            let carried = subdivide(&SubdivMesh { positions: pts, ..m.clone() }, levels).map_err(|e| SpanError { span: sv.span(), message: format!("cannot subdivide: {e}"), expected: None })?;
            Some(carried.positions.into_iter().map(|p| [p.x, p.y]).collect())
        }
        None => None,
    };
    Ok((MeshData { positions: s.positions, indices: s.triangles, normals, uvs }, sharp))
}

fn inline_mesh(t: &Table) -> Result<MeshData> {
    let vs = t.array("vertices", "[[x, y, z], ...]")?;
    if vs.is_empty() {
        return err(t.get("vertices").unwrap().span(), "the mesh has no vertices", "at least three points [[x, y, z], ...]");
    }
    let positions = vs.iter().map(|p| vec3(p, "vertices", -COORD, COORD).map(v3)).collect::<Result<Vec<_>>>()?;
    let idx = t.array("indices", "[[i, j, k], ...] or a flat list of indices")?;
    let max = positions.len() as i64 - 1;
    let mut flat = Vec::new();
    for item in idx {
        match item.get_ref() {
            DeValue::Array(tri) => {
                if tri.len() != 3 {
                    return err(item.span(), format!("a triangle needs 3 indices, found {}", tri.len()), "[i, j, k]");
                }
                for x in tri.iter() {
                    flat.push(integer(x, "indices", 0, max)? as u32);
                }
            }
            _ => flat.push(integer(item, "indices", 0, max)? as u32),
        }
    }
    if flat.is_empty() {
        return err(t.get("indices").unwrap().span(), "the mesh has no triangles", "at least one triangle [i, j, k]");
    }
    if flat.len() % 3 != 0 {
        return err(t.get("indices").unwrap().span(), format!("{} indices is not a whole number of triangles", flat.len()), "a multiple of 3");
    }
    // Indices were range-checked and vertices finite-checked above.
    let uvs = match t.get("uvs") {
        None => None,
        Some(u) => {
            let a = array(u, "uvs", "[[u, v], ...], one per vertex")?;
            if a.len() != positions.len() {
                return err(u.span(), format!("{} texture coordinates for {} vertices", a.len(), positions.len()), "one [u, v] per vertex");
            }
            let mut out = Vec::with_capacity(a.len());
            for item in a {
                let p = array(item, "uvs", "[u, v]")?;
                if p.len() != 2 {
                    return err(item.span(), format!("texture coordinates have {} numbers", p.len()), "[u, v]");
                }
                out.push([super::super::reader::number(&p[0], "uvs", -COORD, COORD)? as f32, super::super::reader::number(&p[1], "uvs", -COORD, COORD)? as f32]);
            }
            Some(out)
        }
    };
    let m = MeshData { positions, indices: flat.chunks_exact(3).map(|c| [c[0], c[1], c[2]]).collect(), normals: None, uvs };
    Ok(m)
}
