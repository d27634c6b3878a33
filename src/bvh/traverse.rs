//! Stack-based BVH2 traversal, nearest child first; the same loop as
//! `shaders/bvh/traverse.wgsl` (fixed-size stack, no recursion).

use glam::{Vec3, Vec3A};

use crate::geometry::csg::{intersect_csg, Crossings};
use crate::geometry::sphere::intersect_sphere;
use crate::geometry::triangle::{intersect_triangle, ray_shear, RayShear};
use crate::geometry::Ray;
use crate::layout::{tags, BvhNode};
use crate::scene_data::SceneData;

/// Nearest hit. `prim == tags::NONE` is a miss.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Hit {
    pub t: f32,
    pub prim: u32,
    /// Barycentrics for triangles (unused for spheres).
    pub u: f32,
    pub v: f32,
    /// The instance whose object holds `prim`, or `tags::NONE` (world), or
    /// `tags::INST_TURNED` (world, a CSG surface whose normals turn round).
    pub inst: u32,
}

impl Hit {
    /// No hit before `tmax`.
    pub fn miss(tmax: f32) -> Self {
        Hit { t: tmax, prim: tags::NONE, u: 0.0, v: 0.0, inst: tags::NONE }
    }
}

pub const STACK_SIZE: usize = 64;

/// What `box_entry` returns for a missed box (WGSL: `BOX_MISS`, the same value).
pub const BOX_MISS: f32 = f32::MAX;

/// 1 + 2γ₃ with γₙ = nε / (1 - nε), ε = 2⁻²⁴ (Pharr et al., PBR 4th ed. §6.8).
pub const BOX_EXIT_SCALE: f32 = 1.0 + 2.0 * (3.0 * 5.960_464_5e-8 / (1.0 - 3.0 * 5.960_464_5e-8));

/// Boxes are entered up to `tmax · BOX_TIE_SCALE`, not just `tmax`: a
/// primitive whose computed t equals the current hit's must still be
/// tested (the hit rule breaks such ties by primitive id), and the rounded
/// entry distance of its box can lie a few ulps beyond it (a flat box, or
/// the CWBVH's quantised one). 2⁻¹² of relative slack costs nothing
/// measurable and keeps every BVH on brute force's hit.
pub const BOX_TIE_SCALE: f32 = 1.0 + 1.0 / 4096.0;

#[inline]
pub(crate) fn safe_inverse(d: Vec3) -> Vec3A {
    let f = |x: f32| if x.abs() < 1e-30 { if x.is_sign_negative() { -1e30 } else { 1e30 } } else { 1.0 / x };
    Vec3A::new(f(d.x), f(d.y), f(d.z))
}

/// Entry distance of the ray into the node's box, or +inf when missed or
/// beyond `tmax`. (SIMD `Vec3A` here; the arithmetic is the WGSL's.)
#[inline(always)]
pub(crate) fn box_entry(n: &BvhNode, origin: Vec3A, inv: Vec3A, tmax: f32) -> f32 {
    let t0 = (Vec3A::from(n.min) - origin) * inv;
    let t1 = (Vec3A::from(n.max) - origin) * inv;
    let (lo, hi) = (t0.min(t1), t0.max(t1));
    let tnear = lo.max(Vec3A::ZERO).max_element();
    // Conservative exit (pbrt-v4): rounding must not push a primitive that
    // touches the box boundary, e.g. a vertex, out of it.
    let tfar = hi.min_element() * BOX_EXIT_SCALE;
    let tmax = tmax * BOX_TIE_SCALE;
    let tfar = if tfar < tmax { tfar } else { tmax };
    if tnear <= tfar {
        tnear
    } else {
        BOX_MISS
    }
}

/// The closest hit is the smallest (t, primitive id, instance): at equal t
/// the smaller id wins, so the hit does not depend on the order in which a
/// BVH visits primitives (BVH2, CWBVH and BVH4 agree bit for bit, and with
/// brute force). t = tmax itself is never a hit: the first hit must be closer.
#[inline(always)]
fn closer(t: f32, prim: u32, inst: u32, hit: &Hit) -> bool {
    t < hit.t || (t == hit.t && (prim, inst) < (hit.prim, hit.inst) && hit.prim != tags::NONE)
}

