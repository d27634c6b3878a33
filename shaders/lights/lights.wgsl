// Light sampling for next-event estimation and the pdfs for MIS: pick a light
// by the power CDF, then a point uniformly by area (triangle, sphere) or a
// direction uniformly on the sphere (sky). Pdfs are per unit solid angle and
// include the selection probability. Twin of src/lights.rs.
#import shared/bindings.wgsl
#import shared/sampling.wgsl
#import geometry/triangle.wgsl
#ifdef HAS_SPHERES
#import geometry/sphere.wgsl
#endif

struct LightSample {
    wi: vec3<f32>,
    dist: f32,
    radiance: vec3<f32>,
    pdf: f32,
}

fn select_light(u: f32) -> u32 {
    var lo = 0u;
    var hi = frame.num_lights - 1u;
    while (lo < hi) {
        let mid = (lo + hi) / 2u;
        if (u < light_cdf[mid]) {
            hi = mid;
        } else {
            lo = mid + 1u;
        }
    }
    return lo;
}

fn sample_light(p: vec3<f32>, u_select: f32, u: f32, v: f32) -> LightSample {
    let light = lights[select_light(u_select)];
    let e = v3(light.emission);
#ifdef HAS_SKY
    if (light.kind == LIGHT_SKY) {
        return LightSample(uniform_sphere(u, v), F32_MAX, e, light.select_pdf / (4.0 * PI));
    }
#endif
    var x: vec3<f32>;
    var n: vec3<f32>;
    if (light.kind == LIGHT_TRIANGLE) {
        let tri = triangles[light.prim];
        let b = uniform_triangle(u, v);
        x = triangle_point(tri, b.x, b.y);
        n = triangle_normal(tri);
    }
#ifdef HAS_SPHERES
    else {
        let s = spheres[light.prim];
        let surf = sphere_normal_and_point(s, v3(s.center) + uniform_sphere(u, v) * s.radius);
        x = surf.p;
        n = surf.n;
    }
#endif
    let d = x - p;
    let d2 = dot(d, d);
    let dist = sqrt(d2);
    let wi = d / dist;
    let cos_l = -dot(n, wi);
    if (cos_l <= 0.0 || d2 == 0.0) {
        return LightSample(wi, dist, vec3<f32>(0.0), 0.0);
    }
    return LightSample(wi, dist, e, light.select_pdf * d2 / (cos_l * light.area));
}

fn area_light_pdf(light: Light, dist: f32, cos_l: f32) -> f32 {
    return light.select_pdf * dist * dist / (cos_l * light.area);
}

fn sky_light_pdf(light: Light) -> f32 {
    return light.select_pdf / (4.0 * PI);
}
