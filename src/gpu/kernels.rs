//! Every WGSL source file, embedded at build time, by its path under
//! `shaders/`. A test checks that this table lists every file there.

pub const SOURCES: &[(&str, &str)] = &[
    ("shared/types.wgsl", include_str!("../../shaders/shared/types.wgsl")),
    ("shared/bindings.wgsl", include_str!("../../shaders/shared/bindings.wgsl")),
    ("shared/rng.wgsl", include_str!("../../shaders/shared/rng.wgsl")),
    ("shared/sampling.wgsl", include_str!("../../shaders/shared/sampling.wgsl")),
    ("geometry/ray.wgsl", include_str!("../../shaders/geometry/ray.wgsl")),
    ("geometry/triangle.wgsl", include_str!("../../shaders/geometry/triangle.wgsl")),
    ("geometry/sphere.wgsl", include_str!("../../shaders/geometry/sphere.wgsl")),
    ("bvh/traverse.wgsl", include_str!("../../shaders/bvh/traverse.wgsl")),
    ("bvh/cwbvh.wgsl", include_str!("../../shaders/bvh/cwbvh.wgsl")),
    ("lights/lights.wgsl", include_str!("../../shaders/lights/lights.wgsl")),
    ("bsdf/sample.wgsl", include_str!("../../shaders/bsdf/sample.wgsl")),
    ("bsdf/bsdf.wgsl", include_str!("../../shaders/bsdf/bsdf.wgsl")),
    ("bsdf/diffuse.wgsl", include_str!("../../shaders/bsdf/diffuse.wgsl")),
    ("bsdf/mirror.wgsl", include_str!("../../shaders/bsdf/mirror.wgsl")),
    ("bsdf/dielectric.wgsl", include_str!("../../shaders/bsdf/dielectric.wgsl")),
    ("camera.wgsl", include_str!("../../shaders/camera.wgsl")),
    ("integrator/path_step.wgsl", include_str!("../../shaders/integrator/path_step.wgsl")),
    ("integrator/path.wgsl", include_str!("../../shaders/integrator/path.wgsl")),
    ("integrator/wavefront.wgsl", include_str!("../../shaders/integrator/wavefront.wgsl")),
    ("tests/rng_test.wgsl", include_str!("../../shaders/tests/rng_test.wgsl")),
    ("tests/primary_hits.wgsl", include_str!("../../shaders/tests/primary_hits.wgsl")),
    ("tests/functions.wgsl", include_str!("../../shaders/tests/functions.wgsl")),
];

/// Kernels (composition roots) and their entry points.
pub const PATH: (&str, &str) = ("integrator/path.wgsl", "render_path");
pub const RNG_TEST: (&str, &str) = ("tests/rng_test.wgsl", "rng_test");
pub const PRIMARY_HITS: (&str, &str) = ("tests/primary_hits.wgsl", "primary_hits");
pub const FUNCTIONS: (&str, &str) = ("tests/functions.wgsl", "functions");
pub const WF_START: (&str, &str) = ("integrator/wavefront.wgsl", "wf_start");
pub const WF_BOUNCE: (&str, &str) = ("integrator/wavefront.wgsl", "wf_bounce");
pub const WF_FINISH: (&str, &str) = ("integrator/wavefront.wgsl", "wf_finish");
pub const ALL: &[(&str, &str)] = &[PATH, RNG_TEST, PRIMARY_HITS, FUNCTIONS, WF_START, WF_BOUNCE, WF_FINISH];

pub fn source(path: &str) -> Option<&'static str> {
    SOURCES.iter().find(|(p, _)| *p == path).map(|(_, s)| *s)
}
