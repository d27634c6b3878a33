// Stack-based BVH2 traversal, nearest child first, fixed-size stack
// (or, with BVH_CWBVH, the compressed wide BVH of bvh/cwbvh.wgsl).
// Twin of src/bvh/traverse.rs. Node encoding: see BvhNode in src/layout.rs
// (leaf when count > 0: prim_refs[first .. first + count]; inner: children
// at first and first + 1; node 0 is the root).
#import shared/bindings.wgsl
#import geometry/triangle.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif

struct Hit {
    t: f32,
    prim: u32,
    u: f32,
    v: f32,
    // The instance whose object holds prim, or NONE (world), or
    // INST_TURNED (world, a CSG surface whose normals turn round).
    inst: u32,
}

fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let big = select(vec3<f32>(1e30), vec3<f32>(-1e30), d < vec3<f32>(0.0));
    return select(1.0 / d, big, abs(d) < vec3<f32>(1e-30));
}

// Entry distance into the node's box, or BOX_MISS.
fn box_entry(n: BvhNode, origin: vec3<f32>, inv: vec3<f32>, tmax: f32) -> f32 {
    let t0 = (n.min - origin) * inv;
    let t1 = (n.max - origin) * inv;
    let lo = min(t0, t1);
    let hi = max(t0, t1);
    let tnear = max(max(lo.x, lo.y), max(lo.z, 0.0));
    // Conservative exit (pbrt-v4), so a vertex on the box boundary stays in.
    let tfar = min(min(min(hi.x, hi.y), hi.z) * BOX_EXIT_SCALE, tmax * BOX_TIE_SCALE);
    return select(BOX_MISS, tnear, tnear <= tfar);
}

// The closest hit is the smallest (t, primitive id): at equal t the smaller
// id wins, so the hit does not depend on the order in which a BVH visits
// primitives (BVH2 and CWBVH agree bit for bit). t = tmax itself is never a
// hit: the first hit must be strictly closer.
fn closer(t: f32, prim: u32, inst: u32, hit: Hit) -> bool {
    return t > 0.0 && (t < hit.t || (t == hit.t && (prim < hit.prim || (prim == hit.prim && inst < hit.inst)) && hit.prim != NONE));
}

// A primitive of instance inst (ray in its object space), or of the world.
fn intersect_prim_in(prim: u32, inst: u32, ray: Ray, sh: RayShear, hit: ptr<function, Hit>) {
    if (prim < frame.num_triangles) {
        let h = intersect_triangle(triangle_at(prim), ray, sh, (*hit).t);
        if (closer(h.x, prim, inst, *hit)) {
            *hit = Hit(h.x, prim, h.y, h.z, inst);
        }
    }
#ifdef HAS_SPHERES
    else {
        let t = intersect_sphere(sphere_at(prim - frame.num_triangles), ray, (*hit).t);
        if (closer(t, prim, inst, *hit)) {
            *hit = Hit(t, prim, 0.0, 0.0, inst);
        }
    }
#endif
}

// The primitive at slot i of the BVH's references, of instance inst (or
// NONE: the world). With LEAF_WORDS the slots hold their triangles'
// corners and spheres' words in the BVH's order (bindings.wgsl:
// leaf_word), so a leaf's primitives are read in one place and not through
// the reference.
fn intersect_slot(i: u32, inst: u32, ray: Ray, sh: RayShear, hit: ptr<function, Hit>) {
#ifdef LEAF_WORDS
    let a = leaf_word(3u * i);
    let b = leaf_word(3u * i + 1u);
    let c = leaf_word(3u * i + 2u);
    let prim = a.w;
    if (prim < frame.num_triangles) {
        let tri = Triangle(bitcast<vec3<f32>>(a.xyz), 0u, bitcast<vec3<f32>>(b.xyz), 0u, bitcast<vec3<f32>>(c.xyz), 0u, 0u, 0u, 0u, 0u);
        let h = intersect_triangle(tri, ray, sh, (*hit).t);
        if (closer(h.x, prim, inst, *hit)) {
            *hit = Hit(h.x, prim, h.y, h.z, inst);
        }
    }
#ifdef HAS_SPHERES
    else {
        let t = intersect_sphere(sphere(SphereWords(b, c)), ray, (*hit).t);
        if (closer(t, prim, inst, *hit)) {
            *hit = Hit(t, prim, 0.0, 0.0, inst);
        }
    }
#endif
#else
    intersect_prim_in(prim_ref_at(i), inst, ray, sh, hit);
#endif
}

#ifdef HAS_INSTANCES
// Word w of instance k's record (src/layout.rs: Instance), stored after the
// environment block of the auxiliary words (aux_at).
fn instance_word(k: u32, w: u32) -> f32 {
    return aux_at(frame.instance_base + k * INSTANCE_WORDS + w);
}

// Row r of instance k's world-to-object (m = 0) or object-to-world (m = 1)
// matrix.
fn instance_row(k: u32, m: u32, r: u32) -> vec4<f32> {
    let b = m * 12u + r * 4u;
    return vec4<f32>(instance_word(k, b), instance_word(k, b + 1u), instance_word(k, b + 2u), instance_word(k, b + 3u));
}

// The ray in instance k's object space (direction not renormalised).
fn ray_to_object(k: u32, ray: Ray) -> Ray {
    let r0 = instance_row(k, 0u, 0u);
    let r1 = instance_row(k, 0u, 1u);
    let r2 = instance_row(k, 0u, 2u);
    let o = vec3<f32>(dot(r0.xyz, ray.origin) + r0.w, dot(r1.xyz, ray.origin) + r1.w, dot(r2.xyz, ray.origin) + r2.w);
    let d = vec3<f32>(dot(r0.xyz, ray.dir), dot(r1.xyz, ray.dir), dot(r2.xyz, ray.dir));
    return Ray(o, d);
}
#endif

