// Constructive solid geometry: the surface of a boolean tree of closed
// solids along a ray, without recursion. Twin of src/geometry/csg.rs,
// which describes the algorithm: each solid keeps its next crossing, in
// (t, primitive) order; a crossing sets (entering) or clears (leaving) its
// solid's bit, and the first crossing that changes the tree's answer is the
// hit (INST_TURNED where the result's inside lies on the solid's outside).
// Records: src/layout.rs Csg, CSG_WORDS words at frame.csg_base in the
// auxiliary words (aux_at, and four at a time aux_quads): leaves 0..8,
// program 8..10, num_leaves 10, num_codes 11, the tree's box 12..18 (lo,
// hi), the program's answer for each mask 18..26, the convex solids' bits
// 26 (CSG_CONVEX_WORD), padding 27.
#import shared/bindings.wgsl
#import geometry/triangle.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif

// A solid's crossing. Unlike the CPU twin's, it holds no barycentrics:
// intersect_csg recomputes them for the one crossing that becomes the hit
// (the same test, so the same bits), which keeps the solids' crossings
// in fewer registers.
struct Crossing {
    t: f32,
    prim: u32,
    entering: bool,
}

// The two nearest crossings of a solid after a point (the next, and the
// one after it).
struct CrossingPair {
    a: Crossing,
    b: Crossing,
}

// Solids a tree of the scene may have: the arrays below are this long,
// and the loops over them run this many times with constant indices.
#ifdef CSG_SMALL
const CSG_LEAVES: u32 = CSG_SMALL_LEAVES;
#else
const CSG_LEAVES: u32 = CSG_MAX_LEAVES;
#endif

// Module scope, as the traversal stacks (see bvh/traverse.wgsl): each
// solid's next crossing and (while intersect_csg's `known` has its bit)
// the one after it. Only ever indexed by constants (csg_set,
// csg_take_second).
var<private> csg_next: array<Crossing, CSG_LEAVES>;
var<private> csg_second: array<Crossing, CSG_LEAVES>;
#ifdef BVH_CWBVH
var<private> cw_stack_csg: array<vec2<u32>, CW_STACK_SIZE>;
#else
var<private> bvh_stack_csg: array<u32, BVH_STACK_SIZE>;
#endif

fn csg_word(c: u32, w: u32) -> u32 {
    return bitcast<u32>(aux_at(frame.csg_base + c * CSG_WORDS + w));
}

// Words 4q .. 4q + 3 of record c.
fn csg_quad(c: u32, q: u32) -> vec4<u32> {
    return aux_quads[(frame.csg_base + c * CSG_WORDS) / 4u + q];
}

// Record c's leaf words: solids 0..4 and 4..8 (the latter unread in a
// small tree's kernel).
struct CsgLeaves {
    lo: vec4<u32>,
    hi: vec4<u32>,
}

fn csg_leaf(l: CsgLeaves, k: u32) -> u32 {
#ifdef CSG_SMALL
    return l.lo[k & 3u];
#else
    return select(l.lo[k & 3u], l.hi[k & 3u], k >= 4u);
#endif
}

// (t, prim) strictly after (t0, p0) in the crossing order.
fn csg_after(t: f32, prim: u32, t0: f32, p0: u32) -> bool {
    return t > t0 || (t == t0 && prim > p0);
}

// Whether the point with solids `mask` inside is inside tree c: the
// record's table of the program's answers (words 18..26, bit m: mask m).
// `first` is the table's first word, which holds every answer of a small
// tree (CSG_SMALL), so that its crossings load no more words.
fn csg_inside(c: u32, first: u32, mask: u32) -> bool {
#ifdef CSG_SMALL
    return ((first >> mask) & 1u) == 1u;
#else
    return ((csg_word(c, 18u + (mask >> 5u)) >> (mask & 31u)) & 1u) == 1u;
#endif
}

// Whether a tree of n solids, its table's first word `first`, lies within
// its solid k: no mask without bit k is inside (the first word holds every
// mask of up to 5 solids; a larger tree says no). Twin of `within` in
// src/geometry/csg.rs.
fn csg_within(first: u32, n: u32, k: u32) -> bool {
    return n <= 5u && (first & (0xffffffffu / ((1u << (1u << k)) + 1u))) == 0u;
}

