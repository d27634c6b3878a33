// Light sampling for next-event estimation and the pdfs for MIS: pick a light
// by the power CDF; triangles: a point by area; spheres from outside: a
// direction in the subtended cone, from inside: a point by area; the sky: a
// uniform direction or the map's distribution (mixed with points on the
// portals where the scene has any: lights/portal.wgsl); point, spot, directional: their one direction (delta:
// pdf = selection probability, no MIS). Two-sided area lights emit on both
// sides. Pdfs are per unit solid angle and include the selection
// probability. Twin of src/lights.rs.
#import shared/bindings.wgsl
#import shared/sampling.wgsl
#import geometry/triangle.wgsl
#ifdef HAS_TEXTURES
#import integrator/surface.wgsl
#endif
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif
#ifdef HAS_ENVMAP
#import lights/envmap.wgsl
#endif
#ifdef HAS_PORTALS
#import lights/portal.wgsl
#endif

struct LightSample {
    wi: vec3<f32>,
    dist: f32,
    radiance: vec3<f32>,
    pdf: f32,
    delta: bool,
}

const CONE_MIN_D2: f32 = 1.0001;

fn select_light(u: f32) -> u32 {
    var lo = 0u;
    var hi = frame.num_lights - 1u;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (u < light_cdf_at(mid)) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

fn light_two_sided(light: Light) -> bool {
    return (light.flags & LIGHT_TWO_SIDED) != 0u;
}

fn emits_towards(light: Light, cos_l: f32) -> bool {
    return cos_l > 0.0 || (light_two_sided(light) && cos_l < 0.0);
}

#ifdef HAS_SPHERES
// 1 - cos theta_max of the cone sphere s subtends from p; negative when p is
// (nearly) inside it.
fn sphere_cone(s: Sphere, p: vec3<f32>) -> f32 {
    let dc = s.center - p;
    let d2 = dot(dc, dc);
    let r2 = s.radius * s.radius;
    if (!(d2 > r2 * CONE_MIN_D2)) {
        return -1.0;
    }
    let sin2 = r2 / d2;
    let cos_max = sqrt(max(1.0 - sin2, 0.0));
    return sin2 / (1.0 + cos_max);
}
#endif

#ifdef HAS_PUNCTUAL_LIGHTS
fn spot_falloff(light: Light, cos: f32) -> f32 {
    if ((light.flags & LIGHT_ANGLE_FALLOFF) != 0u) {
        if (cos <= light.cos_outer) {
            return 0.0;
        }
        if (cos >= light.cos_inner) {
            return 1.0;
        }
        let outer = acos(light.cos_outer);
        return clamp((outer - acos(cos)) / (outer - acos(light.cos_inner)), 0.0, 1.0);
    }
    let w = light.cos_inner - light.cos_outer;
    if (w <= 1e-6) {
        return select(0.0, 1.0, cos > light.cos_outer);
    }
    let t = clamp((cos - light.cos_outer) / w, 0.0, 1.0);
    return t * t * (3.0 - 2.0 * t);
}
#endif

fn sample_light(p: vec3<f32>, u_select: f32, u: f32, v: f32) -> LightSample {
    let light = light_at(select_light(u_select));
    let e = light.emission;
#ifdef HAS_SKY
    if (light.kind == LIGHT_SKY) {
#ifdef HAS_PORTALS
        return portal_sample_sky(light, p, u, v);
#else
#ifdef HAS_ENVMAP
        if (light.prim != NONE) {
            let es = env_sample(light.prim, u, v);
            if (!(es.pdf > 0.0)) {
                return LightSample(es.dir, F32_MAX, vec3<f32>(0.0), 0.0, false);
            }
            return LightSample(es.dir, F32_MAX, env_eval(light.prim, es.dir), light.select_pdf * es.pdf, false);
        }
#endif
        return LightSample(uniform_sphere(u, v), F32_MAX, e, light.select_pdf / (4.0 * PI), false);
#endif
    }
#endif
#ifdef HAS_PUNCTUAL_LIGHTS
    if (light.kind == LIGHT_POINT || light.kind == LIGHT_SPOT) {
        let d = light.position - p;
        let d2 = dot(d, d);
        let dist = sqrt(d2);
        let wi = d / dist;
        if (!(d2 > 0.0)) {
            return LightSample(wi, dist, vec3<f32>(0.0), 0.0, false);
        }
        var radiance = e / d2;
        if (light.kind == LIGHT_SPOT) {
            radiance *= spot_falloff(light, -dot(wi, light.direction));
        }
        return LightSample(wi, dist, radiance, light.select_pdf, true);
    }
    if (light.kind == LIGHT_DIRECTIONAL) {
        return LightSample(-light.direction, F32_MAX, e, light.select_pdf, true);
    }
#endif
    var x: vec3<f32>;
    var n: vec3<f32>;
    var cone_pdf = -1.0;
    var bary = vec2<f32>(0.0);
    if (light.kind == LIGHT_TRIANGLE) {
        let tri = triangle_at(light.prim);
        let b = uniform_triangle(u, v);
        bary = b;
        x = triangle_point(tri, b.x, b.y);
        n = triangle_normal(tri);
    }
#ifdef HAS_SPHERES
    else if (light.kind == LIGHT_DISK) {
        let surf = disk_point(sphere_at(light.prim), u, v);
        x = surf.p;
        n = surf.n;
    }
    else {
        let s = sphere_at(light.prim);
        let c = s.center;
        let one_minus = sphere_cone(s, p);
        if (one_minus >= 0.0) {
            let dc = c - p;
            let d2 = dot(dc, dc);
            let axis = dc / sqrt(d2);
            let q = u * one_minus;
            let cos_t = 1.0 - q;
            let sin2_t = max(q * (2.0 - q), 0.0);
            let sin_t = sqrt(sin2_t);
            let phi = 2.0 * PI * v;
            let basis = onb(axis);
            let wi = normalize(basis.t * (sin_t * cos(phi)) + basis.b * (sin_t * sin(phi)) + axis * cos_t);
            let ds = sqrt(d2) * cos_t - sqrt(max(s.radius * s.radius - d2 * sin2_t, 0.0));
            cone_pdf = light.select_pdf / (2.0 * PI * one_minus);
            let surf = sphere_normal_and_point(s, p + wi * ds);
            x = surf.p;
            n = surf.n;
        } else {
            let surf = sphere_normal_and_point(s, c + uniform_sphere(u, v) * s.radius);
            x = surf.p;
            n = surf.n;
        }
    }
#endif
    let d = x - p;
    let d2 = dot(d, d);
    let dist = sqrt(d2);
    let wi = d / dist;
    var cos_l = -dot(n, wi);
    if (light_two_sided(light)) {
        cos_l = abs(cos_l);
    }
    if (cos_l <= 0.0 || d2 == 0.0) {
        return LightSample(wi, dist, vec3<f32>(0.0), 0.0, false);
    }
    let pdf = select(light.select_pdf * d2 / (cos_l * light.area), cone_pdf, cone_pdf >= 0.0);
#ifdef HAS_TEXTURES
    return LightSample(wi, dist, emitted_at_point(light, x, bary), pdf, false);
#else
    return LightSample(wi, dist, e, pdf, false);
#endif
}

fn area_light_pdf(light: Light, origin: vec3<f32>, dist: f32, cos_l: f32) -> f32 {
#ifdef HAS_SPHERES
    if (light.kind == LIGHT_SPHERE) {
        let one_minus = sphere_cone(sphere_at(light.prim), origin);
        if (one_minus >= 0.0) {
            return light.select_pdf / (2.0 * PI * one_minus);
        }
    }
#endif
    return light.select_pdf * dist * dist / (cos_l * light.area);
}

fn sky_light_pdf(light: Light, origin: vec3<f32>, dir: vec3<f32>) -> f32 {
#ifdef HAS_PORTALS
    return portal_sky_pdf(light, origin, dir);
#else
#ifdef HAS_ENVMAP
    if (light.prim != NONE) {
        return light.select_pdf * env_pdf(light.prim, dir);
    }
#endif
    return light.select_pdf / (4.0 * PI);
#endif
}

fn sky_radiance(light: Light, dir: vec3<f32>) -> vec3<f32> {
#ifdef HAS_ENVMAP
    if (light.prim != NONE) {
        return env_eval(light.prim, dir);
    }
#endif
    return light.emission;
}
