//! glTF import (`scene::gltf`) of tests/assets/two_boxes.glb, written by a
//! third-party writer (pygltflib, scripts/make_gltf_test.py): the node
//! tree's transforms, a mesh shared by two nodes as one object with two
//! instances, the camera, the light and emitter, the material rule, the
//! base colour texture, the one warning; and the file renders through the
//! CLI and inside a TOML scene.

use glam::{Mat4, Vec3};
use liar_gpu::scene::gltf::{artist_conductor, import, Offsets};
use liar_gpu::scene::{Geometry, LightDesc, MaterialDesc};

use crate::common::*;

fn asset() -> std::path::PathBuf {
    repo().join("tests/assets/two_boxes.glb")
}

#[test]
fn the_node_tree_materials_camera_and_lights_come_through() {
    let g = import(&asset(), Mat4::IDENTITY, Offsets::default()).unwrap();
    // Materials by the rule, in the file's order, then the default.
    let kinds: Vec<&str> = g.materials.iter().map(|(_, m)| match m {
        MaterialDesc::Plastic { .. } => "plastic",
        MaterialDesc::Conductor { .. } => "conductor",
        MaterialDesc::Dielectric { .. } => "dielectric",
        _ => "other",
    }).collect();
    // (The lamp names no metallic factor: glTF's default is 1, a metal.)
    assert_eq!(kinds, ["plastic", "plastic", "conductor", "dielectric", "conductor", "plastic"]);
    assert!(matches!(g.materials[3].1, MaterialDesc::Dielectric { ior, .. } if (ior - 1.45).abs() < 1e-6));
    assert_eq!(g.material_textures[1][0], Some(0), "the floor's base colour texture");
    assert_eq!(g.textures.len(), 1);
    // The gold's η, k give back its base colour at normal incidence.
    let (eta, k) = artist_conductor([1.0, 0.77, 0.34], [1.0, 0.77, 0.34]);
    for c in 0..3 {
        let r = ((eta[c] - 1.0).powi(2) + k[c] * k[c]) / ((eta[c] + 1.0).powi(2) + k[c] * k[c]);
        assert!((r - [0.99, 0.77, 0.34][c]).abs() < 1e-3, "channel {c}: F0 {r}");
    }
    // The red material's normal texture: one warning naming it.
    assert_eq!(g.warnings.len(), 1, "{:?}", g.warnings);
    assert!(g.warnings[0].contains("`red`") && g.warnings[0].contains("normal texture"), "{:?}", g.warnings);
    // The shared box: one object, two instances; box_b under the rotated group.
    assert_eq!(g.objects.len(), 1);
    let inst: Vec<Mat4> = g.shapes.iter().filter_map(|s| match s.geometry { Geometry::Instance { to_world, .. } => Some(to_world), _ => None }).collect();
    assert_eq!(inst.len(), 2);
    let b = inst[1].transform_point3(Vec3::ZERO);
    let want = Mat4::from_rotation_translation(glam::Quat::from_xyzw(0.0, 0.3826834, 0.0, 0.9238795), Vec3::new(1.0, 0.0, -0.5)).transform_point3(Vec3::new(0.0, 0.5, 0.0));
    assert!((b - want).length() < 1e-5, "box_b at {b}, want {want}");
    // Floor, metal, glass, lamp: baked triangles; the lamp emits 5 × its colour.
    let emitters: Vec<[f32; 3]> = g.shapes.iter().filter_map(|s| s.emission).collect();
    assert_eq!(emitters, vec![[5.0, 4.5, 4.0]]);
    assert!(matches!(g.lights[..], [LightDesc::Point { position, intensity }] if (position - Vec3::new(0.0, 2.0, 2.0)).length() < 1e-6 && intensity == [3.0; 3]));
    let (pos, look, up, fov, aspect) = g.camera.unwrap();
    assert!((pos - Vec3::new(0.0, 1.5, 5.0)).length() < 1e-5);
    let dir = (look - pos).normalize();
    assert!((dir - Vec3::new(0.0, -(15f32.to_radians()).sin(), -(15f32.to_radians()).cos())).length() < 1e-4, "looking along {dir}");
    assert!(up.y > 0.9 && (fov - 0.8f32.to_degrees()).abs() < 1e-4 && aspect == Some(1.5));
}

