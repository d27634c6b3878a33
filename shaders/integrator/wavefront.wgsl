// Bounce-synchronous wavefront variant of the path tracer, kept for the
// megakernel-vs-wavefront measurement (docs/architecture.md). One path per
// pixel per wave; its PathState lives in `wave.slots` between dispatches:
// wf_start (camera), wf_bounce (one path_step; counts the paths still
// alive), wf_finish (adds the radiance to the film, as the megakernel does).
// No compaction: finished paths return at once.
#import integrator/path_step.wgsl

@group(0) @binding(8) var<storage, read_write> film: array<vec4<f32>>;

// 64 bytes per path (80 with a medium stack: src/gpu/wavefront.rs).
struct PathSlot {
    origin_pdf: vec4<f32>,
    dir_rx: vec4<f32>,
    beta_ry: vec4<f32>,
    // key.hash, rays, depth | prev_delta << 30 | done << 31, bits of radiance.z
    // (the key's pixel and sample come back from the slot's index and the
    // wave's sample: unpack)
    misc: vec4<u32>,
#ifdef HAS_MEDIA
    media: vec4<u32>,
#endif
}

struct Wave {
    alive: atomic<u32>,
    _pad0: u32,
    _pad1: u32,
    _pad2: u32,
    slots: array<PathSlot>,
}

@group(0) @binding(9) var<storage, read_write> wave: Wave;

fn pack(st: PathState) -> PathSlot {
    let flags = st.depth | select(0u, 0x80000000u, st.done) | select(0u, 0x40000000u, st.prev_delta);
    return PathSlot(
        vec4<f32>(st.ray.origin, st.prev_pdf),
        vec4<f32>(st.ray.dir, st.radiance.x),
        vec4<f32>(st.beta, st.radiance.y),
        vec4<u32>(st.key.hash, st.rays, flags, bitcast<u32>(st.radiance.z)),
#ifdef HAS_MEDIA
        st.media,
#endif
    );
}

// Slot i holds pixel i's path of sample frame.sample_start.
fn unpack(s: PathSlot, i: u32) -> PathState {
    let radiance = vec3<f32>(s.dir_rx.w, s.beta_ry.w, bitcast<f32>(s.misc.w));
    return PathState(
        PathKey(s.misc.x, pcg_hash(i + pcg_hash(frame.seed)), frame.sample_start, min(frame.qmc_dims, DIM_QMC_END)),
        Ray(s.origin_pdf.xyz, s.dir_rx.xyz),
        radiance,
        s.beta_ry.xyz,
        s.origin_pdf.w,
        (s.misc.z & 0x40000000u) != 0u,
        s.misc.y,
        s.misc.z & 0x3fffffffu,
        (s.misc.z & 0x80000000u) != 0u,
#ifdef HAS_MEDIA
        s.media,
#endif
    );
}

@compute @workgroup_size(8, 8, 1)
fn wf_start(@builtin(global_invocation_id) gid: vec3<u32>) {
    if (gid.x >= frame.width || gid.y >= frame.height) {
        return;
    }
    wave.slots[gid.y * frame.width + gid.x] = pack(path_start(gid.x, gid.y, frame.sample_start));
}

@compute @workgroup_size(64, 1, 1)
fn wf_bounce(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width * frame.height) {
        return;
    }
    let slot = wave.slots[i];
    if ((slot.misc.z & 0x80000000u) != 0u) {
        return;
    }
    var st = unpack(slot, i);
    path_step(&st);
    wave.slots[i] = pack(st);
    if (!st.done) {
        atomicAdd(&wave.alive, 1u);
    }
}

@compute @workgroup_size(64, 1, 1)
fn wf_finish(@builtin(global_invocation_id) gid: vec3<u32>) {
    let i = gid.x;
    if (i >= frame.width * frame.height) {
        return;
    }
    let st = unpack(wave.slots[i], i);
    film[2u * i] += vec4<f32>(st.radiance, f32(st.rays));
    film[2u * i + 1u] += vec4<f32>(st.radiance * st.radiance, 0.0);
}
