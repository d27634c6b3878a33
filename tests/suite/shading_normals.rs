//! Shading normals: vertex normals read from PLY and OBJ, angle-weighted
//! smooth normals, interpolation at hits on both backends, and photon
//! mapping agreeing with path tracing on a smooth-shaded mesh (which needs
//! the adjoint correction for photons).

use glam::Vec3;
use liar_gpu::scene::mesh_file::load_mesh;
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

#[test]
fn vertex_normals_are_read_from_ply_and_obj() {
    let dir = output_dir().join("normals");
    std::fs::create_dir_all(&dir).unwrap();
    let ply = dir.join("tri.ply");
    std::fs::write(&ply, "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 0.6 0 0.8\n0 1 0 0 0.6 0.8\n3 0 1 2\n").unwrap();
    let m = load_mesh(&ply).unwrap();
    let n = m.normals.expect("the PLY has normals");
    assert_eq!(n[1], Vec3::new(0.6, 0.0, 0.8));
    let obj = dir.join("tri.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0.6 0 0.8\nvn 0 0.6 0.8\nf 1//1 2//2 3//3\n").unwrap();
    let m = load_mesh(&obj).unwrap();
    assert_eq!(m.normals.expect("the OBJ has normals")[2], Vec3::new(0.0, 0.6, 0.8));
    // A zero normal is an error naming the vertex.
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvn 0 0 1\nvn 0 0 0\nvn 0 0.6 0.8\nf 1//1 2//2 3//3\n").unwrap();
    assert!(load_mesh(&obj).unwrap_err().contains("vertex 1"));
}

#[test]
fn smooth_normals_are_angle_weighted() {
    // A vertex of a cube corner: three faces at right angles, equal weights.
    let p = vec![Vec3::ZERO, Vec3::X, Vec3::Y, Vec3::Z];
    let idx = vec![[0, 2, 1], [0, 1, 3], [0, 3, 2]];
    let n = liar_gpu::geometry::mesh::smooth_normals(&p, &idx);
    assert!((n[0] - -Vec3::ONE.normalize()).length() < 1e-5, "{}", n[0]);
}

/// The Stanford bunny, smooth-shaded, in a box lit from above.
fn bunny_scene(assets: &std::path::Path) -> String {
    format!(
        "[camera]\nposition = [-0.02, 0.11, 0.3]\nlook_at = [-0.02, 0.1, 0]\nfov = 35\nresolution = [32, 32]\n[materials.m]\ntype = \"diffuse\"\nalbedo = [0.8, 0.7, 0.6]\n[materials.floor]\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\nsmooth = true\n[[shapes]]\ntype = \"quad\"\nmaterial = \"floor\"\nvertices = [[-1, 0.033, 1], [1, 0.033, 1], [1, 0.033, -1], [-1, 0.033, -1]]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"floor\"\nvertices = [[-0.1, 0.4, -0.1], [0.1, 0.4, -0.1], [0.1, 0.4, 0.1], [-0.1, 0.4, 0.1]]\nemission = [30, 30, 30]\nflip_normals = true\n[sky]\nradiance = [0.2, 0.25, 0.3]\n",
        assets.join("meshes/stanford_bunny/bun_zipper_res2.ply").display()
    )
}

/// A coarse mesh with strongly bent shading normals: a smooth-shaded
/// octahedron (each vertex normal 55° off its faces) on a floor.
const OCTAHEDRON: &str = "[camera]\nposition = [0, 1.6, 3]\nlook_at = [0, 0.4, 0]\nfov = 40\nresolution = [32, 32]\n[materials.m]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nsmooth = true\nvertices = [[1, 0.8, 0], [-1, 0.8, 0], [0, 1.8, 0], [0, -0.2, 0], [0, 0.8, 1], [0, 0.8, -1]]\nindices = [[0, 2, 4], [4, 2, 1], [1, 2, 5], [5, 2, 0], [4, 3, 0], [1, 3, 4], [5, 3, 1], [0, 3, 5]]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-3, -0.2, 3], [3, -0.2, 3], [3, -0.2, -3], [-3, -0.2, -3]]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-0.5, 3, -0.5], [0.5, 3, -0.5], [0.5, 3, 0.5], [-0.5, 3, 0.5]]\nemission = [12, 12, 12]\n";

