//! Texture coordinates: read from PLY and OBJ files (and inline meshes),
//! carried through Loop subdivision, interpolated at hits on both backends
//! (with instances), and the analytic shapes' own parameterisations.

use glam::{Vec2, Vec3};
use liar_gpu::bvh::intersect_scene;
use liar_gpu::camera::camera_ray;
use liar_gpu::integrator::surface::surface_hit;
use liar_gpu::layout::tags;
use liar_gpu::scene::mesh_file::load_mesh;
use liar_gpu::scene_data::build_scene;

use crate::common::*;

#[test]
fn ply_and_obj_texture_coordinates_are_read() {
    let dir = output_dir();
    let ply = dir.join("uv_quad.ply");
    std::fs::write(&ply, "ply\nformat ascii 1.0\nelement vertex 4\nproperty float x\nproperty float y\nproperty float z\nproperty float s\nproperty float t\nelement face 1\nproperty list uchar int vertex_indices\nend_header\n0 0 0 0 0\n1 0 0 2 0\n1 1 0 2 3\n0 1 0 0 3\n4 0 1 2 3\n").unwrap();
    let m = load_mesh(&ply).unwrap();
    assert_eq!(m.uvs.as_deref(), Some(&[[0.0, 0.0], [2.0, 0.0], [2.0, 3.0], [0.0, 3.0]][..]));
    let obj = dir.join("uv_tri.obj");
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nvt 0.25 0.5\nvt 0.75 0.5\nvt 0.25 1\nf 1/1 2/2 3/3\n").unwrap();
    let m = load_mesh(&obj).unwrap();
    assert_eq!(m.uvs.as_deref(), Some(&[[0.25, 0.5], [0.75, 0.5], [0.25, 1.0]][..]));
    // A file without them has none; a bad count is an error.
    std::fs::write(&obj, "v 0 0 0\nv 1 0 0\nv 0 1 0\nf 1 2 3\n").unwrap();
    assert!(load_mesh(&obj).unwrap().uvs.is_none());
}

/// A quad whose uvs are its x and z scaled: at every primary hit the
/// interpolated uv is that map of the hit point; without uvs, a triangle
/// reports its barycentrics; spheres and disks their own coordinates.
#[test]
fn hits_interpolate_texture_coordinates() {
    let toml = "[camera]\nposition = [0, 3, 0.001]\nlook_at = [0, 0, 0]\nup = [0, 0, -1]\nfov = 60\nresolution = [24, 24]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nvertices = [[-2, 0, -2], [2, 0, -2], [2, 0, 2], [-2, 0, 2]]\nindices = [[0, 2, 1], [0, 3, 2]]\nuvs = [[0, 0], [2, 0], [2, 1], [0, 1]]\n";
    let s = build_scene(&scene_from_str("uv.toml", toml));
    let f = s.frame;
    let mut checked = 0;
    for y in 0..f.height {
        for x in 0..f.width {
            let ray = camera_ray(&f, x as f32 + 0.5, y as f32 + 0.5);
            let hit = intersect_scene(&s, &ray, f32::MAX);
            if hit.prim == tags::NONE {
                continue;
            }
            let sh = surface_hit(&s, &hit, ray.origin, ray.dir);
            let want = Vec2::new((sh.p.x + 2.0) / 2.0, (sh.p.z + 2.0) / 4.0);
            assert!((sh.uv - want).length() < 1e-5, "pixel ({x}, {y}): uv {} at {} (want {want})", sh.uv, sh.p);
            checked += 1;
        }
    }
    assert!(checked > 400, "{checked}");
    // Spheres: (φ/2π, θ/π) about +Y, φ = atan2(x, −z); disks: (r/R, φ/2π)
    // (in a scene with textures: elsewhere nothing reads them).
    let shapes = "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\nalbedo = { type = \"checker\" }\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0, 0]\nradius = 1\nmaterial = \"m\"\n[[shapes]]\ntype = \"disk\"\ncenter = [0, -3, 0]\nradius = 2\nnormal = [0, 1, 0]\nmaterial = \"m\"\n";
    let s = build_scene(&scene_from_str("uv2.toml", shapes));
    let at = |o: Vec3, d: Vec3| {
        let ray = liar_gpu::geometry::Ray { origin: o, dir: d.normalize() };
        let hit = intersect_scene(&s, &ray, f32::MAX);
        surface_hit(&s, &hit, ray.origin, ray.dir).uv
    };
    // +X is at u = 0.25, the equator at v = 0.5; the north pole at v = 0.
    assert!((at(Vec3::new(5.0, 0.0, 0.0), -Vec3::X) - Vec2::new(0.25, 0.5)).length() < 1e-5);
    assert!(at(Vec3::new(0.0, 1.9, 0.0), -Vec3::Y).y < 1e-3);
    // The disk at (1, −3, 0.5): r = √1.25 of R = 2.
    let d = at(Vec3::new(1.0, 0.0, 0.5), -Vec3::Y);
    assert!((d.x - 1.25f32.sqrt() / 2.0).abs() < 1e-5 && (0.0..1.0).contains(&d.y), "disk uv {d}");
}

