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
}

fn safe_inverse(d: vec3<f32>) -> vec3<f32> {
    let big = select(vec3<f32>(1e30), vec3<f32>(-1e30), d < vec3<f32>(0.0));
    return select(1.0 / d, big, abs(d) < vec3<f32>(1e-30));
}

// Entry distance into the node's box, or BOX_MISS.
fn box_entry(n: BvhNode, origin: vec3<f32>, inv: vec3<f32>, tmax: f32) -> f32 {
    let t0 = (v3(n.min) - origin) * inv;
    let t1 = (v3(n.max) - origin) * inv;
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
fn closer(t: f32, prim: u32, hit: Hit) -> bool {
    return t > 0.0 && (t < hit.t || (t == hit.t && prim < hit.prim && hit.prim != NONE));
}

fn intersect_prim(prim: u32, ray: Ray, sh: RayShear, hit: ptr<function, Hit>) {
    if (prim < frame.num_triangles) {
        let h = intersect_triangle(triangles[prim], ray, sh, (*hit).t);
        if (closer(h.x, prim, *hit)) {
            *hit = Hit(h.x, prim, h.y, h.z);
        }
    }
#ifdef HAS_SPHERES
    else {
        let t = intersect_sphere(spheres[prim - frame.num_triangles], ray, (*hit).t);
        if (closer(t, prim, *hit)) {
            *hit = Hit(t, prim, 0.0, 0.0);
        }
    }
#endif
}

#ifdef BVH_CWBVH
#import bvh/cwbvh.wgsl
#else
fn traverse(ray: Ray, tmax: f32, any_hit: bool) -> Hit {
    var hit = Hit(tmax, NONE, 0.0, 0.0);
    let inv = safe_inverse(ray.dir);
    let sh = ray_shear(ray.dir);
    if (frame.num_triangles + frame.num_spheres == 0u || box_entry(bvh_nodes[0], ray.origin, inv, tmax) == BOX_MISS) {
        return hit;
    }
    var stack: array<u32, BVH_STACK_SIZE>;
    var sp = 0u;
    var idx = 0u;
    loop {
        let n = bvh_nodes[idx];
        var descend = false;
        if (n.count > 0u) {
            for (var i = n.first; i < n.first + n.count; i++) {
                intersect_prim(prim_refs[i], ray, sh, &hit);
            }
            if (any_hit && hit.prim != NONE) {
                return hit;
            }
        } else {
            let l = n.first;
            let r = l + 1u;
            let tl = box_entry(bvh_nodes[l], ray.origin, inv, hit.t);
            let tr = box_entry(bvh_nodes[r], ray.origin, inv, hit.t);
            if (tl != BOX_MISS || tr != BOX_MISS) {
                var near = l;
                var far = r;
                var tfar = tr;
                if (tr < tl) {
                    near = r;
                    far = l;
                    tfar = tl;
                }
                if (tfar != BOX_MISS && sp < BVH_STACK_SIZE) {
                    stack[sp] = far;
                    sp++;
                }
                idx = near;
                descend = true;
            }
        }
        if (!descend) {
            if (sp == 0u) {
                break;
            }
            sp--;
            idx = stack[sp];
        }
    }
    return hit;
}

#endif

fn intersect_scene(ray: Ray, tmax: f32) -> Hit {
    return traverse(ray, tmax, false);
}

fn occluded(ray: Ray, tmax: f32) -> bool {
    return traverse(ray, tmax, true).prim != NONE;
}
