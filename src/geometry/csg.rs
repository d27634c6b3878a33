//! Constructive solid geometry: the surface of a boolean combination of
//! closed solids (union, intersection, difference; LiAR's `Csg`), found
//! along a ray without recursion, so that the WGSL twin
//! (`shaders/geometry/csg.wgsl`) runs the same loop.
//!
//! Each solid ("leaf", at most [`CSG_MAX_LEAVES`]) keeps its next surface
//! crossing along the ray, ordered by (t, primitive id) so that ties are
//! broken the same way everywhere. Walking the crossings front to back,
//! a crossing sets its solid's bit in `mask` (entering: the ray against
//! the outward geometric normal) or clears it (leaving); the tree, a
//! postfix program over those bits, says whether the point is inside the
//! result. The first crossing that changes that answer is the hit. Where
//! the result's inside lies on the solid's outside (a difference's inner
//! wall) the hit is marked `tags::INST_TURNED`, and its normals point the
//! other way. Whether the ray starts inside a solid follows from its first
//! crossing: leaving first means inside.
//!
//! Setting bits from the crossing's direction, rather than toggling them,
//! keeps a ray that crosses a mesh edge (both faces report the same
//! entry) right. Each search returns a solid's two nearest crossings, so
//! the event that takes the first finds the second without a walk; a
//! convex solid (`Csg::convex`) is not walked again after a crossing that
//! leaves it (one walk in all). Crossings are searched through the
//! solid's own BVH (a bottom level, like an instanced object's, but in
//! world space), or with `brute = true` over its triangles, for tests.

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;

use super::sphere::sphere_roots;
use super::triangle::{intersect_triangle, ray_shear, RayShear};
use super::Ray;
use crate::bvh::{box_entry, safe_inverse, Hit, Walk, BOX_MISS};
use crate::layout::{tags, Csg, CSG_MAX_EVENTS, CSG_MAX_LEAVES};
use crate::scene::{CsgOp, CsgTree, Geometry, ShapeDesc};
use crate::scene_data::SceneData;

/// One surface crossing of a solid.
#[derive(Clone, Copy, Debug)]
struct Crossing {
    t: f32,
    prim: u32,
    u: f32,
    v: f32,
    entering: bool,
}

/// How a solid's crossings are searched: through its own BVH2 (a bottom
/// level of the scene's), through its subtree of the GPU's CWBVH (the
/// kernel's twin), or over all its triangles (tests).
#[derive(Clone, Copy)]
pub enum Crossings<'a> {
    Bvh2,
    Cw(&'a crate::bvh::cwbvh::CwBvh),
    Brute,
}

/// (t, prim) strictly after (t0, p0) in the crossing order.
#[inline]
fn after(t: f32, prim: u32, t0: f32, p0: u32) -> bool {
    t > t0 || (t == t0 && prim > p0)
}

/// Whether the point with solids `mask` inside is inside the tree: the
/// record's table (filled by [`compile`] from the program).
#[inline]
pub fn inside(rec: &Csg, mask: u32) -> bool {
    (rec.table[(mask >> 5) as usize] >> (mask & 31)) & 1 == 1
}

/// [`inside`] by running the tree's program (what fills the table).
pub fn run_program(rec: &Csg, mask: u32) -> bool {
    let (mut stack, mut sp) = (0u32, 0u32);
    for k in 0..rec.num_codes {
        let code = (rec.program[(k / 8) as usize] >> (4 * (k % 8))) & 15;
        let bit = if code < CSG_MAX_LEAVES {
            (mask >> code) & 1
        } else {
            let (b, a) = ((stack >> (sp - 1)) & 1, (stack >> (sp - 2)) & 1);
            sp -= 2;
            match code {
                tags::CSG_UNION => a | b,
                tags::CSG_INTERSECTION => a & b,
                _ => a & (b ^ 1),
            }
        };
        stack = (stack & !(1 << sp)) | (bit << sp);
        sp += 1;
    }
    stack & 1 == 1
}

