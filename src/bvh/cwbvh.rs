//! Compressed wide BVH (CWBVH, Ylitie, Karras & Laine, "Efficient
//! Incoherent Ray Traversal on GPUs Through Compressed Wide BVHs", HPG 2017),
//! built by obvhs from the same pre-split BVH2 as [`super::build_bvh`].
//!
//! The GPU kernel traverses it by default (feature `BVH_CWBVH`,
//! `shaders/bvh/cwbvh.wgsl`, twin of [`traverse_cwbvh`] here): on lavapipe
//! it is about twice as fast as the BVH2, on the CPU the BVH2 wins
//! (docs/architecture.md has the figures). Each 80-byte node is uploaded as
//! `array<vec4<u32>, 5>`, the bytes of obvhs's `CwBvhNode` in order:
//!
//! | words | field |
//! |---|---|
//! | 0–2 | `p`: the node's quantisation origin (f32 x, y, z) |
//! | 3 | bytes `e[0..3]` (exponents: the quantisation step per axis is 2^(e−127)) and `imask` (bit i: child slot i is an inner node) |
//! | 4 | `child_base_idx`: index of the first child node (children are contiguous) |
//! | 5 | `primitive_base_idx`: first primitive reference of the leaf children |
//! | 6–7 | `child_meta[8]`: 0 = empty; inner: `0b001_11xxx` with xxx the slot + 24; leaf: unary primitive count in bits 5–7, offset in bits 0–4 |
//! | 8–19 | `child_{min,max}_{x,y,z}[8]`: quantised child boxes (min x, max x, min y, max y, min z, max z; 8 bytes each) |

use obvhs::cwbvh::bvh2_to_cwbvh::bvh2_to_cwbvh;
use obvhs::BvhBuildParams;

use crate::layout::{Sphere, Triangle};

#[derive(Debug, Clone)]
pub struct CwBvh {
    /// Nodes as 20 words each.
    pub nodes: Vec<[u32; 20]>,
    /// Global primitive ids (as in [`super::Bvh::prim_refs`]); in a
    /// two-level CWBVH also `nprims + k` for instance k.
    pub prim_refs: Vec<u32>,
    /// Per instance, the node of its object's root ([`build_cwbvh_levels`]);
    /// empty for a one-level CWBVH. The GPU reads it in the instance's
    /// record (`SceneData::aux_words_with`), in place of the BVH2 root.
    pub inst_roots: Vec<u32>,
    /// The scene's CSG records with each mesh solid's root here in place
    /// of its BVH2 root (what the GPU reads in the auxiliary words).
    pub csgs: Vec<crate::layout::Csg>,
}

/// Leaves hold at most 3 primitives (the CWBVH encoding's limit).
pub const MAX_PRIMS_PER_LEAF: u32 = 3;

pub fn build_cwbvh(triangles: &[Triangle], spheres: &[Sphere]) -> CwBvh {
    if triangles.is_empty() && spheres.is_empty() {
        return CwBvh { nodes: vec![[0; 20]], prim_refs: Vec::new(), inst_roots: Vec::new(), csgs: Vec::new() };
    }
    let params = BvhBuildParams::slow_build();
    let bvh2 = super::build_bvh2_presplit(triangles, spheres, &params);
    let cw = bvh2_to_cwbvh(&bvh2, MAX_PRIMS_PER_LEAF, true, false);
    let nodes = cw.nodes.iter().map(|n| bytemuck::cast::<_, [u32; 20]>(*n)).collect();
    CwBvh { nodes, prim_refs: cw.primitive_indices, inst_roots: Vec::new(), csgs: Vec::new() }
}

