// Unidirectional path tracing with next-event estimation and MIS (power
// heuristic), Russian roulette from depth RR_DEPTH, no clamping; max_depth
// counted as in Mitsuba 3. Twin of src/integrator/path.rs, line for line.
//
// Megakernel: one invocation per pixel runs frame.sample_count samples
// starting at frame.sample_start and adds them, in sample order, to the
// pixel's running sums: film[2 p] = (sum r, g, b, rays), film[2 p + 1] =
// (sum of squares r, g, b, unused).
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import shared/sampling.wgsl
#import geometry/ray.wgsl
#import bvh/traverse.wgsl
#import lights/lights.wgsl
#import bsdf/bsdf.wgsl
#import camera.wgsl

@group(0) @binding(8) var<storage, read_write> film: array<vec4<f32>>;

struct SurfaceHit {
    p: vec3<f32>,
    n: vec3<f32>,
    material: u32,
    light: u32,
}

fn surface_hit(prim: u32, origin: vec3<f32>, dir: vec3<f32>, t: f32, u: f32, v: f32) -> SurfaceHit {
    if (prim < frame.num_triangles) {
        let tri = triangles[prim];
        return SurfaceHit(triangle_point(tri, u, v), triangle_normal(tri), tri.material, tri.light);
    }
#ifdef HAS_SPHERES
    let s = spheres[prim - frame.num_triangles];
    let surf = sphere_normal_and_point(s, origin + dir * t);
    return SurfaceHit(surf.p, surf.n, s.material, s.light);
#else
    return SurfaceHit(vec3<f32>(0.0), vec3<f32>(0.0, 0.0, 1.0), 0u, NONE);
#endif
}

struct PathResult {
    radiance: vec3<f32>,
    rays: u32,
}

fn trace_path(px: u32, py: u32, sample: u32) -> PathResult {
    let key = rng_key(frame.seed, py * frame.width + px, sample);
    let jx = rng_f32(key, DIM_PIXEL);
    let jy = rng_f32(key, DIM_PIXEL + 1u);
    var ray = camera_ray(f32(px) + jx, f32(py) + jy);
    var radiance = vec3<f32>(0.0);
    var beta = vec3<f32>(1.0);
    var prev_pdf = 0.0;
    var rays = 0u;
    var depth = 0u;
    loop {
        let hit = intersect_scene(ray, F32_MAX);
        rays++;
        if (hit.prim == NONE) {
#ifdef HAS_SKY
            if (frame.sky_light != NONE) {
                let sky = lights[frame.sky_light];
                var w = 1.0;
                if (depth != 0u) {
                    w = power_heuristic(prev_pdf, sky_light_pdf(sky));
                }
                radiance += beta * v3(sky.emission) * w;
            }
#endif
            break;
        }
        let s = surface_hit(hit.prim, ray.origin, ray.dir, hit.t, hit.u, hit.v);
        let wo = -ray.dir;
        let cos_o = dot(s.n, wo);
        if (s.light != NONE && cos_o > 0.0) {
            let light = lights[s.light];
            var w = 1.0;
            if (depth != 0u) {
                w = power_heuristic(prev_pdf, area_light_pdf(light, hit.t, cos_o));
            }
            radiance += beta * v3(light.emission) * w;
        }
        if (depth + 1u >= frame.max_depth) {
            break;
        }
        let n = select(-s.n, s.n, cos_o >= 0.0);
        let material = materials[s.material];
        let base = DIM_BOUNCE + depth * DIM_PER_BOUNCE;

        // Next-event estimation.
        if (frame.num_lights > 0u) {
            let ls = sample_light(
                s.p,
                rng_f32(key, base + DIM_LIGHT_SELECT),
                rng_f32(key, base + DIM_LIGHT_UV),
                rng_f32(key, base + DIM_LIGHT_UV + 1u),
            );
            if (ls.pdf > 0.0) {
                let fv = bsdf_eval(material, n, wo, ls.wi);
                if (max(fv.x, max(fv.y, fv.z)) > 0.0) {
                    let shadow = spawn_ray(s.p, s.n, ls.wi);
                    rays++;
                    if (!occluded(shadow, ls.dist * (1.0 - SHADOW_EPS))) {
                        let w = power_heuristic(ls.pdf, bsdf_pdf(material, n, wo, ls.wi));
                        radiance += beta * fv * ls.radiance * (w / ls.pdf);
                    }
                }
            }
        }

        // BSDF sampling.
        let bs = bsdf_sample(material, n, wo, rng_f32(key, base + DIM_BSDF_UV), rng_f32(key, base + DIM_BSDF_UV + 1u));
        if (bs.pdf <= 0.0) {
            break;
        }
        beta *= bs.weight;
        prev_pdf = bs.pdf;
        ray = spawn_ray(s.p, s.n, bs.wi);
        depth++;

        if (depth >= RR_DEPTH) {
            let q = min(max(beta.x, max(beta.y, beta.z)), 0.95);
            if (rng_f32(key, base + DIM_ROULETTE) >= q) {
                break;
            }
            beta /= q;
        }
    }
    return PathResult(radiance, rays);
}

@compute @workgroup_size(8, 8, 1)
fn render_path(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.width || gid.y >= frame.height) {
        return;
    }
    let pixel = gid.y * frame.width + gid.x;
    var sum = film[2u * pixel];
    var sq = film[2u * pixel + 1u];
    for (var k = 0u; k < frame.sample_count; k++) {
        let r = trace_path(gid.x, gid.y, frame.sample_start + k);
        sum += vec4<f32>(r.radiance, f32(r.rays));
        sq += vec4<f32>(r.radiance * r.radiance, 0.0);
    }
    film[2u * pixel] = sum;
    film[2u * pixel + 1u] = sq;
}
