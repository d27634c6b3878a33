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
    ("geometry/csg.wgsl", include_str!("../../shaders/geometry/csg.wgsl")),
    ("bvh/traverse.wgsl", include_str!("../../shaders/bvh/traverse.wgsl")),
    ("bvh/cwbvh.wgsl", include_str!("../../shaders/bvh/cwbvh.wgsl")),
    ("lights/lights.wgsl", include_str!("../../shaders/lights/lights.wgsl")),
    ("lights/envmap.wgsl", include_str!("../../shaders/lights/envmap.wgsl")),
    ("lights/portal.wgsl", include_str!("../../shaders/lights/portal.wgsl")),
    ("bsdf/sample.wgsl", include_str!("../../shaders/bsdf/sample.wgsl")),
    ("bsdf/bsdf.wgsl", include_str!("../../shaders/bsdf/bsdf.wgsl")),
    ("bsdf/diffuse.wgsl", include_str!("../../shaders/bsdf/diffuse.wgsl")),
    ("bsdf/mirror.wgsl", include_str!("../../shaders/bsdf/mirror.wgsl")),
    ("bsdf/dielectric.wgsl", include_str!("../../shaders/bsdf/dielectric.wgsl")),
    ("bsdf/frame.wgsl", include_str!("../../shaders/bsdf/frame.wgsl")),
    ("bsdf/fresnel.wgsl", include_str!("../../shaders/bsdf/fresnel.wgsl")),
    ("bsdf/microfacet.wgsl", include_str!("../../shaders/bsdf/microfacet.wgsl")),
    ("bsdf/conductor.wgsl", include_str!("../../shaders/bsdf/conductor.wgsl")),
    ("bsdf/thin_dielectric.wgsl", include_str!("../../shaders/bsdf/thin_dielectric.wgsl")),
    ("bsdf/plastic.wgsl", include_str!("../../shaders/bsdf/plastic.wgsl")),
    ("bsdf/ashikhmin_shirley.wgsl", include_str!("../../shaders/bsdf/ashikhmin_shirley.wgsl")),
    ("bsdf/phase.wgsl", include_str!("../../shaders/bsdf/phase.wgsl")),
    ("camera.wgsl", include_str!("../../shaders/camera.wgsl")),
    ("texture.wgsl", include_str!("../../shaders/texture.wgsl")),
    ("integrator/surface.wgsl", include_str!("../../shaders/integrator/surface.wgsl")),
    ("integrator/medium.wgsl", include_str!("../../shaders/integrator/medium.wgsl")),
    ("integrator/photon/bindings.wgsl", include_str!("../../shaders/integrator/photon/bindings.wgsl")),
    ("integrator/photon/emit.wgsl", include_str!("../../shaders/integrator/photon/emit.wgsl")),
    ("integrator/photon/grid.wgsl", include_str!("../../shaders/integrator/photon/grid.wgsl")),
    ("integrator/photon/grid_build.wgsl", include_str!("../../shaders/integrator/photon/grid_build.wgsl")),
    ("integrator/photon/estimate.wgsl", include_str!("../../shaders/integrator/photon/estimate.wgsl")),
    ("integrator/photon/records.wgsl", include_str!("../../shaders/integrator/photon/records.wgsl")),
    ("integrator/photon/gather.wgsl", include_str!("../../shaders/integrator/photon/gather.wgsl")),
    ("integrator/path_step.wgsl", include_str!("../../shaders/integrator/path_step.wgsl")),
    ("integrator/path.wgsl", include_str!("../../shaders/integrator/path.wgsl")),
    ("integrator/wavefront.wgsl", include_str!("../../shaders/integrator/wavefront.wgsl")),
    ("integrator/aov.wgsl", include_str!("../../shaders/integrator/aov.wgsl")),
    ("tests/rng_test.wgsl", include_str!("../../shaders/tests/rng_test.wgsl")),
    ("tests/primary_hits.wgsl", include_str!("../../shaders/tests/primary_hits.wgsl")),
    ("tests/surface_test.wgsl", include_str!("../../shaders/tests/surface_test.wgsl")),
    ("tests/functions.wgsl", include_str!("../../shaders/tests/functions.wgsl")),
    ("tests/bsdf_test.wgsl", include_str!("../../shaders/tests/bsdf_test.wgsl")),
    ("tests/phase_test.wgsl", include_str!("../../shaders/tests/phase_test.wgsl")),
    ("tests/texture_test.wgsl", include_str!("../../shaders/tests/texture_test.wgsl")),
    ("tests/light_test.wgsl", include_str!("../../shaders/tests/light_test.wgsl")),
    ("tests/photon_lookup.wgsl", include_str!("../../shaders/tests/photon_lookup.wgsl")),
    ("tests/ray_hits.wgsl", include_str!("../../shaders/tests/ray_hits.wgsl")),
];