/// The CWBVH of a two-level BVH2 (`bvh`, from [`super::build_two_level`];
/// instance k's object root at `instances[k].root`, CSG solids in
/// `csgs`): the top level, each object's bottom level and each CSG mesh's
/// converted on their own and laid end to end (child and primitive
/// offsets shifted), the top level's root first. A top-level reference
/// `nprims + k` is instance k, walked from `inst_roots[k]` in its object
/// space; after the instances, CSG solid c, whose meshes' roots here are
/// in `csgs[c]`.
pub fn build_cwbvh_levels(bvh: &super::Bvh, triangles: &[Triangle], spheres: &[Sphere], instances: &[crate::layout::Instance], csgs: &[crate::layout::Csg]) -> CwBvh {
    if bvh.prim_refs.is_empty() {
        return CwBvh { nodes: vec![[0; 20]], prim_refs: Vec::new(), inst_roots: vec![0; instances.len()], csgs: csgs.to_vec() };
    }
    let mesh_leaves = |c: &crate::layout::Csg| (0..c.num_leaves as usize).map(|k| c.leaves[k]).filter(|l| l & tags::CSG_LEAF_SPHERE == 0).collect::<Vec<u32>>();
    let mut cw = CwBvh { nodes: Vec::new(), prim_refs: Vec::new(), inst_roots: Vec::new(), csgs: Vec::new() };
    let mut placed: Vec<(u32, u32)> = Vec::new();
    let mut level_roots: Vec<u32> = std::iter::once(0).chain(instances.iter().map(|i| i.root)).chain(csgs.iter().flat_map(mesh_leaves)).collect();
    level_roots.sort_unstable();
    level_roots.dedup();
    let ref_boxes = super::two_level::top_ref_boxes(bvh, instances, csgs);
    for r in level_roots {
        let level = bvh2_to_cwbvh(&single_leaves(bvh, r, triangles, spheres, &ref_boxes), MAX_PRIMS_PER_LEAF, true, false);
        let (node_off, ref_off) = (cw.nodes.len() as u32, cw.prim_refs.len() as u32);
        placed.push((r, node_off));
        cw.nodes.extend(level.nodes.iter().map(|n| {
            let mut d = bytemuck::cast::<_, [u32; 20]>(*n);
            d[4] += node_off;
            d[5] += ref_off;
            d
        }));
        cw.prim_refs.extend_from_slice(&level.primitive_indices);
    }
    // The top level's root (BVH2 node 0) is the first placed.
    debug_assert_eq!(placed[0], (0, 0));
    let at = |r: u32| placed[placed.binary_search_by_key(&r, |p| p.0).unwrap()].1;
    cw.inst_roots = instances.iter().map(|i| at(i.root)).collect();
    cw.csgs = csgs.to_vec();
    for c in &mut cw.csgs {
        for k in 0..c.num_leaves as usize {
            if c.leaves[k] & tags::CSG_LEAF_SPHERE == 0 {
                c.leaves[k] = at(c.leaves[k]);
            }
        }
    }
    cw
}

/// The subtree of `bvh` from node `root`, as the BVH2 that obvhs's CWBVH
/// conversion takes: children adjacent, root at 0, one primitive a leaf
/// (a leaf of several becomes a small tree of them, each boxed by its
/// primitive's box within the leaf's: an instance's or a CSG tree's is
/// `ref_boxes[r - primitives]`, so that a ray near one of a leaf's trees
/// does not meet the others).
/// The subtree ends at its leaves: a bottom level is reached through an
/// instance reference, not a node.
fn single_leaves(bvh: &super::Bvh, root: u32, triangles: &[Triangle], spheres: &[Sphere], ref_boxes: &[obvhs::aabb::Aabb]) -> obvhs::bvh2::Bvh2 {
    use obvhs::aabb::Aabb;
    use obvhs::bvh2::node::Bvh2Node;
    let boxed = |n: &crate::layout::BvhNode| Aabb::new(glam::Vec3A::from(n.min), glam::Vec3A::from(n.max));
    let ntri = triangles.len();
    let prim_box = |r: u32, leaf: &Aabb| -> Aabb {
        let b = match r as usize {
            i if i < ntri => super::triangle_aabb(&triangles[i]),
            i if i < ntri + spheres.len() => super::sphere_aabb(&spheres[i - ntri]),
            i => ref_boxes[i - ntri - spheres.len()],
        };
        // Pre-split references reach past their leaf's box: clip to it.
        Aabb::new(b.min.max(leaf.min), b.max.min(leaf.max))
    };
    let mut out = obvhs::bvh2::Bvh2 { uses_spatial_splits: true, ..Default::default() };
    let node = |aabb: Aabb, count: u32, first: u32| Bvh2Node { aabb, prim_count: count, first_index: first, ..Default::default() };
    out.nodes.push(node(Aabb::empty(), 0, 0));
    // (slot in out, what goes there): a node of `bvh`, or references
    // refs[a..b] of one of its leaves under the leaf's box.
    enum Job {
        Node(u32),
        Refs(usize, usize, Aabb),
    }
    let mut jobs = vec![(0usize, Job::Node(root))];
    while let Some((slot, job)) = jobs.pop() {
        let (a, b, leaf) = match job {
            Job::Node(i) => {
                let n = &bvh.nodes[i as usize];
                if n.count == 0 {
                    let c = out.nodes.len() as u32;
                    out.nodes[slot] = node(boxed(n), 0, c);
                    out.nodes.push(node(Aabb::empty(), 0, 0));
                    out.nodes.push(node(Aabb::empty(), 0, 0));
                    jobs.push((c as usize, Job::Node(n.first)));
                    jobs.push((c as usize + 1, Job::Node(n.first + 1)));
                    continue;
                }
                (n.first as usize, (n.first + n.count) as usize, boxed(n))
            }
            Job::Refs(a, b, leaf) => (a, b, leaf),
        };
        if b - a == 1 {
            let r = bvh.prim_refs[a];
            out.nodes[slot] = node(prim_box(r, &leaf), 1, out.primitive_indices.len() as u32);
            out.primitive_indices.push(r);
        } else {
            let mid = a + (b - a) / 2;
            let c = out.nodes.len() as u32;
            let mut bx = Aabb::empty();
            for &r in &bvh.prim_refs[a..b] {
                bx = bx.union(&prim_box(r, &leaf));
            }
            out.nodes[slot] = node(bx, 0, c);
            out.nodes.push(node(Aabb::empty(), 0, 0));
            out.nodes.push(node(Aabb::empty(), 0, 0));
            jobs.push((c as usize, Job::Refs(a, mid, leaf)));
            jobs.push((c as usize + 1, Job::Refs(mid, b, leaf)));
        }
    }
    out
}