#ifdef BVH_CWBVH
#import bvh/cwbvh.wgsl
#else
#ifdef HAS_CSG
#import geometry/csg.wgsl
#endif
// Traversal stacks at module scope, one per level: WGSL zero-initialises a
// function's local array on every call, and on llvmpipe that cost more
// than the traversal (docs/performance.md). Entries above sp are never read.
var<private> bvh_stack_top: array<u32, BVH_STACK_SIZE>;
#ifdef HAS_INSTANCES
var<private> bvh_stack_object: array<u32, BVH_STACK_SIZE>;
#endif

// The children of inner node n that the ray enters before t: (near, far,
// how many), nearer first (the BVH2 loop of src/bvh/traverse.rs).
fn enter_children(n: BvhNode, origin: vec3<f32>, inv: vec3<f32>, t: f32) -> vec3<u32> {
    let l = n.first;
    let r = l + 1u;
    let tl = box_entry(bvh_node_at(l), origin, inv, t);
    let tr = box_entry(bvh_node_at(r), origin, inv, t);
    let count = u32(tl != BOX_MISS) + u32(tr != BOX_MISS);
    // One entered: it is the near one. Both: the nearer (l on a tie).
    if (tr < tl) {
        return vec3<u32>(r, l, count);
    }
    return vec3<u32>(l, r, count);
}

// A stack walk of the BVH2 (twin of Walk in src/bvh/traverse.rs): after
// visiting node n, on to the nearer of its children that the ray enters
// before t (the other pushed), or for a leaf or a missed node to the top of
// the stack; false when it is empty.
fn next_node(n: BvhNode, origin: vec3<f32>, inv: vec3<f32>, t: f32, stack: ptr<private, array<u32, BVH_STACK_SIZE>>, sp: ptr<function, u32>, idx: ptr<function, u32>) -> bool {
    if (n.count == 0u) {
        let c = enter_children(n, origin, inv, t);
        if (c.z != 0u) {
            if (c.z == 2u && *sp < BVH_STACK_SIZE) {
                (*stack)[*sp] = c.y;
                *sp += 1u;
            }
            *idx = c.x;
            return true;
        }
    }
    if (*sp == 0u) {
        return false;
    }
    *sp -= 1u;
    *idx = (*stack)[*sp];
    return true;
}

// Walks the BVH2 from the top-level root, updating hit. Twin of `walk` in
// src/bvh/traverse.rs: a top-level reference past the primitives is an
// instance, walked in its object space by walk_object (one level deep),
// or after the instances a CSG solid (geometry/csg.wgsl).
fn walk_top(ray: Ray, hit: ptr<function, Hit>, any_hit: bool) {
    let inv = safe_inverse(ray.dir);
    let sh = ray_shear(ray.dir);
    if (box_entry(bvh_node_at(0), ray.origin, inv, (*hit).t) == BOX_MISS) {
        return;
    }
    var sp = 0u;
    var idx = 0u;
    loop {
        let n = bvh_node_at(idx);
        if (n.count > 0u) {
            for (var i = n.first; i < n.first + n.count; i++) {
                let pr = prim_ref_at(i);
                // Past the primitives: instances, then CSG solids.
#ifdef HAS_INSTANCES
                if (pr >= frame.num_triangles + frame.num_spheres && pr < frame.num_triangles + frame.num_spheres + frame.num_instances) {
                    let k = pr - frame.num_triangles - frame.num_spheres;
                    walk_object(bitcast<u32>(instance_word(k, INSTANCE_ROOT_WORD)), k, ray_to_object(k, ray), hit, any_hit);
                    continue;
                }
#endif
#ifdef HAS_CSG
                if (pr >= frame.num_triangles + frame.num_spheres + frame.num_instances) {
                    intersect_csg(pr - frame.num_triangles - frame.num_spheres - frame.num_instances, ray, hit);
                    continue;
                }
#endif
                intersect_slot(i, NONE, ray, sh, hit);
            }
            if (any_hit && (*hit).prim != NONE) {
                return;
            }
        }
        if (!next_node(n, ray.origin, inv, (*hit).t, &bvh_stack_top, &sp, &idx)) {
            break;
        }
    }
}

#ifdef HAS_INSTANCES
// An object's bottom-level BVH from node root, the ray in instance inst's
// object space.
fn walk_object(root: u32, inst: u32, ray: Ray, hit: ptr<function, Hit>, any_hit: bool) {
    let inv = safe_inverse(ray.dir);
    let sh = ray_shear(ray.dir);
    if (box_entry(bvh_node_at(root), ray.origin, inv, (*hit).t) == BOX_MISS) {
        return;
    }
    var sp = 0u;
    var idx = root;
    loop {
        let n = bvh_node_at(idx);
        if (n.count > 0u) {
            for (var i = n.first; i < n.first + n.count; i++) {
                intersect_slot(i, inst, ray, sh, hit);
            }
            if (any_hit && (*hit).prim != NONE) {
                return;
            }
        }
        if (!next_node(n, ray.origin, inv, (*hit).t, &bvh_stack_object, &sp, &idx)) {
            break;
        }
    }
}
#endif

fn traverse(ray: Ray, tmax: f32, any_hit: bool) -> Hit {
    var hit = Hit(tmax, NONE, 0.0, 0.0, NONE);
    if (frame.num_triangles + frame.num_spheres == 0u) {
        return hit;
    }
    walk_top(ray, &hit, any_hit);
    return hit;
}

#endif

fn intersect_scene(ray: Ray, tmax: f32) -> Hit {
    return traverse(ray, tmax, false);
}

fn occluded(ray: Ray, tmax: f32) -> bool {
    return traverse(ray, tmax, true).prim != NONE;
}
