//! CSG: volumes of boolean solids by ray counting against their analytic
//! values, the BVH's hits against brute force, the GPU's surfaces against
//! the CPU's, renders on both backends, and located errors for what is no
//! solid.

use std::f64::consts::PI;

use glam::Vec3;
use liar_gpu::bvh::{intersect_brute_force, intersect_scene, occluded};
use liar_gpu::camera::camera_ray;
use liar_gpu::geometry::Ray;
use liar_gpu::integrator::surface::surface_hit;
use liar_gpu::layout::tags;
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

const HEAD: &str = "[camera]\nposition = [0.6, 1.4, 4.2]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [48, 48]\n[render]\nseed = 3\n[sky]\nradiance = [0.8, 0.9, 1.0]\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[materials.red]\ntype = \"diffuse\"\nalbedo = [0.8, 0.2, 0.1]\n[materials.blue]\ntype = \"diffuse\"\nalbedo = [0.1, 0.2, 0.8]\n";

/// The cube [-1, 1]³ as an inline mesh whose faces point inward (the
/// parser turns it round).
const INWARD_CUBE: &str = "type = \"mesh\"\nvertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]\nindices = [[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 4, 5], [0, 5, 1], [3, 2, 6], [3, 6, 7], [0, 3, 7], [0, 7, 4], [1, 5, 6], [1, 6, 2]]\n";

/// The same cube with a pit in its top face, a pyramid down to (0, 0.2,
/// 0): a concave mesh (one that a line can leave and enter again).
const INWARD_DENTED_CUBE: &str = "type = \"mesh\"\nvertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1], [0, 0.2, 0]]\nindices = [[0, 1, 2], [0, 2, 3], [4, 6, 5], [4, 7, 6], [0, 4, 5], [0, 5, 1], [3, 2, 8], [2, 6, 8], [6, 7, 8], [7, 3, 8], [0, 3, 7], [0, 7, 4], [1, 5, 6], [1, 6, 2]]\n";

/// Solids with known volumes, each turned by `rotate` so that no face lies
/// along the counting grid: (name, csg body, volume).
fn solids() -> Vec<(&'static str, String, f64)> {
    let lens = 5.0 * PI / 12.0; // two unit spheres one radius apart
    let ball = 4.0 * PI / 3.0;
    vec![
        // A unit sphere without the octant x, y, z > 0.
        ("sphere minus cube", "op = \"difference\"\n[shapes.a]\ntype = \"sphere\"\n[shapes.b]\ntype = \"cube\"\nmaterial = \"blue\"\ntransform = { translate = [1, 1, 1] }\n".into(), 7.0 / 8.0 * ball),
        ("lens", "op = \"intersection\"\n[shapes.a]\ntype = \"sphere\"\ncenter = [-0.5, 0, 0]\n[shapes.b]\ntype = \"sphere\"\ncenter = [0.5, 0, 0]\n".into(), lens),
        ("union of two spheres", "op = \"union\"\n[shapes.a]\ntype = \"sphere\"\ncenter = [-0.5, 0, 0]\n[shapes.b]\ntype = \"sphere\"\ncenter = [0.5, 0, 0]\n".into(), 2.0 * ball - lens),
        // (sphere ∩ the half-space y > 0, as a big cube) minus a small
        // sphere inside: nested nodes, a mesh given inside out.
        (
            "nested",
            format!("op = \"difference\"\n[shapes.a]\ntype = \"csg\"\nop = \"intersection\"\n[shapes.a.a]\ntype = \"sphere\"\n[shapes.a.b]\n{INWARD_CUBE}transform = {{ scale = 2, translate = [0, 2, 0] }}\n[shapes.b]\ntype = \"sphere\"\nradius = 0.3\ncenter = [0, 0.5, 0]\nmaterial = \"blue\"\n"),
            ball / 2.0 - 4.0 * PI / 3.0 * 0.027,
        ),
        // Five solids, one more than the GPU's small trees hold
        // (`CSG_SMALL`): five disjoint balls of radius 0.4 in nested unions.
        ("five balls", five_balls(), 5.0 * 4.0 * PI / 3.0 * 0.064),
    ]
}