// ---- Traversal: twin of shaders/bvh/cwbvh.wgsl, in 32-bit words.

use glam::Vec3;

use super::traverse::{intersect_prim_in, ray_to_object, safe_inverse, Hit, BOX_EXIT_SCALE, BOX_TIE_SCALE};
use crate::geometry::csg::Crossings;
use crate::geometry::triangle::ray_shear;
use crate::geometry::Ray;
use crate::layout::tags;
use crate::scene_data::SceneData;

pub const CW_STACK_SIZE: usize = 32;

#[inline(always)]
fn cw_byte(lo: u32, hi: u32, i: u32) -> u32 {
    ((if i >= 4 { hi } else { lo }) >> ((i & 3) * 8)) & 0xff
}

#[inline(always)]
fn cw_intersect_node(d: &[u32; 20], origin: Vec3, inv: Vec3, tmax: f32, oct_inv4: u32) -> u32 {
    let p = Vec3::new(f32::from_bits(d[0]), f32::from_bits(d[1]), f32::from_bits(d[2]));
    let e = d[3];
    let ext = Vec3::new(f32::from_bits((e & 0xff) << 23), f32::from_bits(((e >> 8) & 0xff) << 23), f32::from_bits(((e >> 16) & 0xff) << 23));
    let adj_inv = ext * inv;
    let adj_o = (p - origin) * inv;
    // The slab distances q·adj_inv + adj_o cancel when the ray starts near
    // a node plane, so their rounding error is bounded absolutely, not
    // relative to t: widen each slab by that bound (once per node).
    let err = (adj_inv.abs() * 255.0 + adj_o.abs()) * CW_SLAB_ERROR;
    let mut child_bits = [0u32; 2];
    let mut bit_index = [0u32; 2];
    for h in 0..2 {
        let m = d[6 + h];
        let is_inner = (m & (m << 1)) & 0x1010_1010;
        let inner_mask = (is_inner >> 4).wrapping_mul(0xff);
        bit_index[h] = (m ^ (oct_inv4 & inner_mask)) & 0x1f1f_1f1f;
        child_bits[h] = (m >> 5) & 0x0707_0707;
    }
    let neg = [inv.x < 0.0, inv.y < 0.0, inv.z < 0.0];
    let mut hit = 0u32;
    for c in 0..8u32 {
        let lo = [cw_byte(d[8], d[9], c), cw_byte(d[12], d[13], c), cw_byte(d[16], d[17], c)];
        let hi = [cw_byte(d[10], d[11], c), cw_byte(d[14], d[15], c), cw_byte(d[18], d[19], c)];
        let q = |k: usize, far: bool| (if neg[k] != far { hi[k] } else { lo[k] }) as f32;
        let t0 = Vec3::new(q(0, false), q(1, false), q(2, false)) * adj_inv + adj_o;
        let t1 = Vec3::new(q(0, true), q(1, true), q(2, true)) * adj_inv + adj_o;
        let (t0, t1) = (t0 - err, t1 + err);
        let tnear = t0.x.max(t0.y).max(t0.z.max(0.0));
        let tfar = (t1.x.min(t1.y).min(t1.z) * BOX_EXIT_SCALE).min(tmax * BOX_TIE_SCALE);
        if tnear <= tfar {
            let h = (c / 4) as usize;
            let sh = (c & 3) * 8;
            hit |= ((child_bits[h] >> sh) & 0xff) << ((bit_index[h] >> sh) & 0xff);
        }
    }
    hit
}