/// Kernels (composition roots) and their entry points.
pub const PATH: (&str, &str) = ("integrator/path.wgsl", "render_path");
pub const RNG_TEST: (&str, &str) = ("tests/rng_test.wgsl", "rng_test");
pub const PRIMARY_HITS: (&str, &str) = ("tests/primary_hits.wgsl", "primary_hits");
pub const SURFACE_TEST: (&str, &str) = ("tests/surface_test.wgsl", "surface_test");
pub const FUNCTIONS: (&str, &str) = ("tests/functions.wgsl", "functions");
pub const BSDF_TEST: (&str, &str) = ("tests/bsdf_test.wgsl", "bsdf_test");
pub const PHASE_TEST: (&str, &str) = ("tests/phase_test.wgsl", "phase_test");
pub const TEXTURE_TEST: (&str, &str) = ("tests/texture_test.wgsl", "texture_test");
pub const LIGHT_TEST: (&str, &str) = ("tests/light_test.wgsl", "light_test");
pub const WF_START: (&str, &str) = ("integrator/wavefront.wgsl", "wf_start");
pub const WF_BOUNCE: (&str, &str) = ("integrator/wavefront.wgsl", "wf_bounce");
pub const WF_FINISH: (&str, &str) = ("integrator/wavefront.wgsl", "wf_finish");
pub const EMIT: (&str, &str) = ("integrator/photon/emit.wgsl", "emit_photons");
pub const GRID_BUILD: &str = "integrator/photon/grid_build.wgsl";
pub const GRID_CLEAR: (&str, &str) = (GRID_BUILD, "grid_clear");
pub const GRID_COUNT: (&str, &str) = (GRID_BUILD, "grid_count");
pub const GRID_SCAN_BLOCKS: (&str, &str) = (GRID_BUILD, "grid_scan_blocks");
pub const GRID_SCAN_TOP: (&str, &str) = (GRID_BUILD, "grid_scan_top");
pub const GRID_SCAN_ADD: (&str, &str) = (GRID_BUILD, "grid_scan_add");
pub const GRID_PLACE: (&str, &str) = (GRID_BUILD, "grid_place");
pub const GRID_RANK: (&str, &str) = (GRID_BUILD, "grid_rank");
pub const GRID_SORT: (&str, &str) = (GRID_BUILD, "grid_sort");
pub const RECORDS: (&str, &str) = ("integrator/photon/records.wgsl", "make_records");
pub const GATHER: (&str, &str) = ("integrator/photon/gather.wgsl", "photon_gather");
pub const PHOTON_LOOKUP: (&str, &str) = ("tests/photon_lookup.wgsl", "photon_lookup");
pub const RAY_HITS: (&str, &str) = ("tests/ray_hits.wgsl", "ray_hits");
pub const AOV: (&str, &str) = ("integrator/aov.wgsl", "render_aov");
pub const ALL: &[(&str, &str)] = &[
    PATH, RNG_TEST, PRIMARY_HITS, SURFACE_TEST, FUNCTIONS, BSDF_TEST, PHASE_TEST, TEXTURE_TEST, LIGHT_TEST, WF_START, WF_BOUNCE, WF_FINISH, EMIT, GRID_CLEAR, GRID_COUNT, GRID_SCAN_BLOCKS,
    GRID_SCAN_TOP, GRID_SCAN_ADD, GRID_PLACE, GRID_RANK, GRID_SORT, RECORDS, GATHER, PHOTON_LOOKUP, RAY_HITS, AOV,
];

/// The source of `path`: the embedded copy, or with `LIAR_SHADER_DIR` set
/// (a developer's switch, for trying a kernel change without a rebuild)
/// that directory's file of the same path when it has one.
pub fn source(path: &str) -> Option<&'static str> {
    if let Some(dir) = std::env::var_os("LIAR_SHADER_DIR") {
        if let Ok(text) = std::fs::read_to_string(std::path::Path::new(&dir).join(path)) {
            // Kernels are composed a few times per process: the leak is small.
            return Some(Box::leak(text.into_boxed_str()));
        }
    }
    SOURCES.iter().find(|(p, _)| *p == path).map(|(_, s)| *s)
}
