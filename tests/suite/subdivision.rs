//! Loop subdivision against OpenSubdiv's reference implementation (Hbr):
//! the regression shapes of ../shared/assets/subdiv/opensubdiv after 1–4
//! steps (`levelN` is after N + 1 steps), compared as point sets, for the
//! smooth, boundary (edge-only, edge-and-corner), integer and fractional
//! (semi-sharp) crease shapes.

use glam::Vec3;
use liar_gpu::geometry::subdivision::{loop_beta, read_obj_with_tags, subdivide, subdivide_once};

use crate::common::*;

fn read_points(text: &str) -> Vec<Vec3> {
    text.lines()
        .filter(|l| l.starts_with("v "))
        .map(|l| {
            let c: Vec<f32> = l.split_whitespace().skip(1).take(3).map(|x| x.parse().unwrap()).collect();
            Vec3::new(c[0], c[1], c[2])
        })
        .collect()
}

/// Largest distance from a point of `a` to its nearest point of `b` (and back).
fn point_set_distance(a: &[Vec3], b: &[Vec3]) -> f32 {
    let one = |x: &[Vec3], y: &[Vec3]| x.iter().map(|p| y.iter().map(|q| (*p - *q).length()).fold(f32::MAX, f32::min)).fold(0.0f32, f32::max);
    one(a, b).max(one(b, a))
}

#[test]
fn loop_matches_hbr_on_the_regression_shapes() {
    let Some(assets) = shared_assets() else {
        eprintln!("skipped: ../shared/assets not found");
        return;
    };
    let dir = assets.join("subdiv/opensubdiv");
    let shapes = [
        ("loop_cube", 3),
        ("loop_icosahedron", 3),
        ("loop_triangle_edgeonly", 3),
        ("loop_triangle_edgecorner", 3),
        ("loop_saddle_edgeonly", 3),
        ("loop_saddle_edgecorner", 3),
        ("loop_cube_creases0", 4), // sharpness 2.8: semi-sharp
        ("loop_cube_creases1", 4), // sharpness 5
    ];
    for (name, max_level) in shapes {
        let base = read_obj_with_tags(&std::fs::read_to_string(dir.join(format!("obj/{name}.obj"))).unwrap()).unwrap();
        let scale = base.positions.iter().map(|p| p.abs().max_element()).fold(0.0f32, f32::max);
        let mut cur = base.clone();
        for level in 0..=max_level {
            cur = subdivide_once(&cur).unwrap();
            let want = read_points(&std::fs::read_to_string(dir.join(format!("hbr_baseline/{name}_level{level}.obj"))).unwrap());
            assert_eq!(cur.positions.len(), want.len(), "{name} level {level}: vertex count");
            let d = point_set_distance(&cur.positions, &want);
            eprintln!("{name} level {level}: {} vertices, max distance {d:.2e}", want.len());
            assert!(d <= 2e-6 * scale.max(1.0), "{name} level {level}: {d} from Hbr");
        }
        assert_eq!(cur.triangles.len(), base.triangles.len() * 4usize.pow(max_level + 1));
    }
}

