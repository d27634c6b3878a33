//! The rules docs/scene-format.md pins where the format could be read two
//! ways: which materials and emitters are two-sided, which side a normal is
//! on under a mirroring transform, where a disk polygon starts, in which
//! space `auto_crease` measures, how `smooth = true` shares vertices, the
//! tangents of disks and triangles, and the conductor presets' values.

use glam::{Mat4, Vec3};
use liar_gpu::scene::{Geometry, SceneDesc};
use liar_gpu::scene_data::build_scene;

use crate::common::*;

/// A quad at z = 0 facing +z (or −z with `flip`), seen by a camera at +z
/// under a sky, no other light.
fn quad_scene(material: &str, extra: &str, flip: bool) -> SceneDesc {
    let toml = format!(
        "[camera]\nposition = [0.3, 0.2, 3]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [16, 16]\n[render]\nseed = 5\n[sky]\nradiance = [0.6, 0.8, 1.0]\n[materials.m]\n{material}\n[materials.floor]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"floor\"\nvertices = [[-4, -1, 4], [4, -1, 4], [4, -1, -4], [-4, -1, -4]]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]\nflip_normals = {flip}\n{extra}"
    );
    scene_from_str("quad.toml", &toml)
}

/// The scene with a black sky and black materials: only emitters seen
/// directly light the image.
fn dark(mut d: SceneDesc) -> SceneDesc {
    d.sky = Some(liar_gpu::scene::SkyDesc::Constant([0.0; 3]));
    for (_, m) in &mut d.materials {
        *m = liar_gpu::scene::MaterialDesc::Diffuse { albedo: [0.0; 3] };
    }
    d
}

/// Every material but the dielectric is two-sided: the BSDF sees the side
/// the ray arrives from, so turning the quad's normal away from the camera
/// changes no bit of the image.
#[test]
fn materials_are_two_sided() {
    let materials = [
        "type = \"diffuse\"\nalbedo = [0.7, 0.5, 0.3]",
        "type = \"mirror\"",
        "type = \"conductor\"\npreset = \"gold\"",
        "type = \"conductor\"\npreset = \"copper\"\nroughness = [0.1, 0.4]",
        "type = \"plastic\"\nalbedo = [0.2, 0.4, 0.7]\nroughness = 0.2",
        "type = \"plastic\"\nalbedo = [0.2, 0.4, 0.7]",
        "type = \"ashikhmin_shirley\"\nnu = 10\nnv = 300",
        "type = \"thin_dielectric\"\ntransmittance = [0.8, 0.9, 0.7]",
    ];
    for m in materials {
        let front = render_cpu(&build_scene(&quad_scene(m, "", false)), 4, 1);
        let back = render_cpu(&build_scene(&quad_scene(m, "", true)), 4, 1);
        assert!(front.sum == back.sum, "`{m}` looks different from behind");
    }
}

/// Emission is one-sided (on the geometric normal's side) unless
/// `two_sided = true`.
#[test]
fn emitters_are_one_sided_unless_two_sided() {
    let lum = |flip: bool, two: bool| {
        let extra = format!("emission = [1, 1, 1]\ntwo_sided = {two}\n");
        mean_luminance(&render_cpu(&build_scene(&dark(quad_scene("type = \"diffuse\"", &extra, flip))), 1, 1))
    };
    assert!(lum(false, false) > 0.1);
    assert_eq!(lum(true, false), 0.0, "a one-sided emitter seen from behind glows");
    assert_eq!(lum(true, true), lum(false, true));
}

fn triangles(d: &SceneDesc, shape: usize) -> (&Vec<Vec3>, &Vec<[u32; 3]>) {
    match &d.shapes[shape].geometry {
        Geometry::Triangles { positions, indices, .. } => (positions, indices),
        g => panic!("not triangles: {g:?}"),
    }
}

/// A mirroring transform keeps a shape's sides: the emitting side of a
/// mirrored quad is the mirror image of its emitting side (as for an
/// instance), so a quad mirrored in x still emits towards +z.
#[test]
fn a_mirrored_shape_keeps_its_sides() {
    let emitter = |transform: &str| {
        let extra = format!("emission = [1, 1, 1]\ntransform = {transform}\n");
        dark(quad_scene("type = \"diffuse\"", &extra, false))
    };
    let plain = emitter("{ scale = [1, 1, 1] }");
    let mirrored = emitter("{ scale = [-1, 1, 1] }");
    assert!(!plain.shapes[1].flip_normals && mirrored.shapes[1].flip_normals);
    let (a, b) = (render_cpu(&build_scene(&plain), 1, 1), render_cpu(&build_scene(&mirrored), 1, 1));
    assert!(mean_luminance(&b) > 0.9 * mean_luminance(&a), "the mirrored emitter turned its back: {} vs {}", mean_luminance(&b), mean_luminance(&a));
    // Mirrored in z it faces away, as its image does.
    let away = render_cpu(&build_scene(&emitter("{ scale = [1, 1, -1] }")), 1, 1);
    assert_eq!(mean_luminance(&away), 0.0);
}

