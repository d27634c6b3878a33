// The ray-query probe of benches/ray_query_probe.rs: diffuse paths traced
// with the driver's own acceleration structure (Vulkan ray queries), to
// measure what the driver's traversal costs per ray against ours. Not part
// of the renderer: no materials, no lights but a fixed shadow-ray target.
enable wgpu_ray_query;

struct Probe {
    cam_pos: vec4<f32>,
    cam_forward: vec4<f32>,
    cam_right: vec4<f32>,
    cam_up: vec4<f32>,
    // xyz: the shadow rays' target.
    light: vec4<f32>,
    width: u32,
    height: u32,
    spp: u32,
    max_depth: u32,
}

@group(0) @binding(0) var<uniform> probe: Probe;
@group(0) @binding(1) var acc: acceleration_structure;
// Three corners per triangle, flat (the BLAS's vertex buffer).
@group(0) @binding(2) var<storage, read> corners: array<f32>;
// Per pixel: rays traced, and a sum of what the paths saw (so that
// nothing is optimised away).
@group(0) @binding(3) var<storage, read_write> out: array<vec2<f32>>;

fn hash(x: u32) -> u32 {
    var v = x * 747796405u + 2891336453u;
    let w = ((v >> ((v >> 28u) + 4u)) ^ v) * 277803737u;
    return (w >> 22u) ^ w;
}

fn uniform01(s: ptr<function, u32>) -> f32 {
    *s = hash(*s);
    return f32(*s >> 8u) * (1.0 / 16777216.0);
}

fn corner(i: u32) -> vec3<f32> {
    return vec3<f32>(corners[3u * i], corners[3u * i + 1u], corners[3u * i + 2u]);
}

@compute @workgroup_size(8, 8)
fn main(@builtin(global_invocation_id) gid: vec3<u32>) {
    if gid.x >= probe.width || gid.y >= probe.height {
        return;
    }
    let pixel = gid.y * probe.width + gid.x;
    var seed = hash(pixel * 9781u + 1u);
    var rays = 0u;
    var seen = 0.0;
    // Declared here, not in the loops: a ray query declared in a loop body
    // is zero-initialised there (an OpStore to an opaque object), and
    // lavapipe's vkCreateComputePipelines fails on it.
    var rq: ray_query;
    var sq: ray_query;
    for (var s = 0u; s < probe.spp; s++) {
        let sx = 2.0 * (f32(gid.x) + uniform01(&seed)) / f32(probe.width) - 1.0;
        let sy = 1.0 - 2.0 * (f32(gid.y) + uniform01(&seed)) / f32(probe.height);
        var o = probe.cam_pos.xyz;
        var d = normalize(probe.cam_forward.xyz + probe.cam_right.xyz * sx + probe.cam_up.xyz * sy);
        for (var depth = 0u; depth < probe.max_depth; depth++) {
            rayQueryInitialize(&rq, acc, RayDesc(RAY_FLAG_FORCE_OPAQUE, 0xffu, 0.0, 1e30, o, d));
            rayQueryProceed(&rq);
            let hit = rayQueryGetCommittedIntersection(&rq);
            rays++;
            if hit.kind != RAY_QUERY_INTERSECTION_TRIANGLE {
                break;
            }
            let t = 3u * hit.primitive_index;
            let p0 = corner(t);
            var n = normalize(cross(corner(t + 1u) - p0, corner(t + 2u) - p0));
            if dot(n, d) > 0.0 {
                n = -n;
            }
            o = o + d * hit.t + n * 1e-4;
            // A shadow ray to the target, any hit ends it.
            let to_light = probe.light.xyz - o;
            rayQueryInitialize(&sq, acc, RayDesc(RAY_FLAG_FORCE_OPAQUE | RAY_FLAG_TERMINATE_ON_FIRST_HIT, 0xffu, 0.0, 0.999, o, to_light));
            rayQueryProceed(&sq);
            rays++;
            if rayQueryGetCommittedIntersection(&sq).kind == RAY_QUERY_INTERSECTION_NONE {
                seen += max(dot(n, normalize(to_light)), 0.0);
            }
            // Cosine-distributed about n.
            let u1 = uniform01(&seed);
            let u2 = uniform01(&seed);
            let r = sqrt(u1);
            let phi = 6.2831853 * u2;
            let a = select(vec3<f32>(1.0, 0.0, 0.0), vec3<f32>(0.0, 1.0, 0.0), abs(n.x) > 0.9);
            let b1 = normalize(cross(n, a));
            let b2 = cross(n, b1);
            d = normalize(b1 * (r * cos(phi)) + b2 * (r * sin(phi)) + n * sqrt(max(1.0 - u1, 0.0)));
        }
    }
    out[pixel] = vec2<f32>(f32(rays), seen);
}
