// Unidirectional path tracing with next-event estimation and MIS (power
// heuristic), Russian roulette from depth RR_DEPTH, no clamping (no light
// sampling at delta vertices; emission after a delta bounce counts fully); max_depth
// counted as in Mitsuba 3. Twin of src/integrator/path.rs, line for line: a
// path is a PathState advanced one bounce at a time by path_step. The
// megakernel (integrator/path.wgsl) loops over steps; the wavefront variant
// (integrator/wavefront.wgsl) runs one step per dispatch.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl
#import bvh/traverse.wgsl
#import lights/lights.wgsl
#import bsdf/bsdf.wgsl
#import camera.wgsl
#import integrator/surface.wgsl
#ifdef HAS_MEDIA
#import integrator/medium.wgsl
#ifdef HAS_FOG
#import bsdf/phase.wgsl
#endif
#endif

struct PathState {
    key: PathKey,
    ray: Ray,
    radiance: vec3<f32>,
    beta: vec3<f32>,
    prev_pdf: f32,
    prev_delta: bool,
    rays: u32,
    depth: u32,
    done: bool,
#ifdef HAS_MEDIA
    // The dielectrics the ray is inside (integrator/medium.wgsl).
    media: vec4<u32>,
#endif
}

fn path_start(px: u32, py: u32, sample: u32) -> PathState {
    let key = path_key(frame.seed, py * frame.width + px, sample, min(frame.qmc_dims, DIM_QMC_END));
    let j = path_uv(key, DIM_PIXEL);
    let ray = camera_ray(f32(px) + j.x, f32(py) + j.y);
#ifdef HAS_MEDIA
    return PathState(key, ray, vec3<f32>(0.0), vec3<f32>(1.0), 0.0, false, 0u, 0u, false, EMPTY_STACK);
#else
    return PathState(key, ray, vec3<f32>(0.0), vec3<f32>(1.0), 0.0, false, 0u, 0u, false);
#endif
}

// Russian roulette once the path has RR_DEPTH scattering events (after
// the bounce whose dimensions start at base): survival with probability
// min(max beta, 0.95), and beta divided by it (twin of russian_roulette in
// src/integrator/path.rs).
fn russian_roulette(st: ptr<function, PathState>, base: u32) {
    if ((*st).depth >= RR_DEPTH) {
        let b = (*st).beta;
        let q = min(max(b.x, max(b.y, b.z)), 0.95);
        if (path_f32((*st).key, base + DIM_ROULETTE) >= q) {
            (*st).done = true;
            return;
        }
        (*st).beta /= q;
    }
}

#ifdef HAS_MEDIA
#ifdef HAS_FOG
// A scattering event at distance t along the path's ray (path_step's twin
// of volume_shade and the volume branch of path_continue in
// src/integrator/path.rs): NEE with the phase function, MIS against phase
// sampling, then an exact HG sample.
fn volume_step(st: ptr<function, PathState>, t: f32) {
    let key = (*st).key;
    let ray = (*st).ray;
    let depth = (*st).depth;
    let p = ray.origin + ray.dir * t;
    if (depth + 1u >= frame.max_depth) {
        (*st).done = true;
        return;
    }
    let g = medium_phase_g(current_medium((*st).media));
    let base = DIM_BOUNCE + depth * DIM_PER_BOUNCE;
    if (frame.num_lights > 0u) {
        let lu = path_uv(key, base + DIM_LIGHT_UV);
        let ls = sample_light(p, path_f32(key, base + DIM_LIGHT_SELECT), lu.x, lu.y);
        let fp = hg_phase(g, dot(ray.dir, ls.wi));
        if (ls.pdf > 0.0 && fp > 0.0) {
            (*st).rays++;
            var w = 1.0;
            if (!ls.delta) {
                w = power_heuristic(ls.pdf, fp);
            }
            let sv = shadow_transmittance(Ray(p, ls.wi), shadow_tmax(p, p, ls.dist, SHADOW_EPS), (*st).media);
            (*st).rays += sv.rays - 1u;
            (*st).radiance += (*st).beta * fp * ls.radiance * (w / ls.pdf) * sv.tr;
        }
    }
    let hu = path_uv(key, base + DIM_BSDF_UV);
    let hs = hg_sample(g, ray.dir, hu.x, hu.y);
    (*st).prev_pdf = hs.w;
    (*st).prev_delta = false;
    (*st).ray = Ray(p, hs.xyz);
    (*st).depth++;
    russian_roulette(st, base);
}
#endif
#endif