#[test]
fn photon_mapping_agrees_with_path_tracing_on_a_smooth_shaded_mesh() {
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    let data = liar_gpu::scene_data::build_scene(&scene_from_str("octahedron.toml", OCTAHEDRON));
    assert!(data.triangles.iter().any(|t| t.flags & liar_gpu::layout::tags::FLAG_SHADING_NORMALS != 0));
    let pm = render_photon_cpu(&data, &PhotonSettings { gather_rays: 32, ..Default::default() }, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&data, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("smooth octahedron: photon {a:.5} vs path {b:.5}: {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.02, "photon mapping differs from path tracing by {:.2} %", 100.0 * rel);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
    assert!(c.whole_pass() && c.tiles_pass(), "photon vs path: {c}");
}

#[test]
fn smooth_shading_renders_the_same_on_both_backends() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let Some(assets) = shared_assets() else { return };
    let desc = scene_from_str("bunny.toml", &bunny_scene(&assets));
    let (_, a) = small(desc.clone(), 32, 64, 41);
    let (_, b) = small(desc, 32, 64, 42);
    let fa = render_cpu(&a, 64, 2);
    let (fb, _) = liar_gpu::gpu::render_gpu(ctx, &b, 0, 64, &|_| {}).unwrap();
    let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&fb), 8);
    assert!(c.pass(), "CPU vs GPU, smooth bunny: {c}");
}