#[inline(always)]
pub(crate) fn intersect_prim(scene: &SceneData, prim: u32, ray: &Ray, sh: &RayShear, hit: &mut Hit) {
    intersect_prim_in(scene, prim, tags::NONE, ray, sh, hit)
}

/// [`intersect_prim`] for a primitive of instance `inst` (`ray` in its
/// object space: t is the same parameter as along the world ray).
#[inline(always)]
pub(crate) fn intersect_prim_in(scene: &SceneData, prim: u32, inst: u32, ray: &Ray, sh: &RayShear, hit: &mut Hit) {
    let ntri = scene.triangles.len() as u32;
    if prim < ntri {
        if let Some((t, u, v)) = intersect_triangle(&scene.triangles[prim as usize], ray, sh, hit.t) {
            if closer(t, prim, inst, hit) {
                *hit = Hit { t, prim, u, v, inst };
            }
        }
    } else if let Some(t) = intersect_sphere(&scene.spheres[(prim - ntri) as usize], ray, hit.t) {
        if closer(t, prim, inst, hit) {
            *hit = Hit { t, prim, u: 0.0, v: 0.0, inst };
        }
    }
}

/// The ray in instance `k`'s object space (direction not renormalised, so
/// that t keeps its meaning).
#[inline]
pub fn ray_to_object(scene: &SceneData, k: u32, ray: &Ray) -> Ray {
    let m = &scene.instances[k as usize].to_object;
    let row = |i: usize| Vec3::new(m[i][0], m[i][1], m[i][2]);
    let (o, d) = (ray.origin, ray.dir);
    Ray { origin: Vec3::new(row(0).dot(o) + m[0][3], row(1).dot(o) + m[1][3], row(2).dot(o) + m[2][3]), dir: Vec3::new(row(0).dot(d), row(1).dot(d), row(2).dot(d)) }
}

/// Walks the BVH; `any` stops at the first hit (shadow rays).
#[inline]
fn traverse(scene: &SceneData, ray: &Ray, tmax: f32, any: bool) -> Hit {
    let mut hit = Hit::miss(tmax);
    if scene.bvh.prim_refs.is_empty() {
        return hit;
    }
    walk(scene, 0, tags::NONE, ray, &mut hit, any);
    hit
}

/// Walks the BVH2 from node `root` (0: the top level; an instance's
/// bottom-level root with `inst` set), updating `hit`. A top-level leaf
/// reference past the primitives is an instance: the ray moves to its
/// object space and walks its object's BVH (one level deep: objects hold
/// no instances). After the instances come the CSG solids
/// (`geometry::csg`). WGSL: `walk_top` and `walk_object`.
fn walk(scene: &SceneData, root: u32, inst: u32, ray: &Ray, hit: &mut Hit, any: bool) {
    let nodes = &scene.bvh.nodes;
    let refs = &scene.bvh.prim_refs;
    let nprims = scene.num_prims() as u32;
    let inv = safe_inverse(ray.dir);
    let sh = ray_shear(ray.dir);
    let origin = Vec3A::from(ray.origin);
    if box_entry(&nodes[root as usize], origin, inv, hit.t) == BOX_MISS {
        return;
    }
    let mut w = Walk::new(root);
    loop {
        let n = &nodes[w.idx as usize];
        if n.count > 0 {
            for i in n.first..n.first + n.count {
                let r = refs[i as usize];
                if r >= nprims {
                    let k = r - nprims;
                    if (k as usize) < scene.instances.len() {
                        let oray = ray_to_object(scene, k, ray);
                        walk(scene, scene.instances[k as usize].root, k, &oray, hit, any);
                    } else {
                        intersect_csg(scene, k - scene.instances.len() as u32, ray, hit, Crossings::Bvh2);
                    }
                } else {
                    intersect_prim_in(scene, r, inst, ray, &sh, hit);
                }
            }
            if any && hit.prim != tags::NONE {
                return;
            }
        }
        if !w.next(nodes, n, origin, inv, hit.t) {
            return;
        }
    }
}

/// A stack walk of the BVH2: the node to visit, and the nodes put aside
/// (fixed-size stack, no recursion). WGSL: `next_node`.
pub(crate) struct Walk {
    stack: [u32; STACK_SIZE],
    sp: usize,
    pub idx: u32,
}

impl Walk {
    pub fn new(root: u32) -> Self {
        Walk { stack: [0; STACK_SIZE], sp: 0, idx: root }
    }