#[test]
fn loop_rules_and_limits() {
    // Loop's original β: 3/16 at valence 3, 1/16 at the regular valence 6.
    assert!((loop_beta(3) - 3.0 / 16.0).abs() < 1e-7);
    assert!((loop_beta(6) - 1.0 / 16.0).abs() < 1e-7);
    // A flat grid stays flat, and its interior vertices stay put (affine
    // invariance of the masks).
    let text = "v 0 0 0\nv 1 0 0\nv 2 0 0\nv 0 1 0\nv 1 1 0\nv 2 1 0\nf 1 2 5\nf 1 5 4\nf 2 3 6\nf 2 6 5\n";
    let m = read_obj_with_tags(text).unwrap();
    let s = subdivide(&m, 3).unwrap();
    assert!(s.positions.iter().all(|p| p.z == 0.0));
    // On a sharp edge the new point is the midpoint; on a smooth one it is
    // ⅜(a + b) + ⅛(c + d). (Tetrahedron, edge 0–1 sharp.)
    let tet = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 1 4 3\nt crease 2/1/0 0 1 10\n";
    let s = subdivide_once(&read_obj_with_tags(tet).unwrap()).unwrap();
    assert!(s.positions.iter().any(|p| (*p - Vec3::new(0.5, 0.0, 0.0)).length() < 1e-6), "the sharp edge's midpoint");
    let smooth = Vec3::new(0.0, 0.0, 0.0) * 0.375 + Vec3::new(0.0, 1.0, 0.0) * 0.375 + (Vec3::new(1.0, 0.0, 0.0) + Vec3::new(0.0, 0.0, 1.0)) * 0.125;
    assert!(s.positions.iter().any(|p| (*p - smooth).length() < 1e-6), "a smooth edge's point");
    // And the sharp edge's children stay sharp for the next 9 steps.
    assert_eq!(s.creases.len(), 2);
    assert!(s.creases.values().all(|&c| c == 9.0));
    // Errors: non-triangles, Chaikin.
    assert!(read_obj_with_tags("v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nf 1 2 3 4\n").unwrap_err().contains("triangles"));
    assert!(read_obj_with_tags("t creasemethod 0/0/1 chaikin\n").unwrap_err().contains("Chaikin"));
}

