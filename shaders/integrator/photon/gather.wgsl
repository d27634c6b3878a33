// The photon integrator's camera pass, twin of
// src/integrator/photon/gather.rs (the decomposition is described there and
// in docs/photon-mapping.md). One invocation per pixel of rows
// frame.row_start .. + frame.row_count adds frame.sample_count samples from
// frame.sample_start to the film, in sample order, as the path kernel does.
#import integrator/photon/estimate.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl
#import bvh/traverse.wgsl
#import lights/lights.wgsl
#import bsdf/bsdf.wgsl
#import camera.wgsl
#import integrator/surface.wgsl
#ifdef HAS_MEDIA
#import integrator/medium.wgsl
// The dielectrics the camera sample's path is inside (photon_sample resets
// it; follow_chain and direct read and update it).
var<private> gather_media: vec4<u32>;
#ifdef HAS_FOG
#import bsdf/phase.wgsl
// Segments marched through fog so far by this camera sample.
var<private> fog_marched: u32;

// Radiance scattered towards r's origin along its first len0 through
// medium, from the volume photons (twin of in_scattered in
// src/integrator/photon/gather.rs: ray marching, jittered by u).
fn in_scattered(r: Ray, len0: f32, medium: u32, u: f32, max_steps: u32) -> vec3<f32> {
    let st = extinction(medium);
    let g = medium_phase_g(medium);
    var thinnest = F32_MAX;
    for (var c = 0u; c < 3u; c++) {
        if (st[c] > 0.0) {
            thinnest = min(thinnest, st[c]);
        }
    }
    let len = min(len0, MARCH_OPTICAL_DEPTH / thinnest);
    let radius = params.radius;
    let n = max(u32(min(ceil(len / radius), f32(max_steps))), 1u);
    let dt = len / f32(n);
    let grid = params.grids[GRID_GLOBAL];
    let r2 = radius * radius;
    var sum = vec3<f32>(0.0);
    for (var k = 0u; k < n; k++) {
        let t = (f32(k) + u) * dt;
        let x = r.origin + r.dir * t;
        var lk = vec3<f32>(0.0);
        let run = lookup_run(grid, x, radius);
        for (var j = 0u; j < run.len; j++) {
            let i = run_item(run, j);
            let d = photon_pos(grid_items[i].a) - x;
            if (dot(d, d) < r2) {
                let p = photon(grid_items[i]);
                if (all(p.normal == vec3<f32>(0.0))) {
                    lk += p.power * hg_phase(g, dot(oct_decode(p.dir), r.dir));
                }
            }
        }
        sum += medium_transmittance(medium, t) * lk;
    }
    return sum * (dt / (4.0 / 3.0 * PI * radius * radius * radius));
}

struct FogHit {
    hit: Hit,
    beta: vec3<f32>,
    l: vec3<f32>,
    rays: u32,
}

// trace_media for the camera side in fog, adding the in-scattered radiance
// of each segment through a scattering medium (gather_media updated).
fn trace_fog(ray: Ray, key: PathKey, beta0: vec3<f32>, steps: u32) -> FogHit {
    var r = ray;
    var beta = beta0;
    var l = vec3<f32>(0.0);
    var dist = 0.0;
    for (var k = 0u; k <= MAX_SKIPPED; k++) {
        let hit = intersect_scene(r, F32_MAX);
        let medium = current_medium(gather_media);
        let len = select(hit.t, F32_MAX, hit.prim == NONE);
        let ss = medium_scattering(medium);
        if (max(ss.x, max(ss.y, ss.z)) > 0.0) {
            let u = path_f32(key, GDIM_MARCH + fog_marched);
            fog_marched++;
            l += beta * in_scattered(r, len, medium, u, steps);
        }
        beta *= medium_transmittance(medium, len);
        if (hit.prim == NONE) {
            return FogHit(hit, beta, l, k + 1u);
        }
        let sk = skipped_surface(gather_media, hit, r);
        if (!sk.skip) {
            return FogHit(Hit(dist + hit.t, hit.prim, hit.u, hit.v, hit.inst), beta, l, k + 1u);
        }
        let sh = sk.sh;
        gather_media = stack_cross(gather_media, sh.material, sk.front);
        dist += hit.t;
        r = spawn_ray(sh.p, sh.n, r.dir, frame.cam_pos.w);
    }
    return FogHit(Hit(F32_MAX, NONE, 0.0, 0.0, NONE), vec3<f32>(0.0), l, MAX_SKIPPED + 1u);
}
#endif
#endif

