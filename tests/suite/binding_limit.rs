//! Scenes above the device's storage-binding limit: triangles and BVH
//! nodes are cut into chunk bindings (`SPLIT_GEOMETRY`), films into bands
//! of rows, and the image is the one the device renders without the limit,
//! bit for bit. A second device on the same adapter gets a small limit, so
//! a scene of 12 288 triangles (786 KB) needs several chunks.

use liar_gpu::gpu::{render_gpu, GpuContext, GpuError};
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

fn scene(size: u32) -> SceneData {
    let toml = format!(
        "[camera]\nposition = [0, 1.5, 4]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [{size}, {size}]\n[render]\nseed = 5\n[sky]\nradiance = [0.6, 0.7, 0.8]\n\
         [materials.white]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[materials.glass]\ntype = \"dielectric\"\nior = 1.5\n\
         [[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-3, -1, 3], [3, -1, 3], [3, -1, -3], [-3, -1, -3]]\n\
         [[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-0.5, 2.5, -0.5], [0.5, 2.5, -0.5], [0.5, 2.5, 0.5], [-0.5, 2.5, 0.5]]\nemission = [8, 8, 8]\nflip_normals = true\n\
         [[shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nvertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]\n\
         indices = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [3, 6, 2], [3, 7, 6], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5]]\n\
         subdivision = {{ levels = 5 }}\n\
         [[shapes]]\ntype = \"sphere\"\nmaterial = \"glass\"\ncenter = [1.4, -0.5, 0.8]\nradius = 0.5\n"
    );
    build_scene(&scene_from_str("split.toml", &toml)).with_cwbvh()
}

/// The shared device's context, and a second one with `limit` bytes.
fn limited(limit: u64) -> Option<(&'static GpuContext, GpuContext)> {
    let ctx = crate::gpu::gpu()?;
    let mut small = GpuContext::new(None).ok()?;
    small.storage_limit = limit;
    Some((ctx, small))
}

fn same_bits(a: &liar_gpu::film::Film, b: &liar_gpu::film::Film) -> bool {
    a.sum == b.sum && a.sum_sq == b.sum_sq
}

/// With a 256 KiB limit the triangles take 3 chunks, and a 96 × 96 film
/// (288 KiB) is rendered in two bands of rows. Both give the unlimited
/// device's image bit for bit, and agree with the CPU statistically. (The
/// unlimited device stores this scene's references as leaf words,
/// `LEAF_WORDS`, the split one as plain references beside the triangles,
/// so the two leaf tests are checked against each other here, for the
/// path tracer and, below, the photon mapper.)
#[test]
fn scenes_above_the_binding_limit_render_split_and_unchanged() {
    let Some((ctx, small)) = limited(256 << 10) else { return };
    let s = scene(32);
    assert!(std::mem::size_of_val(s.triangles.as_slice()) > 3 * (256 << 10) - (64 << 10), "the triangles must need 3 chunks");
    let (whole, st) = render_gpu(ctx, &s, 0, 8, &|_| {}).unwrap();
    assert!(!st.features.contains(&"SPLIT_GEOMETRY") && st.features.contains(&"LEAF_WORDS"), "{:?}", st.features);
    let (split, st) = render_gpu(&small, &s, 0, 8, &|_| {}).unwrap();
    assert!(st.features.contains(&"SPLIT_GEOMETRY") && !st.features.contains(&"LEAF_WORDS"), "{:?}", st.features);
    assert!(same_bits(&whole, &split), "the split scene renders another image");
    let cpu = render_cpu(&s, 8, 2);
    let c = compare(&Estimate::from_film(&cpu), &Estimate::from_film(&split), 4);
    assert!(c.pass(), "split GPU vs CPU: {c}");
    let big = scene(96);
    let (whole, _) = render_gpu(ctx, &big, 0, 1, &|_| {}).unwrap();
    let (banded, st) = render_gpu(&small, &big, 0, 1, &|_| {}).unwrap();
    assert!(st.dispatches >= 2, "{} dispatches", st.dispatches);
    assert!(same_bits(&whole, &banded), "the banded film renders another image");
}

/// The photon kernels (14 bindings of their own) take the chunks too, and
/// the photon mapper's film its bands (96² × 32 bytes = 288 KiB, two
/// passes, so the running sums go back and forth between bands).
#[test]
fn photon_mapping_of_a_split_scene_is_unchanged() {
    let Some((ctx, small)) = limited(256 << 10) else { return };
    let settings = PhotonSettings { count: 4000, gather_rays: 2, passes: 2, ..Default::default() };
    for size in [32, 96] {
        let s = scene(size);
        let whole = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &s, &settings, &|_| {}).unwrap().0;
        let split = liar_gpu::gpu::photon_pass::render_photon_gpu(&small, &s, &settings, &|_| {}).unwrap().0;
        assert!(same_bits(&whole, &split), "{size}²: photon mapping of the split scene differs");
    }
}

/// What still cannot fit is refused with the numbers: 786 KB of triangles
/// are more than 6 chunks of 64 KiB.
#[test]
fn what_cannot_fit_even_split_is_refused_with_the_numbers() {
    let Some((_, small)) = limited(64 << 10) else { return };
    let s = scene(16);
    let e = render_gpu(&small, &s, 0, 1, &|_| {}).unwrap_err();
    assert!(matches!(e, GpuError::TooLargeSplit { .. }), "{e}");
    let msg = e.to_string();
    assert!(msg.contains("triangles") && msg.contains("786") && msg.contains("6 bindings") && msg.contains("65536"), "{msg}");
}

/// A scene small enough (the Cornell box: 36 triangles) has its CWBVH,
/// triangles and primitive references read from one uniform buffer
/// (`HOT_GEOMETRY`), and its materials and lights from another
/// (`HOT_SHADING`); split over storage chunks instead, it renders the
/// same bits. (The photon tests' small scenes take the uniform path too,
/// and store exactly the CPU's photons.)
#[test]
fn a_small_scene_read_from_a_uniform_renders_the_same_bits() {
    let Some((ctx, small_dev)) = limited(1 << 10) else { return };
    let (_, s) = small(load("scenes/cornell_box.toml"), 24, 4, 9);
    let s = s.with_cwbvh();
    let (hot, st) = render_gpu(ctx, &s, 0, 4, &|_| {}).unwrap();
    assert!(st.features.contains(&"HOT_GEOMETRY") && st.features.contains(&"HOT_SHADING"), "{:?}", st.features);
    let (split, st) = render_gpu(&small_dev, &s, 0, 4, &|_| {}).unwrap();
    assert!(st.features.contains(&"SPLIT_GEOMETRY") && !st.features.contains(&"HOT_GEOMETRY") && !st.features.contains(&"HOT_SHADING"), "{:?}", st.features);
    assert!(same_bits(&hot, &split), "the uniform geometry renders another image");
}