fn five_balls() -> String {
    let ball = |c: [f32; 3]| format!("type = \"sphere\"\nradius = 0.4\ncenter = [{}, {}, {}]\n", c[0], c[1], c[2]);
    let union = "type = \"csg\"\nop = \"union\"\n";
    format!(
        "op = \"union\"\n[shapes.a]\n{union}[shapes.a.a]\n{union}[shapes.a.a.a]\n{}[shapes.a.a.b]\n{}[shapes.a.b]\n{union}[shapes.a.b.a]\n{}[shapes.a.b.b]\n{}[shapes.b]\n{}",
        ball([-1.0, -0.5, 0.0]),
        ball([0.0, -0.5, 0.0]),
        ball([1.0, -0.5, 0.0]),
        ball([-0.5, 0.5, 0.0]),
        ball([0.5, 0.5, 0.0]),
    )
}

/// Solids with a mesh of more than one BVH leaf (the cube above,
/// Loop-subdivided twice into 192 triangles), whose crossings walk several
/// levels, and one with a concave mesh: (name, csg body).
fn walked_solids() -> Vec<(&'static str, String)> {
    vec![
        // The dented cube's part above y = 0.5 (its intersection with a
        // big cube): a ray that leaves it into the pit below y = 0.5 and
        // enters it again above hits it there, so the crossing loop must
        // walk a concave mesh on after a crossing that leaves it.
        ("dented cube's top", format!("op = \"intersection\"\n[shapes.a]\n{INWARD_DENTED_CUBE}[shapes.b]\ntype = \"cube\"\nmaterial = \"blue\"\ntransform = {{ scale = 2, translate = [0, 2.5, 0] }}\n")),
        ("sphere minus a rounded cube", format!("op = \"difference\"\n[shapes.a]\ntype = \"sphere\"\n[shapes.b]\n{INWARD_CUBE}subdivision = {{ levels = 2 }}\nmaterial = \"blue\"\ntransform = {{ scale = 0.8, translate = [0.6, 0.6, 0.6] }}\n")),
        (
            "rounded cube and cube minus a cube",
            format!("op = \"difference\"\n[shapes.a]\ntype = \"csg\"\nop = \"union\"\n[shapes.a.a]\n{INWARD_CUBE}subdivision = {{ levels = 2 }}\ntransform = {{ scale = 0.9 }}\n[shapes.a.b]\ntype = \"cube\"\ntransform = {{ scale = 0.5, translate = [0.8, 0, 0] }}\n[shapes.b]\ntype = \"cube\"\nmaterial = \"blue\"\ntransform = {{ scale = 0.4, translate = [0, 0.7, 0.3] }}\n"),
        ),
    ]
}

/// Every solid of the tests: [`solids`] and [`walked_solids`].
fn all_solids() -> Vec<(&'static str, String)> {
    solids().into_iter().map(|(n, b, _)| (n, b)).chain(walked_solids()).collect()
}

fn csg_scene(name: &str, body: &str, rotate: f32) -> SceneData {
    let toml = format!("{HEAD}[[shapes]]\ntype = \"csg\"\nmaterial = \"red\"\ntransform = {{ rotate = {{ axis = [1, 2, 3], angle = {rotate} }} }}\n{body}");
    build_scene(&scene_from_str(&format!("{name}.toml"), &toml))
}

/// Length of the line x, y (along z) inside the solid: crossings are walked
/// front to back and each one's surface normal says whether the ray enters
/// (against it) or leaves, so a turned normal is caught too.
fn chord(scene: &SceneData, x: f32, y: f32) -> f64 {
    let dir = Vec3::Z;
    let mut origin = Vec3::new(x, y, -4.0);
    let (mut len, mut entered_at) = (0.0f64, None);
    for _ in 0..16 {
        let hit = intersect_scene(scene, &Ray { origin, dir }, f32::MAX);
        if hit.prim == tags::NONE {
            break;
        }
        let s = surface_hit(scene, &hit, origin, dir);
        let z = origin.z + hit.t;
        match (s.n.dot(dir) < 0.0, entered_at) {
            (true, None) => entered_at = Some(z),
            (false, Some(z0)) => {
                len += (z - z0) as f64;
                entered_at = None;
            }
            (entering, state) => panic!("({x}, {y}) at z = {z}: {} twice in a row ({state:?})", if entering { "entering" } else { "leaving" }),
        }
        origin.z = z + 1e-4;
    }
    assert!(entered_at.is_none(), "({x}, {y}): the ray ends inside the solid");
    len
}

