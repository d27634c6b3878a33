//! BVH traversal against brute force, on random rays.

use glam::Vec3;
use liar_gpu::bvh::{intersect_brute_force, intersect_one, intersect_scene, occluded};
use liar_gpu::geometry::Ray;
use liar_gpu::layout::tags;
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::sampling::uniform_sphere;
use liar_gpu::scene_data::build_scene;

use crate::common::*;

fn random_rays(n: u32, centre: Vec3, extent: f32) -> impl Iterator<Item = Ray> {
    (0..n).map(move |i| {
        let k = rng_key(42, i, 0);
        let o = centre + Vec3::new(rng_f32(k, 0) - 0.5, rng_f32(k, 1) - 0.5, rng_f32(k, 2) - 0.5) * 2.0 * extent;
        Ray { origin: o, dir: uniform_sphere(rng_f32(k, 3), rng_f32(k, 4)) }
    })
}

/// Checks each of the scene's BVHs (the CPU's default, the BVH8 where the
/// processor has AVX2; the BVH4; the BVH2 alone and the GPU's CWBVH)
/// against brute force.
fn check(data: &liar_gpu::scene_data::SceneData, centre: Vec3, extent: f32) -> usize {
    assert!(data.bvh4.is_some(), "the CPU's BVH4 is built");
    assert_eq!(data.bvh8.is_some(), liar_gpu::bvh::bvh8::available(), "the BVH8 is built where AVX2 runs it");
    check_one(&data.clone().with_cwbvh(), centre, extent);
    check_one(&data.clone().without_wide_bvh(), centre, extent);
    check_one(&data.clone().without_bvh8(), centre, extent);
    check_one(data, centre, extent)
}

/// The closest hit is the smallest (t, primitive id), whatever the BVH:
/// every traversal must return brute force's hit exactly, ties included.
fn check_one(data: &liar_gpu::scene_data::SceneData, centre: Vec3, extent: f32) -> usize {
    let mut hits = 0;
    for ray in random_rays(4000, centre, extent) {
        let a = intersect_scene(data, &ray, f32::MAX);
        let b = intersect_brute_force(data, &ray, f32::MAX);
        assert_eq!(a, b, "ray {ray:?}");
        if a.prim != tags::NONE {
            let only = intersect_one(data, a.prim, &ray, f32::MAX);
            assert_eq!((only.prim, only.t), (a.prim, a.t), "ray {ray:?}");
        }
        assert_eq!(occluded(data, &ray, f32::MAX), b.prim != tags::NONE);
        if b.prim != tags::NONE {
            hits += 1;
            assert!(!occluded(data, &ray, b.t * 0.999), "nothing lies before the nearest hit");
        }
    }
    hits
}

#[test]
fn cornell_box_bvh_equals_brute_force() {
    let data = build_scene(&load("scenes/cornell_box.toml"));
    let hits = check(&data, Vec3::ZERO, 1.5);
    assert!(hits > 1000, "too few rays hit to test anything: {hits}");
}

#[test]
fn bunny_bvh_equals_brute_force() {
    let Some(assets) = shared_assets() else {
        eprintln!("skipped: ../shared/assets not found");
        return;
    };
    let toml = format!(
        r#"
        [camera]
        position = [0, 0.1, 0.4]
        look_at = [0, 0.1, 0]
        resolution = [16, 16]
        [materials.m]
        type = "diffuse"
        [[shapes]]
        type = "mesh"
        file = "{}"
        material = "m"
        [[shapes]]
        type = "sphere"
        center = [0.02, 0.1, 0.0]
        radius = 0.03
        material = "m"
        "#,
        assets.join("meshes/stanford_bunny/bun_zipper_res2.ply").display()
    );
    let data = build_scene(&scene_from_str("bunny.toml", &toml));
    assert_eq!(data.triangles.len(), 16301);
    let hits = check(&data, Vec3::new(-0.02, 0.1, 0.0), 0.1);
    assert!(hits > 500, "{hits}");
}