/// Relative error bound of a slab distance q·adj_inv + adj_o (2γ₄, ε = 2⁻²⁴:
/// the subtraction, the products, the reciprocal and the sum), applied to
/// |q·adj_inv| + |adj_o| ≤ 255·|adj_inv| + |adj_o|.
pub const CW_SLAB_ERROR: f32 = 2.0 * (4.0 * 5.960_464_5e-8 / (1.0 - 4.0 * 5.960_464_5e-8));

/// One step of a walk ([`traverse_cwbvh`], [`cw_walk_solid`]): the
/// nearest node of `current`'s group of entered inner children (the rest
/// of the group pushed on `stack`), whose entered inner children become
/// the group; returns its entered leaf children's references (first slot,
/// unary bits), none when the group was empty. WGSL: `cw_step`.
#[inline(always)]
#[allow(clippy::too_many_arguments)]
fn cw_step(cw: &CwBvh, current: &mut (u32, u32), stack: &mut [(u32, u32); CW_STACK_SIZE], sp: &mut usize, origin: Vec3, inv: Vec3, t: f32, oct_inv4: u32) -> (u32, u32) {
    let hits_imask = current.1;
    if hits_imask & 0xff00_0000 == 0 {
        *current = (0, 0);
        return (0, 0);
    }
    let offset = 31 - hits_imask.leading_zeros();
    current.1 &= !(1 << offset);
    if current.1 & 0xff00_0000 != 0 && *sp < CW_STACK_SIZE {
        stack[*sp] = *current;
        *sp += 1;
    }
    let slot = (offset - 24) ^ (oct_inv4 & 0xff);
    let relative = (hits_imask & !(0xffff_ffffu32 << slot)).count_ones();
    let d = &cw.nodes[(current.0 + relative) as usize];
    let hitmask = cw_intersect_node(d, origin, inv, t, oct_inv4);
    *current = (d[4], (hitmask & 0xff00_0000) | (d[3] >> 24));
    (d[5], hitmask & 0x00ff_ffff)
}

/// The ray's octant, as the node's child order wants it (per byte).
#[inline(always)]
fn octant_inv4(dir: Vec3) -> u32 {
    (if dir.x < 0.0 { 0 } else { 0x0404_0404 }) | (if dir.y < 0.0 { 0 } else { 0x0202_0202 }) | (if dir.z < 0.0 { 0 } else { 0x0101_0101 })
}

/// CSG references that [`traverse_cwbvh`] gathers before it intersects
/// them (`csg_pending` in shaders/bvh/cwbvh.wgsl, whose `CSG_PENDING`
/// equals this: tests/suite/layout.rs checks it).
pub const CSG_PENDING: u32 = 4;

