//! Instancing: objects defined once and placed many times, through a
//! two-level BVH on both backends. The instanced scene must render as the
//! same scene written out shape by shape (its "flattened" twin), its
//! memory must grow with the unique geometry only, its BVH must agree with
//! brute force, and the GPU must agree with the CPU.

use glam::Vec3;
use liar_gpu::bvh::{intersect_brute_force, intersect_scene, occluded};
use liar_gpu::geometry::Ray;
use liar_gpu::integrator::surface::surface_hit;
use liar_gpu::layout::tags;
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

const HEAD: &str = "[camera]\nposition = [0, 1.2, 4]\nlook_at = [0, 0.2, 0]\nfov = 45\nresolution = [32, 32]\n[render]\nseed = 3\n[sky]\nradiance = [0.8, 0.9, 1.0]\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[materials.red]\ntype = \"diffuse\"\nalbedo = [0.7, 0.2, 0.1]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-3, -0.5, 3], [3, -0.5, 3], [3, -0.5, -3], [-3, -0.5, -3]]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-1.6, 1.5, -0.4], [-0.6, 1.5, -0.4], [-0.6, 1.5, 0.6], [-1.6, 1.5, 0.6]]\nemission = [6, 6, 5]\n";

/// Placements: a plain one, a turned and non-uniformly scaled one, and a
/// mirrored one (negative scale).
const PLACES: [&str; 3] = [
    "{ scale = 0.3, translate = [-0.8, -0.2, 0] }",
    "{ scale = [0.2, 0.5, 0.3], rotate = { axis = [0, 1, 0], angle = 35 }, translate = [0.3, 0, -0.4] }",
    "{ scale = [-0.25, 0.25, 0.25], rotate = { axis = [1, 0, 1], angle = 20 }, translate = [0.9, -0.1, 0.5] }",
];

/// The object: a red cube and a white tetrahedron (two shapes, two
/// materials), in object space.
const OBJECT_SHAPES: &str = "type = \"cube\"\nmaterial = \"red\"\n";
const TETRA: &str = "type = \"mesh\"\nmaterial = \"white\"\nvertices = [[0, 1, 0], [1.2, 2.2, 0], [0, 2.2, 1.2], [-1, 2.2, -1]]\nindices = [[0, 1, 2], [0, 2, 3], [0, 3, 1], [1, 3, 2]]\n";

fn instanced() -> String {
    let mut s = format!("{HEAD}[[objects.thing.shapes]]\n{OBJECT_SHAPES}[[objects.thing.shapes]]\n{TETRA}");
    for p in PLACES {
        s += &format!("[[shapes]]\ntype = \"instance\"\nobject = \"thing\"\ntransform = {p}\n");
    }
    s
}

fn flattened() -> String {
    let mut s = HEAD.to_string();
    for p in PLACES {
        s += &format!("[[shapes]]\n{OBJECT_SHAPES}transform = {p}\n[[shapes]]\n{TETRA}transform = {p}\n");
    }
    s
}

fn scenes() -> (SceneData, SceneData) {
    (build_scene(&scene_from_str("instanced.toml", &instanced())), build_scene(&scene_from_str("flat.toml", &flattened())))
}

fn random_rays(n: u32) -> impl Iterator<Item = Ray> {
    (0..n).map(|i| {
        let k = rng_key(9, i, 0);
        let o = Vec3::new(rng_f32(k, 0) - 0.5, rng_f32(k, 1) * 0.8 - 0.1, rng_f32(k, 2) - 0.5) * 2.4;
        Ray { origin: o, dir: liar_gpu::sampling::uniform_sphere(rng_f32(k, 3), rng_f32(k, 4)) }
    })
}