struct Vertex {
    s: SurfaceHit,
    n: vec3<f32>,
    wo: vec3<f32>,
    front: bool,
    t: f32,
    found: bool,
}

struct Chain {
    v: Vertex,
    beta: vec3<f32>,
    l: vec3<f32>,
    rays: u32,
}

fn direct(s: SurfaceHit, n: vec3<f32>, wo: vec3<f32>, m: Material, key: PathKey, d: u32, rays: ptr<function, u32>) -> vec3<f32> {
    if (frame.num_lights == 0u) {
        return vec3<f32>(0.0);
    }
    let lu = path_uv(key, d + 1u);
    let ls = sample_light(s.p, path_f32(key, d), lu.x, lu.y);
    if (ls.pdf <= 0.0 || dot(ls.wi, n) <= 0.0) {
        return vec3<f32>(0.0);
    }
    let ns = turned_shading_normal(s, n);
    var f = bsdf_eval(m, ns, s.dpdu, wo, ls.wi);
    if (max(f.x, max(f.y, f.z)) <= 0.0) {
        return vec3<f32>(0.0);
    }
    // MIS against the gather ray's BSDF sampling (follow_chain's mis_pdf).
    if (!ls.delta) {
        f *= power_heuristic(ls.pdf, bsdf_pdf(m, ns, s.dpdu, wo, ls.wi));
    }
    *rays += 1u;
    let shadow = spawn_ray(s.p, s.n, ls.wi, frame.cam_pos.w);
    let tmax = shadow_tmax(s.p, shadow.origin, ls.dist, SHADOW_EPS);
#ifdef HAS_MEDIA
    let sv = shadow_transmittance(shadow, tmax, gather_media);
    *rays += sv.rays - 1u;
    return f * ls.radiance * sv.tr / ls.pdf;
#else
    if (occluded(shadow, tmax)) {
        return vec3<f32>(0.0);
    }
    return f * ls.radiance / ls.pdf;
#endif
}

// mis_pdf > 0: a gather ray drawn from a non-delta lobe with this pdf; the
// emission its first segment meets counts with the power heuristic's weight
// against direct()'s light sampling at its origin (twin of gather.rs).
fn follow_chain(ray0: Ray, beta0: vec3<f32>, camera: bool, mis_pdf: f32, key: PathKey, d: u32, max_chain: u32) -> Chain {
    var out: Chain;
    out.beta = beta0;
    out.l = vec3<f32>(0.0);
    out.rays = 0u;
    out.v.found = false;
    var ray = ray0;
    var k = 0u;
    loop {
#ifdef HAS_MEDIA
#ifdef HAS_FOG
        let fh = trace_fog(ray, key, out.beta, select(GATHER_MARCH_STEPS, MAX_MARCH_STEPS, camera));
        let hit = fh.hit;
        out.beta = fh.beta;
        out.l += fh.l;
        out.rays += fh.rays;
#else
        let mh = trace_media(ray, gather_media, false, 0.0, 0.0);
        let hit = mh.hit;
        gather_media = mh.stack;
        out.beta *= mh.tr;
        out.rays += mh.rays;
#endif
#else
        let hit = intersect_scene(ray, F32_MAX);
        out.rays++;
#endif
        let mis = !camera && k == 0u && mis_pdf > 0.0;
        if (hit.prim == NONE) {
#ifdef HAS_SKY
            if ((camera || mis) && frame.sky_light != NONE) {
                let sky = light_at(frame.sky_light);
                var w = 1.0;
                if (mis) {
                    w = power_heuristic(mis_pdf, sky_light_pdf(sky, ray.origin, ray.dir));
                }
                out.l += out.beta * sky_radiance(sky, ray.dir) * w;
            }
#endif
            return out;
        }
        let s = surface_hit(hit, ray.origin, ray.dir);
        let wo = -ray.dir;
        let cos_o = dot(s.n, wo);
        if ((camera || mis) && s.light != NONE) {
            let light = light_at(s.light);
            if (emits_towards(light, cos_o)) {
                var w = 1.0;
                if (mis) {
                    w = power_heuristic(mis_pdf, area_light_pdf(light, ray.origin, hit.t, abs(cos_o)));
                }
#ifdef HAS_TEXTURES
                out.l += out.beta * emitted_at(light, s) * w;
#else
                out.l += out.beta * light.emission * w;
#endif
            }
        }
        let n = select(-s.n, s.n, cos_o >= 0.0);
        let m = material_at_hit(s);
        if (!bsdf_is_delta(m)) {
            out.v = Vertex(s, n, wo, cos_o >= 0.0, hit.t, true);
            return out;
        }
        if (k >= max_chain) {
            return out;
        }
#ifdef HAS_MEDIA
        let ms = sample_in_media(gather_media, s.material, m, turned_shading_normal(s, n), n, s.dpdu, wo, cos_o >= 0.0, true, path_f32(key, d + k), 0.0);
        let bs = ms.bs;
        gather_media = ms.stack;
#else
        let bs = bsdf_sample(m, turned_shading_normal(s, n), s.dpdu, wo, cos_o >= 0.0, true, path_f32(key, d + k), 0.0);
#endif
        if (bs.pdf <= 0.0 || (dot(bs.wi, n) <= 0.0 && !bsdf_transmits(m))) {
            return out;
        }
        out.beta *= bs.weight;
        ray = spawn_ray(s.p, s.n, bs.wi, frame.cam_pos.w);
        k++;
    }
    return out;
}