/// A disk's polygon starts at centre + r·t, t the first axis of the
/// Duff et al. (2017) frame of its normal, and goes around counter-
/// clockwise seen from the normal's side.
#[test]
fn a_disk_polygon_starts_on_the_frames_first_axis() {
    let toml = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"disk\"\nmaterial = \"m\"\nsegments = 6\ncenter = [1, 2, 3]\nradius = 2\n[[shapes]]\ntype = \"disk\"\nmaterial = \"m\"\nsegments = 4\nnormal = [0, 1, 0]\n[[shapes]]\ntype = \"disk\"\nmaterial = \"m\"\nsegments = 5\nnormal = [1, -2, 0.5]\n";
    let d = scene_from_str("disks.toml", toml);
    let (p, idx) = triangles(&d, 0);
    assert_eq!(p[0], Vec3::new(1.0, 2.0, 3.0));
    assert!((p[1] - Vec3::new(3.0, 2.0, 3.0)).length() < 1e-6, "+z disk starts at +x: {}", p[1]);
    assert!((p[2] - Vec3::new(1.0 + 2.0 * 0.5, 2.0 + 2.0 * 0.75f32.sqrt(), 3.0)).length() < 1e-5, "then turns towards +y: {}", p[2]);
    assert_eq!(idx[0], [0, 1, 2]);
    // +y: starts at +x, then towards −z.
    let (p, _) = triangles(&d, 1);
    assert!((p[1] - Vec3::X).length() < 1e-6 && (p[2] - Vec3::NEG_Z).length() < 1e-6, "{:?}", &p[1..3]);
    // Any normal: first axis of the frame, winding about the normal.
    let n = Vec3::new(1.0, -2.0, 0.5).normalize();
    let (p, idx) = triangles(&d, 2);
    let t = liar_gpu::sampling::onb(n).0;
    assert!((p[1] - t).length() < 1e-6);
    let face = (p[idx[0][1] as usize] - p[idx[0][0] as usize]).cross(p[idx[0][2] as usize] - p[idx[0][0] as usize]);
    assert!(face.normalize().dot(n) > 0.9999);
}

/// `auto_crease` measures the dihedral angle between the two faces' normals
/// of the mesh as written (object space, before `transform` and before
/// subdividing): a stretching transform does not change which edges crease.
#[test]
fn auto_crease_measures_in_object_space() {
    // Half an octahedron, closed underneath: the four edges at its apex
    // meet at 70.5° as written and at 89.7° once stretched ×10 along y, so
    // with max_angle = 80 only the object-space reading leaves them smooth
    // (the rim creases either way: 125° as written, 94° stretched).
    let mesh = |transform: &str| {
        format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nvertices = [[1, 0, 0], [0, 1, 0], [-1, 0, 0], [0, 0, 1], [0, 0, -1]]\nindices = [[0, 1, 3], [1, 2, 3], [1, 0, 4], [2, 1, 4], [0, 3, 2], [0, 2, 4]]\nsubdivision = {{ levels = 2, auto_crease = {{ level = 5, max_angle = 80 }} }}\n{transform}")
    };
    let plain = scene_from_str("tent.toml", &mesh(""));
    let stretched = scene_from_str("tent_y.toml", &mesh("transform = { scale = [1, 10, 1] }\n"));
    let xf = Mat4::from_scale(Vec3::new(1.0, 10.0, 1.0));
    let (a, _) = triangles(&plain, 0);
    let (b, _) = triangles(&stretched, 0);
    assert_eq!(a.len(), b.len());
    let worst = a.iter().zip(b).map(|(p, q)| (xf.transform_point3(*p) - *q).length()).fold(0.0f32, f32::max);
    assert!(worst < 1e-4, "the stretched mesh creased differently: {worst}");
    // And the creases did something: without them the ridge is rounder.
    let soft = scene_from_str("tent_soft.toml", &mesh("").replace(", auto_crease = { level = 5, max_angle = 80 }", ""));
    let (c, _) = triangles(&soft, 0);
    assert!(a.iter().zip(c).any(|(p, q)| (*p - *q).length() > 1e-3));
}

