//! Mesh files referenced by `[[shapes]] type = "mesh", file = "..."`:
//! PLY (ascii, binary little/big endian; `vertex` x/y/z and `face`
//! vertex_indices, polygons fanned into triangles) and Wavefront OBJ (via tobj).

use std::path::Path;

use glam::Vec3;

#[derive(Debug)]
pub struct MeshData {
    pub positions: Vec<Vec3>,
    pub indices: Vec<[u32; 3]>,
    /// Per-vertex normals (PLY `nx ny nz`, OBJ `vn`), when the file has them.
    pub normals: Option<Vec<Vec3>>,
    /// Per-vertex texture coordinates (PLY `u v`, `s t`, `texture_u
    /// texture_v` or `texture_s texture_t`; OBJ `vt`), when the file has them.
    pub uvs: Option<Vec<[f32; 2]>>,
}

/// The largest input file liar-gpu reads (a mesh, a map, a part), bytes.
pub const MAX_INPUT_BYTES: u64 = 16 << 30;

/// Reads a regular file of at most [`MAX_INPUT_BYTES`]: not a device, a
/// pipe or a directory (`/dev/zero` would never end), so that a scene
/// naming one gets an error instead of a hang.
pub fn read_input(path: &Path, what: &str) -> Result<Vec<u8>, String> {
    let meta = std::fs::metadata(path).map_err(|e| format!("cannot read {what} `{}`: {e}", path.display()))?;
    if !meta.is_file() {
        return Err(format!("cannot read {what} `{}`: not a regular file", path.display()));
    }
    if meta.len() > MAX_INPUT_BYTES {
        return Err(format!("{what} `{}` is {} bytes, more than the {} bytes liar-gpu reads", path.display(), meta.len(), MAX_INPUT_BYTES));
    }
    // Never more than the size the file reports (+1 to notice growth):
    // files in /proc report 0 and could otherwise be read without end.
    use std::io::Read;
    let mut bytes = Vec::new();
    std::fs::File::open(path)
        .and_then(|f| f.take(meta.len() + 1).read_to_end(&mut bytes))
        .map_err(|e| format!("cannot read {what} `{}`: {e}", path.display()))?;
    Ok(bytes)
}

/// Loads a mesh; the error is one line naming the file (and line for PLY).
pub fn load_mesh(path: &Path) -> Result<MeshData, String> {
    let ext = path.extension().and_then(|e| e.to_str()).unwrap_or("").to_ascii_lowercase();
    if ext != "ply" && ext != "obj" {
        return Err(format!("unsupported mesh format `{}` (expected .ply or .obj)", path.display()));
    }
    let bytes = read_input(path, "mesh file")?;
    let mesh = if ext == "ply" { parse_ply(&bytes) } else { parse_obj(&bytes) }.map_err(|e| format!("{}: {e}", path.display()))?;
    validate(&mesh).map_err(|e| format!("{}: {e}", path.display()))?;
    Ok(mesh)
}

/// [`load_mesh`] of bytes (the fuzz targets' entry): parse and validate.
pub fn mesh_from_bytes(bytes: &[u8], ply: bool) -> Result<MeshData, String> {
    let mesh = if ply { parse_ply(bytes) } else { parse_obj(bytes) }?;
    validate(&mesh)?;
    Ok(mesh)
}

fn validate(mesh: &MeshData) -> Result<(), String> {
    let n = mesh.positions.len() as u32;
    if let Some(p) = mesh.positions.iter().position(|p| !p.is_finite()) {
        return Err(format!("vertex {p} is not finite"));
    }
    if let Some((i, t)) = mesh.indices.iter().enumerate().find(|(_, t)| t.iter().any(|&v| v >= n)) {
        return Err(format!("triangle {i} refers to vertex {:?}, but there are only {n} vertices", t));
    }
    if let Some(ns) = &mesh.normals {
        if ns.len() != mesh.positions.len() {
            return Err(format!("{} normals for {} vertices", ns.len(), mesh.positions.len()));
        }
        if let Some(p) = ns.iter().position(|v| !v.is_finite() || v.length_squared() == 0.0) {
            return Err(format!("the normal of vertex {p} is zero or not finite"));
        }
    }
    if let Some(uv) = &mesh.uvs {
        if uv.len() != mesh.positions.len() {
            return Err(format!("{} texture coordinates for {} vertices", uv.len(), mesh.positions.len()));
        }
        if let Some(p) = uv.iter().position(|t| !t[0].is_finite() || !t[1].is_finite()) {
            return Err(format!("the texture coordinates of vertex {p} are not finite"));
        }
    }
    Ok(())
}