// The ray meets the triangle against its geometric normal (after flags).
fn csg_entering(tri: Triangle, dir: vec3<f32>) -> bool {
    let p0 = tri.p0;
    let n = cross(tri.p1 - p0, tri.p2 - p0);
    return (dot(n, dir) < 0.0) != ((tri.flags & FLAG_FLIP_NORMAL) != 0u);
}

// (t, prim) before (t1, p1) in the crossing order (NONE last).
fn csg_before(t: f32, prim: u32, t1: f32, p1: u32) -> bool {
    return t < t1 || (t == t1 && prim < p1);
}

// Triangle prim as one of the two nearest crossings after (t0, p0), if it
// is nearer than the second (the (t, prim) order); walks cull against the
// second.
fn csg_test(prim: u32, ray: Ray, sh: RayShear, t0: f32, p0: u32, first: ptr<function, Crossing>, second: ptr<function, Crossing>) {
    let tri = triangle_at(prim);
    let h = intersect_triangle(tri, ray, sh, (*second).t);
    if (h.x > 0.0 && csg_after(h.x, prim, t0, p0)) {
        let x = Crossing(h.x, prim, csg_entering(tri, ray.dir));
        if (csg_before(h.x, prim, (*first).t, (*first).prim)) {
            *second = *first;
            *first = x;
        } else if (csg_before(h.x, prim, (*second).t, (*second).prim)) {
            *second = x;
        }
    }
}

// The two nearest crossings of the solid `leaf` (a Csg::leaves word) after
// (t0, p0), in order; prim = NONE where there is none. Twin of
// next_crossings in src/geometry/csg.rs.
fn csg_next_crossings(leaf: u32, ray: Ray, sh: RayShear, inv: vec3<f32>, t0: f32, p0: u32) -> CrossingPair {
    var best = Crossing(F32_MAX, NONE, false);
    var second = best;
    if ((leaf & CSG_LEAF_SPHERE) != 0u) {
#ifdef HAS_SPHERES
        let s = leaf & ~CSG_LEAF_SPHERE;
        let prim = frame.num_triangles + s;
        let r = sphere_roots(sphere_at(s), ray);
        // A tangent ray (equal roots) touches without crossing.
        if (r.z != 0.0 && r.x != r.y) {
            let exit = Crossing(r.y, prim, false);
            if (r.x > 0.0 && csg_after(r.x, prim, t0, p0)) {
                return CrossingPair(Crossing(r.x, prim, true), exit);
            }
            if (r.y > 0.0 && csg_after(r.y, prim, t0, p0)) {
                return CrossingPair(exit, second);
            }
        }
#endif
        return CrossingPair(best, second);
    }
#ifdef BVH_CWBVH
    // The mesh's subtree of the CWBVH from node `leaf` (twin of
    // cw_walk_solid in src/bvh/cwbvh.rs: the walk of bvh/cwbvh.wgsl on one
    // level, on a stack of its own).
    let oct_inv4 = cw_octant(ray.dir);
    var sp = 0u;
    var current = vec2<u32>(leaf, 0x80000000u);
    var prims = vec2<u32>(0u, 0u);
    loop {
        loop {
            if (prims.y != 0u) {
                let local = firstLeadingBit(prims.y);
                prims.y &= ~(1u << local);
                csg_test(prim_ref_at(prims.x + local), ray, sh, t0, p0, &best, &second);
            }
            if (prims.y == 0u) {
                break;
            }
        }
        prims = cw_step(&current, &cw_stack_csg, &sp, ray.origin, inv, second.t, oct_inv4);
        if (prims.y == 0u && (current.y & 0xff000000u) == 0u) {
            if (sp == 0u) {
                break;
            }
            sp--;
            current = cw_stack_csg[sp];
        }
    }
#else
    if (box_entry(bvh_node_at(leaf), ray.origin, inv, second.t) == BOX_MISS) {
        return CrossingPair(best, second);
    }
    var sp = 0u;
    var idx = leaf;
    loop {
        let n = bvh_node_at(idx);
        if (n.count > 0u) {
            for (var i = n.first; i < n.first + n.count; i++) {
                csg_test(prim_ref_at(i), ray, sh, t0, p0, &best, &second);
            }
        }
        if (!next_node(n, ray.origin, inv, second.t, &bvh_stack_csg, &sp, &idx)) {
            break;
        }
    }
#endif
    return CrossingPair(best, second);
}

