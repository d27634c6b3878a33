// Portals: rectangles through which the sky enters the scene. Sky NEE is a
// one-sample mixture, half the sky's own directions, half uniform points on
// the portals (rejected unless they leave through their portal from the
// inside); pdf 1/2 p_sky + 1/2 q for the sample and for MIS. Twin of
// src/lights/portal.rs (the estimator is described there); photons from
// the portals: integrator/photon/emit.wgsl.

struct Portal {
    corner: vec3<f32>,
    cdf: f32,
    edge1: vec3<f32>,
    area: f32,
    edge2: vec3<f32>,
    total_area: f32,
    normal: vec3<f32>,
    _pad: f32,
}

const PORTAL_ONE_MINUS_EPSILON: f32 = 0x1.fffffep-1f;

fn portal_at(i: u32) -> Portal {
    let b = frame.portal_base + PORTAL_WORDS * i;
    return Portal(
        vec3<f32>(aux_at(b), aux_at(b + 1u), aux_at(b + 2u)), aux_at(b + 3u),
        vec3<f32>(aux_at(b + 4u), aux_at(b + 5u), aux_at(b + 6u)), aux_at(b + 7u),
        vec3<f32>(aux_at(b + 8u), aux_at(b + 9u), aux_at(b + 10u)), aux_at(b + 11u),
        vec3<f32>(aux_at(b + 12u), aux_at(b + 13u), aux_at(b + 14u)), 0.0,
    );
}

struct PortalPick {
    index: u32,
    u: f32,
}

// A portal by area with u, and u stretched back onto [0, 1).
fn pick_portal(u: f32) -> PortalPick {
    var lo = 0.0;
    for (var i = 0u; i < frame.num_portals; i++) {
        let cdf = portal_at(i).cdf;
        if (u < cdf || i + 1u == frame.num_portals) {
            let w = cdf - lo;
            var s = 0.0;
            if (w > 0.0) {
                s = clamp((u - lo) / w, 0.0, PORTAL_ONE_MINUS_EPSILON);
            }
            return PortalPick(i, s);
        }
        lo = cdf;
    }
    return PortalPick(0u, 0.0);
}

fn portal_point(p: Portal, a: f32, b: f32) -> vec3<f32> {
    return p.corner + p.edge1 * a + p.edge2 * b;
}

// Distance along unit dir from x to where the ray leaves the scene through
// portal p (from its inner side outwards), or -1.
fn exit_distance(p: Portal, x: vec3<f32>, dir: vec3<f32>) -> f32 {
    let cos = dot(dir, p.normal);
    let h = dot(x - p.corner, p.normal);
    if (!(cos < 0.0 && h > 0.0)) {
        return -1.0;
    }
    let t = -h / cos;
    let q = x + dir * t - p.corner;
    let a = dot(q, p.edge1) / dot(p.edge1, p.edge1);
    let b = dot(q, p.edge2) / dot(p.edge2, p.edge2);
    if (a >= 0.0 && a <= 1.0 && b >= 0.0 && b <= 1.0) {
        return t;
    }
    return -1.0;
}

fn portal_pdf(x: vec3<f32>, dir: vec3<f32>) -> f32 {
    var pdf = 0.0;
    for (var i = 0u; i < frame.num_portals; i++) {
        let p = portal_at(i);
        let t = exit_distance(p, x, dir);
        if (t > 0.0) {
            pdf += t * t / (p.total_area * -dot(dir, p.normal));
        }
    }
    return pdf;
}

fn sky_dir_pdf(light: Light, dir: vec3<f32>) -> f32 {
#ifdef HAS_ENVMAP
    if (light.prim != NONE) {
        return env_pdf(light.prim, dir);
    }
#endif
    return 0.25 * FRAC_1_PI;
}

fn sky_dir_sample(light: Light, u: f32, v: f32) -> vec3<f32> {
#ifdef HAS_ENVMAP
    if (light.prim != NONE) {
        return env_sample(light.prim, u, v).dir;
    }
#endif
    return uniform_sphere(u, v);
}

fn portal_sky_pdf(light: Light, x: vec3<f32>, dir: vec3<f32>) -> f32 {
    return light.select_pdf * 0.5 * (sky_dir_pdf(light, dir) + portal_pdf(x, dir));
}

fn portal_sample_sky(light: Light, x: vec3<f32>, u: f32, v: f32) -> LightSample {
    var wi: vec3<f32>;
    if (u < 0.5) {
        wi = sky_dir_sample(light, 2.0 * u, v);
    } else {
        let pick = pick_portal(2.0 * u - 1.0);
        let p = portal_at(pick.index);
        let d = portal_point(p, pick.u, v) - x;
        let len = length(d);
        wi = d / len;
        if (!(len > 0.0) || exit_distance(p, x, wi) < 0.0) {
            return LightSample(wi, F32_MAX, vec3<f32>(0.0), 0.0, false);
        }
    }
    let pdf = portal_sky_pdf(light, x, wi);
    if (!(pdf > 0.0)) {
        return LightSample(wi, F32_MAX, vec3<f32>(0.0), 0.0, false);
    }
    return LightSample(wi, F32_MAX, sky_radiance(light, wi), pdf, false);
}