/// An OBJ's triangles (its `mtllib` is not read: materials come from the scene).
pub fn parse_obj(bytes: &[u8]) -> Result<MeshData, String> {
    // One index per vertex (tobj splits vertices whose normals differ).
    let opts = tobj::LoadOptions { triangulate: true, single_index: true, ..Default::default() };
    let mut reader = std::io::BufReader::new(bytes);
    let (models, _) = tobj::load_obj_buf(&mut reader, &opts, |_| Err(tobj::LoadError::OpenFileFailed)).map_err(|e| format!("cannot read the OBJ: {e}"))?;
    let mut mesh = MeshData { positions: Vec::new(), indices: Vec::new(), normals: None, uvs: None };
    let all_normals = !models.is_empty() && models.iter().all(|m| m.mesh.normals.len() == m.mesh.positions.len());
    let all_uvs = !models.is_empty() && models.iter().all(|m| 3 * m.mesh.texcoords.len() == 2 * m.mesh.positions.len() && !m.mesh.texcoords.is_empty());
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    for m in models {
        let base = mesh.positions.len() as u32;
        mesh.positions.extend(m.mesh.positions.chunks_exact(3).map(|p| Vec3::new(p[0], p[1], p[2])));
        mesh.indices.extend(m.mesh.indices.chunks_exact(3).map(|t| [base + t[0], base + t[1], base + t[2]]));
        if all_normals {
            normals.extend(m.mesh.normals.chunks_exact(3).map(|n| Vec3::new(n[0], n[1], n[2])));
        }
        if all_uvs {
            uvs.extend(m.mesh.texcoords.chunks_exact(2).map(|t| [t[0], t[1]]));
        }
    }
    if all_normals {
        mesh.normals = Some(normals);
    }
    if all_uvs {
        mesh.uvs = Some(uvs);
    }
    Ok(mesh)
}

#[derive(Clone, Copy, PartialEq)]
enum Format {
    Ascii,
    BinaryLe,
    BinaryBe,
}

#[derive(Clone, Copy)]
enum Scalar {
    I8,
    U8,
    I16,
    U16,
    I32,
    U32,
    F32,
    F64,
}

impl Scalar {
    fn parse(s: &str) -> Option<Self> {
        Some(match s {
            "char" | "int8" => Self::I8,
            "uchar" | "uint8" => Self::U8,
            "short" | "int16" => Self::I16,
            "ushort" | "uint16" => Self::U16,
            "int" | "int32" => Self::I32,
            "uint" | "uint32" => Self::U32,
            "float" | "float32" => Self::F32,
            "double" | "float64" => Self::F64,
            _ => return None,
        })
    }
    fn size(self) -> usize {
        match self {
            Self::I8 | Self::U8 => 1,
            Self::I16 | Self::U16 => 2,
            Self::I32 | Self::U32 | Self::F32 => 4,
            Self::F64 => 8,
        }
    }
}

enum Property {
    Scalar(String, Scalar),
    List(String, Scalar, Scalar),
}

struct Element {
    name: String,
    count: usize,
    props: Vec<Property>,
}

/// Reads values of one PLY body in either encoding.
struct Body<'a> {
    format: Format,
    bytes: &'a [u8],
    pos: usize,
    line: usize,
}

