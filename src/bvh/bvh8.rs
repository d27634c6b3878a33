//! An eight-wide BVH for the CPU backend on x86-64 processors with AVX2: the
//! scene's BVH2 folded until each node holds eight child boxes, which one ray
//! tests with one 256-bit instruction per slab (as Embree's BVH8 and obvhs's
//! own CPU traversal do), and leaves of up to eight triangles tested in eight
//! lanes at once. Chosen at run time (`is_x86_feature_detected!`), so a
//! user needs no build flag; elsewhere the BVH4 (`bvh4.rs`) serves.
//!
//! Same hit rule and same primitive arithmetic as `traverse.rs` and the
//! BVH4: each lane of the leaf test computes exactly what
//! `intersect_triangle` computes (separate multiplies and adds, no FMA:
//! Rust never fuses them, and the intrinsics below are plain `mul`/`add`),
//! so the closest hit, and the image, stay the same bits.

use super::traverse::{intersect_prim, safe_inverse, Hit, BOX_EXIT_SCALE, BOX_TIE_SCALE};
use super::near_stack::NearStack;
use super::huge_pages::PageArray;
use super::Bvh;
use crate::geometry::triangle::{ray_shear, shear_axes, RayShear};
use crate::geometry::Ray;
use crate::layout::{tags, Triangle};
use crate::scene_data::SceneData;

/// Lanes of a node and of a leaf.
pub const WIDTH: usize = 8;

/// A BVH2 subtree with at most this many primitive references becomes one
/// leaf.
pub const LEAF8_PRIMS: usize = 8;

/// Traversal stack depth: a node pushes at most eight entries (seven net),
/// so this holds any BVH8 of depth ≤ 64; a deeper one is not built.
pub const BVH8_STACK: usize = 512;

/// Eight child boxes, lane k for child k. An empty lane has min = max =
/// +inf, which no ray enters.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Bvh8Node {
    pub min: [[f32; WIDTH]; 3],
    pub max: [[f32; WIDTH]; 3],
    /// Per lane: the child node's index, or a leaf word ([`leaf_word`]:
    /// the leaf's index in `leaves`, its triangle count and whether it has
    /// other primitives), so that the leaf itself holds only what its test
    /// reads.
    pub child: [u32; WIDTH],
    /// Bit k set: lane k is a leaf.
    pub leaf_mask: u32,
}

/// Up to eight triangles with their corners in lanes (`v[corner][axis]`)
/// and their primitive ids: 320 bytes, five cache lines.
#[derive(Clone, Copy, Debug)]
#[repr(C, align(64))]
pub struct Leaf8 {
    pub v: [[[f32; WIDTH]; 3]; 3],
    pub prim: [u32; WIDTH],
}

const _: () = assert!(std::mem::size_of::<Leaf8>() == 320 && std::mem::size_of::<Bvh8Node>() == 256);

/// A leaf word: bits 0..27 the leaf's index, 27..31 its triangle count
/// (0..=8), bit 31 set when it also has other primitives (spheres, disks:
/// `Bvh8::leaf_others`).
const LEAF_INDEX_BITS: u32 = 27;
const LEAF_OTHERS: u32 = 1 << 31;

fn leaf_word(index: u32, triangles: u32, others: bool) -> u32 {
    index | triangles << LEAF_INDEX_BITS | if others { LEAF_OTHERS } else { 0 }
}

#[inline(always)]
fn leaf_index(word: u32) -> usize {
    (word & ((1 << LEAF_INDEX_BITS) - 1)) as usize
}

#[inline(always)]
fn leaf_triangles(word: u32) -> u32 {
    (word >> LEAF_INDEX_BITS) & 0xf
}

