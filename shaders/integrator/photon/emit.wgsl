// Photon emission and tracing, one invocation per photon path: twin of
// src/integrator/photon/emit.rs (the algorithm is described there). Stored
// photons are appended with atomics; their ids (path x MAX_PHOTON_BOUNCES
// + bounce) make the grid built from them independent of that order.
#import integrator/photon/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl
#import bvh/traverse.wgsl
#import lights/lights.wgsl
#import bsdf/bsdf.wgsl
#import integrator/surface.wgsl
#ifdef HAS_MEDIA
#import integrator/medium.wgsl
#ifdef HAS_FOG
#import bsdf/phase.wgsl
#endif
#endif

struct Emitted {
    ray: Ray,
    power: vec3<f32>,
}

// A uniform point on the disk of radius r facing d behind the scene's
// bounding sphere (centre c): where photons from infinity start.
fn disk_origin(c: vec3<f32>, r: f32, d: vec3<f32>, u: f32, v: f32) -> vec3<f32> {
    let basis = onb(d);
    let disk = cosine_hemisphere(u, v);
    return c - d * r + (basis.t * disk.x + basis.b * disk.y) * r;
}

#ifdef HAS_PORTALS
// A sky photon's start on the portals and its flux (zero when rejected or
// hidden): twin of emit.rs's emit_through_portals.
fn emit_through_portals(light: Light, pos: vec2<f32>, dir: vec2<f32>, scale: f32) -> Emitted {
    let pick = pick_portal(pos.x);
    let p = portal_at(pick.index);
    let y = portal_point(p, pick.u, pos.y);
    let n = p.normal;
    var d: vec3<f32>;
    if (dir.x < 0.5) {
        d = -sky_dir_sample(light, 2.0 * dir.x, dir.y);
    } else {
        let l = cosine_hemisphere(2.0 * dir.x - 1.0, dir.y);
        let basis = onb(n);
        d = normalize(basis.t * l.x + basis.b * l.y + n * l.z);
    }
    let cos = dot(d, n);
    if (!(cos > 0.0)) {
        return Emitted(Ray(y, d), vec3<f32>(0.0));
    }
    let pdf = 0.5 * (sky_dir_pdf(light, -d) + cos * FRAC_1_PI);
    if (!(pdf > 0.0) || occluded(Ray(y, -d), F32_MAX)) {
        return Emitted(Ray(y, d), vec3<f32>(0.0));
    }
    return Emitted(Ray(y, d), sky_radiance(light, -d) * (cos * p.total_area / pdf * scale));
}
#endif

struct EmissionNumbers {
    // Light choice, point (2), direction (2).
    sel: f32,
    pos: vec2<f32>,
    dir: vec2<f32>,
    // 1 / p(u): the flux's factor.
    weight: f32,
}

fn guide_res(d: u32) -> u32 {
    switch (d) {
        case 0u: { return GUIDE_RES_0; }
        case 1u: { return GUIDE_RES_1; }
        case 2u: { return GUIDE_RES_2; }
        case 3u: { return GUIDE_RES_3; }
        default: { return GUIDE_RES_4; }
    }
}

// The guide's CDF lives in the grid-build scratch during emission.
fn guide_cdf_at(b: u32) -> f32 {
    return bitcast<f32>(scratch_bucket[b]);
}

// The emission numbers of a photon path, guided where the pass is: twin of
// guided_numbers in src/integrator/photon/guide.rs.
fn guided_numbers(key: PathKey) -> EmissionNumbers {
    let up = path_uv(key, PDIM_LIGHT_POS);
    let ud = path_uv(key, PDIM_LIGHT_DIR);
    var u = array<f32, 5>(path_f32(key, PDIM_LIGHT_SELECT), up.x, up.y, ud.x, ud.y);
    var weight = 1.0;
    if (params.guided != 0u) {
        let g = path_f32(key, PDIM_GUIDE);
        if (g >= 0.5) {
            let x = 2.0 * g - 1.0;
            var lo = 0u;
            var hi = GUIDE_BINS - 1u;
            while (lo < hi) {
                let mid = (lo + hi) / 2u;
                if (x < guide_cdf_at(mid)) {
                    hi = mid;
                } else {
                    lo = mid + 1u;
                }
            }
            var b = lo;
            for (var k = 0u; k < 5u; k++) {
                let d = 4u - k;
                let r = guide_res(d);
                u[d] = min((f32(b % r) + u[d]) / f32(r), f32(b % r + 1u) / f32(r) - GUIDE_BELOW_EDGE);
                b /= r;
            }
        }
        var bin = 0u;
        for (var d = 0u; d < 5u; d++) {
            let r = guide_res(d);
            bin = bin * r + min(u32(u[d] * f32(r)), r - 1u);
        }
        var below = 0.0;
        if (bin > 0u) {
            below = guide_cdf_at(bin - 1u);
        }
        let density = (guide_cdf_at(bin) - below) * f32(GUIDE_BINS);
        weight = 1.0 / (0.5 + 0.5 * density);
    }
    return EmissionNumbers(u[0], vec2<f32>(u[1], u[2]), vec2<f32>(u[3], u[4]), weight);
}