struct Sample {
    l: vec3<f32>,
    rays: u32,
}

// rho/pi E serves: Lambertian and no shading normal.
fn lambert_estimate(s: SurfaceHit, m: Material) -> bool {
    return m.kind == MATERIAL_DIFFUSE && all(s.ns == s.n);
}

// Reflected radiance towards wo from grid gi's photons at s.p: the sum of
// f(wo, photon direction) * power * weight * norm, the photons weighted by
// `filt` (FILTER_*, estimate.wgsl).
fn radiance_kernel(gi: u32, s: SurfaceHit, n: vec3<f32>, wo: vec3<f32>, m: Material, r: f32, filt: u32) -> vec3<f32> {
    let g = params.grids[gi];
    let run = lookup_run(g, s.p, r);
    let r2 = r * r;
    var sum = vec3<f32>(0.0);
    for (var j = 0u; j < run.len; j++) {
        let k = run_item(run, j);
        let d = photon_pos(grid_items[k].a) - s.p;
        let d2 = dot(d, d);
        if (d2 < r2) {
            let p = photon(grid_items[k]);
            let w = filter_weight(p, s.p, n, d2, r, filt);
            if (w > 0.0) {
                let wp = oct_decode(p.dir);
                // Flux per geometric area: eval(ns) / |ng . wp|.
                let cp = dot(n, wp);
                if (cp > 1e-4) {
                    let f = bsdf_eval(m, turned_shading_normal(s, n), s.dpdu, wo, wp) / cp;
                    sum += p.power * f * w;
                }
            }
        }
    }
    return sum * filter_norm(r, filt);
}

// Both maps, box kernel, BSDF-weighted, each at its own radius.
fn radiance_both(s: SurfaceHit, n: vec3<f32>, wo: vec3<f32>, m: Material, r: f32) -> vec3<f32> {
#ifdef HAS_CAUSTICS
    return radiance_kernel(GRID_GLOBAL, s, n, wo, m, r, FILTER_BOX) + radiance_kernel(GRID_CAUSTIC, s, n, wo, m, params.caustic_radius, FILTER_BOX);
#else
    return radiance_kernel(GRID_GLOBAL, s, n, wo, m, r, FILTER_BOX);
#endif
}

#ifdef HAS_CAUSTICS
// The caustic term at a gather vertex: cone filter of the caustic radius.
fn caustics(v: Vertex, m: Material) -> vec3<f32> {
    let k = params.caustic_k;
    if (lambert_estimate(v.s, m)) {
        return m.albedo.xyz * FRAC_1_PI * caustic_irradiance(v.s.p, v.n, params.caustic_radius, k);
    }
    return radiance_kernel(GRID_CAUSTIC, v.s, v.n, v.wo, m, params.caustic_radius, caustic_filter(k));
}
#endif