#[derive(Clone, Debug)]
pub struct Bvh8 {
    /// In huge pages where the system allows (`huge_pages.rs`).
    pub nodes: PageArray<Bvh8Node>,
    pub leaves: PageArray<Leaf8>,
    pub others: Vec<u32>,
    /// Per leaf: its other primitives, `others[first .. first + count]`.
    pub leaf_others: Vec<(u32, u32)>,
    /// Per instance: the BVH8 node of its object's bottom level (the
    /// two-level BVH2's bottoms folded like the top; `two_level.rs`).
    pub inst_roots: Vec<u32>,
    pub depth: u32,
    /// Too large for a core's cache ([`PREFETCH_BYTES`]): the traversal
    /// asks for each entered child's lines ahead of its visit.
    pub prefetch: bool,
}

/// Nodes and leaves above this many bytes are prefetched (a 2 MiB L2 holds
/// them below it, and prefetching them only costs instructions).
pub const PREFETCH_BYTES: usize = 1 << 20;

/// True when this processor runs the AVX2 traversal (and the packet
/// driver's AVX2 stages, whose sine and cosine also use FMA: every
/// processor with AVX2 but a few early ones has it), unless `LIAR_NO_AVX2`
/// is set. Checked once.
pub fn available() -> bool {
    static AVX2: std::sync::OnceLock<bool> = std::sync::OnceLock::new();
    *AVX2.get_or_init(|| {
        #[cfg(target_arch = "x86_64")]
        {
            std::arch::is_x86_feature_detected!("avx2") && std::arch::is_x86_feature_detected!("fma") && std::env::var_os("LIAR_NO_AVX2").is_none()
        }
        #[cfg(not(target_arch = "x86_64"))]
        {
            false
        }
    })
}

/// The BVH8 while [`Bvh8::from_bvh2`] folds it.
struct Build {
    nodes: Vec<Bvh8Node>,
    leaves: Vec<Leaf8>,
    others: Vec<u32>,
    leaf_others: Vec<(u32, u32)>,
    depth: u32,
}

impl Bvh8 {
    /// Folds `bvh` into eight-wide nodes (as `Bvh4::from_bvh2` folds it
    /// into four-wide ones). `None` for an empty scene or one too deep.
    pub fn from_bvh2(bvh: &Bvh, triangles: &[Triangle]) -> Option<Bvh8> {
        Self::from_levels(bvh, triangles, u32::MAX, &[])
    }

    /// [`Bvh8::from_bvh2`] of a two-level BVH2: the top level from node 0
    /// and each instance's bottom level from its root `inst_roots[k]` (a
    /// BVH2 node; objects placed several times are folded once). Top-level
    /// references from `nprims` on (instances, CSG solids) get wide leaves
    /// of their own.
    pub fn from_levels(bvh: &Bvh, triangles: &[Triangle], nprims: u32, inst_roots: &[u32]) -> Option<Bvh8> {
        if bvh.prim_refs.is_empty() {
            return None;
        }
        let mut roots: Vec<u32> = inst_roots.to_vec();
        roots.sort_unstable();
        roots.dedup();
        let refs = super::bvh4::count_refs_from(bvh, &[&[0], roots.as_slice()].concat(), nprims, LEAF8_PRIMS as u32);
        let mut b = Build { nodes: Vec::with_capacity(bvh.nodes.len() / 8 + 1), leaves: Vec::new(), others: Vec::new(), leaf_others: Vec::new(), depth: 0 };
        b.fold(bvh, &refs, triangles, 0, 1);
        let folded: Vec<(u32, u32)> = roots.iter().map(|&r| (r, b.fold(bvh, &refs, triangles, r, 1))).collect();
        let inst_roots = inst_roots.iter().map(|r| folded.iter().find(|f| f.0 == *r).expect("folded above").1).collect();
        if b.leaves.len() >= 1 << LEAF_INDEX_BITS || b.depth as usize * WIDTH > BVH8_STACK {
            return None;
        }
        let prefetch = b.nodes.len() * std::mem::size_of::<Bvh8Node>() + b.leaves.len() * std::mem::size_of::<Leaf8>() > PREFETCH_BYTES;
        Some(Bvh8 {
            nodes: PageArray::new(&b.nodes),
            leaves: PageArray::new(&b.leaves),
            others: b.others,
            leaf_others: b.leaf_others,
            inst_roots,
            depth: b.depth,
            prefetch,
        })
    }
}

