// AOV layers for denoisers and compositors, twin of src/integrator/aov.rs:
// one invocation per pixel of rows frame.row_start .. + frame.row_count
// sums frame.sample_count jittered camera rays of the AOV stream into
// out[3 p ..]: (albedo, hits), (normal, depth), (position, 0); depth and
// position at the first hit, albedo and normal at the first non-delta hit
// through at most MAX_AOV_CHAIN delta vertices.
#import shared/bindings.wgsl
#import shared/rng.wgsl
#import bvh/traverse.wgsl
#import camera.wgsl
#import geometry/ray.wgsl
#import integrator/surface.wgsl
#import bsdf/bsdf.wgsl

@group(0) @binding(8) var<storage, read_write> out: array<vec4<f32>>;

fn aov_albedo(m: Material) -> vec3<f32> {
#ifdef MAT_CONDUCTOR
    if (m.kind == MATERIAL_CONDUCTOR) {
        return fresnel_conductor(1.0, m.albedo.xyz, m.extra.xyz);
    }
#endif
#ifdef MAT_ASHIKHMIN_SHIRLEY
    if (m.kind == MATERIAL_ASHIKHMIN_SHIRLEY) {
        return min(m.albedo.xyz + m.extra.xyz, vec3<f32>(1.0));
    }
#endif
    return m.albedo.xyz;
}

@compute @workgroup_size(8, 8, 1)
fn render_aov(@builtin(global_invocation_id) gid: vec3<u32>) {
    let y = frame.row_start + gid.y;
    if (gid.x >= frame.width || gid.y >= frame.row_count || y >= frame.height) {
        return;
    }
    let eye = frame.cam_pos.xyz;
    let forward = normalize(frame.cam_forward.xyz);
    var albedo = vec4<f32>(0.0);
    var normal = vec4<f32>(0.0);
    var position = vec4<f32>(0.0);
    for (var sample = 0u; sample < frame.sample_count; sample++) {
        let key = rng_key(frame.seed ^ STREAM_AOV, y * frame.width + gid.x, sample);
        var ray = camera_ray(f32(gid.x) + rng_f32(key, 0u), f32(y) + rng_f32(key, 1u));
        var beta = vec3<f32>(1.0);
        for (var k = 0u; k <= MAX_AOV_CHAIN; k++) {
            let hit = intersect_scene(ray, F32_MAX);
            if (hit.prim == NONE) {
                break;
            }
            let s = surface_hit(hit, ray.origin, ray.dir);
            if (k == 0u) {
                albedo.w += 1.0;
                normal.w += dot(s.p - eye, forward);
                position += vec4<f32>(s.p, 0.0);
            }
            let wo = -ray.dir;
            let cos_o = dot(s.n, wo);
            let n = select(-s.n, s.n, cos_o >= 0.0);
            let m = material_at_hit(s);
            let ns = turned_shading_normal(s, n);
            if (!bsdf_is_delta(m)) {
                albedo += vec4<f32>(beta * aov_albedo(m), 0.0);
                normal += vec4<f32>(ns, 0.0);
                break;
            }
            let d = 2u + 2u * k;
            let bs = bsdf_sample(m, ns, s.dpdu, wo, cos_o >= 0.0, true, rng_f32(key, d), rng_f32(key, d + 1u));
            if (bs.pdf <= 0.0) {
                break;
            }
            beta *= bs.weight;
            ray = spawn_ray(s.p, s.n, bs.wi, frame.cam_pos.w);
        }
    }
    let p = (y - frame.row_start) * frame.width + gid.x;
    out[3u * p] = albedo;
    out[3u * p + 1u] = normal;
    out[3u * p + 2u] = position;
}
