// Compressed wide BVH traversal (Ylitie, Karras & Laine, HPG 2017), following
// obvhs's `traverse!` and `CwBvhNode::intersect_ray`, in 32-bit words (WGSL
// has no u64). Node encoding: src/bvh/cwbvh.rs. Imported by
// bvh/traverse.wgsl under BVH_CWBVH; defines traverse() like the BVH2 path.

// Byte `i` (0..8) of the 8-byte array stored little-endian in (lo, hi).
fn cw_byte(lo: u32, hi: u32, i: u32) -> u32 {
    return (select(lo, hi, i >= 4u) >> ((i & 3u) * 8u)) & 0xffu;
}

// Which children the ray enters: inner children set bit (24 + priority),
// leaf children their unary primitive count at the primitive offset.
fn cw_intersect_node(d: array<vec4<u32>, 5>, origin: vec3<f32>, inv: vec3<f32>, tmax: f32, oct_inv4: u32) -> u32 {
    let p = bitcast<vec3<f32>>(d[0].xyz);
    let e = d[0].w;
    let ext = vec3<f32>(bitcast<f32>((e & 0xffu) << 23u), bitcast<f32>(((e >> 8u) & 0xffu) << 23u), bitcast<f32>(((e >> 16u) & 0xffu) << 23u));
    let adj_inv = ext * inv;
    let adj_o = (p - origin) * inv;
    // Slabs widened by their absolute rounding bound (see src/bvh/cwbvh.rs).
    let err = (abs(adj_inv) * 255.0 + abs(adj_o)) * CW_SLAB_ERROR;
    var child_bits = vec2<u32>(0u);
    var bit_index = vec2<u32>(0u);
    let metas = vec2<u32>(d[1].z, d[1].w);
    for (var h = 0u; h < 2u; h++) {
        let m = metas[h];
        let is_inner = (m & (m << 1u)) & 0x10101010u;
        let inner_mask = (is_inner >> 4u) * 0xffu;
        bit_index[h] = (m ^ (oct_inv4 & inner_mask)) & 0x1f1f1f1fu;
        child_bits[h] = (m >> 5u) & 0x07070707u;
    }
    let neg = inv < vec3<f32>(0.0);
    var hit = 0u;
    for (var c = 0u; c < 8u; c++) {
        let lo = vec3<f32>(f32(cw_byte(d[2].x, d[2].y, c)), f32(cw_byte(d[3].x, d[3].y, c)), f32(cw_byte(d[4].x, d[4].y, c)));
        let hi = vec3<f32>(f32(cw_byte(d[2].z, d[2].w, c)), f32(cw_byte(d[3].z, d[3].w, c)), f32(cw_byte(d[4].z, d[4].w, c)));
        let qmin = select(lo, hi, neg);
        let qmax = select(hi, lo, neg);
        let t0 = qmin * adj_inv + adj_o - err;
        let t1 = qmax * adj_inv + adj_o + err;
        let tnear = max(max(t0.x, t0.y), max(t0.z, 0.0));
        let tfar = min(min(min(t1.x, t1.y), t1.z) * BOX_EXIT_SCALE, tmax * BOX_TIE_SCALE);
        if (tnear <= tfar) {
            let h = c / 4u;
            let sh = (c & 3u) * 8u;
            hit |= ((child_bits[h] >> sh) & 0xffu) << ((bit_index[h] >> sh) & 0xffu);
        }
    }
    return hit;
}

// The traversal stack lives at module scope: WGSL zero-initialises a
// function's local array on every call, and on llvmpipe that store (a
// scratch array per SIMD lane) cost more than the traversal itself.
// Entries above sp are never read, so one array per invocation serves
// every call.
var<private> cw_stack: array<vec2<u32>, CW_STACK_SIZE>;

// The ray's octant, as the node's child order wants it (per byte).
fn cw_octant(dir: vec3<f32>) -> u32 {
    return select(0x04040404u, 0u, dir.x < 0.0) | select(0x02020202u, 0u, dir.y < 0.0) | select(0x01010101u, 0u, dir.z < 0.0);
}

// One step of a walk (traverse, and the CSG crossings' walk in
// geometry/csg.wgsl): the nearest node of `current`'s group of entered
// inner children (the rest of the group pushed on `stack`), whose entered
// inner children become the group; returns its entered leaf children's
// references (first slot, unary bits), none when the group was empty.
// Twin of cw_step in src/bvh/cwbvh.rs.
fn cw_step(current: ptr<function, vec2<u32>>, stack: ptr<private, array<vec2<u32>, CW_STACK_SIZE>>, sp: ptr<function, u32>, origin: vec3<f32>, inv: vec3<f32>, t: f32, oct_inv4: u32) -> vec2<u32> {
    let hits_imask = (*current).y;
    if ((hits_imask & 0xff000000u) == 0u) {
        *current = vec2<u32>(0u, 0u);
        return vec2<u32>(0u, 0u);
    }
    let offset = firstLeadingBit(hits_imask);
    (*current).y &= ~(1u << offset);
    if (((*current).y & 0xff000000u) != 0u && *sp < CW_STACK_SIZE) {
        (*stack)[*sp] = *current;
        *sp += 1u;
    }
    let slot = (offset - 24u) ^ (oct_inv4 & 0xffu);
    let relative = countOneBits(hits_imask & ~(0xffffffffu << slot));
    let d = cw_node_at((*current).x + relative).d;
    let hitmask = cw_intersect_node(d, origin, inv, t, oct_inv4);
    *current = vec2<u32>(d[1].x, (hitmask & 0xff000000u) | (d[0].w >> 24u));
    return vec2<u32>(d[1].y, hitmask & 0x00ffffffu);
}

