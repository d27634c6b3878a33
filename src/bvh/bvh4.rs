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
use super::Bvh;
use crate::geometry::triangle::ray_shear;
use crate::geometry::Ray;
use crate::layout::{tags, BvhNode};
use crate::scene_data::SceneData;

/// Four child boxes, lane k for child k. An empty lane has min = max = +inf,
/// which no ray enters (its slabs are both at +inf or both at -inf).
#[derive(Clone, Copy, Debug)]
pub struct Bvh4Node {
    pub min: [Vec4; 3],
    pub max: [Vec4; 3],
    /// Per lane: the child node's index, or a leaf's first `prim_refs` index.
    pub child: [u32; 4],
    /// Per lane: 0 for an inner node, else the leaf's primitive count.
    pub count: [u32; 4],
}

/// Traversal stack depth. Each node pushes at most three entries, so this
/// holds any BVH4 of depth ≤ 85; a deeper one falls back to the BVH2.
pub const BVH4_STACK: usize = 256;

#[derive(Clone, Debug)]
pub struct Bvh4 {
    pub nodes: Vec<Bvh4Node>,
    /// Depth of the deepest node (root = 1).
    pub depth: u32,
}

impl Bvh4 {
    /// Folds `bvh` (whose inner nodes keep their children at `first` and
    /// `first + 1`) into four-wide nodes: each node opens its largest inner
    /// child (by surface area) until it has four. Leaves keep their
    /// primitives, in the BVH2's order. `None` for an empty scene or one too
    /// deep for [`BVH4_STACK`] (the BVH2 then serves).
    pub fn from_bvh2(bvh: &Bvh) -> Option<Bvh4> {
        if bvh.prim_refs.is_empty() {
            return None;
        }
        let mut out = Bvh4 { nodes: Vec::with_capacity(bvh.nodes.len() / 2 + 1), depth: 0 };
        out.fold(bvh, 0, 1);
        (out.depth as usize * 3 + 1 <= BVH4_STACK).then_some(out)
    }

    fn fold(&mut self, bvh: &Bvh, root: u32, depth: u32) -> u32 {
        self.depth = self.depth.max(depth);
        let n = &bvh.nodes[root as usize];
        let mut kids: Vec<u32> = if n.count > 0 { vec![root] } else { vec![n.first, n.first + 1] };
        while kids.len() < 4 {
            let open = kids
                .iter()
                .enumerate()
                .filter(|(_, &k)| bvh.nodes[k as usize].count == 0)
                .max_by(|a, b| half_area(&bvh.nodes[*a.1 as usize]).total_cmp(&half_area(&bvh.nodes[*b.1 as usize])));
            let Some((i, &k)) = open else { break };
            let first = bvh.nodes[k as usize].first;
            kids.splice(i..=i, [first, first + 1]);
        }
        let me = self.nodes.len() as u32;
        let inf = Vec4::splat(f32::INFINITY);
        self.nodes.push(Bvh4Node { min: [inf; 3], max: [inf; 3], child: [tags::NONE; 4], count: [0; 4] });
        for (lane, &k) in kids.iter().enumerate() {
            let c = &bvh.nodes[k as usize];
            let (child, count) = if c.count > 0 { (c.first, c.count) } else { (self.fold(bvh, k, depth + 1), 0) };
            let node = &mut self.nodes[me as usize];
            for axis in 0..3 {
                node.min[axis][lane] = c.min[axis];
                node.max[axis][lane] = c.max[axis];
            }
            node.child[lane] = child;
            node.count[lane] = count;
        }
        me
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

/// Stack entry `i`, below the stack pointer (so written).
#[inline(always)]
fn entry(stack: &[MaybeUninit<(u32, u32, f32)>; BVH4_STACK], i: usize) -> (u32, u32, f32) {
    // SAFETY: callers read only indices below `sp`, each written by a push.
    unsafe { stack[i].assume_init() }
}

/// Nearest hit (`any`: some hit) before `tmax`, nearest child first.
pub fn traverse_bvh4(scene: &SceneData, b4: &Bvh4, ray: &Ray, tmax: f32, any: bool) -> Hit {
    let mut hit = Hit { t: tmax, prim: tags::NONE, u: 0.0, v: 0.0 };
    if b4.nodes.is_empty() {
        return hit;
    }
    let refs = &scene.bvh.prim_refs;
    let inv3 = safe_inverse(ray.dir);
    let sh = ray_shear(ray.dir);
    let o = [Vec4::splat(ray.origin.x), Vec4::splat(ray.origin.y), Vec4::splat(ray.origin.z)];
    let inv = [Vec4::splat(inv3.x), Vec4::splat(inv3.y), Vec4::splat(inv3.z)];
    // Entries: (child, count, entry distance); popped nearest first. Not
    // zeroed (3 KiB a ray: a memset took a tenth of the render); entries
    // below `sp` are always written.
    let mut stack = [MaybeUninit::<(u32, u32, f32)>::uninit(); BVH4_STACK];
    let mut sp = 0usize;
    let (mut child, mut count) = (0u32, 0u32);
    loop {
        if count > 0 {
            for i in child..child + count {
                intersect_prim(scene, refs[i as usize], ray, &sh, &mut hit);
            }
            if any && hit.prim != tags::NONE {
                return hit;
            }
        } else {
            let n = &b4.nodes[child as usize];
            let (near, mut mask) = enter4(n, &o, &inv, hit.t);
            if mask != 0 {
                // Push the entered children farthest first (at most four:
                // insertion into the stack's top), then take the nearest.
                let base = sp;
                while mask != 0 {
                    let lane = mask.trailing_zeros() as usize;
                    mask &= mask - 1;
                    let e = (n.child[lane], n.count[lane], near[lane]);
                    let mut j = sp;
                    while j > base && entry(&stack, j - 1).2 < e.2 {
                        stack[j] = stack[j - 1];
                        j -= 1;
                    }
                    stack[j] = MaybeUninit::new(e);
                    sp += 1;
                }
                sp -= 1;
                (child, count, _) = entry(&stack, sp);
                continue;
            }
        }
        // Pop the next entry that may still hold something closer.
        loop {
            if sp == 0 {
                return hit;
            }
            sp -= 1;
            let e = entry(&stack, sp);
            if e.2 <= hit.t * BOX_TIE_SCALE {
                (child, count) = (e.0, e.1);
                break;
            }
        }
    }
}