/// The volume by 240² parallel rays over [-1.6, 1.6]², against the
/// analytic value, for two orientations of each solid. The midpoint grid
/// lands within 0.01 % for these shapes; 0.1 % is allowed. (A wrong
/// operation, inside test or turned normal is off by whole percents, or
/// trips the walk's enter/leave check.)
#[test]
fn csg_volumes_by_ray_counting_match_analytic_values() {
    let n = 240;
    let h = 3.2 / n as f32;
    for (name, body, want) in solids() {
        for rotate in [17.0, 63.0] {
            let scene = csg_scene(name, &body, rotate);
            let mut v = 0.0;
            for i in 0..n {
                for j in 0..n {
                    v += chord(&scene, -1.6 + (i as f32 + 0.5) * h, -1.6 + (j as f32 + 0.5) * h);
                }
            }
            v *= (h * h) as f64;
            let err = (v - want) / want;
            eprintln!("{name}, turned {rotate}°: volume {v:.5}, analytic {want:.5} ({:+.3} %)", err * 100.0);
            assert!(err.abs() < 0.001, "{name}, turned {rotate}°: volume {v} vs analytic {want}");
        }
    }
}

fn random_rays(n: u32) -> impl Iterator<Item = Ray> {
    (0..n).map(|i| {
        let k = rng_key(11, i, 0);
        let o = Vec3::new(rng_f32(k, 0) - 0.5, rng_f32(k, 1) - 0.5, rng_f32(k, 2) - 0.5) * 3.0;
        Ray { origin: o, dir: liar_gpu::sampling::uniform_sphere(rng_f32(k, 3), rng_f32(k, 4)) }
    })
}

/// Through the BVH (the solids' meshes in their own bottom levels) the CSG
/// hit is brute force's, bit for bit, from origins inside and outside.
#[test]
fn csg_hits_through_the_bvh_equal_brute_force() {
    let mut hits = 0;
    for (name, body) in all_solids() {
        let scene = csg_scene(name, &body, 17.0);
        assert!(scene.bvh4.is_none() && !scene.csgs.is_empty());
        assert_eq!(scene.bvh8.is_some(), liar_gpu::bvh::bvh8::available(), "the BVH8 holds the CSG solids' boxes");
        // The GPU's two-level CWBVH (its CPU twin): the solids' meshes are
        // subtrees of it, walked for each crossing.
        let cw = scene.clone().with_cwbvh();
        assert!(cw.cwbvh.as_ref().is_some_and(|c| c.csgs.len() == scene.csgs.len()));
        for ray in random_rays(3000) {
            let a = intersect_scene(&scene, &ray, f32::MAX);
            let b = intersect_brute_force(&scene, &ray, f32::MAX);
            assert_eq!(a, b, "{name}: ray {ray:?}");
            assert_eq!(liar_gpu::bvh::intersect_bvh2(&scene, &ray, f32::MAX), b, "{name}: ray {ray:?} (BVH2)");
            assert_eq!(intersect_scene(&cw, &ray, f32::MAX), b, "{name}: ray {ray:?} (CWBVH)");
            assert_eq!(occluded(&cw, &ray, 2.0), b.prim != tags::NONE && b.t < 2.0, "{name}: ray {ray:?} (CWBVH)");
            assert_eq!(occluded(&scene, &ray, 2.0), b.prim != tags::NONE && b.t < 2.0, "{name}: ray {ray:?}");
            hits += (a.prim != tags::NONE) as u32;
        }
    }
    assert!(hits > 3000, "{hits} of 18000 rays hit");
}

/// The record's table holds the program's answer for every mask, in the
/// bit order the kernel reads (word m / 32, bit m % 32).
#[test]
fn the_inside_table_is_the_programs_answer() {
    for (name, body, _) in solids() {
        let scene = csg_scene(name, &body, 17.0);
        for rec in &scene.csgs {
            for m in 0..256u32 {
                assert_eq!(liar_gpu::geometry::csg::inside(rec, m), liar_gpu::geometry::csg::run_program(rec, m), "{name}: mask {m:#b}");
            }
            // Not a constant: some mask is inside and some is not.
            assert!((0..256).any(|m| liar_gpu::geometry::csg::inside(rec, m)) && (0..256).any(|m| !liar_gpu::geometry::csg::inside(rec, m)), "{name}");
        }
    }
}

