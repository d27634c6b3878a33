//! A four-wide BVH for the CPU backend: the scene's BVH2 with every other
//! level folded into its parent, so that one node holds four child boxes in
//! SIMD lanes (struct of arrays) and one ray tests them at once with four-wide
//! vector instructions (glam's `Vec4`: SSE2 on x86-64, NEON on AArch64; no
//! build flags, nothing to dispatch at run time).
//!
//! It has no WGSL twin on purpose: the GPU's wide BVH is the CWBVH
//! (`cwbvh.rs` ↔ `shaders/bvh/cwbvh.wgsl`), whose compressed nodes suit GPU
//! memory but cost the CPU more to decode than they save. What makes them
//! interchangeable is the hit rule of `traverse.rs`: the closest hit is the
//! smallest (t, primitive id), tested with the same primitive code, so BVH2,
//! CWBVH, this BVH4 and brute force return the same hit bit for bit, and the
//! CPU image does not depend on which one rendered it (tests/suite/bvh.rs).

use std::mem::MaybeUninit;

use glam::{Vec3A, Vec4};

use super::traverse::{intersect_prim, safe_inverse, Hit, BOX_EXIT_SCALE, BOX_TIE_SCALE};
use super::near_stack::NearStack;
use super::Bvh;
use crate::geometry::triangle::{ray_shear, RayShear};
use crate::geometry::Ray;
use crate::layout::{tags, BvhNode, Triangle};
use crate::scene_data::SceneData;

/// Four child boxes, lane k for child k. An empty lane has min = max = +inf,
/// which no ray enters (its slabs are both at +inf or both at -inf).
#[derive(Clone, Copy, Debug)]
pub struct Bvh4Node {
    pub min: [Vec4; 3],
    pub max: [Vec4; 3],
    /// Per lane: the child node's index, or the leaf's index in `leaves`.
    pub child: [u32; 4],
    /// Per lane: 0 for an inner node, 1 for a leaf.
    pub leaf: [u32; 4],
}

/// Up to [`LEAF_PRIMS`] primitives: the triangles' vertices in SIMD lanes
/// (one watertight test for all four, each lane the scalar test's exact
/// arithmetic), and any spheres or disks as a list tested one by one.
#[derive(Clone, Copy, Debug)]
pub struct Leaf4 {
    /// `v[corner][axis]`: lane k holds triangle k's corner.
    pub v: [[Vec4; 3]; 3],
    /// Global primitive ids of the triangle lanes.
    pub prim: [u32; 4],
    pub triangles: u32,
    /// The leaf's other primitives: `others[first..first + count]`.
    pub others_first: u32,
    pub others_count: u32,
}

/// A BVH2 subtree with at most this many primitive references becomes one
/// leaf (measured on the Cornell box and the bunny, docs/performance.md).
pub const LEAF_PRIMS: usize = 4;

/// Traversal stack depth. A node pushes at most four entries (three net
/// for nearest-first), so this holds any BVH4 of depth ≤ 64; a deeper one
/// falls back to the BVH2.
pub const BVH4_STACK: usize = 256;

#[derive(Clone, Debug)]
pub struct Bvh4 {
    pub nodes: Vec<Bvh4Node>,
    pub leaves: Vec<Leaf4>,
    /// Global ids of the leaves' non-triangle primitives.
    pub others: Vec<u32>,
    /// Depth of the deepest node (root = 1).
    pub depth: u32,
}

impl Bvh4 {
    /// Folds `bvh` (whose inner nodes keep their children at `first` and
    /// `first + 1`) into four-wide nodes: a subtree of at most
    /// [`LEAF_PRIMS`] primitive references becomes a leaf, and each node
    /// opens its largest other child (by surface area) until it has four.
    /// `None` for an empty scene or one too deep for [`BVH4_STACK`] (the
    /// BVH2 then serves).
    pub fn from_bvh2(bvh: &Bvh, triangles: &[Triangle]) -> Option<Bvh4> {
        if bvh.prim_refs.is_empty() {
            return None;
        }
        let refs = count_all_refs(bvh);
        let mut out = Bvh4 { nodes: Vec::with_capacity(bvh.nodes.len() / 4 + 1), leaves: Vec::new(), others: Vec::new(), depth: 0 };
        out.fold(bvh, &refs, triangles, 0, 1);
        (out.depth as usize * 4 <= BVH4_STACK).then_some(out)
    }

