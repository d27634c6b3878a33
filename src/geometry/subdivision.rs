//! Loop subdivision on the host (Loop 1987), with semi-sharp creases and
//! boundaries as OpenSubdiv's Hbr does them, matched against Hbr's own
//! outputs in tests/suite/subdivision.rs:
//! - edge (odd) points: smooth ⅜(a + b) + ⅛(c + d); on a sharp edge or a
//!   boundary ½(a + b); for sharpness s ∈ (0, 1) the blend of the two by s;
//! - vertex (even) points by the number of incident sharp edges (or a
//!   corner tag): 0 or 1 (a dart) smooth, (1 − nβ)v + βΣ, Loop's original
//!   β = (1/n)(5/8 − (3/8 + cos(2π/n)/4)²); 2 the crease rule ¾v + ⅛(a + b)
//!   along the two sharp edges (Hoppe et al. 1994); 3 or more a corner,
//!   fixed; where the rule changes between this level and the next because
//!   a sharpness drops below 1 (a semi-sharp crease), the two rules are
//!   blended by the mean sharpness of the edges that stop being sharp;
//! - each step lowers every edge and corner sharpness by 1, so an edge of
//!   integer crease level c is sharp during the first c steps and smooth
//!   after; boundaries are infinitely sharp, and with `EdgeAndCorner`
//!   boundary vertices on one face are corners.
//! Time and memory are linear in the output size. Host only (the GPU gets
//! the triangles), so there is no WGSL twin.

use std::collections::HashMap;

use glam::Vec3;

#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum Boundary {
    /// Boundary edges sharp, boundary vertices by the crease rule.
    EdgeOnly,
    /// As `EdgeOnly`, and boundary vertices with a single face are corners.
    EdgeAndCorner,
}

#[derive(Clone, Debug, PartialEq)]
pub struct SubdivMesh {
    pub positions: Vec<Vec3>,
    pub triangles: Vec<[u32; 3]>,
    /// Edge (vertices sorted) → sharpness; absent is smooth.
    pub creases: HashMap<(u32, u32), f32>,
    /// Vertex → corner sharpness.
    pub corners: HashMap<u32, f32>,
    pub boundary: Boundary,
}

fn key(a: u32, b: u32) -> (u32, u32) {
    if a < b {
        (a, b)
    } else {
        (b, a)
    }
}

/// Loop's original vertex weight.
pub fn loop_beta(n: usize) -> f32 {
    let n = n as f64;
    let c = 3.0 / 8.0 + (2.0 * std::f64::consts::PI / n).cos() / 4.0;
    ((5.0 / 8.0 - c * c) / n) as f32
}

struct Edge {
    v: [u32; 2],
    /// Vertices opposite the edge in its (one or two) faces.
    opposite: Vec<u32>,
    sharpness: f32,
}