#[test]
fn the_subdivide_command_writes_what_hbr_makes() {
    let Some(assets) = shared_assets() else { return };
    let dir = assets.join("subdiv/opensubdiv");
    let out = output_dir().join("creases1_l2.obj");
    let (code, err) = cli(&["subdivide", &dir.join("obj/loop_cube_creases1.obj").to_string_lossy(), "--levels", "2", "-o", &out.to_string_lossy()], &[]);
    assert_eq!(code, Some(0), "{err}");
    let got = read_points(&std::fs::read_to_string(&out).unwrap());
    let want = read_points(&std::fs::read_to_string(dir.join("hbr_baseline/loop_cube_creases1_level1.obj")).unwrap());
    assert!(point_set_distance(&got, &want) < 1e-5, "the written mesh is not Hbr's");
    let (code, err) = cli(&["subdivide", "no_such.obj", "--levels", "1"], &[]);
    assert_eq!(code, Some(2), "{err}");
    // The command takes the levels a scene takes (12), and refuses before
    // subdividing what a scene would refuse (12 levels of a cube's 12
    // triangles are 201 M), with the numbers.
    let cube = dir.join("obj/loop_cube_creases1.obj");
    let (code, err) = cli(&["subdivide", &cube.to_string_lossy(), "--levels", "12"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("12 levels make 201326592 triangles of 12") && err.contains("at most 33554432 triangles"), "{err}");
    let (code, err) = cli(&["subdivide", &cube.to_string_lossy(), "--levels", "13"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("0..=12"), "{err}");
}

#[test]
fn scenes_subdivide_meshes_with_crease_levels() {
    let cube = "vertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]\nindices = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [3, 7, 6], [3, 6, 2], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5]]\n";
    let scene = |sub: &str| format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\n{cube}subdivision = {sub}\n");
    let d = liar_gpu::scene_data::build_scene(&scene_from_str("s.toml", &scene("{ levels = 2 }")));
    assert_eq!(d.triangles.len(), 12 * 16);
    // Creases keep the cube's corners out further than the smooth surface.
    let extent = |d: &liar_gpu::scene_data::SceneData| d.triangles.iter().flat_map(|t| [t.p0, t.p1, t.p2]).map(|p| Vec3::from(p).length()).fold(0.0f32, f32::max);
    let smooth = extent(&d);
    let creased = extent(&liar_gpu::scene_data::build_scene(&scene_from_str("s.toml", &scene("{ levels = 2, auto_crease = { level = 10, max_angle = 60 } }"))));
    assert!(creased > smooth + 0.2, "auto_crease keeps the cube's edges: {creased} vs {smooth}");
    // A crease between vertices that share no edge is a located error.
    let e = liar_gpu::scene::parse_scene(std::path::Path::new("s.toml"), &scene("{ levels = 1, creases = [[0, 6, 2]] }")).unwrap_err().to_string();
    assert!(e.contains("share no edge") && e.contains("s.toml:"), "{e}");
}

/// A PLY's vertex normals go through the subdivision with the positions'
/// own masks: on a sphere-like mesh (an octahedron with normals pointing
/// out of its centre) they stay close to the subdivided surface's
/// computed normals.
#[test]
fn file_normals_are_carried_through_subdivision() {
    let dir = output_dir().join("subdiv");
    std::fs::create_dir_all(&dir).unwrap();
    let ply = dir.join("octa.ply");
    let v = [[1.0f32, 0.0, 0.0], [-1.0, 0.0, 0.0], [0.0, 1.0, 0.0], [0.0, -1.0, 0.0], [0.0, 0.0, 1.0], [0.0, 0.0, -1.0]];
    let f = [[0, 2, 4], [4, 2, 1], [1, 2, 5], [5, 2, 0], [4, 3, 0], [1, 3, 4], [5, 3, 1], [0, 3, 5]];
    let mut text = format!("ply\nformat ascii 1.0\nelement vertex 6\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 8\nproperty list uchar int vertex_indices\nend_header\n");
    for p in v {
        text += &format!("{} {} {} {} {} {}\n", p[0], p[1], p[2], p[0], p[1], p[2]);
    }
    for t in f {
        text += &format!("3 {} {} {}\n", t[0], t[1], t[2]);
    }
    std::fs::write(&ply, text).unwrap();
    let toml = format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nfile = \"{}\"\nsubdivision = {{ levels = 3 }}\n", ply.display());
    let d = liar_gpu::scene_data::build_scene(&scene_from_str("o.toml", &toml));
    assert_eq!(d.triangles.len(), 8 * 64);
    assert!(d.triangles.iter().all(|t| t.flags & liar_gpu::layout::tags::FLAG_SHADING_NORMALS != 0));
    // Radial normals stay radial (within a few degrees) on the subdivided mesh.
    for t in &d.triangles {
        let p = Vec3::from(t.p0).normalize();
        assert!(liar_gpu::sampling::oct_decode(t.n0).dot(p) > 0.98, "a carried normal strays from radial");
    }
}

/// `smooth = true` splits computed normals along edges that are still
/// creases after subdivision: a cube whose twelve edges stay sharp (crease
/// level 10 > 2 steps) remains a cube, and every corner normal is its face's
/// normal; with crease level 1 (smooth after the first step) the normals
/// are averaged across the rounded edges instead.
#[test]
fn smooth_normals_split_along_remaining_creases() {
    let cube = "vertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]\nindices = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [3, 7, 6], [3, 6, 2], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5]]\n";
    let scene = |level: u32| {
        let toml = format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nsmooth = true\n{cube}subdivision = {{ levels = 2, auto_crease = {{ level = {level}, max_angle = 60 }} }}\n");
        liar_gpu::scene_data::build_scene(&scene_from_str("s.toml", &toml))
    };
    // Largest angle between a corner's shading normal and its face's normal.
    let worst = |d: &liar_gpu::scene_data::SceneData| {
        d.triangles
            .iter()
            .flat_map(|t| {
                let n = liar_gpu::geometry::triangle::triangle_normal(t);
                [t.n0, t.n1, t.n2].map(move |e| liar_gpu::sampling::oct_decode(e).dot(n).clamp(-1.0, 1.0).acos())
            })
            .fold(0.0f32, f32::max)
    };
    let sharp = scene(10);
    assert!(sharp.triangles.iter().all(|t| t.flags & liar_gpu::layout::tags::FLAG_SHADING_NORMALS != 0));
    assert!(worst(&sharp) < 1e-3, "sharp creases: a corner normal is {} rad off its face", worst(&sharp));
    let rounded = worst(&scene(1));
    assert!(rounded > 0.1, "creases smooth after one step: normals should bend across the edges ({rounded} rad)");
}