impl Body<'_> {
    fn token(&mut self) -> Result<&str, String> {
        while self.pos < self.bytes.len() && self.bytes[self.pos].is_ascii_whitespace() {
            if self.bytes[self.pos] == b'\n' {
                self.line += 1;
            }
            self.pos += 1;
        }
        let start = self.pos;
        while self.pos < self.bytes.len() && !self.bytes[self.pos].is_ascii_whitespace() {
            self.pos += 1;
        }
        if start == self.pos {
            return Err(format!("line {}: unexpected end of file", self.line));
        }
        std::str::from_utf8(&self.bytes[start..self.pos]).map_err(|_| format!("line {}: not ASCII", self.line))
    }

    fn value(&mut self, s: Scalar) -> Result<f64, String> {
        if self.format == Format::Ascii {
            let line = self.line;
            let t = self.token()?;
            return t.parse::<f64>().map_err(|_| format!("line {line}: `{t}` is not a number"));
        }
        let n = s.size();
        let b = self.bytes.get(self.pos..self.pos + n).ok_or("unexpected end of binary data")?;
        self.pos += n;
        let mut a = [0u8; 8];
        a[..n].copy_from_slice(b);
        if self.format == Format::BinaryBe {
            a[..n].reverse();
        }
        Ok(match s {
            Scalar::I8 => a[0] as i8 as f64,
            Scalar::U8 => a[0] as f64,
            Scalar::I16 => i16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::U16 => u16::from_le_bytes([a[0], a[1]]) as f64,
            Scalar::I32 => i32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::U32 => u32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F32 => f32::from_le_bytes([a[0], a[1], a[2], a[3]]) as f64,
            Scalar::F64 => f64::from_le_bytes(a),
        })
    }
}