fn path_step(st: ptr<function, PathState>) {
    let key = (*st).key;
    let ray = (*st).ray;
    let depth = (*st).depth;
#ifdef HAS_MEDIA
    // Through skipped interfaces, attenuated by the media on the way.
#ifdef HAS_FOG
    // Free flights through scattering media.
    let dm = DIM_MEDIUM + depth * DIM_PER_MEDIUM;
    let mu = path_uv(key, dm);
    let mh = trace_media(ray, (*st).media, true, mu.x, mu.y);
#else
    let mh = trace_media(ray, (*st).media, false, 0.0, 0.0);
#endif
    let hit = mh.hit;
    (*st).media = mh.stack;
    (*st).beta *= mh.tr;
    (*st).rays += mh.rays;
#ifdef HAS_FOG
    if (mh.scattered) {
        volume_step(st, hit.t);
        return;
    }
#endif
#else
    let hit = intersect_scene(ray, F32_MAX);
    (*st).rays++;
#endif
    if (hit.prim == NONE) {
#ifdef HAS_SKY
        if (frame.sky_light != NONE) {
            let sky = light_at(frame.sky_light);
            var w = 1.0;
            if (depth != 0u && !(*st).prev_delta) {
                w = power_heuristic((*st).prev_pdf, sky_light_pdf(sky, ray.origin, ray.dir));
            }
            (*st).radiance += (*st).beta * sky_radiance(sky, ray.dir) * w;
        }
#endif
        (*st).done = true;
        return;
    }
    let s = surface_hit(hit, ray.origin, ray.dir);
    let wo = -ray.dir;
    let cos_o = dot(s.n, wo);
    if (s.light != NONE) {
        let light = light_at(s.light);
        if (emits_towards(light, cos_o)) {
            var w = 1.0;
            if (depth != 0u && !(*st).prev_delta) {
                w = power_heuristic((*st).prev_pdf, area_light_pdf(light, ray.origin, hit.t, abs(cos_o)));
            }
#ifdef HAS_TEXTURES
            (*st).radiance += (*st).beta * emitted_at(light, s) * w;
#else
            (*st).radiance += (*st).beta * light.emission * w;
#endif
        }
    }
    if (depth + 1u >= frame.max_depth) {
        (*st).done = true;
        return;
    }
    let n = select(-s.n, s.n, cos_o >= 0.0);
    let ns = turned_shading_normal(s, n);
    let material = material_at_hit(s);
    let base = DIM_BOUNCE + depth * DIM_PER_BOUNCE;

    // Next-event estimation (never at a delta vertex).
    if (frame.num_lights > 0u && !bsdf_is_delta(material)) {
        let lu = path_uv(key, base + DIM_LIGHT_UV);
        let ls = sample_light(s.p, path_f32(key, base + DIM_LIGHT_SELECT), lu.x, lu.y);
        if (ls.pdf > 0.0 && dot(ls.wi, n) > 0.0) {
            let fv = bsdf_eval(material, ns, s.dpdu, wo, ls.wi);
            if (max(fv.x, max(fv.y, fv.z)) > 0.0) {
                let shadow = spawn_ray(s.p, s.n, ls.wi, frame.cam_pos.w);
                (*st).rays++;
                let tmax = shadow_tmax(s.p, shadow.origin, ls.dist, SHADOW_EPS);
#ifdef HAS_MEDIA
                let sv = shadow_transmittance(shadow, tmax, (*st).media);
                (*st).rays += sv.rays - 1u;
                var w = 1.0;
                if (!ls.delta) {
                    w = power_heuristic(ls.pdf, bsdf_pdf(material, ns, s.dpdu, wo, ls.wi));
                }
                (*st).radiance += (*st).beta * fv * ls.radiance * (w / ls.pdf) * sv.tr;
#else
                if (!occluded(shadow, tmax)) {
                    var w = 1.0;
                    if (!ls.delta) {
                        w = power_heuristic(ls.pdf, bsdf_pdf(material, ns, s.dpdu, wo, ls.wi));
                    }
                    (*st).radiance += (*st).beta * fv * ls.radiance * (w / ls.pdf);
                }
#endif
            }
        }
    }

    // BSDF sampling.
    let buv = path_uv(key, base + DIM_BSDF_UV);
    let bu = buv.x;
    let bv = buv.y;
#ifdef HAS_MEDIA
    let ms = sample_in_media((*st).media, s.material, material, ns, n, s.dpdu, wo, cos_o >= 0.0, true, bu, bv);
    let bs = ms.bs;
    (*st).media = ms.stack;
#else
    let bs = bsdf_sample(material, ns, s.dpdu, wo, cos_o >= 0.0, true, bu, bv);
#endif
    if (bs.pdf <= 0.0 || (dot(bs.wi, n) <= 0.0 && !bsdf_transmits(material))) {
        (*st).done = true;
        return;
    }
    (*st).beta *= bs.weight;
    (*st).prev_pdf = bs.pdf;
    (*st).prev_delta = bs.delta;
    (*st).ray = spawn_ray(s.p, s.n, bs.wi, frame.cam_pos.w);
    (*st).depth++;

    russian_roulette(st, base);
}