/// Where the adjoint factor shows: the floor lit only by light a smooth-
/// shaded octahedron reflects (a spot lights the octahedron alone), read
/// straight from the photon maps (`final_gather = false`, so the photons
/// that scattered off the shading normals are what the image shows).
/// Many small passes, so that the progressive radius takes the density
/// estimate's own bias out: with 4 passes of 400 k photons the maps were
/// 4–8 % below the path tracer (seeds 0–3; the −1.2 % once measured here
/// was seed 0's luck), with 64 passes of 25 k photons 0.6–1.1 % below
/// (seeds 0–2). Without the factor the maps were 16.5 % above (measured
/// with the 4 passes: so this test fails without it); the bound is 5 %.
#[test]
fn photons_scattered_by_shading_normals_carry_the_adjoint_factor() {
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    // The octahedron and floor without the ceiling light; the camera looks
    // at the floor in front.
    let body = &OCTAHEDRON[..OCTAHEDRON.rfind("[[shapes]]").unwrap()];
    let toml = body.replace("position = [0, 1.6, 3]\nlook_at = [0, 0.4, 0]", "position = [0, 2.5, 2.2]\nlook_at = [0, -0.2, 0.9]")
        + "[[lights]]\ntype = \"spot\"\nposition = [0, 4, 0]\nlook_at = [0, 0, 0]\nintensity = [40, 40, 40]\nangle = 13\nblend = 0\n";
    assert!(toml.contains("[0, 2.5, 2.2]"));
    let data = liar_gpu::scene_data::build_scene(&scene_from_str("octahedron_spot.toml", &toml));
    let s = PhotonSettings { count: 25_000, passes: 64, gather_rays: 1, final_gather: false, ..Default::default() };
    let pm = render_photon_cpu(&data, &s, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&data, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("octahedron bounce: photon maps {a:.6} vs path {b:.6}: {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.05, "the photon maps differ from path tracing by {:.2} %", 100.0 * rel);
}


/// The GPU twin with shading normals: photon maps of the smooth octahedron
/// (both estimates: through the BSDF at the gather point and at y) equal
/// the CPU's pixel for pixel.
#[test]
fn gpu_photon_mapping_with_shading_normals_matches_the_cpu() {
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::gpu::photon_pass::render_photon_gpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    let Some(ctx) = crate::gpu::gpu() else { return };
    let (_, data) = small(scene_from_str("octahedron.toml", OCTAHEDRON), 24, 1, 12);
    let s = PhotonSettings { count: 20_000, passes: 2, gather_rays: 8, ..Default::default() };
    let g = render_photon_gpu(ctx, &data, &s, &|_| {}).unwrap().0;
    let c = render_photon_cpu(&data, &s, Some(2), &|_| {}).unwrap().0;
    let (mc, mg) = (c.mean(), g.mean());
    let close = mc.iter().zip(&mg).filter(|(x, y)| (0..3).all(|k| (x[k] - y[k]).abs() <= 1e-3 * x[k].abs().max(1e-2))).count();
    assert!(close as f64 >= 0.97 * mc.len() as f64, "only {close} of {} pixels agree", mc.len());
    let cmp = compare(&Estimate::from_film(&c), &Estimate::from_film(&g), 8);
    assert!(cmp.pass(), "CPU vs GPU photon mapping with shading normals: {cmp}");
}

/// The PLY reader is fuzzed like the scene parser: every prefix and
/// thousands of byte-mangled variants of an ASCII and a binary file with
/// normals give a result or an error, never a panic; and the OBJ tag reader
/// of the subdivision code the same.
#[test]
fn mangled_mesh_files_never_panic() {
    let ascii = "ply\nformat ascii 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nproperty float nx\nproperty float ny\nproperty float nz\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0 1\n1 0 0 0.6 0 0.8\n0 1 0 0 0.6 0.8\n3 0 1 2\n".as_bytes().to_vec();
    let mut binary = b"ply\nformat binary_little_endian 1.0\nelement vertex 3\nproperty float x\nproperty float y\nproperty float z\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n".to_vec();
    for v in [[0.0f32, 0.0, 0.0], [1.0, 0.0, 0.0], [0.0, 1.0, 0.0]] {
        for c in v {
            binary.extend_from_slice(&c.to_le_bytes());
        }
    }
    binary.push(3);
    for i in [0i32, 1, 2] {
        binary.extend_from_slice(&i.to_le_bytes());
    }
    use liar_gpu::scene::mesh_file::parse_ply;
    assert!(parse_ply(&ascii).unwrap().normals.is_some());
    assert_eq!(parse_ply(&binary).unwrap().indices.len(), 1);
    let obj = "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nt crease 2/1/0 0 1 2.5\nt corner 1/1/0 3 1\n".as_bytes().to_vec();
    let mut x = 777u32;
    for (name, good) in [("ascii", &ascii), ("binary", &binary), ("obj", &obj)] {
        for end in 0..good.len() {
            let r = std::panic::catch_unwind(|| {
                if name == "obj" {
                    let _ = liar_gpu::geometry::subdivision::read_obj_with_tags(&String::from_utf8_lossy(&good[..end]));
                } else {
                    let _ = parse_ply(&good[..end]);
                }
            });
            assert!(r.is_ok(), "{name}: a prefix of {end} bytes panicked");
        }
        for i in 0..3000 {
            let mut bytes = good.clone();
            for _ in 0..1 + i % 6 {
                x = liar_gpu::rng::pcg_hash(x);
                let at = x as usize % bytes.len();
                bytes[at] = if x & 1 == 0 { (x >> 8) as u8 } else { b" \n0-9.e/tfv"[(x >> 20) as usize % 11] };
            }
            let r = std::panic::catch_unwind(|| {
                if name == "obj" {
                    if let Ok(m) = liar_gpu::geometry::subdivision::read_obj_with_tags(&String::from_utf8_lossy(&bytes)) {
                        let _ = liar_gpu::geometry::subdivision::subdivide(&m, 1);
                    }
                } else {
                    let _ = parse_ply(&bytes);
                }
            });
            assert!(r.is_ok(), "{name}: mangled variant {i} panicked");
        }
    }
}

/// `max_angle` splits smooth normals where faces meet at a sharper angle:
/// a cube with `max_angle = 45` keeps its face normals (its two triangles
/// per face are coplanar, its faces meet at 90°); without it the corners
/// average the three faces.
#[test]
fn smooth_normals_split_at_max_angle() {
    let cube = "vertices = [[-1, -1, -1], [1, -1, -1], [1, 1, -1], [-1, 1, -1], [-1, -1, 1], [1, -1, 1], [1, 1, 1], [-1, 1, 1]]\nindices = [[0, 2, 1], [0, 3, 2], [4, 5, 6], [4, 6, 7], [0, 1, 5], [0, 5, 4], [3, 7, 6], [3, 6, 2], [0, 4, 7], [0, 7, 3], [1, 2, 6], [1, 6, 5]]\n";
    let scene = |extra: &str| format!("[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\n{cube}smooth = true\n{extra}");
    let split = liar_gpu::scene_data::build_scene(&scene_from_str("c.toml", &scene("max_angle = 45\n")));
    for t in &split.triangles {
        let n = liar_gpu::geometry::triangle::triangle_normal(t);
        for e in [t.n0, t.n1, t.n2] {
            assert!((liar_gpu::sampling::oct_decode(e) - n).length() < 1e-3, "a split normal is the face's");
        }
    }
    let smooth = liar_gpu::scene_data::build_scene(&scene_from_str("c.toml", &scene("")));
    let d = liar_gpu::sampling::oct_decode(smooth.triangles[0].n0);
    assert!((d.abs() - Vec3::splat(1.0 / 3f32.sqrt())).length() < 1e-3, "a corner averages three faces: {d}");
    let e = liar_gpu::scene::parse_scene(std::path::Path::new("c.toml"), &scene("").replace("smooth = true\n", "max_angle = 30\n")).unwrap_err().to_string();
    assert!(e.contains("max_angle") && e.contains("c.toml:"), "{e}");
}