fn photon_sample(px: u32, py: u32, sample: u32) -> Sample {
    let key = path_key(frame.seed, py * frame.width + px, sample, min(frame.qmc_dims, GDIM_QMC_END));
    let j = path_uv(key, GDIM_PIXEL);
    let ray = camera_ray(f32(px) + j.x, f32(py) + j.y);
#ifdef HAS_MEDIA
    gather_media = EMPTY_STACK;
#ifdef HAS_FOG
    fog_marched = 0u;
#endif
#endif
    let c = follow_chain(ray, vec3<f32>(1.0), true, 0.0, key, GDIM_CAMERA_CHAIN, MAX_CAMERA_CHAIN);
    var beta = c.beta;
    var l = c.l;
    var rays = c.rays;
    if (!c.v.found) {
        return Sample(l, rays);
    }
    var v = c.v;
    let r = params.radius;
    let m = material_at_hit(v.s);
    if (params.final_gather == 0u) {
        if (!lambert_estimate(v.s, m)) {
            return Sample(l + beta * radiance_both(v.s, v.n, v.wo, m, r), rays);
        }
        let e = irradiance_both(v.s.p, v.n, r);
        return Sample(l + beta * m.albedo.xyz * FRAC_1_PI * e, rays);
    }
    l += beta * direct(v.s, v.n, v.wo, m, key, GDIM_NEE, &rays);
#ifdef HAS_CAUSTICS
    l += beta * caustics(v, m);
#endif
    for (var level = 0u; level <= MAX_CORNER_LEVELS; level++) {
        let base = GDIM_LEVEL + level * GDIM_PER_LEVEL;
        let mv = material_at_hit(v.s);
        let buv = path_uv(key, base + GDIM_BSDF_UV);
        let bs = bsdf_sample(mv, turned_shading_normal(v.s, v.n), v.s.dpdu, v.wo, v.front, true, buv.x, buv.y);
        if (bs.pdf <= 0.0 || (dot(bs.wi, v.n) <= 0.0 && !bsdf_transmits(mv))) {
            break;
        }
        beta *= bs.weight;
        let g = follow_chain(spawn_ray(v.s.p, v.s.n, bs.wi, frame.cam_pos.w), beta, bs.delta, select(bs.pdf, 0.0, bs.delta), key, base + GDIM_CHAIN, MAX_GATHER_CHAIN);
        l += g.l;
        beta = g.beta;
        rays += g.rays;
        if (!g.v.found) {
            break;
        }
        let y = g.v;
        let my = material_at_hit(y.s);
        if (y.t < CORNER_FACTOR * r && level < MAX_CORNER_LEVELS) {
            l += beta * direct(y.s, y.n, y.wo, my, key, base + GDIM_CORNER_NEE, &rays);
#ifdef HAS_CAUSTICS
            l += beta * caustics(y, my);
#endif
            v = y;
            continue;
        }
        if (lambert_estimate(y.s, my)) {
            l += beta * my.albedo.xyz * FRAC_1_PI * cached_irradiance(y.s.p, y.n, r);
        } else {
            l += beta * radiance_both(y.s, y.n, y.wo, my, r);
        }
        break;
    }
    return Sample(l, rays);
}

@compute @workgroup_size(PATH_WG_X, PATH_WG_Y, 1)
fn photon_gather(@builtin(global_invocation_id) gid: vec3<u32>) {
    let y = frame.row_start + gid.y;
    if (gid.x >= frame.width || gid.y >= frame.row_count || y >= frame.height) {
        return;
    }
    // The film buffer holds rows frame.film_row ..
    let pixel = (y - frame.film_row) * frame.width + gid.x;
    var sum = film[2u * pixel];
    var sq = film[2u * pixel + 1u];
    for (var k = 0u; k < frame.sample_count; k++) {
        let s = photon_sample(gid.x, y, frame.sample_start + k);
        sum += vec4<f32>(s.l, f32(s.rays));
        sq += vec4<f32>(s.l * s.l, 0.0);
    }
    film[2u * pixel] = sum;
    film[2u * pixel + 1u] = sq;
}