pub fn parse_ply(bytes: &[u8]) -> Result<MeshData, String> {
    let header_end = find(bytes, b"end_header").ok_or("not a PLY file (no `end_header`)")?;
    let header = std::str::from_utf8(&bytes[..header_end]).map_err(|_| "PLY header is not ASCII")?;
    let mut lines = header.lines().enumerate();
    if lines.next().map(|(_, l)| l.trim()) != Some("ply") {
        return Err("line 1: not a PLY file (first line is not `ply`)".into());
    }
    let mut format = None;
    let mut elements: Vec<Element> = Vec::new();
    for (i, line) in lines {
        let w: Vec<&str> = line.split_whitespace().collect();
        let bad = || format!("line {}: cannot read `{}`", i + 1, line.trim());
        match w.first().copied() {
            Some("format") => {
                format = Some(match w.get(1).copied() {
                    Some("ascii") => Format::Ascii,
                    Some("binary_little_endian") => Format::BinaryLe,
                    Some("binary_big_endian") => Format::BinaryBe,
                    _ => return Err(bad()),
                })
            }
            Some("element") => {
                let count = w.get(2).and_then(|c| c.parse().ok()).ok_or_else(bad)?;
                elements.push(Element { name: w.get(1).ok_or_else(bad)?.to_string(), count, props: Vec::new() });
            }
            Some("property") => {
                let el = elements.last_mut().ok_or_else(bad)?;
                let p = if w.get(1) == Some(&"list") {
                    let c = w.get(2).and_then(|s| Scalar::parse(s)).ok_or_else(bad)?;
                    let t = w.get(3).and_then(|s| Scalar::parse(s)).ok_or_else(bad)?;
                    Property::List(w.get(4).ok_or_else(bad)?.to_string(), c, t)
                } else {
                    let t = w.get(1).and_then(|s| Scalar::parse(s)).ok_or_else(bad)?;
                    Property::Scalar(w.get(2).ok_or_else(bad)?.to_string(), t)
                };
                el.props.push(p);
            }
            Some("comment") | Some("obj_info") | None => {}
            Some(_) => return Err(bad()),
        }
    }
    let format = format.ok_or("PLY header has no `format` line")?;
    let mut pos = header_end + b"end_header".len();
    while pos < bytes.len() && bytes[pos] != b'\n' {
        pos += 1;
    }
    let line = header.lines().count() + 2;
    let mut body = Body { format, bytes, pos: pos + 1, line };
    let mut mesh = MeshData { positions: Vec::new(), indices: Vec::new(), normals: None, uvs: None };
    let has = |n: &str| elements.iter().any(|e| e.name == "vertex" && e.props.iter().any(|p| matches!(p, Property::Scalar(name, _) if name == n)));
    let with_normals = has("nx") && has("ny") && has("nz");
    // The first texture-coordinate naming the file uses.
    let uv_names = [("u", "v"), ("s", "t"), ("texture_u", "texture_v"), ("texture_s", "texture_t")].into_iter().find(|(a, b)| has(a) && has(b));
    let mut normals = Vec::new();
    let mut uvs = Vec::new();
    for el in &elements {
        // Guard against absurd counts before allocating anything.
        if el.count > bytes.len() {
            return Err(format!("element `{}` claims {} entries, more than the file can hold", el.name, el.count));
        }
        for _ in 0..el.count {
            let mut xyz = [0.0f32; 3];
            let mut nxyz = [0.0f32; 3];
            let mut uv = [0.0f32; 2];
            for p in &el.props {
                match p {
                    Property::Scalar(name, t) => {
                        let v = body.value(*t)?;
                        match (el.name.as_str(), name.as_str()) {
                            ("vertex", "x") => xyz[0] = v as f32,
                            ("vertex", "y") => xyz[1] = v as f32,
                            ("vertex", "z") => xyz[2] = v as f32,
                            ("vertex", "nx") => nxyz[0] = v as f32,
                            ("vertex", "ny") => nxyz[1] = v as f32,
                            ("vertex", "nz") => nxyz[2] = v as f32,
                            ("vertex", n) if uv_names.is_some_and(|(a, _)| a == n) => uv[0] = v as f32,
                            ("vertex", n) if uv_names.is_some_and(|(_, b)| b == n) => uv[1] = v as f32,
                            _ => {}
                        }
                    }
                    Property::List(name, c, t) => {
                        let n = body.value(*c)?;
                        if !(0.0..=1024.0).contains(&n) {
                            return Err(format!("line {}: list of {n} entries", body.line));
                        }
                        let mut idx = Vec::with_capacity(n as usize);
                        for _ in 0..n as usize {
                            idx.push(body.value(*t)?);
                        }
                        let is_face = el.name == "face" && (name == "vertex_indices" || name == "vertex_index");
                        if is_face {
                            if idx.iter().any(|&v| v < 0.0 || v.fract() != 0.0 || v > u32::MAX as f64) {
                                return Err(format!("line {}: bad vertex index in face", body.line));
                            }
                            for k in 1..idx.len().saturating_sub(1) {
                                mesh.indices.push([idx[0] as u32, idx[k] as u32, idx[k + 1] as u32]);
                            }
                        }
                    }
                }
            }
            if el.name == "vertex" {
                mesh.positions.push(glam::Vec3::from(xyz));
                if with_normals {
                    normals.push(glam::Vec3::from(nxyz));
                }
                if uv_names.is_some() {
                    uvs.push(uv);
                }
            }
        }
    }
    if with_normals {
        mesh.normals = Some(normals);
    }
    if uv_names.is_some() {
        mesh.uvs = Some(uvs);
    }
    Ok(mesh)
}

fn find(hay: &[u8], needle: &[u8]) -> Option<usize> {
    hay.windows(needle.len()).position(|w| w == needle)
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn ascii_ply_quad_is_fanned() {
        let ply = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0\n1 0 0\n1 1 0\n0 1 0\n4 0 1 2 3\n";
        let m = parse_ply(ply).unwrap();
        assert_eq!(m.positions.len(), 4);
        assert_eq!(m.indices, vec![[0, 1, 2], [0, 2, 3]]);
    }

    #[test]
    fn binary_ply_matches_ascii() {
        let mut b = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar uint vertex_indices\nend_header\n".to_vec();
        for v in [0.0f32, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
            b.extend(v.to_le_bytes());
        }
        b.push(3);
        for i in [0u32, 1, 2] {
            b.extend(i.to_le_bytes());
        }
        let m = parse_ply(&b).unwrap();
        assert_eq!(m.positions[1], Vec3::X);
        assert_eq!(m.indices, vec![[0, 1, 2]]);
    }

    #[test]
    fn truncated_ply_is_an_error() {
        let ply = b"ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nend_header\n0 0 0\n";
        assert!(parse_ply(ply).unwrap_err().contains("unexpected end of file"));
    }
}