impl Build {
    fn fold(&mut self, bvh: &Bvh, refs: &[u32], triangles: &[Triangle], root: u32, depth: u32) -> u32 {
        self.depth = self.depth.max(depth);
        let kids = super::bvh4::open_children(bvh, refs, root, WIDTH, LEAF8_PRIMS);
        let me = self.nodes.len() as u32;
        let inf = [f32::INFINITY; WIDTH];
        self.nodes.push(Bvh8Node {
            min: [inf; 3],
            max: [inf; 3],
            child: [tags::NONE; WIDTH],
            leaf_mask: 0,
        });
        for (lane, &k) in kids.iter().enumerate() {
            let c = bvh.nodes[k as usize];
            let is_leaf = refs[k as usize] as usize <= LEAF8_PRIMS;
            let child = if is_leaf {
                self.make_leaf(bvh, triangles, k)
            } else {
                self.fold(bvh, refs, triangles, k, depth + 1)
            };
            let node = &mut self.nodes[me as usize];
            for axis in 0..3 {
                node.min[axis][lane] = c.min[axis];
                node.max[axis][lane] = c.max[axis];
            }
            node.child[lane] = child;
            node.leaf_mask |= (is_leaf as u32) << lane;
        }
        me
    }

    fn make_leaf(&mut self, bvh: &Bvh, triangles: &[Triangle], k: u32) -> u32 {
        let others_first = self.others.len() as u32;
        let tris = super::bvh4::leaf_prims(bvh, triangles, k, &mut self.others);
        let inf = [f32::INFINITY; WIDTH];
        let others_count = self.others.len() as u32 - others_first;
        let word = leaf_word(self.leaves.len() as u32, tris.len() as u32, others_count > 0);
        let mut leaf = Leaf8 { v: [[inf; 3]; 3], prim: [tags::NONE; WIDTH] };
        for (lane, (p, corners)) in tris.into_iter().enumerate() {
            leaf.prim[lane] = p;
            for (corner, q) in corners.iter().enumerate() {
                for (axis, &x) in q.iter().enumerate() {
                    leaf.v[corner][axis][lane] = x;
                }
            }
        }
        self.leaves.push(leaf);
        self.leaf_others.push((others_first, others_count));
        word
    }
}

/// Nearest hit (`any`: some hit, its t and primitive, no barycentrics)
/// before `tmax`. Only call when [`available`] said yes.
pub fn traverse_bvh8(scene: &SceneData, b8: &Bvh8, ray: &Ray, tmax: f32, any: bool) -> Hit {
    #[cfg(target_arch = "x86_64")]
    {
        debug_assert!(available());
        // SAFETY: `available()` checked that the processor has AVX2 before
        // the BVH8 was chosen (SceneData only builds one then).
        unsafe {
            if any {
                avx2::traverse_any(scene, b8, ray, tmax)
            } else {
                avx2::traverse_closest(scene, b8, ray, tmax)
            }
        }
    }
    #[cfg(not(target_arch = "x86_64"))]
    {
        let _ = (scene, b8, ray, tmax, any);
        unreachable!("the BVH8 is only built on x86-64")
    }
}

#[cfg(target_arch = "x86_64")]
mod avx2 {
    use super::*;
    use std::arch::x86_64::*;
    use std::mem::MaybeUninit;

    struct Ray8 {
        o: [__m256; 3],
        inv: [__m256; 3],
        sh: RayShear,
    }