#[test]
fn instances_share_their_objects_geometry() {
    let (inst, flat) = scenes();
    // 2 world quads (4 triangles) + the object once (12 + 4) vs 3 copies.
    assert_eq!(inst.triangles.len(), 4 + 16);
    assert_eq!(flat.triangles.len(), 4 + 3 * 16);
    assert_eq!(inst.instances.len(), 3);
    // A hundred instances still hold the object once.
    let mut many = format!("{HEAD}[[objects.thing.shapes]]\n{OBJECT_SHAPES}[[objects.thing.shapes]]\n{TETRA}");
    for k in 0..100 {
        many += &format!("[[shapes]]\ntype = \"instance\"\nobject = \"thing\"\ntransform = {{ scale = 0.05, translate = [{}, 0, {}] }}\n", (k % 10) as f32 * 0.2 - 1.0, (k / 10) as f32 * 0.2 - 1.0);
    }
    let many = build_scene(&scene_from_str("many.toml", &many));
    assert_eq!((many.triangles.len(), many.instances.len()), (20, 100));
    assert!(many.bvh4.is_none(), "the BVH4 is one-level");
    assert_eq!(many.bvh8.is_some(), liar_gpu::bvh::bvh8::available(), "the BVH8 folds both levels");
    // The GPU's CWBVH folds them too: the object's nodes once, each
    // instance's record pointing at them.
    let cw = many.build_cwbvh().expect("a CWBVH for instances");
    let once = build_scene(&scene_from_str("one.toml", &format!("{HEAD}[[shapes]]\n{OBJECT_SHAPES}[[shapes]]\n{TETRA}"))).build_cwbvh().unwrap();
    assert_eq!(cw.inst_roots.len(), 100);
    assert!(cw.inst_roots.iter().all(|&r| r == cw.inst_roots[0]) && cw.inst_roots[0] > 0, "{:?}", &cw.inst_roots[..4]);
    assert!(cw.nodes.len() < 2 * once.nodes.len() + 40, "{} nodes for 100 instances of {}", cw.nodes.len(), once.nodes.len());
}

/// The two-level BVH returns brute force's hit exactly (both test objects
/// in object space), and the flattened scene the same surface: the same t
/// to rounding, the same world point and normal.
#[test]
fn two_level_bvh_equals_brute_force_and_the_flattened_scene() {
    let (inst, flat) = scenes();
    let cw = inst.clone().with_cwbvh();
    assert!(cw.cwbvh.as_ref().is_some_and(|c| c.inst_roots.len() == 3));
    let (mut hits_instances, mut neighbours) = (0, 0);
    for ray in random_rays(6000) {
        let a = intersect_scene(&inst, &ray, f32::MAX);
        let b = intersect_brute_force(&inst, &ray, f32::MAX);
        assert_eq!(a, b, "ray {ray:?}");
        // The two-level BVH2 (the CPU's without AVX2) and the GPU's
        // two-level CWBVH (its CPU twin) too.
        assert_eq!(liar_gpu::bvh::intersect_bvh2(&inst, &ray, f32::MAX), b, "ray {ray:?} (BVH2)");
        assert_eq!(intersect_scene(&cw, &ray, f32::MAX), b, "ray {ray:?} (CWBVH)");
        assert_eq!(occluded(&inst, &ray, f32::MAX), b.prim != tags::NONE);
        assert_eq!(occluded(&cw, &ray, f32::MAX), b.prim != tags::NONE, "ray {ray:?} (CWBVH)");
        let f = intersect_scene(&flat, &ray, f32::MAX);
        assert_eq!(a.prim == tags::NONE, f.prim == tags::NONE, "ray {ray:?}: {a:?} vs flattened {f:?}");
        if a.prim == tags::NONE {
            continue;
        }
        assert!((a.t - f.t).abs() <= 1e-4 * f.t.max(1.0), "ray {ray:?}: t {} vs flattened {}", a.t, f.t);
        let (sa, sf) = (surface_hit(&inst, &a, ray.origin, ray.dir), surface_hit(&flat, &f, ray.origin, ray.dir));
        if a.inst != tags::NONE {
            hits_instances += 1;
            assert_eq!(sa.inst, a.inst);
            assert!((sa.p - sf.p).length() < 1e-4, "ray {ray:?}: point {} vs {}", sa.p, sf.p);
            // At an edge, where the tetrahedron touches the cube, or where
            // a cube's face lies in the floor, the two may pick neighbouring
            // faces; elsewhere the same face, on the same side: a mirrored
            // instance and its mirrored flattened twin keep the object's
            // outward normals.
            if sa.material != sf.material || sa.n.dot(sf.n).abs() <= 0.999 {
                neighbours += 1;
            } else {
                assert!(sa.n.dot(sf.n) > 0.9999, "ray {ray:?}: normal {} vs {}", sa.n, sf.n);
            }
        }
    }
    assert!(hits_instances > 300, "too few rays hit an instance: {hits_instances}");
    assert!(neighbours * 100 < hits_instances, "{neighbours} of {hits_instances} hits found another face");
}