/// The two nearest crossings of solid `k` of CSG `c` after (t0, p0), in
/// the crossing order: the next, and the one after it, so that the event
/// that takes the next need not walk the solid again.
#[allow(clippy::too_many_arguments)]
fn next_crossings(scene: &SceneData, c: usize, k: usize, ray: &Ray, sh: &RayShear, t0: f32, p0: u32, via: Crossings) -> [Option<Crossing>; 2] {
    let leaf = match via {
        Crossings::Cw(cw) => cw.csgs[c].leaves[k],
        _ => scene.csgs[c].leaves[k],
    };
    let ntri = scene.triangles.len() as u32;
    if leaf & tags::CSG_LEAF_SPHERE != 0 {
        let s = leaf & !tags::CSG_LEAF_SPHERE;
        let prim = ntri + s;
        let mut out = [None; 2];
        // A tangent ray (a = b) touches without crossing.
        if let Some((a, b)) = sphere_roots(&scene.spheres[s as usize], ray).filter(|(a, b)| a != b) {
            let mut n = 0;
            for (t, entering) in [(a, true), (b, false)] {
                if t > 0.0 && after(t, prim, t0, p0) {
                    out[n] = Some(Crossing { t, prim, u: 0.0, v: 0.0, entering });
                    n += 1;
                }
            }
        }
        return out;
    }
    let none = Crossing { t: f32::MAX, prim: tags::NONE, u: 0.0, v: 0.0, entering: false };
    let mut two = [none; 2];
    // Keeps the two smallest (t, prim) after (t0, p0); a walk culls
    // against the second.
    let test = |prim: u32, two: &mut [Crossing; 2]| {
        let tri = &scene.triangles[prim as usize];
        if let Some((t, u, v)) = intersect_triangle(tri, ray, sh, two[1].t) {
            if after(t, prim, t0, p0) {
                let x = Crossing { t, prim, u, v, entering: entering(tri, ray.dir) };
                if (t, prim) < (two[0].t, two[0].prim) {
                    two[1] = two[0];
                    two[0] = x;
                } else if (t, prim) < (two[1].t, two[1].prim) {
                    two[1] = x;
                }
            }
        }
    };
    if let Crossings::Cw(cw) = via {
        crate::bvh::cwbvh::cw_walk_solid(cw, leaf, ray, two[1].t, &mut |prim| {
            test(prim, &mut two);
            two[1].t
        });
    } else if let Crossings::Brute = via {
        let (first, count) = scene.csg_leaf_triangles[c][k];
        for prim in first..first + count {
            test(prim, &mut two);
        }
    } else {
        let (nodes, refs) = (&scene.bvh.nodes, &scene.bvh.prim_refs);
        let (origin, inv) = (Vec3A::from(ray.origin), safe_inverse(ray.dir));
        if box_entry(&nodes[leaf as usize], origin, inv, two[1].t) != BOX_MISS {
            let mut w = Walk::new(leaf);
            loop {
                let n = &nodes[w.idx as usize];
                if n.count > 0 {
                    for i in n.first..n.first + n.count {
                        test(refs[i as usize], &mut two);
                    }
                }
                if !w.next(nodes, n, origin, inv, two[1].t) {
                    break;
                }
            }
        }
    }
    two.map(|x| (x.prim != tags::NONE).then_some(x))
}

/// The ray meets the triangle against its geometric normal (after flags).
#[inline]
fn entering(tri: &crate::layout::Triangle, dir: Vec3) -> bool {
    let p0 = Vec3::from(tri.p0);
    let n = (Vec3::from(tri.p1) - p0).cross(Vec3::from(tri.p2) - p0);
    (n.dot(dir) < 0.0) != (tri.flags & tags::FLAG_FLIP_NORMAL != 0)
}