/// `smooth = true` averages over the faces that share a vertex index;
/// vertices at the same position with different indices are not welded.
#[test]
fn smooth_normals_share_vertices_by_index_only() {
    let toml = |indices: &str| {
        format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nsmooth = true\nvertices = [[0, 0, 0], [1, 0, 0], [0, 1, 0], [0, 0, -1], [0, 0, 0]]\nindices = {indices}\n")
    };
    let normals = |d: &SceneDesc| match &d.shapes[0].geometry {
        Geometry::Triangles { normals: Some(n), .. } => n.clone(),
        g => panic!("{g:?}"),
    };
    // Shared vertex 0: the corner normals there are averaged.
    let shared = normals(&scene_from_str("shared.toml", &toml("[[0, 1, 2], [0, 2, 3]]")));
    assert!(shared[0][0].dot(Vec3::Z) < 0.99);
    // Vertex 4 sits where vertex 0 is: not welded, both faces stay flat there.
    let split = normals(&scene_from_str("split.toml", &toml("[[0, 1, 2], [4, 2, 3]]")));
    assert!((split[0][0] - Vec3::Z).length() < 1e-6 && (split[1][0] - Vec3::NEG_X).length() < 1e-6, "{split:?}");
}

/// The shape's own tangent (anisotropic materials without `tangent`): on a
/// triangle the edge v0 → v1, on an analytic disk the first axis of its
/// normal's frame, on a sphere ∂p/∂φ about +Y.
#[test]
fn shape_tangents() {
    let toml = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[0, 0, 0], [0, 2, 0], [-2, 2, 0], [-2, 0, 0]]\n[[shapes]]\ntype = \"disk\"\nmaterial = \"m\"\ncenter = [0, 0, -3]\nnormal = [0, 0, 1]\n";
    let data = build_scene(&scene_from_str("tangents.toml", toml));
    let ray = |o: Vec3| liar_gpu::geometry::Ray { origin: o, dir: Vec3::NEG_Z };
    let at = |o: Vec3| {
        let r = ray(o);
        let h = liar_gpu::bvh::intersect_scene(&data, &r, f32::MAX);
        liar_gpu::integrator::surface::surface_hit(&data, &h, r.origin, r.dir)
    };
    let quad = at(Vec3::new(-0.5, 0.5, 1.0));
    assert!((quad.dpdu.normalize() - Vec3::Y).length() < 1e-6, "quad: {}", quad.dpdu);
    let disk = at(Vec3::new(0.5, 0.2, 1.0));
    assert!(disk.p.z < -2.9);
    assert!((disk.dpdu.normalize() - Vec3::X).length() < 1e-6, "disk: {}", disk.dpdu);
}

/// docs/scene-format.md lists every conductor preset's η and k as the code
/// holds them (every digit an f32 prints).
#[test]
fn conductor_presets_are_documented_to_full_precision() {
    let doc = std::fs::read_to_string(repo().join("docs/scene-format.md")).unwrap();
    for (name, eta, k) in liar_gpu::scene::parse::CONDUCTOR_PRESETS {
        let row = format!("| `{name}` | {:?}, {:?}, {:?} | {:?}, {:?}, {:?} |", eta[0], eta[1], eta[2], k[0], k[1], k[2]);
        assert!(doc.contains(&row), "docs/scene-format.md lacks the row\n{row}");
    }
}

/// Every mesh file an example of docs/scene-format.md names is shipped
/// under `scenes/` (relative to a scene there) and reads.
#[test]
fn the_format_examples_meshes_are_shipped() {
    let doc = std::fs::read_to_string(repo().join("docs/scene-format.md")).unwrap();
    let mut named = 0;
    for line in doc.lines().filter(|l| l.trim_start().starts_with("file = \"")) {
        let name = line.split('"').nth(1).unwrap();
        if !name.starts_with("meshes/") {
            continue;
        }
        named += 1;
        let m = liar_gpu::scene::mesh_file::load_mesh(&repo().join("scenes").join(name)).unwrap_or_else(|e| panic!("{name}: {e}"));
        assert!(!m.indices.is_empty(), "{name}");
    }
    assert!(named >= 2, "the examples name {named} meshes");
}