/// `within(rec, k)`, the crossing loop's early end, against the program:
/// tree within solid k when no mask without bit k is inside; and the
/// answers for the operations whose answer is known.
#[test]
fn a_tree_lies_within_the_solids_its_program_says() {
    use liar_gpu::geometry::csg::{run_program, within};
    let mut required = std::collections::BTreeMap::new();
    for (name, body, _) in solids() {
        let scene = csg_scene(name, &body, 17.0);
        let rec = &scene.csgs[0];
        let n = rec.num_leaves as usize;
        let ks: Vec<bool> = (0..n).map(|k| within(rec, k)).collect();
        for (k, &w) in ks.iter().enumerate() {
            let by_program = (0..1u32 << n).filter(|m| m & (1 << k) == 0).all(|m| !run_program(rec, m));
            assert_eq!(w, by_program && n <= 5, "{name}: solid {k}");
        }
        required.insert(name, ks);
    }
    assert_eq!(required["sphere minus cube"], [true, false]);
    assert_eq!(required["lens"], [true, true]);
    assert_eq!(required["union of two spheres"], [false, false]);
    assert_eq!(required["nested"], [true, true, false]);
    assert_eq!(required["five balls"], [false; 5]);
}

/// `Csg::convex`: spheres and plain cubes are convex; the dented cube is
/// not (the crossing loop must walk it on after a leaving crossing, which
/// `csg_hits_through_the_bvh_equal_brute_force` checks against brute
/// force, which always walks on).
#[test]
fn convex_solids_are_told_apart() {
    let convex = |name: &str| {
        let (_, body) = all_solids().into_iter().find(|s| s.0 == name).unwrap();
        let rec = csg_scene(name, &body, 17.0).csgs[0];
        (0..rec.num_leaves).map(|k| (rec.convex >> k) & 1 == 1).collect::<Vec<bool>>()
    };
    assert_eq!(convex("sphere minus cube"), [true, true]);
    assert_eq!(convex("lens"), [true, true]);
    assert_eq!(convex("nested"), [true, true, true]);
    assert_eq!(convex("dented cube's top"), [false, true]);
    let scene = csg_scene("", &walked_solids()[0].1, 0.0);
    let (first, count) = scene.csg_leaf_triangles[0][0];
    assert_eq!(count, 14);
    assert!(!liar_gpu::geometry::csg::convex_mesh(&scene.triangles[first as usize..(first + count) as usize]));
    let (first, count) = scene.csg_leaf_triangles[0][1];
    assert!(liar_gpu::geometry::csg::convex_mesh(&scene.triangles[first as usize..(first + count) as usize]));
}

fn showcase() -> SceneData {
    let body = format!("{}[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-4, -1, 4], [4, -1, 4], [4, -1, -4], [-4, -1, -4]]\n", solids()[3].1);
    csg_scene("nested", &body, 17.0)
}

/// The GPU finds the same surfaces as the CPU through every pixel of
/// scenes with each operation: point and normal (turned walls included).
/// The GPU walks its two-level CWBVH (the solids' meshes are subtrees).
#[test]
fn gpu_csg_surfaces_equal_the_cpus() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let mut small = [0, 0];
    for (name, body) in all_solids() {
        let s = csg_scene(name, &body, 17.0);
        let features = liar_gpu::gpu::compose::Features::of_scene(&s).0;
        assert!(features.contains("BVH_CWBVH"));
        small[features.contains("CSG_SMALL") as usize] += 1;
        let (hits, differ) = gpu_surfaces_against_cpu(ctx, &s, name);
        assert!(hits > 200, "{name}: {hits} hits");
        // A pixel centre on a rim may round to the other side on one backend.
        assert!(differ <= 1, "{name}: {differ} of {hits} pixels differ");
    }
    // Both sizes of the crossing loop's arrays were compared.
    assert!(small[0] >= 1 && small[1] >= 1, "{small:?}");
}