    /// The ray's reciprocal direction (`safe_inverse`) and shear
    /// (`ray_shear`) from one eight-wide division: the same quotients.
    #[inline]
    #[target_feature(enable = "avx2")]
    fn splat_ray(ray: &Ray) -> Ray8 {
        let d = ray.dir.to_array();
        let (kx, ky, kz) = shear_axes(ray.dir);
        let num = [1.0, 1.0, 1.0, d[kx], d[ky], 1.0, 1.0, 1.0];
        let den = [d[0], d[1], d[2], d[kz], d[kz], d[kz], 1.0, 1.0];
        let mut q = [0.0f32; WIDTH];
        // SAFETY: eight f32 each (unaligned loads and store).
        unsafe { _mm256_storeu_ps(q.as_mut_ptr(), _mm256_div_ps(_mm256_loadu_ps(num.as_ptr()), _mm256_loadu_ps(den.as_ptr()))) };
        let inv = |k: usize| if d[k].abs() < 1e-30 { if d[k].is_sign_negative() { -1e30 } else { 1e30 } } else { q[k] };
        let sh = RayShear { kx, ky, kz, sx: q[3], sy: q[4], sz: q[5] };
        debug_assert_eq!(sh.sx.to_bits(), ray_shear(ray.dir).sx.to_bits());
        debug_assert_eq!(inv(0).to_bits(), safe_inverse(ray.dir).x.to_bits());
        Ray8 {
            o: [_mm256_set1_ps(ray.origin.x), _mm256_set1_ps(ray.origin.y), _mm256_set1_ps(ray.origin.z)],
            inv: [_mm256_set1_ps(inv(0)), _mm256_set1_ps(inv(1)), _mm256_set1_ps(inv(2))],
            sh,
        }
    }

    #[inline]
    #[target_feature(enable = "avx2")]
    fn load(a: &[f32; WIDTH]) -> __m256 {
        // SAFETY: eight f32 (unaligned load).
        unsafe { _mm256_loadu_ps(a.as_ptr()) }
    }

    /// The BVH4's slab test (`enter4`), eight lanes: the same operations in
    /// the same order (min/max with the same operand order, so NaN lanes
    /// resolve the same way).
    #[inline]
    #[target_feature(enable = "avx2")]
    fn enter8(n: &Bvh8Node, r: &Ray8, tmax: f32) -> (__m256, u32) {
        let t0x = _mm256_mul_ps(_mm256_sub_ps(load(&n.min[0]), r.o[0]), r.inv[0]);
        let t1x = _mm256_mul_ps(_mm256_sub_ps(load(&n.max[0]), r.o[0]), r.inv[0]);
        let t0y = _mm256_mul_ps(_mm256_sub_ps(load(&n.min[1]), r.o[1]), r.inv[1]);
        let t1y = _mm256_mul_ps(_mm256_sub_ps(load(&n.max[1]), r.o[1]), r.inv[1]);
        let t0z = _mm256_mul_ps(_mm256_sub_ps(load(&n.min[2]), r.o[2]), r.inv[2]);
        let t1z = _mm256_mul_ps(_mm256_sub_ps(load(&n.max[2]), r.o[2]), r.inv[2]);
        let near = _mm256_max_ps(
            _mm256_max_ps(_mm256_min_ps(t0x, t1x), _mm256_min_ps(t0y, t1y)),
            _mm256_max_ps(_mm256_min_ps(t0z, t1z), _mm256_setzero_ps()),
        );
        let far = _mm256_mul_ps(
            _mm256_min_ps(_mm256_min_ps(_mm256_max_ps(t0x, t1x), _mm256_max_ps(t0y, t1y)), _mm256_max_ps(t0z, t1z)),
            _mm256_set1_ps(BOX_EXIT_SCALE),
        );
        let far = _mm256_min_ps(far, _mm256_set1_ps((tmax * BOX_TIE_SCALE).min(f32::MAX)));
        (near, _mm256_movemask_ps(_mm256_cmp_ps::<_CMP_LE_OQ>(near, far)) as u32)
    }