    /// After visiting node `n`: on to the nearer of its children that the
    /// ray enters before `t` (the other one put aside; the left on a tie),
    /// or for a leaf or a missed node to the last node put aside. False
    /// when none is left.
    #[inline(always)]
    pub fn next(&mut self, nodes: &[BvhNode], n: &BvhNode, origin: Vec3A, inv: Vec3A, t: f32) -> bool {
        if n.count == 0 {
            let (l, r) = (n.first, n.first + 1);
            let tl = box_entry(&nodes[l as usize], origin, inv, t);
            let tr = box_entry(&nodes[r as usize], origin, inv, t);
            if tl != BOX_MISS || tr != BOX_MISS {
                let (near, far, tfar) = if tl <= tr { (l, r, tr) } else { (r, l, tl) };
                if tfar != BOX_MISS && self.sp < STACK_SIZE {
                    self.stack[self.sp] = far;
                    self.sp += 1;
                }
                self.idx = near;
                return true;
            }
        }
        if self.sp == 0 {
            return false;
        }
        self.sp -= 1;
        self.idx = self.stack[self.sp];
        true
    }
}

/// Nearest hit, through the scene's CWBVH when it has one (the GPU's, for
/// twin tests), else its BVH8 (the CPU's default with AVX2), else its BVH4
/// (the CPU's default without), else its BVH2. All give the same hit.
pub fn intersect_scene(scene: &SceneData, ray: &Ray, tmax: f32) -> Hit {
    match (&scene.cwbvh, &scene.bvh8, &scene.bvh4) {
        (Some(cw), _, _) => super::cwbvh::traverse_cwbvh(scene, cw, ray, tmax, false),
        (None, Some(b8), _) => super::bvh8::traverse_bvh8(scene, b8, ray, tmax, false),
        (None, None, Some(b4)) => super::bvh4::traverse_bvh4(scene, b4, ray, tmax, false),
        (None, None, None) => traverse(scene, ray, tmax, false),
    }
}

/// Nearest hit through the BVH2 (even when the scene also has a CWBVH).
pub fn intersect_bvh2(scene: &SceneData, ray: &Ray, tmax: f32) -> Hit {
    traverse(scene, ray, tmax, false)
}

/// True when something blocks the ray before `tmax`.
pub fn occluded(scene: &SceneData, ray: &Ray, tmax: f32) -> bool {
    let hit = match (&scene.cwbvh, &scene.bvh8, &scene.bvh4) {
        (Some(cw), _, _) => super::cwbvh::traverse_cwbvh(scene, cw, ray, tmax, true),
        (None, Some(b8), _) => super::bvh8::traverse_bvh8(scene, b8, ray, tmax, true),
        (None, None, Some(b4)) => super::bvh4::traverse_bvh4(scene, b4, ray, tmax, true),
        (None, None, None) => traverse(scene, ray, tmax, true),
    };
    hit.prim != tags::NONE
}

/// Tests one primitive alone (for checking ties in tests).
pub fn intersect_one(scene: &SceneData, prim: u32, ray: &Ray, tmax: f32) -> Hit {
    let mut hit = Hit::miss(tmax);
    intersect_prim(scene, prim, ray, &ray_shear(ray.dir), &mut hit);
    hit
}

/// Tests every primitive (for checking the BVH): the world's, every CSG
/// solid (its solids' crossings found without their BVHs), then every
/// instance's object triangles in its object space.
pub fn intersect_brute_force(scene: &SceneData, ray: &Ray, tmax: f32) -> Hit {
    let mut hit = Hit::miss(tmax);
    let sh = ray_shear(ray.dir);
    let ntri = scene.triangles.len() as u32;
    for prim in (0..scene.world_triangles).chain(ntri..ntri + scene.world_spheres) {
        intersect_prim(scene, prim, ray, &sh, &mut hit);
    }
    for c in 0..scene.csgs.len() as u32 {
        intersect_csg(scene, c, ray, &mut hit, Crossings::Brute);
    }
    for (k, ins) in scene.instances.iter().enumerate() {
        let oray = ray_to_object(scene, k as u32, ray);
        let osh = ray_shear(oray.dir);
        let (first, count) = scene.object_triangles[ins.object as usize];
        for prim in first..first + count {
            intersect_prim_in(scene, prim, k as u32, &oray, &osh, &mut hit);
        }
    }
    hit
}
