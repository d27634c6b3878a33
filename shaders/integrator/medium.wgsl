// Media along rays: Beer's law in homogeneous media, nested dielectrics
// with priorities, index-matched boundaries that are no surface at all.
// Twin of src/integrator/medium.rs (the rules are written there), for
// scenes with media only (HAS_MEDIA). A medium stack is a vec4<u32> of
// dielectric material indices, first entered first, NONE in the free
// slots after the used ones (MEDIA_STACK = 4 entries).
#import shared/bindings.wgsl
#import bvh/traverse.wgsl
#import geometry/ray.wgsl
#import integrator/surface.wgsl
#import bsdf/bsdf.wgsl

const EMPTY_STACK: vec4<u32> = vec4<u32>(NONE, NONE, NONE, NONE);

fn stack_top(s: vec4<u32>) -> u32 {
    var best = NONE;
    var best_priority = -2147483647 - 1;
    for (var i = 0u; i < 4u; i++) {
        let e = s[i];
        if (e != NONE) {
            let p = material_at(e).priority;
            if (p >= best_priority) {
                best = e;
                best_priority = p;
            }
        }
    }
    return best;
}

fn stack_push(s: vec4<u32>, m: u32) -> vec4<u32> {
    var r = s;
    for (var i = 0u; i < 4u; i++) {
        if (r[i] == NONE) {
            r[i] = m;
            return r;
        }
    }
    return r;
}

fn stack_remove(s: vec4<u32>, m: u32) -> vec4<u32> {
    var k = 4u;
    for (var i = 0u; i < 4u; i++) {
        if (s[i] == m) {
            k = i;
        }
    }
    if (k == 4u) {
        return s;
    }
    var r = s;
    for (var i = k; i < 3u; i++) {
        r[i] = r[i + 1u];
    }
    r[3] = NONE;
    return r;
}

fn current_medium(s: vec4<u32>) -> u32 {
    let top = stack_top(s);
    if (top == NONE) {
        return frame.camera_medium;
    }
    return material_at(top).medium;
}

// sigma_t = sigma_a + sigma_s (zero for vacuum).
fn extinction(medium: u32) -> vec3<f32> {
    if (medium == NONE) {
        return vec3<f32>(0.0);
    }
    let b = frame.media_base + MEDIUM_WORDS * medium;
    return vec3<f32>(aux_at(b), aux_at(b + 1u), aux_at(b + 2u)) + vec3<f32>(aux_at(b + 4u), aux_at(b + 5u), aux_at(b + 6u));
}

fn medium_scattering(medium: u32) -> vec3<f32> {
    if (medium == NONE) {
        return vec3<f32>(0.0);
    }
    let b = frame.media_base + MEDIUM_WORDS * medium;
    return vec3<f32>(aux_at(b + 4u), aux_at(b + 5u), aux_at(b + 6u));
}

fn medium_phase_g(medium: u32) -> f32 {
    return aux_at(frame.media_base + MEDIUM_WORDS * medium + 3u);
}

fn medium_transmittance(medium: u32, t: f32) -> vec3<f32> {
    if (medium == NONE) {
        return vec3<f32>(1.0);
    }
    return exp(-(extinction(medium) * t));
}

struct MediumCrossing {
    skip: bool,
    eta_i: f32,
    eta_t: f32,
}

fn ior_of(e: u32, outside: f32) -> f32 {
    if (e == NONE) {
        return outside;
    }
    return material_at(e).params.x;
}

fn crossing(s: vec4<u32>, m: u32, front: bool) -> MediumCrossing {
    let mat = material_at(m);
    let top = stack_top(s);
    if (front) {
        if (top != NONE && material_at(top).priority > mat.priority) {
            return MediumCrossing(true, 1.0, 1.0);
        }
        let eta_i = ior_of(top, mat.params.y);
        return MediumCrossing(eta_i == mat.params.x, eta_i, mat.params.x);
    }
    if (top != m) {
        return MediumCrossing(true, 1.0, 1.0);
    }
    let eta_t = ior_of(stack_top(stack_remove(s, m)), mat.params.y);
    return MediumCrossing(mat.params.x == eta_t, mat.params.x, eta_t);
}

fn stack_cross(s: vec4<u32>, m: u32, front: bool) -> vec4<u32> {
    if (front) {
        return stack_push(s, m);
    }
    return stack_remove(s, m);
}

struct Skipped {
    skip: bool,
    sh: SurfaceHit,
    front: bool,
}

// The surface hit of ray r and the side it is met from when it is a skipped
// interface for stack s (twin of skipped_surface in
// src/integrator/medium.rs): the primitive's material is looked at first,
// so a real surface costs no surface evaluation here.
fn skipped_surface(s: vec4<u32>, hit: Hit, r: Ray) -> Skipped {
    var out: Skipped;
    out.skip = false;
    var material = 0u;
    if (hit.prim < frame.num_triangles) {
        material = triangle_at(hit.prim).material;
    }
#ifdef HAS_SPHERES
    else {
        material = sphere_at(hit.prim - frame.num_triangles).material;
    }
#endif
    if (material_at(material).kind != MATERIAL_DIELECTRIC) {
        return out;
    }
    out.sh = surface_hit(hit, r.origin, r.dir);
    out.front = dot(out.sh.n, r.dir) < 0.0;
    out.skip = crossing(s, out.sh.material, out.front).skip;
    return out;
}

struct MediaSample {
    bs: BsdfSample,
    stack: vec4<u32>,
}

