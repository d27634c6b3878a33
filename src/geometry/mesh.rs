//! Host-side mesh helpers the scene reader builds shapes with: the disk
//! polygon, the unit cube, and angle-weighted shading normals.

use std::collections::HashSet;

use glam::Vec3;

/// Angle-weighted normals per triangle corner: at each corner, the faces
/// around its vertex whose normals are within `max_angle` of this face's
/// (π: all of them, plain smooth vertex normals) and that are reached from
/// it around the vertex without crossing a `sharp` edge (vertex pairs,
/// smaller first).
pub fn smooth_corner_normals(positions: &[Vec3], indices: &[[u32; 3]], max_angle: f32, sharp: &HashSet<(u32, u32)>) -> Vec<[Vec3; 3]> {
    let face: Vec<Vec3> = indices.iter().map(|t| {
        let p = t.map(|i| positions[i as usize]);
        (p[1] - p[0]).cross(p[2] - p[0]).normalize_or_zero()
    }).collect();
    // Faces around each vertex with the corner angle there.
    let mut around: Vec<Vec<(u32, f32)>> = vec![Vec::new(); positions.len()];
    for (f, t) in indices.iter().enumerate() {
        let p = t.map(|i| positions[i as usize]);
        for k in 0..3 {
            let (a, b) = ((p[(k + 1) % 3] - p[k]).normalize_or_zero(), (p[(k + 2) % 3] - p[k]).normalize_or_zero());
            around[t[k] as usize].push((f as u32, a.dot(b).clamp(-1.0, 1.0).acos()));
        }
    }
    // Around each vertex, faces joined by a shared non-sharp edge through
    // the vertex form one fan (union-find over the faces around it).
    let fan: Vec<Vec<u32>> = if sharp.is_empty() {
        around.iter().map(|a| vec![0; a.len()]).collect()
    } else {
        around
            .iter()
            .enumerate()
            .map(|(v, a)| {
                let mut parent: Vec<usize> = (0..a.len()).collect();
                fn root(p: &mut [usize], mut i: usize) -> usize {
                    while p[i] != i {
                        p[i] = p[p[i]];
                        i = p[i];
                    }
                    i
                }
                let others = |f: u32| indices[f as usize].into_iter().filter(move |&w| w as usize != v);
                for i in 0..a.len() {
                    for j in i + 1..a.len() {
                        let shared = others(a[i].0).find(|w| others(a[j].0).any(|x| x == *w));
                        if let Some(w) = shared {
                            let e = ((v as u32).min(w), (v as u32).max(w));
                            if !sharp.contains(&e) {
                                let (ri, rj) = (root(&mut parent, i), root(&mut parent, j));
                                parent[ri] = rj;
                            }
                        }
                    }
                }
                (0..a.len()).map(|i| root(&mut parent, i) as u32).collect()
            })
            .collect()
    };
    let cos_max = max_angle.cos();
    indices
        .iter()
        .enumerate()
        .map(|(f, t)| {
            t.map(|v| {
                let mut n = Vec3::ZERO;
                let me = around[v as usize].iter().position(|&(g, _)| g as usize == f).map(|i| fan[v as usize][i]);
                for (i, &(g, angle)) in around[v as usize].iter().enumerate() {
                    if Some(fan[v as usize][i]) != me {
                        continue;
                    }
                    if max_angle >= std::f32::consts::PI || face[g as usize].dot(face[f]) >= cos_max {
                        n += face[g as usize] * angle;
                    }
                }
                n.normalize_or(face[f])
            })
        })
        .collect()
}

/// Angle-weighted vertex normals (Thürmer and Wüthrich 1998).
pub fn smooth_normals(positions: &[Vec3], indices: &[[u32; 3]]) -> Vec<Vec3> {
    let mut n = vec![Vec3::ZERO; positions.len()];
    for t in indices {
        let p = t.map(|i| positions[i as usize]);
        let face = (p[1] - p[0]).cross(p[2] - p[0]);
        if face.length_squared() == 0.0 {
            continue;
        }
        let face = face.normalize();
        for k in 0..3 {
            let (a, b) = ((p[(k + 1) % 3] - p[k]).normalize_or_zero(), (p[(k + 2) % 3] - p[k]).normalize_or_zero());
            n[t[k] as usize] += face * a.dot(b).clamp(-1.0, 1.0).acos();
        }
    }
    n.into_iter().map(|v| v.normalize_or(Vec3::Z)).collect()
}

/// A disk as a regular polygon of `segments` sides inscribed in the circle
/// (a fan about the centre), its geometric normal `normal`.
pub fn disk(center: Vec3, radius: f32, normal: Vec3, segments: u32) -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let (t, b) = crate::sampling::onb(normal);
    let mut p = vec![center];
    for k in 0..segments {
        let a = 2.0 * std::f32::consts::PI * k as f32 / segments as f32;
        let (sin, cos) = crate::trig::sin_cos(a);
        p.push(center + (t * cos + b * sin) * radius);
    }
    let idx = (0..segments).map(|k| [0, 1 + k, 1 + (k + 1) % segments]).collect();
    (p, idx)
}

/// The cube [-1, 1]³ with outward-facing triangles.
pub fn unit_cube() -> (Vec<Vec3>, Vec<[u32; 3]>) {
    let mut p = Vec::new();
    let mut idx = Vec::new();
    for axis in 0..3 {
        for sign in [-1.0f32, 1.0] {
            let n = Vec3::AXES[axis] * sign;
            let u = Vec3::AXES[(axis + 1) % 3];
            let v = n.cross(u);
            let b = p.len() as u32;
            for (a, c) in [(-1.0, -1.0), (1.0, -1.0), (1.0, 1.0), (-1.0, 1.0)] {
                p.push(n + u * a + v * c);
            }
            idx.push([b, b + 1, b + 2]);
            idx.push([b, b + 2, b + 3]);
        }
    }
    (p, idx)
}