#[test]
fn a_glb_renders_from_the_cli_and_inside_a_toml_scene() {
    let out = output_dir().join("two_boxes.png");
    let (code, err) = cli(&["render", asset().to_str().unwrap(), "--backend", "cpu", "--spp", "4", "-o", out.to_str().unwrap()], &[]);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("512x341"), "the camera's aspect 1.5: {err}");
    assert!(err.contains("warning: glTF material `red`"), "{err}");
    // Placed twice in a TOML scene, the second copy moved and scaled.
    let toml = format!(
        "[camera]\nposition = [0, 2, 9]\nlook_at = [0, 0.5, 0]\nresolution = [24, 16]\n[render]\nspp = 4\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"sphere\"\nradius = 0.2\nmaterial = \"white\"\n[[shapes]]\ntype = \"gltf\"\nfile = \"{0}\"\n[[shapes]]\ntype = \"gltf\"\nfile = \"{0}\"\ntransform = {{ scale = 0.5, translate = [4, 0, 0] }}\n",
        asset().display()
    );
    let desc = scene_from_str("with_gltf.toml", &toml);
    assert_eq!(desc.materials.len(), 1 + 2 * 6);
    assert_eq!(desc.objects.len(), 2);
    assert_eq!(desc.lights.len(), 2);
    assert!(desc.shapes.iter().any(|s| matches!(s.geometry, Geometry::Instance { object: 1, .. })), "the second file's object");
    let (_, scene) = small(desc, 24, 4, 1);
    let film = render_cpu(&scene, 4, 2);
    assert!(film.all_finite_non_negative() && mean_luminance(&film) > 0.0);
}

/// A file with no camera and no light: the documented default framing
/// (down −Z at the bounds' centre from 1.2 diagonals, 40°, 512 × 512) and a
/// white sky. (A one-triangle .gltf with its buffer as a data URI.)
#[test]
fn a_file_without_camera_or_lights_gets_the_default_framing_and_a_sky() {
    use base64_free::encode;
    let mut bytes = Vec::new();
    for v in [0.0f32, 0.0, 0.0, 2.0, 0.0, 0.0, 0.0, 1.0, 0.0] {
        bytes.extend_from_slice(&v.to_le_bytes());
    }
    let json = format!(
        r#"{{"asset":{{"version":"2.0"}},"scene":0,"scenes":[{{"nodes":[0]}}],"nodes":[{{"mesh":0}}],
"meshes":[{{"primitives":[{{"attributes":{{"POSITION":0}}}}]}}],
"accessors":[{{"bufferView":0,"componentType":5126,"count":3,"type":"VEC3","min":[0,0,0],"max":[2,1,0]}}],
"bufferViews":[{{"buffer":0,"byteLength":36}}],
"buffers":[{{"byteLength":36,"uri":"data:application/octet-stream;base64,{}"}}]}}"#,
        encode(&bytes)
    );
    let path = output_dir().join("one_triangle.gltf");
    std::fs::write(&path, json).unwrap();
    let desc = liar_gpu::scene::load_scene(&path).unwrap_or_else(|e| panic!("{e}"));
    assert_eq!((desc.camera.width, desc.camera.height), (512, 512));
    assert!((desc.camera.look_at - Vec3::new(1.0, 0.5, 0.0)).length() < 1e-6);
    let d = Vec3::new(2.0, 1.0, 0.0).length();
    assert!((desc.camera.position - Vec3::new(1.0, 0.5, 1.2 * d)).length() < 1e-5, "{}", desc.camera.position);
    assert_eq!(desc.camera.fov_deg, 40.0);
    assert_eq!(desc.sky, Some(liar_gpu::scene::SkyDesc::Constant([1.0; 3])));
    assert!(matches!(desc.materials.last(), Some((name, MaterialDesc::Plastic { .. })) if name == "gltf:default"));
}

/// Base64 without a crate (the test's data URI).
mod base64_free {
    pub fn encode(b: &[u8]) -> String {
        const A: &[u8; 64] = b"ABCDEFGHIJKLMNOPQRSTUVWXYZabcdefghijklmnopqrstuvwxyz0123456789+/";
        let mut s = String::new();
        for c in b.chunks(3) {
            let n = (c[0] as u32) << 16 | (*c.get(1).unwrap_or(&0) as u32) << 8 | *c.get(2).unwrap_or(&0) as u32;
            for k in 0..4 {
                if k <= c.len() {
                    s.push(A[(n >> (18 - 6 * k) & 63) as usize] as char);
                } else {
                    s.push('=');
                }
            }
        }
        s
    }
}