// BSDF sampling at a real surface (material mi, m as evaluated there) in
// a scene with media: a
// dielectric's indices come from the stack, a refraction updates it.
fn sample_in_media(stack: vec4<u32>, mi: u32, m: Material, ns: vec3<f32>, n: vec3<f32>, dpdu: vec3<f32>, wo: vec3<f32>, front: bool, radiance: bool, u: f32, v: f32) -> MediaSample {
#ifdef MAT_DIELECTRIC
    if (m.kind == MATERIAL_DIELECTRIC) {
        let c = crossing(stack, mi, front);
        let bs = dielectric_sample_eta(ns, wo, c.eta_i, c.eta_t, radiance, u);
        var s = stack;
        if (bs.pdf > 0.0 && dot(bs.wi, n) < 0.0) {
            s = stack_cross(stack, mi, front);
        }
        return MediaSample(bs, s);
    }
#endif
    return MediaSample(bsdf_sample(m, ns, dpdu, wo, front, radiance, u, v), stack);
}

struct MediaHit {
    hit: Hit,
    tr: vec3<f32>,
    rays: u32,
    stack: vec4<u32>,
    // A scattering event at hit.t along the ray (HAS_FOG, sampled only),
    // at scatter_p.
    scattered: bool,
    scatter_p: vec3<f32>,
}

// T / mean(T) of the sampled segments' optical depth tau.
fn free_flight_weight(tau: vec3<f32>) -> vec3<f32> {
    let t = exp(-tau);
    let pdf = (t.x + t.y + t.z) / 3.0;
    return select(vec3<f32>(0.0), t / pdf, pdf > 0.0);
}

// The next real surface along ray and the weight of the way there (hit.t
// from ray's origin), through skipped interfaces; the stack after them.
// With `sampled` (HAS_FOG), free flights through scattering media from
// (uc, ud) as src/integrator/medium.rs documents.
fn trace_media(ray: Ray, stack: vec4<u32>, sampled: bool, uc: f32, ud: f32) -> MediaHit {
    var r = ray;
    var s = stack;
    var tr = vec3<f32>(1.0);
    var dist = 0.0;
#ifdef HAS_FOG
    let c = min(u32(uc * 3.0), 2u);
    var budget = -log(1.0 - ud);
    var tau = vec3<f32>(0.0);
#endif
    for (var k = 0u; k <= MAX_SKIPPED; k++) {
        let hit = intersect_scene(r, F32_MAX);
        let medium = current_medium(s);
        let len = select(hit.t, F32_MAX, hit.prim == NONE);
        var sampled_here = false;
#ifdef HAS_FOG
        if (sampled && max(medium_scattering(medium).x, max(medium_scattering(medium).y, medium_scattering(medium).z)) > 0.0) {
            sampled_here = true;
            let st = extinction(medium);
            if (st[c] * len > budget) {
                let t = budget / st[c];
                let at = exp(-(tau + st * t));
                let pdf = dot(st * at, vec3<f32>(1.0)) / 3.0;
                let w = select(vec3<f32>(0.0), medium_scattering(medium) * at / pdf, pdf > 0.0);
                return MediaHit(Hit(dist + t, NONE, 0.0, 0.0, NONE), tr * w, k + 1u, s, true, r.origin + r.dir * t);
            }
            budget -= st[c] * len;
            tau += st * len;
        }
#endif
        if (!sampled_here) {
            tr *= medium_transmittance(medium, len);
        }
        var w = vec3<f32>(1.0);
#ifdef HAS_FOG
        if (sampled) {
            w = free_flight_weight(tau);
        }
#endif
        if (hit.prim == NONE) {
            return MediaHit(hit, tr * w, k + 1u, s, false, vec3<f32>(0.0));
        }
        let sk = skipped_surface(s, hit, r);
        if (!sk.skip) {
            return MediaHit(Hit(dist + hit.t, hit.prim, hit.u, hit.v, hit.inst), tr * w, k + 1u, s, false, vec3<f32>(0.0));
        }
        let sh = sk.sh;
        s = stack_cross(s, sh.material, sk.front);
        dist += hit.t;
        r = spawn_ray(sh.p, sh.n, r.dir, frame.cam_pos.w);
    }
    return MediaHit(Hit(F32_MAX, NONE, 0.0, 0.0, NONE), vec3<f32>(0.0), MAX_SKIPPED + 1u, s, false, vec3<f32>(0.0));
}

struct ShadowTr {
    tr: vec3<f32>,
    rays: u32,
}

// A shadow ray's transmittance from inside stack up to tmax: 0 when a real
// surface blocks it.
fn shadow_transmittance(ray: Ray, tmax: f32, stack: vec4<u32>) -> ShadowTr {
    var s = stack;
    var r = ray;
    var tr = vec3<f32>(1.0);
    var left = tmax;
    for (var k = 0u; k <= MAX_SKIPPED; k++) {
        let hit = intersect_scene(r, left);
        let medium = current_medium(s);
        if (hit.prim == NONE) {
            return ShadowTr(tr * medium_transmittance(medium, left), k + 1u);
        }
        let sk = skipped_surface(s, hit, r);
        if (!sk.skip) {
            return ShadowTr(vec3<f32>(0.0), k + 1u);
        }
        let sh = sk.sh;
        tr *= medium_transmittance(medium, hit.t);
        s = stack_cross(s, sh.material, sk.front);
        let next = spawn_ray(sh.p, sh.n, r.dir, frame.cam_pos.w);
        left -= hit.t + dot(next.origin - sh.p, r.dir);
        if (left <= 0.0) {
            return ShadowTr(tr, k + 1u);
        }
        r = next;
    }
    return ShadowTr(vec3<f32>(0.0), MAX_SKIPPED + 1u);
}