/// Loop subdivision carries uvs with the positions' own masks: on a planar
/// grid whose uvs equal its (x, y), every subdivided corner keeps uv = (x, y)
/// (the masks are affine).
#[test]
fn subdivision_carries_texture_coordinates() {
    let mut v = String::new();
    let mut uv = String::new();
    for j in 0..3 {
        for i in 0..3 {
            v += &format!("[{i}, {j}, 0], ");
            uv += &format!("[{i}, {j}], ");
        }
    }
    let mut idx = String::new();
    for j in 0..2 {
        for i in 0..2 {
            let a = j * 3 + i;
            idx += &format!("[{a}, {}, {}], [{a}, {}, {}], ", a + 1, a + 4, a + 4, a + 3);
        }
    }
    let toml = format!("[camera]\nposition = [1, 1, 5]\nlook_at = [1, 1, 0]\nresolution = [8, 8]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nvertices = [{v}]\nindices = [{idx}]\nuvs = [{uv}]\nsubdivision = {{ levels = 2 }}\n");
    let s = build_scene(&scene_from_str("grid.toml", &toml));
    assert_eq!(s.triangles.len(), 8 * 16);
    for t in &s.triangles {
        let c = s.uvs[t.uv as usize];
        for (k, p) in [t.p0, t.p1, t.p2].iter().enumerate() {
            assert!((c[2 * k] - p[0]).abs() < 1e-5 && (c[2 * k + 1] - p[1]).abs() < 1e-5, "corner {p:?}: uv ({}, {})", c[2 * k], c[2 * k + 1]);
        }
    }
}

/// The GPU's surfaces at primary hits equal the CPU's: points, normals,
/// texture coordinates and the instance, on a scene with a uv-mapped mesh
/// placed as two instances (one mirrored), a sphere and a disk (textured,
/// so that the CPU gives spheres and disks their uvs).
#[test]
fn gpu_surfaces_equal_the_cpus() {
    let Some(ctx) = crate::gpu::gpu() else { return };
    let toml = "[camera]\nposition = [0, 1.5, 4]\nlook_at = [0, 0, 0]\nfov = 50\nresolution = [32, 32]\n[materials.m]\ntype = \"diffuse\"\nalbedo = { type = \"checker\" }\n[[objects.tile.shapes]]\ntype = \"mesh\"\nmaterial = \"m\"\nvertices = [[-1, 0, -1], [1, 0, -1], [1, 0.3, 1], [-1, 0, 1]]\nindices = [[0, 2, 1], [0, 3, 2]]\nuvs = [[0, 0], [1, 0], [1, 1], [0, 1]]\n[[shapes]]\ntype = \"instance\"\nobject = \"tile\"\ntransform = { translate = [-1.1, -0.5, 0] }\n[[shapes]]\ntype = \"instance\"\nobject = \"tile\"\ntransform = { scale = [-1, 1, 1.5], rotate = { axis = [0, 1, 0], angle = 30 }, translate = [1.1, -0.4, 0] }\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0.6, -0.5]\nradius = 0.5\nmaterial = \"m\"\n[[shapes]]\ntype = \"disk\"\ncenter = [0, 0.2, -2]\nradius = 1.5\nnormal = [0, 0.3, 1]\nmaterial = \"m\"\n";
    let s = build_scene(&scene_from_str("surfaces.toml", toml));
    let f = s.frame;
    let (w, h) = (f.width, f.height);
    let out = crate::gpu::run(ctx, &s, liar_gpu::gpu::kernels::SURFACE_TEST, f, (w * h) as u64 * 48, (w.div_ceil(8), h.div_ceil(8)));
    let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
    let (mut compared, mut kinds) = (0, std::collections::BTreeSet::new());
    for y in 0..h {
        for x in 0..w {
            let i = 3 * (y * w + x) as usize;
            let ray = camera_ray(&f, x as f32 + 0.5, y as f32 + 0.5);
            let hit = intersect_scene(&s, &ray, f32::MAX);
            let ginst = g[i + 2][3].to_bits();
            if hit.prim == tags::NONE {
                assert_eq!(ginst, tags::NONE, "pixel ({x}, {y}): the GPU hit something");
                continue;
            }
            let c = surface_hit(&s, &hit, ray.origin, ray.dir);
            assert_eq!(ginst, c.inst, "pixel ({x}, {y})");
            let (gp, gn, guv) = (Vec3::new(g[i][0], g[i][1], g[i][2]), Vec3::new(g[i + 1][0], g[i + 1][1], g[i + 1][2]), Vec2::new(g[i][3], g[i + 1][3]));
            assert!((gp - c.p).length() < 1e-4, "pixel ({x}, {y}): p {gp} vs {}", c.p);
            assert!((gn - c.n).length() < 1e-4, "pixel ({x}, {y}): n {gn} vs {}", c.n);
            // (u near the sphere's seam may wrap to the other end.)
            let du = (guv - c.uv).abs();
            assert!((du.x < 1e-4 || (du.x - 1.0).abs() < 1e-4) && du.y < 1e-4, "pixel ({x}, {y}): uv {guv} vs {}", c.uv);
            kinds.insert(if c.inst != tags::NONE { c.inst as i64 } else { -(hit.prim as i64) - 1 });
            compared += 1;
        }
    }
    assert!(compared > 300 && kinds.iter().filter(|&&k| k >= 0).count() == 2, "{compared} pixels, {kinds:?}");
}