/// One subdivision step; errors name a non-manifold edge.
pub fn subdivide_once(m: &SubdivMesh) -> Result<SubdivMesh, String> {
    let nv = m.positions.len();
    let mut edge_index: HashMap<(u32, u32), u32> = HashMap::with_capacity(m.triangles.len() * 2);
    let mut edges: Vec<Edge> = Vec::with_capacity(m.triangles.len() * 3 / 2 + 3);
    let mut face_edges = Vec::with_capacity(m.triangles.len());
    for t in &m.triangles {
        let mut fe = [0u32; 3];
        for k in 0..3 {
            let (a, b, c) = (t[k], t[(k + 1) % 3], t[(k + 2) % 3]);
            let id = *edge_index.entry(key(a, b)).or_insert_with(|| {
                edges.push(Edge { v: [a, b], opposite: Vec::new(), sharpness: m.creases.get(&key(a, b)).copied().unwrap_or(0.0) });
                (edges.len() - 1) as u32
            });
            let e = &mut edges[id as usize];
            e.opposite.push(c);
            if e.opposite.len() > 2 {
                return Err(format!("edge {a}–{b} has more than two faces (non-manifold)"));
            }
            fe[k] = id;
        }
        face_edges.push(fe);
    }
    // Boundary edges are infinitely sharp.
    for e in edges.iter_mut() {
        if e.opposite.len() == 1 {
            e.sharpness = f32::INFINITY;
        }
    }
    // Per vertex: neighbours and incident edges.
    let mut vert_edges: Vec<Vec<u32>> = vec![Vec::new(); nv];
    let mut faces_at = vec![0u32; nv];
    for (i, e) in edges.iter().enumerate() {
        vert_edges[e.v[0] as usize].push(i as u32);
        vert_edges[e.v[1] as usize].push(i as u32);
    }
    for t in &m.triangles {
        for &v in t {
            faces_at[v as usize] += 1;
        }
    }
    let p = &m.positions;
    let mut out = Vec::with_capacity(nv + edges.len());
    // Even vertices.
    for v in 0..nv {
        let ring = &vert_edges[v];
        if ring.is_empty() {
            out.push(p[v]);
            continue;
        }
        let other = |e: &Edge| if e.v[0] as usize == v { e.v[1] } else { e.v[0] };
        let boundary_corner = m.boundary == Boundary::EdgeAndCorner && faces_at[v] == 1;
        let corner_s = if boundary_corner { f32::INFINITY } else { m.corners.get(&(v as u32)).copied().unwrap_or(0.0) };
        // The rule for sharpness values `s` of the edges and corner.
        let rule = |shift: f32| -> (usize, Vec3) {
            let sharp: Vec<u32> = ring.iter().copied().filter(|&e| edges[e as usize].sharpness - shift > 0.0).collect();
            if corner_s - shift > 0.0 || sharp.len() >= 3 {
                return (3, p[v]);
            }
            if sharp.len() == 2 {
                let (a, b) = (other(&edges[sharp[0] as usize]), other(&edges[sharp[1] as usize]));
                return (2, p[v] * 0.75 + (p[a as usize] + p[b as usize]) * 0.125);
            }
            let n = ring.len();
            let beta = loop_beta(n);
            let sum: Vec3 = ring.iter().map(|&e| p[other(&edges[e as usize]) as usize]).sum();
            (0, p[v] * (1.0 - n as f32 * beta) + sum * beta)
        };
        let (parent_class, parent) = rule(0.0);
        let (child_class, child) = rule(1.0);
        if parent_class == child_class {
            out.push(parent);
        } else {
            // A semi-sharp transition: weight by the mean sharpness of what
            // stops being sharp (edges and the corner).
            let mut sum = 0.0f32;
            let mut count = 0;
            for &e in ring {
                let s = edges[e as usize].sharpness;
                if s > 0.0 && s - 1.0 <= 0.0 {
                    sum += s;
                    count += 1;
                }
            }
            if corner_s > 0.0 && corner_s - 1.0 <= 0.0 {
                sum += corner_s;
                count += 1;
            }
            let w = if count > 0 { (sum / count as f32).clamp(0.0, 1.0) } else { 1.0 };
            out.push(child * (1.0 - w) + parent * w);
        }
    }
    // Odd vertices.
    for e in &edges {
        let (a, b) = (p[e.v[0] as usize], p[e.v[1] as usize]);
        let sharp = (a + b) * 0.5;
        let point = if e.opposite.len() == 2 {
            let smooth = (a + b) * 0.375 + (p[e.opposite[0] as usize] + p[e.opposite[1] as usize]) * 0.125;
            let s = e.sharpness.clamp(0.0, 1.0);
            smooth * (1.0 - s) + sharp * s
        } else {
            sharp
        };
        out.push(point);
    }
    let odd = |e: u32| nv as u32 + e;
    let mut triangles = Vec::with_capacity(m.triangles.len() * 4);
    for (t, fe) in m.triangles.iter().zip(&face_edges) {
        let (e01, e12, e20) = (odd(fe[0]), odd(fe[1]), odd(fe[2]));
        triangles.push([t[0], e01, e20]);
        triangles.push([t[1], e12, e01]);
        triangles.push([t[2], e20, e12]);
        triangles.push([e01, e12, e20]);
    }
    // Children's sharpness: one less per step.
    let mut creases = HashMap::new();
    for (i, e) in edges.iter().enumerate() {
        let s = m.creases.get(&key(e.v[0], e.v[1])).copied().unwrap_or(0.0) - 1.0;
        if s > 0.0 {
            let mid = odd(i as u32);
            creases.insert(key(e.v[0], mid), s);
            creases.insert(key(mid, e.v[1]), s);
        }
    }
    let corners = m.corners.iter().filter(|(_, &s)| s - 1.0 > 0.0).map(|(&v, &s)| (v, s - 1.0)).collect();
    Ok(SubdivMesh { positions: out, triangles, creases, corners, boundary: m.boundary })
}

/// Most subdivision steps a scene's `levels` or `liar-gpu subdivide
/// --levels` accepts.
pub const MAX_LEVELS: u32 = 12;
/// Most triangles one mesh may subdivide into (12 levels of a cube are 201 M).
pub const MAX_TRIANGLES: u64 = 1 << 25;

/// The triangle count `levels` steps make of `triangles`, or why they are
/// refused before subdividing: more than [`MAX_TRIANGLES`], or more memory
/// than the machine can give ([`crate::limits`]). The message and the hint
/// of what to do instead.
pub fn check_size(triangles: usize, levels: u32) -> Result<u64, (String, String)> {
    // Each step makes four triangles of one.
    let out = triangles as u64 * 4u64.pow(levels.min(MAX_LEVELS));
    if out > MAX_TRIANGLES {
        return Err((format!("{levels} levels make {out} triangles of {triangles}"), format!("fewer levels: at most {MAX_TRIANGLES} triangles per mesh")));
    }
    crate::limits::check(&format!("{levels} levels of subdivision ({out} triangles)"), out * crate::limits::BYTES_PER_TRIANGLE).map_err(|e| (e, "fewer levels".to_string()))?;
    Ok(out)
}