/// The surface test kernel's point and normal at every pixel centre
/// against the CPU's: (pixels with a hit, pixels that differ).
fn gpu_surfaces_against_cpu(ctx: &liar_gpu::gpu::GpuContext, s: &SceneData, name: &str) -> (u32, u32) {
    let f = s.frame;
    let (w, h) = (f.width, f.height);
    let out = crate::gpu::run(ctx, s, liar_gpu::gpu::kernels::SURFACE_TEST, f, (w * h) as u64 * 48, (w.div_ceil(8), h.div_ceil(8)));
    let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
    let (mut hits, mut differ) = (0, 0);
    for y in 0..h {
        for x in 0..w {
            let i = 3 * (y * w + x) as usize;
            let ray = camera_ray(&f, x as f32 + 0.5, y as f32 + 0.5);
            let hit = intersect_scene(s, &ray, f32::MAX);
            let (gp, gn) = (Vec3::new(g[i][0], g[i][1], g[i][2]), Vec3::new(g[i + 1][0], g[i + 1][1], g[i + 1][2]));
            if hit.prim == tags::NONE {
                differ += (gn != Vec3::ZERO) as u32;
                continue;
            }
            hits += 1;
            let c = surface_hit(s, &hit, ray.origin, ray.dir);
            if (gp - c.p).length() > 1e-4 || (gn - c.n).length() > 1e-4 {
                eprintln!("{name}: pixel ({x}, {y}): GPU p {gp} n {gn}, CPU p {} n {}", c.p, c.n);
                differ += 1;
            }
        }
    }
    (hits, differ)
}

/// Eight small CSG solids in a row along x, and a camera looking down the
/// row: a ray along it enters all eight boxes, more than the traversal's
/// list of CSG references met (`cwbvh::CSG_PENDING`) holds, so the walk
/// stops, intersects them, and resumes.
fn csg_row() -> SceneData {
    let mut toml = HEAD.replace("position = [0.6, 1.4, 4.2]", "position = [-5, 0.3, 0.2]").replace("fov = 40", "fov = 12");
    for i in 0..8 {
        let x = -1.75 + 0.5 * i as f32;
        toml += &format!("[[shapes]]\ntype = \"csg\"\nop = \"difference\"\nmaterial = \"red\"\ntransform = {{ rotate = {{ axis = [1, 2, 3], angle = {} }}, scale = 0.22, translate = [{x}, 0, 0] }}\n[shapes.a]\ntype = \"sphere\"\n[shapes.b]\ntype = \"cube\"\nmaterial = \"blue\"\ntransform = {{ translate = [1, 1, 1] }}\n", 20 * i);
    }
    let scene = build_scene(&scene_from_str("row.toml", &toml));
    assert!(scene.csgs.len() as u32 > liar_gpu::bvh::cwbvh::CSG_PENDING);
    scene
}

/// Along the row (rays down it and across it), the CWBVH walk that
/// gathers CSG references and resumes after intersecting them finds brute
/// force's hits, bit for bit, and so do the BVH8 and the BVH2.
#[test]
fn rows_of_csg_solids_hit_as_brute_force() {
    let scene = csg_row();
    let cw = scene.clone().with_cwbvh();
    let mut hits = [0u32; 8];
    for i in 0..4000u32 {
        let k = rng_key(5, i, 0);
        let origin = Vec3::new(-3.0 + 6.0 * (i % 2) as f32, (rng_f32(k, 0) - 0.5) * 0.5, (rng_f32(k, 1) - 0.5) * 0.5);
        let to = Vec3::new(3.0 - 6.0 * (i % 2) as f32, (rng_f32(k, 2) - 0.5) * 0.5, (rng_f32(k, 3) - 0.5) * 0.5);
        let ray = Ray { origin, dir: (to - origin).normalize() };
        let b = intersect_brute_force(&scene, &ray, f32::MAX);
        assert_eq!(intersect_scene(&cw, &ray, f32::MAX), b, "ray {ray:?} (CWBVH)");
        assert_eq!(intersect_scene(&scene, &ray, f32::MAX), b, "ray {ray:?}");
        assert_eq!(liar_gpu::bvh::intersect_bvh2(&scene, &ray, f32::MAX), b, "ray {ray:?} (BVH2)");
        for tmax in [0.5, 2.5, 4.5] {
            assert_eq!(occluded(&cw, &ray, tmax), b.prim != tags::NONE && b.t < tmax, "ray {ray:?}, {tmax} (CWBVH)");
        }
        if b.prim != tags::NONE {
            let x = ray.origin.x + b.t * ray.dir.x;
            hits[((x + 2.0) / 0.5).clamp(0.0, 7.0) as usize] += 1;
        }
    }
    // Rays from both ends: the end solids take most hits, and some rays
    // pass between them to inner ones.
    assert!(hits[0] > 500 && hits[7] > 500 && hits[1..7].iter().sum::<u32>() > 100, "hits per solid {hits:?}");
}