/// Updates `hit` with CSG solid `c`'s surface if it is closer (the hit
/// rule of `bvh::traverse`). `ray.dir` unit length (world space).
pub fn intersect_csg(scene: &SceneData, c: u32, ray: &Ray, hit: &mut Hit, via: Crossings) {
    let c = c as usize;
    // Brute force, the tests' reference, takes none of the shortcuts (the
    // tree's box, the early end, the convex solids' end).
    let shortcuts = !matches!(via, Crossings::Brute);
    // The tree's box first.
    let rec = &scene.csgs[c];
    let bounds = crate::layout::BvhNode { min: rec.lo, count: 0, max: rec.hi, first: 0 };
    if shortcuts && box_entry(&bounds, Vec3A::from(ray.origin), safe_inverse(ray.dir), hit.t) == BOX_MISS {
        return;
    }
    let n = rec.num_leaves as usize;
    let sh = ray_shear(ray.dir);
    // Each solid's next crossing and, while `known` has its bit, the one
    // after it (from the same walk).
    let mut next: [Option<Crossing>; CSG_MAX_LEAVES as usize] = [None; CSG_MAX_LEAVES as usize];
    let mut second: [Option<Crossing>; CSG_MAX_LEAVES as usize] = [None; CSG_MAX_LEAVES as usize];
    let mut known = 0u32;
    let mut mask = 0u32;
    for k in 0..n {
        [next[k], second[k]] = next_crossings(scene, c, k, ray, &sh, 0.0, tags::NONE, via);
        known |= 1 << k;
        if matches!(next[k], Some(x) if !x.entering) {
            mask |= 1 << k;
        }
        // A solid the ray never crosses keeps its bit clear; if the tree
        // lies within it, no crossing can change the tree's answer, so the
        // other solids need no walk.
        if next[k].is_none() && shortcuts && within(rec, k) {
            return;
        }
    }
    let state = inside(rec, mask);
    for _ in 0..CSG_MAX_EVENTS {
        let mut pick: Option<usize> = None;
        for k in 0..n {
            if let Some(x) = next[k] {
                if pick.is_none_or(|p| { let y = next[p].unwrap(); (x.t, x.prim) < (y.t, y.prim) }) {
                    pick = Some(k);
                }
            }
        }
        let Some(k) = pick else { return };
        let x = next[k].unwrap();
        if x.t > hit.t {
            return;
        }
        mask = if x.entering { mask | 1 << k } else { mask & !(1 << k) };
        let now = inside(rec, mask);
        if now != state {
            let inst = if x.entering == now { tags::NONE } else { tags::INST_TURNED };
            if x.t < hit.t || (x.t == hit.t && hit.prim != tags::NONE && (x.prim, inst) < (hit.prim, hit.inst)) {
                *hit = Hit { t: x.t, prim: x.prim, u: x.u, v: x.v, inst };
            }
            return;
        }
        if known & (1 << k) != 0 {
            next[k] = second[k];
            known &= !(1 << k);
        } else if !x.entering && rec.convex & (1 << k) != 0 && shortcuts {
            // A convex solid is not entered again once the ray has left it.
            next[k] = None;
        } else {
            [next[k], second[k]] = next_crossings(scene, c, k, ray, &sh, x.t, x.prim, via);
            known |= 1 << k;
        }
    }
}

/// Meshes of more triangles than this are not tested for convexity
/// ([`convex_mesh`] takes time in triangles × vertices) and are walked as
/// any mesh.
pub const CONVEX_TEST_MAX_TRIANGLES: usize = 2048;

/// Whether the closed mesh `tris` is convex: every vertex lies behind (or,
/// to 1e-5 of the mesh's size, on) the plane of every face, faces facing
/// out (after `FLAG_FLIP_NORMAL`). A line then enters it at most once and
/// leaves it after that (an edge may report either crossing twice), so a
/// ray that has left it does not enter it again. Says no above
/// [`CONVEX_TEST_MAX_TRIANGLES`] (3 × 2048 corners against 2048 planes at
/// most).
pub fn convex_mesh(tris: &[crate::layout::Triangle]) -> bool {
    if tris.is_empty() || tris.len() > CONVEX_TEST_MAX_TRIANGLES {
        return false;
    }
    let corners = || tris.iter().flat_map(|t| [t.p0, t.p1, t.p2]).map(Vec3::from);
    let (lo, hi) = corners().fold((Vec3::MAX, Vec3::MIN), |(lo, hi), p| (lo.min(p), hi.max(p)));
    let tolerance = 1e-5 * (hi - lo).length();
    let points: Vec<Vec3> = corners().collect();
    tris.iter().all(|t| {
        let p0 = Vec3::from(t.p0);
        let n = (Vec3::from(t.p1) - p0).cross(Vec3::from(t.p2) - p0);
        let n = if t.flags & tags::FLAG_FLIP_NORMAL != 0 { -n } else { n };
        let len = n.length();
        len > 0.0 && points.iter().all(|&p| n.dot(p - p0) <= tolerance * len)
    })
}