fn emit_photon(key: PathKey) -> Emitted {
    let nums = guided_numbers(key);
    var e = emit_with(nums);
    e.power *= nums.weight;
    return e;
}

fn emit_with(nums: EmissionNumbers) -> Emitted {
    let light = light_at(select_light(nums.sel));
    let le = light.emission;
    let scale = 1.0 / (light.select_pdf * f32(params.paths));
#ifdef HAS_SKY
    if (light.kind == LIGHT_SKY) {
        let c = params.scene_sphere.xyz;
        let r = params.scene_sphere.w;
#ifdef HAS_PORTALS
        return emit_through_portals(light, vec2<f32>(nums.pos.x, nums.pos.y), vec2<f32>(nums.dir.x, nums.dir.y), scale);
#else
#ifdef HAS_ENVMAP
        if (light.prim != NONE) {
            let es = env_sample(light.prim, nums.dir.x, nums.dir.y);
            let d = -es.dir;
            let o = disk_origin(c, r, d, nums.pos.x, nums.pos.y);
            var flux = vec3<f32>(0.0);
            if (es.pdf > 0.0) {
                flux = env_eval(light.prim, es.dir) * (PI * r * r / es.pdf * scale);
            }
            return Emitted(Ray(o, d), flux);
        }
#endif
        let d = -uniform_sphere(nums.dir.x, nums.dir.y);
        let o = disk_origin(c, r, d, nums.pos.x, nums.pos.y);
        return Emitted(Ray(o, d), le * (PI * r * r * 4.0 * PI * scale));
#endif
    }
#endif
#ifdef HAS_PUNCTUAL_LIGHTS
    if (light.kind == LIGHT_POINT) {
        let d = uniform_sphere(nums.dir.x, nums.dir.y);
        return Emitted(Ray(light.position, d), le * (4.0 * PI * scale));
    }
    if (light.kind == LIGHT_SPOT) {
        let axis = light.direction;
        let one_minus = 1.0 - light.cos_outer;
        let cos_t = 1.0 - nums.dir.x * one_minus;
        let sin_t = sqrt(max(1.0 - cos_t * cos_t, 0.0));
        let phi = 2.0 * PI * nums.dir.y;
        let sb = onb(axis);
        let d = normalize(sb.t * (sin_t * cos(phi)) + sb.b * (sin_t * sin(phi)) + axis * cos_t);
        return Emitted(Ray(light.position, d), le * (spot_falloff(light, cos_t) * 2.0 * PI * one_minus * scale));
    }
    if (light.kind == LIGHT_DIRECTIONAL) {
        let d = light.direction;
        let c = params.scene_sphere.xyz;
        let r = params.scene_sphere.w;
        let o = disk_origin(c, r, d, nums.pos.x, nums.pos.y);
        return Emitted(Ray(o, d), le * (PI * r * r * scale));
    }
#endif
    var p: vec3<f32>;
    var n: vec3<f32>;
    let u0 = nums.pos.x;
    let u1 = nums.pos.y;
    var bary = vec2<f32>(0.0);
    if (light.kind == LIGHT_TRIANGLE) {
        let tri = triangle_at(light.prim);
        let b = uniform_triangle(u0, u1);
        bary = b;
        p = triangle_point(tri, b.x, b.y);
        n = triangle_normal(tri);
    } else {
#ifdef HAS_SPHERES
        let s = sphere_at(light.prim);
        var surf: SphereSurface;
        if (light.kind == LIGHT_DISK) {
            surf = disk_point(s, u0, u1);
        } else {
            surf = sphere_normal_and_point(s, s.center + uniform_sphere(u0, u1) * s.radius);
        }
        p = surf.p;
        n = surf.n;
#endif
    }
    var ud = nums.dir.x;
    var sides = 1.0;
    if (light_two_sided(light)) {
        sides = 2.0;
        if (ud < 0.5) {
            ud *= 2.0;
        } else {
            ud = 2.0 * ud - 1.0;
            n = -n;
        }
    }
    let l = cosine_hemisphere(min(ud, 1.0), nums.dir.y);
    let basis = onb(n);
    let d = normalize(basis.t * l.x + basis.b * l.y + n * l.z);
#ifdef HAS_TEXTURES
    // A textured emitter's radiance at the point.
    let lp = emitted_at_point(light, p, bary);
#else
    let lp = le;
#endif
    return Emitted(spawn_ray(p, n, d, frame.cam_pos.w), lp * (PI * light.area * sides * scale));
}

fn store_photon(caustic: bool, ph: Photon) {
    if (caustic) {
        let slot = atomicAdd(&counters[0], 1u);
        if (slot < params.capacity) {
            raw_caustic[slot] = words(ph);
        }
    } else {
        let slot = atomicAdd(&counters[1], 1u);
        if (slot < params.capacity) {
            raw_global[slot] = words(ph);
        }
    }
}