/// The GPU finds the CPU's surfaces looking down the row.
#[test]
fn gpu_csg_rows_equal_the_cpus() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let (hits, differ) = gpu_surfaces_against_cpu(ctx, &csg_row(), "row");
    assert!(hits > 300, "{hits} hits");
    assert!(differ <= 1, "{differ} of {hits} pixels differ");
}

/// Rendered (the nested solid on a floor), the GPU agrees with the CPU
/// statistically (independent seeds), and photon mapping on the CPU with
/// path tracing (the 2 % bound of photon.rs).
#[test]
fn csg_renders_agree_across_backends_and_integrators() {
    let mut scene = showcase();
    let a = render_cpu(&scene, 64, 2);
    assert!(a.all_finite_non_negative());
    if let Some(ctx) = crate::gpu::gpu() {
        scene.frame.seed = 29;
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &scene, 0, 64, &|_| {}).unwrap();
        let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "CSG, CPU vs GPU: {c}");
    }
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    let settings = PhotonSettings { count: 50_000, gather_rays: 16, ..Default::default() };
    let pm = render_photon_cpu(&scene, &settings, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 128);
    let (x, y) = (mean_luminance(&pm), mean_luminance(&pt));
    assert!(((x - y) / y).abs() < 0.02, "photon {x} vs path {y}");
}

#[test]
fn csg_errors_are_located() {
    let csg = |body: &str| format!("{HEAD}[[shapes]]\ntype = \"csg\"\nop = \"union\"\nmaterial = \"red\"\n{body}");
    let sphere = "[shapes.a]\ntype = \"sphere\"\n";
    let eight: String = (0..8).fold("type = \"sphere\"".to_string(), |inner, _| format!("type = \"csg\", op = \"union\", a = {{ {inner} }}, b = {{ type = \"sphere\" }}"));
    let nine = format!("type = \"csg\"\nop = \"union\"\na = {{ {eight} }}\nb = {{ type = \"sphere\" }}");
    let cases = [
        ("open mesh", csg(&format!("{sphere}[shapes.b]\ntype = \"mesh\"\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0]]\nindices = [[0, 1, 2]]\n")), "borders only one face"),
        ("a quad", csg(&format!("{sphere}[shapes.b]\ntype = \"quad\"\nvertices = [[0, 0, 0], [1, 0, 0], [1, 1, 0], [0, 1, 0]]\n")), "not a closed solid"),
        ("a disk", csg(&format!("{sphere}[shapes.b]\ntype = \"disk\"\n")), "not a closed solid"),
        ("no operand b", csg(sphere), "no operand `b`"),
        ("unknown op", format!("{HEAD}[[shapes]]\ntype = \"csg\"\nop = \"xor\"\nmaterial = \"red\"\n{sphere}[shapes.b]\ntype = \"sphere\"\n"), "xor"),
        ("emitting operand", csg(&format!("{sphere}[shapes.b]\ntype = \"sphere\"\nemission = [1, 1, 1]\n")), "does not apply to a CSG operand"),
        ("emitting node", csg(&format!("emission = [1, 1, 1]\n{sphere}[shapes.b]\ntype = \"sphere\"\n")), "does not apply to a CSG solid"),
        ("no material", format!("{HEAD}[[shapes]]\ntype = \"csg\"\nop = \"union\"\n{sphere}[shapes.b]\ntype = \"sphere\"\n"), "has no material"),
        ("ten solids", format!("{HEAD}[[shapes]]\nmaterial = \"red\"\n{nine}\n"), "at most 8"),
        ("sheared sphere", csg(&format!("{sphere}[shapes.b]\ntype = \"sphere\"\n")).replace("material = \"red\"\n[shapes.a]", "material = \"red\"\ntransform = { scale = [1, 2, 1] }\n[shapes.a]"), "keep it a sphere"),
    ];
    for (name, toml, want) in cases {
        let e = liar_gpu::scene::parse_scene(std::path::Path::new("s.toml"), &toml).expect_err(name).to_string();
        assert!(e.contains(want) && e.contains("s.toml:"), "{name}: {e}");
    }
}