    fn fold(&mut self, bvh: &Bvh, refs: &[u32], triangles: &[Triangle], root: u32, depth: u32) -> u32 {
        self.depth = self.depth.max(depth);
        let small = |k: u32| refs[k as usize] as usize <= LEAF_PRIMS;
        let kids = open_children(bvh, refs, root, 4, LEAF_PRIMS);
        let me = self.nodes.len() as u32;
        let inf = Vec4::splat(f32::INFINITY);
        self.nodes.push(Bvh4Node { min: [inf; 3], max: [inf; 3], child: [tags::NONE; 4], leaf: [0; 4] });
        for (lane, &k) in kids.iter().enumerate() {
            let c = &bvh.nodes[k as usize];
            let (child, leaf) = if small(k) { (self.make_leaf(bvh, triangles, k), 1) } else { (self.fold(bvh, refs, triangles, k, depth + 1), 0) };
            let node = &mut self.nodes[me as usize];
            for axis in 0..3 {
                node.min[axis][lane] = c.min[axis];
                node.max[axis][lane] = c.max[axis];
            }
            node.child[lane] = child;
            node.leaf[lane] = leaf;
        }
        me
    }

    /// The primitives of the subtree at `k`, in the BVH2's order: the
    /// triangles' corners into the SIMD lanes, the rest into `others`.
    fn make_leaf(&mut self, bvh: &Bvh, triangles: &[Triangle], k: u32) -> u32 {
        let others_first = self.others.len() as u32;
        let tris = leaf_prims(bvh, triangles, k, &mut self.others);
        let inf = Vec4::splat(f32::INFINITY);
        let mut leaf = Leaf4 { v: [[inf; 3]; 3], prim: [tags::NONE; 4], triangles: tris.len() as u32, others_first, others_count: self.others.len() as u32 - others_first };
        for (lane, (p, corners)) in tris.into_iter().enumerate() {
            leaf.prim[lane] = p;
            for (corner, q) in corners.iter().enumerate() {
                for (axis, &x) in q.iter().enumerate() {
                    leaf.v[corner][axis][lane] = x;
                }
            }
        }
        self.leaves.push(leaf);
        (self.leaves.len() - 1) as u32
    }
}

/// The primitives of the subtree at `k`, in the BVH2's order: its
/// triangles as (id, corners) for a wide leaf's lanes; the ids of the
/// others (spheres, disks) appended to `others`.
pub(crate) fn leaf_prims(bvh: &Bvh, triangles: &[Triangle], k: u32, others: &mut Vec<u32>) -> Vec<(u32, [[f32; 3]; 3])> {
    let mut prims = Vec::new();
    gather_prims(bvh, k, &mut prims);
    let mut tris = Vec::with_capacity(prims.len());
    for p in prims {
        match triangles.get(p as usize) {
            Some(t) => tris.push((p, [t.p0, t.p1, t.p2])),
            None => others.push(p),
        }
    }
    tris
}

/// Primitive references under each BVH2 node.
pub(crate) fn count_all_refs(bvh: &Bvh) -> Vec<u32> {
    count_refs_from(bvh, &[0], u32::MAX, u32::MAX)
}

/// [`count_all_refs`] under each of `roots` (a two-level BVH's top and
/// bottom levels).
/// References from `heavy` on (instances, CSG solids) count `leaf_prims`
/// each, so that a wide leaf never holds one beside other primitives' boxes
/// (its own box is tested before its costly walk); a BVH2 leaf counts at
/// most `leaf_prims`, so that it is never opened.
pub(crate) fn count_refs_from(bvh: &Bvh, roots: &[u32], heavy: u32, leaf_prims: u32) -> Vec<u32> {
    let mut refs = vec![0u32; bvh.nodes.len()];
    for &r in roots {
        count_weighted(bvh, r, heavy, leaf_prims, &mut refs);
    }
    refs
}

fn count_weighted(bvh: &Bvh, k: u32, heavy: u32, leaf_prims: u32, out: &mut [u32]) -> u32 {
    let n = &bvh.nodes[k as usize];
    let c = if n.count > 0 {
        let refs = &bvh.prim_refs[n.first as usize..(n.first + n.count) as usize];
        let w: u32 = refs.iter().map(|&r| if r >= heavy { leaf_prims } else { 1 }).sum();
        w.min(leaf_prims.max(n.count))
    } else {
        count_weighted(bvh, n.first, heavy, leaf_prims, out) + count_weighted(bvh, n.first + 1, heavy, leaf_prims, out)
    };
    out[k as usize] = c;
    c
}