@compute @workgroup_size(64, 1, 1)
fn emit_photons(@builtin(global_invocation_id) gid: vec3<u32>, @builtin(num_workgroups) groups: vec3<u32>) {
    let index = params.emit_base + gid.y * groups.x * 64u + gid.x;
    if (index >= params.paths) {
        return;
    }
    let key = photon_path_key(frame.seed, params.pass_index, index, min(frame.qmc_dims, PDIM_QMC_END));
    let e = emit_photon(key);
    var ray = e.ray;
    var beta = e.power;
    var all_specular = true;
    var rays = 0u;
#ifdef HAS_MEDIA
    // Lights sit in the camera's medium.
    var media = EMPTY_STACK;
#endif
    for (var bounce = 0u; bounce < MAX_PHOTON_BOUNCES; bounce++) {
        if (max(beta.x, max(beta.y, beta.z)) <= 0.0) {
            break;
        }
#ifdef HAS_MEDIA
#ifdef HAS_FOG
        // Free flights through fog.
        let dm = PDIM_MEDIUM + bounce * PDIM_PER_MEDIUM;
        let before = beta;
        let mh = trace_media(ray, media, true, path_f32(key, dm), path_f32(key, dm + 1u));
#else
        let mh = trace_media(ray, media, false, 0.0, 0.0);
#endif
        let hit = mh.hit;
        media = mh.stack;
        beta *= mh.tr;
        rays += mh.rays;
#ifdef HAS_FOG
        if (mh.scattered) {
            // A volume photon in the global map, with no normal; then HG.
            let vb = PDIM_BOUNCE + bounce * PDIM_PER_BOUNCE;
            let x = mh.scatter_p;
            if (path_f32(key, vb + PDIM_STORE) * params.q < 1.0) {
                store_photon(false, Photon(x, index * MAX_PHOTON_BOUNCES + bounce, beta * params.q, oct_encode(-ray.dir), vec3<f32>(0.0), 0u));
            }
            let qv = min(max(beta.x, max(beta.y, beta.z)) / max(before.x, max(before.y, before.z)), 1.0);
            if (!(qv > 0.0) || path_f32(key, vb + PDIM_ROULETTE) >= qv) {
                break;
            }
            beta /= qv;
            let hu = path_uv(key, vb + PDIM_BSDF_UV);
            let hs = hg_sample(medium_phase_g(current_medium(media)), ray.dir, hu.x, hu.y);
            all_specular = false;
            ray = Ray(x, hs.xyz);
            continue;
        }
#endif
        if (hit.prim == NONE || max(beta.x, max(beta.y, beta.z)) <= 0.0) {
            break;
        }
#else
        let hit = intersect_scene(ray, F32_MAX);
        rays++;
        if (hit.prim == NONE) {
            break;
        }
#endif
        let s = surface_hit(hit, ray.origin, ray.dir);
        let wo = -ray.dir;
        let cos_o = dot(s.n, wo);
        let n = select(-s.n, s.n, cos_o >= 0.0);
        let material = material_at_hit(s);
        let base = PDIM_BOUNCE + bounce * PDIM_PER_BOUNCE;
        if (!bsdf_is_delta(material)) {
            var stored_caustic = false;
            let id = index * MAX_PHOTON_BOUNCES + bounce;
            var ph = Photon(s.p, id, vec3<f32>(0.0), oct_encode(wo), n, 0u);
#ifdef HAS_CAUSTICS
            if (all_specular && bounce > 0u) {
                ph.power = beta;
                store_photon(true, ph);
                stored_caustic = true;
            }
#endif
            if (!stored_caustic && path_f32(key, base + PDIM_STORE) * params.q < 1.0) {
                let pw = beta * params.q;
                ph.power = pw;
                store_photon(false, ph);
            }
        }
        let ns = turned_shading_normal(s, n);
        let bu = path_uv(key, base + PDIM_BSDF_UV);
#ifdef HAS_MEDIA
        let ms = sample_in_media(media, s.material, material, ns, n, s.dpdu, wo, cos_o >= 0.0, false, bu.x, bu.y);
        let bs = ms.bs;
        media = ms.stack;
#else
        let bs = bsdf_sample(material, ns, s.dpdu, wo, cos_o >= 0.0, false, bu.x, bu.y);
#endif
        if (bs.pdf <= 0.0 || (dot(bs.wi, n) <= 0.0 && !bsdf_transmits(material))) {
            break;
        }
        var adjoint = 1.0;
        if (any(ns != n)) {
            adjoint = adjoint_shading_correction(n, ns, wo, bs.wi);
        }
        let next = beta * bs.weight * adjoint;
        let q = min(max(next.x, max(next.y, next.z)) / max(beta.x, max(beta.y, beta.z)), 1.0);
        if (path_f32(key, base + PDIM_ROULETTE) >= q) {
            break;
        }
        beta = next / q;
        all_specular = all_specular && bs.delta;
        ray = spawn_ray(s.p, s.n, bs.wi, frame.cam_pos.w);
    }
    atomicAdd(&counters[2], rays);
}