/// Rendered, the instanced scene equals its flattened twin statistically
/// (CPU, independent seeds), and the GPU's two-level traversal equals the
/// CPU's (instanced scene, independent seeds); also under photon mapping on
/// the CPU.
#[test]
fn instanced_renders_match_the_flattened_scene_on_both_backends() {
    let (mut inst, mut flat) = scenes();
    flat.frame.seed = 17;
    let a = render_cpu(&inst, 64, 2);
    let b = render_cpu(&flat, 64, 2);
    let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&b), 8);
    assert!(c.pass(), "instanced vs flattened (CPU): {c}");
    if let Some(ctx) = crate::gpu::gpu() {
        inst.frame.seed = 23;
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &inst, 0, 64, &|_| {}).unwrap();
        assert!(g.all_finite_non_negative());
        let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "instanced, CPU vs GPU: {c}");
        // That was the two-level CWBVH (tests/suite/gpu.rs compares its hits).
        assert!(liar_gpu::gpu::compose::Features::of_scene(&inst).0.contains("BVH_CWBVH"));
    }
}

#[test]
fn instancing_errors_are_located() {
    let object = format!("{HEAD}[[objects.thing.shapes]]\n{OBJECT_SHAPES}");
    let cases = [
        ("unknown object", format!("{object}[[shapes]]\ntype = \"instance\"\nobject = \"nothing\"\n"), "object `nothing` is not defined"),
        ("material on an instance", format!("{object}[[shapes]]\ntype = \"instance\"\nobject = \"thing\"\nmaterial = \"red\"\n"), "does not apply to an instance"),
        ("emitting object", format!("{HEAD}[[objects.thing.shapes]]\n{OBJECT_SHAPES}emission = [1, 1, 1]\n"), "cannot emit"),
        ("sphere in an object", format!("{HEAD}[[objects.thing.shapes]]\ntype = \"sphere\"\nmaterial = \"red\"\n"), "triangle shapes only"),
        ("instance in an object", format!("{HEAD}[[objects.thing.shapes]]\ntype = \"instance\"\nobject = \"thing\"\n"), "cannot contain instances"),
        ("singular transform", format!("{object}[[shapes]]\ntype = \"instance\"\nobject = \"thing\"\ntransform = {{ matrix = [[1, 0, 0, 0], [0, 0, 0, 0], [0, 0, 1, 0], [0, 0, 0, 1]] }}\n"), "singular"),
    ];
    for (name, toml, want) in cases {
        let e = liar_gpu::scene::parse_scene(std::path::Path::new("s.toml"), &toml).expect_err(name).to_string();
        assert!(e.contains(want) && e.contains("s.toml:"), "{name}: {e}");
    }
}

/// Photons travel through instances too: photon mapping of the instanced
/// scene agrees with path tracing (the 2 % bound of photon.rs), on the CPU
/// and, where there is one, on the GPU (same seed as the CPU: statistically).
#[test]
fn photon_mapping_sees_instances() {
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    let (inst, _) = scenes();
    let settings = PhotonSettings { count: 50_000, gather_rays: 16, ..Default::default() };
    let pm = render_photon_cpu(&inst, &settings, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&inst, 128);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    assert!(((a - b) / b).abs() < 0.02, "photon {a} vs path {b}");
    if let Some(ctx) = crate::gpu::gpu() {
        let g = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &inst, &settings, &|_| {}).unwrap().0;
        let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "instanced photon mapping, CPU vs GPU: {c}");
    }
}