    /// The leaf's triangles eight at a time, lane k the exact arithmetic of
    /// `intersect_triangle` for triangle k; hits merged in lane order by
    /// the (t, primitive id) rule; then the other primitives one by one.
    /// `ANY` (shadow rays): some triangle before `hit.t` (a miss so far)
    /// ends it, with no barycentrics and no merging; the same triangles
    /// count as hits as in the closest-hit test. (One copy per traversal
    /// loop, each with one call site, so that both are inlined.)
    #[inline]
    #[target_feature(enable = "avx2")]
    fn intersect_leaf<const ANY: bool>(scene: &SceneData, b8: &Bvh8, word: u32, inst: u32, ray: &Ray, r: &Ray8, hit: &mut Hit) {
        let leaf = &b8.leaves[leaf_index(word)];
        let triangles = leaf_triangles(word);
        if triangles > 0 {
            let sh = &r.sh;
            let (kx, ky, kz) = (sh.kx, sh.ky, sh.kz);
            let (sx, sy, sz) = (_mm256_set1_ps(sh.sx), _mm256_set1_ps(sh.sy), _mm256_set1_ps(sh.sz));
            let rel = |corner: usize, k: usize| _mm256_sub_ps(load(&leaf.v[corner][k]), r.o[k]);
            let (az, bz, cz) = (rel(0, kz), rel(1, kz), rel(2, kz));
            let (ax, ay) = (_mm256_sub_ps(rel(0, kx), _mm256_mul_ps(sx, az)), _mm256_sub_ps(rel(0, ky), _mm256_mul_ps(sy, az)));
            let (bx, by) = (_mm256_sub_ps(rel(1, kx), _mm256_mul_ps(sx, bz)), _mm256_sub_ps(rel(1, ky), _mm256_mul_ps(sy, bz)));
            let (cx, cy) = (_mm256_sub_ps(rel(2, kx), _mm256_mul_ps(sx, cz)), _mm256_sub_ps(rel(2, ky), _mm256_mul_ps(sy, cz)));
            let u = _mm256_sub_ps(_mm256_mul_ps(cx, by), _mm256_mul_ps(cy, bx));
            let v = _mm256_sub_ps(_mm256_mul_ps(ax, cy), _mm256_mul_ps(ay, cx));
            let w = _mm256_sub_ps(_mm256_mul_ps(bx, ay), _mm256_mul_ps(by, ax));
            let zero = _mm256_setzero_ps();
            let lt = |a| _mm256_cmp_ps::<_CMP_LT_OQ>(a, zero);
            let gt = |a| _mm256_cmp_ps::<_CMP_GT_OQ>(a, zero);
            let neg = _mm256_or_ps(_mm256_or_ps(lt(u), lt(v)), lt(w));
            let pos = _mm256_or_ps(_mm256_or_ps(gt(u), gt(v)), gt(w));
            let det = _mm256_add_ps(_mm256_add_ps(u, v), w);
            // The inside test first: most leaves are missed by every
            // triangle, and then the division is not needed.
            let inside = _mm256_andnot_ps(_mm256_and_ps(neg, pos), _mm256_cmp_ps::<_CMP_NEQ_UQ>(det, zero));
            let lanes = (1u32 << triangles) - 1;
            let mut mask = _mm256_movemask_ps(inside) as u32 & lanes;
            if mask != 0 {
                let t_scaled = _mm256_add_ps(
                    _mm256_add_ps(_mm256_mul_ps(u, _mm256_mul_ps(sz, az)), _mm256_mul_ps(v, _mm256_mul_ps(sz, bz))),
                    _mm256_mul_ps(w, _mm256_mul_ps(sz, cz)),
                );
                let t = _mm256_div_ps(t_scaled, det);
                if ANY {
                    // The closest-hit rule takes t < hit.t while nothing is
                    // hit yet (t = hit.t = tmax only breaks ties between hits).
                    let ok = _mm256_and_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(t, zero), _mm256_cmp_ps::<_CMP_LT_OQ>(t, _mm256_set1_ps(hit.t)));
                    let m = mask & _mm256_movemask_ps(ok) as u32;
                    if m != 0 && hit.prim == tags::NONE {
                        let lane = m.trailing_zeros() as usize;
                        let mut ts = [0.0f32; WIDTH];
                        // SAFETY: eight f32 (unaligned store).
                        unsafe { _mm256_storeu_ps(ts.as_mut_ptr(), t) };
                        *hit = Hit { t: ts[lane], prim: leaf.prim[lane], u: 0.0, v: 0.0, inst };
                        return;
                    }
                    mask = 0;
                }
                let ok = _mm256_and_ps(_mm256_cmp_ps::<_CMP_GT_OQ>(t, zero), _mm256_cmp_ps::<_CMP_LE_OQ>(t, _mm256_set1_ps(hit.t)));
                mask &= _mm256_movemask_ps(ok) as u32;
                if mask != 0 {
                    let mut ts = [0.0f32; WIDTH];
                    // SAFETY: eight f32 (unaligned store).
                    unsafe { _mm256_storeu_ps(ts.as_mut_ptr(), t) };
                    let (mut best, mut best_lane) = (hit.t, usize::MAX);
                    let (mut best_prim, mut best_inst) = (hit.prim, hit.inst);
                    while mask != 0 {
                        let lane = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        let (tl, prim) = (ts[lane], leaf.prim[lane]);
                        // `traverse::closer`: the smallest (t, primitive, instance).
                        if tl < best || (tl == best && (prim, inst) < (best_prim, best_inst) && best_prim != tags::NONE) {
                            (best, best_lane, best_prim, best_inst) = (tl, lane, prim, inst);
                        }
                    }
                    if best_lane != usize::MAX {
                        let (mut bu, mut bv) = ([0.0f32; WIDTH], [0.0f32; WIDTH]);
                        // SAFETY: eight f32 each.
                        unsafe {
                            _mm256_storeu_ps(bu.as_mut_ptr(), _mm256_div_ps(v, det));
                            _mm256_storeu_ps(bv.as_mut_ptr(), _mm256_div_ps(w, det));
                        }
                        *hit = Hit {
                            t: best,
                            prim: best_prim,
                            u: bu[best_lane],
                            v: bv[best_lane],
                            inst,
                        };
                    }
                }
            }
        }
        if word & LEAF_OTHERS != 0 {
            intersect_others::<ANY>(scene, b8, leaf_index(word), ray, &r.sh, hit);
        }
    }

    /// Asks for the cache lines of child `lane` of `n` (a node or a
    /// leaf), so that they are on their way while the ray works elsewhere.
    #[inline(always)]
    fn prefetch_child(b8: &Bvh8, n: &Bvh8Node, lane: usize) {
        if !b8.prefetch {
            return;
        }
        let c = n.child[lane] as usize;
        let (p, bytes) = if (n.leaf_mask >> lane) & 1 != 0 {
            (b8.leaves.as_ptr().wrapping_add(leaf_index(c as u32)) as *const i8, std::mem::size_of::<Leaf8>())
        } else {
            (b8.nodes.as_ptr().wrapping_add(c) as *const i8, std::mem::size_of::<Bvh8Node>())
        };
        for off in (0..bytes).step_by(64) {
            // SAFETY: a prefetch is a hint and never faults.
            unsafe { _mm_prefetch::<_MM_HINT_T0>(p.wrapping_add(off)) };
        }
    }

    /// A leaf's other primitives (kept out of line, so that the triangle
    /// test inlines into the traversal loops): spheres and disks; in a
    /// two-level BVH the instances, whose object's bottom level the ray
    /// walks in object space, and the CSG solids (`geometry::csg`), as
    /// `traverse::walk` does.
    #[inline(never)]
    #[target_feature(enable = "avx2")]
    fn intersect_others<const ANY: bool>(scene: &SceneData, b8: &Bvh8, leaf: usize, ray: &Ray, sh: &RayShear, hit: &mut Hit) {
        let (first, count) = b8.leaf_others[leaf];
        let nprims = scene.num_prims() as u32;
        for i in first..first + count {
            let p = b8.others[i as usize];
            if p < nprims {
                intersect_prim(scene, p, ray, sh, hit);
            } else if ((p - nprims) as usize) < scene.instances.len() {
                let k = p - nprims;
                let oray = super::super::traverse::ray_to_object(scene, k, ray);
                let root = b8.inst_roots[k as usize];
                if ANY {
                    any_from(scene, b8, root, k, &oray, hit);
                } else {
                    closest_from(scene, b8, root, k, &oray, hit);
                }
            } else {
                crate::geometry::csg::intersect_csg(scene, p - nprims - scene.instances.len() as u32, ray, hit, crate::geometry::csg::Crossings::Bvh2);
            }
            if ANY && hit.prim != tags::NONE {
                return;
            }
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn traverse_closest(scene: &SceneData, b8: &Bvh8, ray: &Ray, tmax: f32) -> Hit {
        let mut hit = Hit::miss(tmax);
        closest_from(scene, b8, 0, tags::NONE, ray, &mut hit);
        hit
    }

    /// The closest hit below node `root` (0: the top level; an object's
    /// bottom level with its instance `inst` and `ray` in object space).
    #[target_feature(enable = "avx2")]
    fn closest_from(scene: &SceneData, b8: &Bvh8, root: u32, inst: u32, ray: &Ray, hit: &mut Hit) {
        let r = splat_ray(ray);
        // (child, is leaf, entry distance), popped nearest first.
        let mut stack = NearStack::<BVH8_STACK>::new();
        let (mut child, mut leaf) = (root, 0u32);
        loop {
            if leaf != 0 {
                intersect_leaf::<false>(scene, b8, child, inst, ray, &r, hit);
            } else {
                let n = &b8.nodes[child as usize];
                let (near, mut mask) = enter8(n, &r, hit.t);
                if mask != 0 {
                    let mut nears = [0.0f32; WIDTH];
                    // SAFETY: eight f32 (unaligned store).
                    unsafe { _mm256_storeu_ps(nears.as_mut_ptr(), near) };
                    let base = stack.height();
                    while mask != 0 {
                        let lane = mask.trailing_zeros() as usize;
                        mask &= mask - 1;
                        prefetch_child(b8, n, lane);
                        stack.push_sorted(base, (n.child[lane], (n.leaf_mask >> lane) & 1, nears[lane]));
                    }
                    (child, leaf) = stack.take_top();
                    continue;
                }
            }
            match stack.pop_closer(hit.t) {
                Some(next) => (child, leaf) = next,
                None => return,
            }
        }
    }

    #[target_feature(enable = "avx2")]
    pub(super) fn traverse_any(scene: &SceneData, b8: &Bvh8, ray: &Ray, tmax: f32) -> Hit {
        let mut hit = Hit::miss(tmax);
        any_from(scene, b8, 0, tags::NONE, ray, &mut hit);
        hit
    }

    /// Some hit below node `root` before `hit.t` (as [`closest_from`]).
    #[target_feature(enable = "avx2")]
    fn any_from(scene: &SceneData, b8: &Bvh8, root: u32, inst: u32, ray: &Ray, hit: &mut Hit) {
        let r = splat_ray(ray);
        let tmax = hit.t;
        let mut stack = [MaybeUninit::<u32>::uninit(); BVH8_STACK];
        let mut sp = 0usize;
        let mut node = root;
        loop {
            let n = &b8.nodes[node as usize];
            let (_, mut mask) = enter8(n, &r, tmax);
            while mask != 0 {
                let lane = mask.trailing_zeros() as usize;
                mask &= mask - 1;
                if (n.leaf_mask >> lane) & 1 != 0 {
                    intersect_leaf::<true>(scene, b8, n.child[lane], inst, ray, &r, hit);
                    if hit.prim != tags::NONE {
                        return;
                    }
                } else {
                    prefetch_child(b8, n, lane);
                    stack[sp] = MaybeUninit::new(n.child[lane]);
                    sp += 1;
                }
            }
            if sp == 0 {
                return;
            }
            sp -= 1;
            // SAFETY: entries below `sp` were written by the pushes above.
            node = unsafe { stack[sp].assume_init() };
        }
    }
}