pub fn subdivide(m: &SubdivMesh, levels: u32) -> Result<SubdivMesh, String> {
    let mut cur = m.clone();
    for _ in 0..levels {
        cur = subdivide_once(&cur)?;
    }
    Ok(cur)
}

/// Interior edges whose dihedral angle (between the two face normals)
/// exceeds `max_angle` radians (`auto_crease`).
pub fn dihedral_edges(m: &SubdivMesh, max_angle: f32) -> Vec<(u32, u32)> {
    let mut faces: HashMap<(u32, u32), Vec<Vec3>> = HashMap::new();
    for t in &m.triangles {
        let p = t.map(|i| m.positions[i as usize]);
        let n = (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero();
        for k in 0..3 {
            faces.entry(key(t[k], t[(k + 1) % 3])).or_default().push(n);
        }
    }
    let mut out: Vec<(u32, u32)> = faces
        .into_iter()
        .filter(|(_, ns)| ns.len() == 2 && ns[0].dot(ns[1]).clamp(-1.0, 1.0).acos() > max_angle)
        .map(|(k, _)| k)
        .collect();
    out.sort_unstable();
    out
}

/// Reads an OBJ with OpenSubdiv's tags (`t crease 2/1/0 a b s`,
/// `t corner 1/1/0 v s`, `t interpolateboundary 1/0/0 N`): triangles only.
pub fn read_obj_with_tags(text: &str) -> Result<SubdivMesh, String> {
    let mut m = SubdivMesh { positions: Vec::new(), triangles: Vec::new(), creases: HashMap::new(), corners: HashMap::new(), boundary: Boundary::EdgeOnly };
    for (ln, line) in text.lines().enumerate() {
        let w: Vec<&str> = line.split_whitespace().collect();
        let bad = |what: &str| format!("line {}: {what}: `{}`", ln + 1, line.trim());
        match w.first().copied() {
            Some("v") => {
                let c: Vec<f32> = w[1..].iter().take(3).map(|x| x.parse().map_err(|_| bad("bad coordinate"))).collect::<Result<_, _>>()?;
                if c.len() != 3 {
                    return Err(bad("a vertex needs 3 coordinates"));
                }
                m.positions.push(Vec3::new(c[0], c[1], c[2]));
            }
            Some("f") => {
                let idx: Vec<u32> = w[1..]
                    .iter()
                    .map(|x| x.split('/').next().unwrap_or("").parse::<u32>().ok().filter(|&i| i >= 1).map(|i| i - 1).ok_or_else(|| bad("bad vertex index")))
                    .collect::<Result<_, _>>()?;
                if idx.len() != 3 {
                    return Err(bad("Loop subdivision needs triangles"));
                }
                m.triangles.push([idx[0], idx[1], idx[2]]);
            }
            Some("t") => match w.get(1).copied() {
                Some("crease") => {
                    let (a, b, s) = (w.get(3), w.get(4), w.get(5));
                    let a: u32 = a.and_then(|x| x.parse().ok()).ok_or_else(|| bad("bad crease"))?;
                    let b: u32 = b.and_then(|x| x.parse().ok()).ok_or_else(|| bad("bad crease"))?;
                    let s: f32 = s.and_then(|x| x.parse().ok()).ok_or_else(|| bad("bad crease"))?;
                    m.creases.insert(key(a, b), s);
                }
                Some("corner") => {
                    let v: u32 = w.get(3).and_then(|x| x.parse().ok()).ok_or_else(|| bad("bad corner"))?;
                    let s: f32 = w.get(4).and_then(|x| x.parse().ok()).ok_or_else(|| bad("bad corner"))?;
                    m.corners.insert(v, s);
                }
                Some("interpolateboundary") => {
                    m.boundary = match w.get(3).copied() {
                        Some("1") => Boundary::EdgeAndCorner,
                        Some("2") => Boundary::EdgeOnly,
                        _ => return Err(bad("only interpolateboundary 1 (edge and corner) and 2 (edge only) are supported")),
                    };
                }
                Some("creasemethod") => return Err(bad("the Chaikin crease method is not supported")),
                _ => {}
            },
            _ => {}
        }
    }
    let n = m.positions.len() as u32;
    if m.triangles.iter().any(|t| t.iter().any(|&i| i >= n)) || m.creases.keys().any(|&(a, b)| a >= n || b >= n) {
        return Err(format!("an index is beyond the {n} vertices"));
    }
    Ok(m)
}

/// Writes the mesh as OBJ (v and f lines, 1-based).
pub fn write_obj(m: &SubdivMesh) -> String {
    let mut s = String::with_capacity(m.positions.len() * 40 + m.triangles.len() * 24);
    for p in &m.positions {
        s += &format!("v {} {} {}\n", p.x, p.y, p.z);
    }
    for t in &m.triangles {
        s += &format!("f {} {} {}\n", t[0] + 1, t[1] + 1, t[2] + 1);
    }
    s
}