// csg_next[k] and csg_second[k] = two, every index a constant once the
// loop is unrolled: llvmpipe builds an array access by a lane's own index
// lane by lane, while constant indices let the arrays live in registers.
fn csg_set(k: u32, two: CrossingPair) {
    for (var j = 0u; j < CSG_LEAVES; j++) {
        if (j == k) {
            csg_next[j] = two.a;
            csg_second[j] = two.b;
        }
    }
}

// csg_next[k] = csg_second[k], at constant indices as csg_set.
fn csg_take_second(k: u32) {
    for (var j = 0u; j < CSG_LEAVES; j++) {
        if (j == k) {
            csg_next[j] = csg_second[j];
        }
    }
}

// Updates hit with CSG solid c's surface if it is closer (the hit rule of
// bvh/traverse.wgsl). ray.dir unit length (world space).
fn intersect_csg(c: u32, ray: Ray, hit: ptr<function, Hit>) {
    // The record's words, four to a load: leaves 0..8, then (program,
    // num_leaves, num_codes), then the box (12..18) and the table's first
    // two words.
#ifdef CSG_SMALL
    let leaves = CsgLeaves(csg_quad(c, 0u), vec4<u32>(0u));
#else
    let leaves = CsgLeaves(csg_quad(c, 0u), csg_quad(c, 1u));
#endif
    let n = csg_quad(c, 2u).z;
    let q3 = csg_quad(c, 3u);
    let q4 = csg_quad(c, 4u);
    let first = q4.z;
    let sh = ray_shear(ray.dir);
    let inv = safe_inverse(ray.dir);
    // The tree's box first, however the BVH's leaf grouped the solid.
    let bounds = BvhNode(bitcast<vec3<f32>>(q3.xyz), 0u, bitcast<vec3<f32>>(vec3<u32>(q3.w, q4.xy)), 0u);
    if (box_entry(bounds, ray.origin, inv, (*hit).t) == BOX_MISS) {
        return;
    }
    var mask = 0u;
    var known = 0u;
    for (var k = 0u; k < n; k++) {
        let two = csg_next_crossings(csg_leaf(leaves, k), ray, sh, inv, 0.0, NONE);
        let x = two.a;
        csg_set(k, two);
        known |= 1u << k;
        if (x.prim != NONE && !x.entering) {
            mask |= 1u << k;
        }
        // A solid the ray never crosses keeps its bit clear; if the tree
        // lies within it, no crossing can change the tree's answer.
        if (x.prim == NONE && csg_within(first, n, k)) {
            return;
        }
    }
    let state = csg_inside(c, first, mask);
    for (var e = 0u; e < CSG_MAX_EVENTS; e++) {
        // The nearest next crossing; its (t, prim) kept in registers, not
        // read back from the array by a lane's own index.
        var pick = NONE;
        var x = Crossing(F32_MAX, NONE, false);
        for (var k = 0u; k < CSG_LEAVES; k++) {
            let y = csg_next[k];
            if (k < n && y.prim != NONE && (pick == NONE || y.t < x.t || (y.t == x.t && y.prim < x.prim))) {
                pick = k;
                x = y;
            }
        }
        if (pick == NONE) {
            return;
        }
        if (x.t > (*hit).t) {
            return;
        }
        mask = select(mask & ~(1u << pick), mask | (1u << pick), x.entering);
        let now = csg_inside(c, first, mask);
        if (now != state) {
            let inst = select(INST_TURNED, NONE, x.entering == now);
            let h = *hit;
            if (x.t < h.t || (x.t == h.t && h.prim != NONE && (x.prim < h.prim || (x.prim == h.prim && inst < h.inst)))) {
                // The crossing's barycentrics, from the same test.
                var uv = vec2<f32>(0.0);
                if (x.prim < frame.num_triangles) {
                    uv = intersect_triangle(triangle_at(x.prim), ray, sh, F32_MAX).yz;
                }
                *hit = Hit(x.t, x.prim, uv.x, uv.y, inst);
            }
            return;
        }
        if ((known & (1u << pick)) != 0u) {
            csg_take_second(pick);
            known &= ~(1u << pick);
        } else if (!x.entering && ((csg_word(c, CSG_CONVEX_WORD) >> pick) & 1u) == 1u) {
            // A convex solid is not entered again once the ray has left it.
            csg_set(pick, CrossingPair(Crossing(F32_MAX, NONE, false), Crossing(F32_MAX, NONE, false)));
        } else {
            csg_set(pick, csg_next_crossings(csg_leaf(leaves, pick), ray, sh, inv, x.t, x.prim));
            known |= 1u << pick;
        }
    }
}