/// The BVH2 nodes that become the lanes of the wide node at `root`: its
/// two children, then the largest (by surface area) of those with more than
/// `leaf_prims` references opened in place, until there are `width`. A
/// subtree of at most `leaf_prims` references is a leaf (and so is `root`
/// itself when it is that small).
pub(crate) fn open_children(bvh: &Bvh, refs: &[u32], root: u32, width: usize, leaf_prims: usize) -> Vec<u32> {
    let small = |k: u32| refs[k as usize] as usize <= leaf_prims;
    let n = &bvh.nodes[root as usize];
    let mut kids: Vec<u32> = if small(root) { vec![root] } else { vec![n.first, n.first + 1] };
    while kids.len() < width {
        let open = kids
            .iter()
            .enumerate()
            .filter(|(_, &k)| !small(k))
            .max_by(|a, b| half_area(&bvh.nodes[*a.1 as usize]).total_cmp(&half_area(&bvh.nodes[*b.1 as usize])));
        let Some((i, &k)) = open else { break };
        let first = bvh.nodes[k as usize].first;
        kids.splice(i..=i, [first, first + 1]);
    }
    kids
}

/// The primitive references of the subtree at `k`, in the BVH2's order.
pub(crate) fn gather_prims(bvh: &Bvh, k: u32, out: &mut Vec<u32>) {
    let n = &bvh.nodes[k as usize];
    if n.count > 0 {
        out.extend_from_slice(&bvh.prim_refs[n.first as usize..(n.first + n.count) as usize]);
    } else {
        gather_prims(bvh, n.first, out);
        gather_prims(bvh, n.first + 1, out);
    }
}

fn half_area(n: &BvhNode) -> f32 {
    let d = Vec3A::from(n.max) - Vec3A::from(n.min);
    d.x * d.y + d.y * d.z + d.z * d.x
}

/// Entry distances of the ray into the four boxes and the mask of those it
/// enters before `tmax`: the BVH2's slab test (`box_entry`, with pbrt-v4's
/// conservative exit), one lane per box.
#[inline(always)]
fn enter4(n: &Bvh4Node, o: &[Vec4; 3], inv: &[Vec4; 3], tmax: f32) -> (Vec4, u32) {
    let t0x = (n.min[0] - o[0]) * inv[0];
    let t1x = (n.max[0] - o[0]) * inv[0];
    let t0y = (n.min[1] - o[1]) * inv[1];
    let t1y = (n.max[1] - o[1]) * inv[1];
    let t0z = (n.min[2] - o[2]) * inv[2];
    let t1z = (n.max[2] - o[2]) * inv[2];
    let near = t0x.min(t1x).max(t0y.min(t1y)).max(t0z.min(t1z).max(Vec4::ZERO));
    let far = t0x.max(t1x).min(t0y.max(t1y)).min(t0z.max(t1z)) * BOX_EXIT_SCALE;
    // At most f32::MAX, so that an empty lane (entry +inf) stays missed.
    let far = far.min(Vec4::splat((tmax * BOX_TIE_SCALE).min(f32::MAX)));
    (near, near.cmple(far).bitmask())
}

/// Tests a leaf: its triangles four at a time (lane k computes exactly what
/// `intersect_triangle` computes for triangle k), the hits merged into
/// `hit` in lane order by the (t, primitive id) rule; then its other
/// primitives one by one.
#[inline(always)]
fn intersect_leaf(scene: &SceneData, b4: &Bvh4, leaf: &Leaf4, ray: &Ray, sh: &RayShear, hit: &mut Hit) {
    if leaf.triangles > 0 {
        let (kx, ky, kz) = (sh.kx, sh.ky, sh.kz);
        let o = ray.origin.to_array();
        let (sx, sy, sz) = (Vec4::splat(sh.sx), Vec4::splat(sh.sy), Vec4::splat(sh.sz));
        let rel = |corner: usize, k: usize| leaf.v[corner][k] - Vec4::splat(o[k]);
        let (az, bz, cz) = (rel(0, kz), rel(1, kz), rel(2, kz));
        let (ax, ay) = (rel(0, kx) - sx * az, rel(0, ky) - sy * az);
        let (bx, by) = (rel(1, kx) - sx * bz, rel(1, ky) - sy * bz);
        let (cx, cy) = (rel(2, kx) - sx * cz, rel(2, ky) - sy * cz);
        let u = cx * by - cy * bx;
        let v = ax * cy - ay * cx;
        let w = bx * ay - by * ax;
        let zero = Vec4::ZERO;
        let neg = u.cmplt(zero) | v.cmplt(zero) | w.cmplt(zero);
        let pos = u.cmpgt(zero) | v.cmpgt(zero) | w.cmpgt(zero);
        let det = u + v + w;
        let t_scaled = u * (sz * az) + v * (sz * bz) + w * (sz * cz);
        let t = t_scaled / det;
        let ok = !(neg & pos) & det.cmpne(zero) & t.cmpgt(zero) & t.cmple(Vec4::splat(hit.t));
        let mut mask = ok.bitmask() & ((1u32 << leaf.triangles) - 1);
        if mask != 0 {
            let (bu, bv) = (v / det, w / det);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                let (tl, prim) = (t[lane], leaf.prim[lane]);
                if tl < hit.t || (tl == hit.t && prim < hit.prim && hit.prim != tags::NONE) {
                    *hit = Hit { t: tl, prim, u: bu[lane], v: bv[lane], inst: tags::NONE };
                }
            }
        }
    }
    for i in leaf.others_first..leaf.others_first + leaf.others_count {
        intersect_prim(scene, b4.others[i as usize], ray, sh, hit);
    }
}