/// Nearest (or, with `any`, first) hit through the CWBVH of `scene`.
///
/// Two levels in one loop (no recursion, as in WGSL): a top-level leaf's
/// reference to instance k saves the top level's place (its next nodes,
/// its leaf's other references, its stack depth), carries the ray to
/// object space and walks the object from `inst_roots[k]` on the same
/// stack; when the object's part of the stack is spent, the top level
/// resumes where it was.
pub fn traverse_cwbvh(scene: &SceneData, cw: &CwBvh, world: &Ray, tmax: f32, any: bool) -> Hit {
    let mut hit = Hit::miss(tmax);
    if cw.prim_refs.is_empty() {
        return hit;
    }
    let nprims = (scene.triangles.len() + scene.spheres.len()) as u32;
    let ninst = scene.instances.len() as u32;
    let mut ray = *world;
    let mut inv = Vec3::from(safe_inverse(ray.dir));
    let mut sh = ray_shear(ray.dir);
    let mut oct_inv4 = octant_inv4(ray.dir);
    let mut stack = [(0u32, 0u32); CW_STACK_SIZE];
    let mut sp = 0usize;
    let mut current = (0u32, 0x8000_0000u32);
    let mut prims = (0u32, 0u32);
    // The instance walked (NONE: the top level) and the top level's place.
    let mut inst = tags::NONE;
    let (mut top_sp, mut top_current, mut top_prims) = (0usize, (0u32, 0u32), (0u32, 0u32));
    // The CSG references met, intersected after the walk or when
    // CSG_PENDING have gathered (then the walk resumes where it was): the
    // kernel keeps the crossing loop out of its traversal loop.
    let mut pending = [0u32; CSG_PENDING as usize];
    let mut npending = 0usize;
    // Walks until the list is full or the walk is done, then intersects.
    loop {
        loop {
            while prims.1 != 0 {
                let local = 31 - prims.1.leading_zeros();
                prims.1 &= !(1 << local);
                let r = cw.prim_refs[(prims.0 + local) as usize];
                if r >= nprims + ninst {
                    // A CSG solid (top level only): its crossings walk its
                    // meshes here too, after the walk.
                    pending[npending] = r - nprims - ninst;
                    npending += 1;
                    if npending == pending.len() {
                        break;
                    }
                    continue;
                }
                if r >= nprims {
                    let k = r - nprims;
                    (top_sp, top_current, top_prims) = (sp, current, prims);
                    inst = k;
                    ray = ray_to_object(scene, k, world);
                    inv = Vec3::from(safe_inverse(ray.dir));
                    sh = ray_shear(ray.dir);
                    oct_inv4 = octant_inv4(ray.dir);
                    current = (cw.inst_roots[k as usize], 0x8000_0000);
                    break;
                }
                intersect_prim_in(scene, r, inst, &ray, &sh, &mut hit);
                if any && hit.prim != tags::NONE {
                    return hit;
                }
            }
            if npending == pending.len() {
                break;
            }
            prims = cw_step(cw, &mut current, &mut stack, &mut sp, ray.origin, inv, hit.t, oct_inv4);
            if prims.1 == 0 && current.1 & 0xff00_0000 == 0 {
                if inst != tags::NONE && sp == top_sp {
                    // The object is done: back to the top level.
                    inst = tags::NONE;
                    ray = *world;
                    inv = Vec3::from(safe_inverse(ray.dir));
                    sh = ray_shear(ray.dir);
                    oct_inv4 = octant_inv4(ray.dir);
                    (current, prims) = (top_current, top_prims);
                    continue;
                }
                if sp == 0 {
                    break;
                }
                sp -= 1;
                current = stack[sp];
            }
        }
        let full = npending == pending.len();
        for &c in &pending[..npending] {
            crate::geometry::csg::intersect_csg(scene, c, world, &mut hit, Crossings::Cw(cw));
            if any && hit.prim != tags::NONE {
                return hit;
            }
        }
        npending = 0;
        if !full {
            return hit;
        }
    }
}

/// The nearest hit of `test` among the references of the CWBVH subtree
/// from node `root` (a CSG mesh's: its next crossing), the walk of
/// [`traverse_cwbvh`] on one level; `test(reference)` tries one and
/// returns the distance to cull against from then on. Twin of the
/// `BVH_CWBVH` walk of `csg_next_crossings` (shaders/geometry/csg.wgsl).
pub(crate) fn cw_walk_solid(cw: &CwBvh, root: u32, ray: &Ray, mut t: f32, test: &mut dyn FnMut(u32) -> f32) {
    let inv = Vec3::from(safe_inverse(ray.dir));
    let oct_inv4 = octant_inv4(ray.dir);
    let mut stack = [(0u32, 0u32); CW_STACK_SIZE];
    let mut sp = 0usize;
    let mut current = (root, 0x8000_0000u32);
    let mut prims = (0u32, 0u32);
    loop {
        while prims.1 != 0 {
            let local = 31 - prims.1.leading_zeros();
            prims.1 &= !(1 << local);
            t = test(cw.prim_refs[(prims.0 + local) as usize]);
        }
        prims = cw_step(cw, &mut current, &mut stack, &mut sp, ray.origin, inv, t, oct_inv4);
        if prims.1 == 0 && current.1 & 0xff00_0000 == 0 {
            if sp == 0 {
                break;
            }
            sp -= 1;
            current = stack[sp];
        }
    }
}