/// Whether tree `rec` lies within its solid `k`: no mask without bit k is
/// inside. Read from the table's first word, which holds every mask of a
/// tree of up to 5 solids (bit m: mask m); a larger tree says no.
/// `!0 / (2^(2^k) + 1)` has the bits m whose bit k is clear. Twin of
/// `csg_within` in shaders/geometry/csg.wgsl.
#[inline]
pub fn within(rec: &Csg, k: usize) -> bool {
    rec.num_leaves <= 5 && rec.table[0] & (u32::MAX / ((1u32 << (1u32 << k)) + 1)) == 0
}

/// Flattens `tree` into a [`Csg`] record: `leaf(k, solid)`, called for
/// the solids left to right with the number k each gets (below), stores
/// the solid (a sphere or a closed mesh) and returns its `Csg::leaves`
/// word, its box and whether it is convex (`Csg::convex`). Returns the
/// record and the tree's box (union: both; intersection: the overlap, or
/// a's box if they do not overlap; difference: a's).
pub fn compile(tree: &CsgTree, leaf: &mut dyn FnMut(u32, &ShapeDesc) -> (u32, Aabb, bool)) -> (Csg, Aabb) {
    // The solids are numbered so that the ones the tree lies within come
    // first, spheres before meshes: the crossing loop walks them in that
    // order and stops at one the ray never crosses (`within`), so the
    // cheapest walks that can end it go first. The numbering changes no
    // hit: crossings are ordered by (t, primitive), and `leaf` is called
    // left to right, so the primitives are the same.
    let solids = tree.solids();
    let mut probe = Csg::default();
    walk(tree, &mut probe, &mut |_, _| (0, Aabb::empty(), false), &mut |j| j);
    fill_table(&mut probe);
    let mut order: Vec<u32> = (0..solids.len() as u32).collect();
    order.sort_by_key(|&j| (!within(&probe, j as usize), !matches!(solids[j as usize].geometry, Geometry::Sphere { .. })));
    let mut number = vec![0u32; solids.len()];
    for (k, &j) in order.iter().enumerate() {
        number[j as usize] = k as u32;
    }
    let mut rec = Csg::default();
    let b = walk(tree, &mut rec, leaf, &mut |j| number[j as usize]);
    (rec.lo, rec.hi) = (b.min.into(), b.max.into());
    fill_table(&mut rec);
    return (rec, b);

    fn fill_table(rec: &mut Csg) {
        rec.table = [0; 8];
        for m in 0..1u32 << CSG_MAX_LEAVES {
            rec.table[(m >> 5) as usize] |= (run_program(rec, m) as u32) << (m & 31);
        }
    }

    /// Appends `t`'s codes to `rec.program`; solid j (left to right) is
    /// solid `number(j)`.
    fn walk(t: &CsgTree, rec: &mut Csg, leaf: &mut dyn FnMut(u32, &ShapeDesc) -> (u32, Aabb, bool), number: &mut dyn FnMut(u32) -> u32) -> Aabb {
        let (code, b) = match t {
            CsgTree::Solid(s) => {
                let k = number(rec.num_leaves);
                let (word, b, convex) = leaf(k, s);
                rec.leaves[k as usize] = word;
                rec.convex |= (convex as u32) << k;
                rec.num_leaves += 1;
                (k, b)
            }
            CsgTree::Op(op, a, b) => {
                let (ba, bb) = (walk(a, rec, leaf, number), walk(b, rec, leaf, number));
                match op {
                    CsgOp::Union => (tags::CSG_UNION, ba.union(&bb)),
                    CsgOp::Intersection => {
                        let i = ba.intersection(&bb);
                        (tags::CSG_INTERSECTION, if i.valid() { i } else { ba })
                    }
                    CsgOp::Difference => (tags::CSG_DIFFERENCE, ba),
                }
            }
        };
        let k = rec.num_codes;
        rec.program[(k / 8) as usize] |= code << (4 * (k % 8));
        rec.num_codes += 1;
        b
    }
}