/// The ray's origin and reciprocal direction per axis in all four lanes,
/// and its watertight-test shear.
#[inline(always)]
fn splat_ray(ray: &Ray) -> ([Vec4; 3], [Vec4; 3], RayShear) {
    let inv = safe_inverse(ray.dir);
    let o = [Vec4::splat(ray.origin.x), Vec4::splat(ray.origin.y), Vec4::splat(ray.origin.z)];
    (o, [Vec4::splat(inv.x), Vec4::splat(inv.y), Vec4::splat(inv.z)], ray_shear(ray.dir))
}

/// Nearest hit (`any`: some hit) before `tmax`, nearest child first.
pub fn traverse_bvh4(scene: &SceneData, b4: &Bvh4, ray: &Ray, tmax: f32, any: bool) -> Hit {
    if any {
        return traverse_bvh4_any(scene, b4, ray, tmax);
    }
    let mut hit = Hit::miss(tmax);
    if b4.nodes.is_empty() {
        return hit;
    }
    let (o, inv, sh) = splat_ray(ray);
    // Entries: (child, leaf, entry distance); popped nearest first.
    let mut stack = NearStack::<BVH4_STACK>::new();
    let (mut child, mut leaf) = (0u32, 0u32);
    loop {
        if leaf != 0 {
            intersect_leaf(scene, b4, &b4.leaves[child as usize], ray, &sh, &mut hit);
        } else {
            let n = &b4.nodes[child as usize];
            let (near, mut mask) = enter4(n, &o, &inv, hit.t);
            if mask != 0 {
                // Push the entered children farthest first, then take the
                // nearest.
                let base = stack.height();
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    stack.push_sorted(base, (n.child[lane], n.leaf[lane], near[lane]));
                }
                (child, leaf) = stack.take_top();
                continue;
            }
        }
        // Pop the next entry that may still hold something closer.
        match stack.pop_closer(hit.t) {
            Some(next) => (child, leaf) = next,
            None => return hit,
        }
    }
}

/// Some hit before `tmax` (shadow rays): children in lane order, leaves
/// tested as soon as their box is entered, no sorting; the first hit ends it.
fn traverse_bvh4_any(scene: &SceneData, b4: &Bvh4, ray: &Ray, tmax: f32) -> Hit {
    let mut hit = Hit::miss(tmax);
    if b4.nodes.is_empty() {
        return hit;
    }
    let (o, inv, sh) = splat_ray(ray);
    let mut stack = [MaybeUninit::<u32>::uninit(); BVH4_STACK];
    let mut sp = 0usize;
    let mut node = 0u32;
    loop {
        let n = &b4.nodes[node as usize];
        let (_, mut mask) = enter4(n, &o, &inv, tmax);
        while mask != 0 {
            let lane = mask.trailing_zeros() as usize;
            mask &= mask - 1;
            if n.leaf[lane] != 0 {
                intersect_leaf(scene, b4, &b4.leaves[n.child[lane] as usize], ray, &sh, &mut hit);
                if hit.prim != tags::NONE {
                    return hit;
                }
            } else {
                stack[sp] = MaybeUninit::new(n.child[lane]);
                sp += 1;
            }
        }
        if sp == 0 {
            return hit;
        }
        sp -= 1;
        // SAFETY: entries below `sp` were written by the pushes above.
        node = unsafe { stack[sp].assume_init() };
    }
}