#[test]
fn empty_and_degenerate_scenes() {
    let toml = r#"
        [camera]
        position = [0, 0, 5]
        look_at = [0, 0, 0]
        resolution = [8, 8]
        [materials.m]
        type = "diffuse"
        [[shapes]]
        type = "mesh"
        vertices = [[0, 0, 0], [1, 1, 1], [2, 2, 2], [1e8, -1e8, 3e7], [1e8, 1e8, 0], [-1e8, 0, 0]]
        indices = [[0, 1, 2], [3, 4, 5]]
        material = "m"
    "#;
    let data = build_scene(&scene_from_str("degenerate.toml", toml));
    check(&data, Vec3::ZERO, 10.0);
    let empty = build_scene(&scene_from_str("empty.toml", "[camera]\nposition = [0,0,1]\nlook_at = [0,0,0]\nresolution = [4,4]\n"));
    let ray = Ray { origin: Vec3::ZERO, dir: Vec3::Z };
    assert_eq!(intersect_scene(&empty, &ray, f32::MAX).prim, tags::NONE);
}

/// The CPU image does not depend on the BVH that rendered it: the BVH8, the
/// BVH4, the BVH2 and the CWBVH give the same bits (the hit rule of
/// `bvh/traverse.rs`), on a scene with coplanar ties (boxes on the floor).
#[test]
fn cpu_image_is_the_same_with_every_bvh() {
    let mut desc = load("scenes/cornell_box.toml");
    desc.camera.width = 24;
    desc.camera.height = 24;
    let data = build_scene(&desc);
    let render = |d: &liar_gpu::scene_data::SceneData| liar_gpu::cpu::render_cpu(d, 0, 4, None, &|_| {}).unwrap().0.mean();
    let base = render(&data);
    assert_eq!(render(&data.clone().without_wide_bvh()), base, "BVH2");
    assert_eq!(render(&data.clone().without_bvh8()), base, "BVH4");
    assert_eq!(render(&data.clone().with_cwbvh()), base, "CWBVH");
    // Two levels: the BVH8 over instances' objects and CSG solids, the BVH2.
    for name in ["scenes/instances.toml", "scenes/csg.toml"] {
        let mut desc = load(name);
        desc.camera.width = 24;
        desc.camera.height = 24;
        let data = build_scene(&desc);
        assert_eq!(data.bvh8.is_some(), liar_gpu::bvh::bvh8::available());
        assert_eq!(render(&data.clone().without_wide_bvh()), render(&data), "{name}: BVH2 against BVH8");
        assert_eq!(render(&data.clone().with_cwbvh()), render(&data), "{name}: two-level CWBVH against BVH8");
    }
}

/// Two Cornell-box paths (256 × 256, seed 0) whose shadow rays graze a
/// wall near a corner: the CWBVH's slab distances cancel there, and before
/// its slabs were widened by their rounding bound it missed the blocker
/// and let light through. Every BVH must give the same path.
#[test]
fn grazing_shadow_rays_near_corners_agree_on_every_bvh() {
    use liar_gpu::integrator::path::trace_path;
    let data = build_scene(&load("scenes/cornell_box.toml"));
    let (bvh2, cw, bvh4) = (data.clone().without_wide_bvh(), data.clone().with_cwbvh(), data.clone().without_bvh8());
    for (x, y, s) in [(119, 54, 16), (144, 65, 6)] {
        let want = trace_path(&data, x, y, s);
        assert_eq!(trace_path(&bvh2, x, y, s), want, "BVH2, pixel ({x}, {y}) sample {s}");
        assert_eq!(trace_path(&bvh4, x, y, s), want, "BVH4, pixel ({x}, {y}) sample {s}");
        assert_eq!(trace_path(&cw, x, y, s), want, "CWBVH, pixel ({x}, {y}) sample {s}");
    }
}