#ifdef HAS_CSG
// CSG solids' crossings walk their meshes' subtrees of this CWBVH.
#import geometry/csg.wgsl

// The CSG references traverse() meets are gathered here and intersected
// after the walk (or when CSG_PENDING have gathered, and then the walk
// resumes), so that the crossing loop runs outside the traversal loop,
// once for all the lanes that met one. The hit rule is a total order, so
// the nearest hit is the same in any order. Twin: CSG_PENDING in
// src/bvh/cwbvh.rs.
const CSG_PENDING: u32 = 4u;
var<private> csg_pending: array<u32, CSG_PENDING>;
#endif

// Two levels in one loop (twin of traverse_cwbvh in src/bvh/cwbvh.rs): a
// top-level leaf's reference to instance k saves the top level's place
// (its next nodes, its leaf's other references, its stack depth), carries
// the ray to object space and walks the object from the root in the
// instance's record on the same stack; when the object's part of the stack
// is spent, the top level resumes where it was.
fn traverse(world: Ray, tmax: f32, any_hit: bool) -> Hit {
    var hit = Hit(tmax, NONE, 0.0, 0.0, NONE);
    if (frame.num_triangles + frame.num_spheres == 0u) {
        return hit;
    }
    var ray = world;
    var inv = safe_inverse(ray.dir);
    var sh = ray_shear(ray.dir);
    var oct_inv4 = cw_octant(ray.dir);
    var sp = 0u;
    var current = vec2<u32>(0u, 0x80000000u);
    var prims = vec2<u32>(0u, 0u);
    let nprims = frame.num_triangles + frame.num_spheres;
#ifdef HAS_INSTANCES
    // The instance walked (NONE: the top level) and the top level's place.
    var inst = NONE;
    var top_sp = 0u;
    var top_current = vec2<u32>(0u, 0u);
    var top_prims = vec2<u32>(0u, 0u);
#else
    let inst = NONE;
#endif
#ifdef HAS_CSG
    var pending = 0u;
    loop {
#endif
    loop {
        // The leaf triangles entered, one per pass, as a do-while: llvmpipe
        // runs a loop's body once more, masked, after its last lane is done,
        // so the test at the end saves that pass whenever a lane had a
        // triangle (docs/performance.md, lavapipe). The same visits as the
        // while loop of the CPU twin (src/bvh/cwbvh.rs).
        loop {
            if (prims.y != 0u) {
                let local = firstLeadingBit(prims.y);
                prims.y &= ~(1u << local);
                let r = prim_ref_at(prims.x + local);
#ifdef HAS_CSG
                // A CSG solid (top level only): its crossings walk its
                // meshes' subtrees here too.
                if (r >= nprims + frame.num_instances) {
                    csg_pending[pending] = r - nprims - frame.num_instances;
                    pending++;
                    if (pending == CSG_PENDING || prims.y == 0u) {
                        break;
                    }
                    continue;
                }
#endif
#ifdef HAS_INSTANCES
                if (r >= nprims) {
                    let k = r - nprims;
                    top_sp = sp;
                    top_current = current;
                    top_prims = prims;
                    inst = k;
                    ray = ray_to_object(k, world);
                    inv = safe_inverse(ray.dir);
                    sh = ray_shear(ray.dir);
                    oct_inv4 = cw_octant(ray.dir);
                    current = vec2<u32>(bitcast<u32>(instance_word(k, INSTANCE_ROOT_WORD)), 0x80000000u);
                    break;
                }
#endif
                intersect_slot(prims.x + local, inst, ray, sh, &hit);
                if (any_hit && hit.prim != NONE) {
                    return hit;
                }
            }
            if (prims.y == 0u) {
                break;
            }
        }
#ifdef HAS_CSG
        if (pending == CSG_PENDING) {
            // The list is full: intersect them, then resume here.
            break;
        }
#endif
        prims = cw_step(&current, &cw_stack, &sp, ray.origin, inv, hit.t, oct_inv4);
        if (prims.y == 0u && (current.y & 0xff000000u) == 0u) {
#ifdef HAS_INSTANCES
            if (inst != NONE && sp == top_sp) {
                // The object is done: back to the top level.
                inst = NONE;
                ray = world;
                inv = safe_inverse(ray.dir);
                sh = ray_shear(ray.dir);
                oct_inv4 = cw_octant(ray.dir);
                current = top_current;
                prims = top_prims;
                continue;
            }
#endif
            if (sp == 0u) {
                break;
            }
            sp--;
            current = cw_stack[sp];
        }
    }
#ifdef HAS_CSG
    let full = pending == CSG_PENDING;
    for (var i = 0u; i < pending; i++) {
        intersect_csg(csg_pending[i], world, &hit);
        if (any_hit && hit.prim != NONE) {
            return hit;
        }
    }
    pending = 0u;
    if (!full) {
        break;
    }
    }
#endif
    return hit;
}
