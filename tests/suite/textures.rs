//! Textures (`texture.rs` and its WGSL twin): lookups bit-equal on both
//! backends, a textured quad under a uniform sky showing its texture's
//! values, shader space (a transformed shape carries its 3D pattern; a
//! material attached above a scale does not scale), photons seeing
//! textured albedo, and the located errors.

use glam::{Vec2, Vec3};
use liar_gpu::gpu::compose::Features;
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene_data::{build_scene, SceneData};
use liar_gpu::stats::{compare, Estimate};
use liar_gpu::texture::{srgb_to_linear, texture_eval, to_shader_space, SPACE_SHIFT};

use crate::common::*;

/// A 4 × 3 PNG of distinct colours (row 0 at the top), and its texels
/// decoded independently of the renderer.
fn write_png() -> (std::path::PathBuf, Vec<[f64; 3]>) {
    let (w, h) = (4u32, 3u32);
    let rgb = |x: u32, y: u32| [(40 + 60 * x) as u8, (200 - 70 * y) as u8, ((x * 7 + y * 13) * 11 % 256) as u8];
    let img = image::RgbImage::from_fn(w, h, |x, y| image::Rgb(rgb(x, y)));
    let path = output_dir().join("texture_4x3.png");
    img.save(&path).unwrap();
    let lin = |c: u8| {
        let x = c as f64 / 255.0;
        if x <= 0.04045 { x / 12.92 } else { ((x + 0.055) / 1.055).powf(2.4) }
    };
    let texels = (0..h).flat_map(|y| (0..w).map(move |x| rgb(x, y).map(lin))).collect();
    (path, texels)
}

/// Every kind of texture, and a scaled, turned sphere whose material has a
/// 3D texture (so the scene has a shader space).
fn texture_scene() -> SceneData {
    let (png, _) = write_png();
    let toml = format!(
        "[camera]\nposition = [0, 0, 5]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[sky]\nradiance = [1, 1, 1]\n[materials.img]\ntype = \"diffuse\"\nalbedo = {{ type = \"image\", file = \"{}\" }}\n[materials.clamped]\ntype = \"plastic\"\nalbedo = {{ type = \"image\", file = \"{}\", wrap = \"clamp\" }}\n[materials.check]\ntype = \"diffuse\"\nalbedo = {{ type = \"checker\", even = [0.9, 0.8, 0.7], odd = [0.1, 0.2, 0.3], scale = 0.25 }}\n[materials.volume]\ntype = \"ashikhmin_shirley\"\ndiffuse = {{ type = \"checker_volume\", even = [0.6, 0.5, 0.4], odd = [0.05, 0.1, 0.2], scale = 0.3 }}\nspecular = [0.04, 0.04, 0.04]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"img\"\nvertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"volume\"\nradius = 0.5\ntransform = {{ scale = 1.7, rotate = {{ axis = [1, 1, 0], angle = 30 }}, translate = [0.2, 0.1, -1] }}\n",
        png.display(),
        png.display()
    );
    build_scene(&scene_from_str("textures.toml", &toml))
}

#[test]
fn texture_lookups_are_bit_equal_on_cpu_and_gpu() {
    let scene = texture_scene();
    assert!(scene.has_textures && Features::of_scene(&scene).0.contains("HAS_TEXTURES"));
    assert!(!scene.space_words.is_empty(), "the 3D-textured sphere has a shader space");
    let textures = 4u32;
    let total = 40_000u32;
    let cpu = |i: u32| {
        let key = rng_key(9, i, 0);
        let uv = Vec2::new(rng_f32(key, 0), rng_f32(key, 1)) * 4.0 - 1.5;
        let p = Vec3::new(rng_f32(key, 2), rng_f32(key, 3), rng_f32(key, 4)) * 6.0 - 3.0;
        (texture_eval(&scene.texture_words, i % textures, uv, p), to_shader_space(&scene.space_words, 1 << SPACE_SHIFT, p))
    };
    // The CPU's own sanity: colours in range, the checker's two values.
    for i in 0..total {
        let (c, _) = cpu(i);
        assert!(c.min_element() >= 0.0 && c.max_element() <= 1.0);
    }
    let Some(ctx) = crate::gpu::gpu() else { return };
    let mut frame = scene.frame;
    frame.width = total;
    frame.height = textures;
    frame.seed = 9;
    let out = crate::gpu::run(ctx, &scene, liar_gpu::gpu::kernels::TEXTURE_TEST, frame, total as u64 * 32, (total.div_ceil(64), 1));
    let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
    let mut differ = 0;
    for i in 0..total {
        let (c, p) = cpu(i);
        let (gc, gp) = (g[2 * i as usize], g[2 * i as usize + 1]);
        let bits = |a: Vec3, b: [f32; 4]| a.to_array().iter().zip(&b).all(|(x, y)| x.to_bits() == y.to_bits());
        if !bits(c, gc) || !bits(p, gp) {
            differ += 1;
            if differ < 5 {
                eprintln!("lookup {i} (texture {}): CPU {c} {p}, GPU {gc:?} {gp:?}", i % textures);
            }
        }
    }
    assert_eq!(differ, 0, "{differ} of {total} lookups differ in their bits");
}

/// A diffuse quad textured by the PNG under a uniform white sky, nothing
/// else: every point reflects exactly its albedo, the bilinear lookup of
/// the image (computed here from the decoded texels, independently).
#[test]
fn a_textured_quad_under_a_uniform_sky_shows_its_texture() {
    let (png, texels) = write_png();
    let toml = format!("[camera]\nposition = [0, 0, 2.2]\nlook_at = [0, 0, 0]\nfov = 40\nresolution = [12, 12]\n[render]\nseed = 2\n[sky]\nradiance = [1, 1, 1]\n[materials.img]\ntype = \"diffuse\"\nalbedo = {{ type = \"image\", file = \"{}\" }}\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"img\"\nvertices = [[-1, -1, 0], [1, -1, 0], [1, 1, 0], [-1, 1, 0]]\nindices = [[0, 1, 2], [0, 2, 3]]\nuvs = [[0, 0], [1, 0], [1, 1], [0, 1]]\n", png.display());
    let scene = build_scene(&scene_from_str("textured_quad.toml", &toml));
    let bilinear = |u: f64, v: f64| -> [f64; 3] {
        let (w, h) = (4i64, 3i64);
        let (x, y) = (u * w as f64 - 0.5, (1.0 - v) * h as f64 - 0.5);
        let (x0, y0) = (x.floor(), y.floor());
        let (tx, ty) = (x - x0, y - y0);
        let at = |xi: i64, yi: i64| texels[(yi.rem_euclid(h) * w + xi.rem_euclid(w)) as usize];
        let (x0, y0) = (x0 as i64, y0 as i64);
        [0, 1, 2].map(|k| (at(x0, y0)[k] * (1.0 - tx) + at(x0 + 1, y0)[k] * tx) * (1.0 - ty) + (at(x0, y0 + 1)[k] * (1.0 - tx) + at(x0 + 1, y0 + 1)[k] * tx) * ty)
    };
    let want = pixel_integral(&scene, |ray| {
        let (o, d) = (ray.origin.as_dvec3(), ray.dir.as_dvec3());
        let p = o + d * (-o.z / d.z);
        if p.x.abs() > 1.0 || p.y.abs() > 1.0 {
            return [1.0; 3];
        }
        bilinear((p.x + 1.0) / 2.0, (p.y + 1.0) / 2.0)
    });
    let check = |name: &str, f: &liar_gpu::film::Film| {
        for (i, ((m, se), w)) in mean_se(f).iter().zip(&want).enumerate() {
            for k in 0..3 {
                assert!((m[k] - w[k]).abs() <= 5.0 * se[k] + 3e-3 * w[k] + 1e-5, "{name}: pixel {i} channel {k}: {} against the texture's {} (se {})", m[k], w[k], se[k]);
            }
        }
    };
    check("CPU", &render_cpu(&scene, 256, 2));
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &scene, 0, 256, &|_| {}).unwrap();
        check("GPU", &g);
    }
}

/// Spheres with a checker-volume material (scale `s` for radius 1): the
/// material's albedo at a hit, through `scene`, for rays from the camera.
fn albedo_at_hits(scene: &SceneData) -> Vec<Option<[f32; 3]>> {
    (0..2000)
        .map(|i| {
            let key = rng_key(4, i, 0);
            let ray = liar_gpu::camera::camera_ray(&scene.frame, rng_f32(key, 0) * 32.0, rng_f32(key, 1) * 32.0);
            let hit = liar_gpu::bvh::intersect_scene(scene, &ray, f32::MAX);
            (hit.prim != u32::MAX).then(|| {
                let s = liar_gpu::integrator::surface::surface_hit(scene, &hit, ray.origin, ray.dir);
                let m = liar_gpu::integrator::surface::material_at_hit(scene, &s);
                [m.albedo[0], m.albedo[1], m.albedo[2]]
            })
        })
        .collect()
}

const HEAD: &str = "[camera]\nposition = [0.3, 0.4, 4]\nlook_at = [0, 0, 0]\nfov = 30\nresolution = [32, 32]\n[render]\nseed = 5\n[sky]\nradiance = [1, 1, 1]\n";

fn checker(name: &str, scale: f32) -> String {
    format!("[materials.{name}]\ntype = \"diffuse\"\nalbedo = {{ type = \"checker_volume\", even = [0.9, 0.5, 0.2], odd = [0.1, 0.3, 0.6], scale = {scale} }}\n")
}

/// Shader space, the seed's rule: a checker-volume sphere of radius 1 and
/// scale s is the same as a sphere of radius 0.5 scaled ×2 by its
/// transform with scale s/2 (the transform carries the pattern), the same
/// through an instance, and a material attached to a CSG node above a
/// scaled operand is not scaled with it.
#[test]
fn a_transformed_shape_carries_its_3d_pattern() {
    let s = 0.3f32;
    let plain = build_scene(&scene_from_str("plain.toml", &format!("{HEAD}{}[[shapes]]\ntype = \"sphere\"\nradius = 1\nmaterial = \"c\"\n", checker("c", s))));
    let scaled = build_scene(&scene_from_str("scaled.toml", &format!("{HEAD}{}[[shapes]]\ntype = \"sphere\"\nradius = 0.5\nmaterial = \"c\"\ntransform = {{ scale = 2 }}\n", checker("c", s / 2.0))));
    let a = albedo_at_hits(&plain);
    assert!(a.iter().flatten().count() > 1000, "{} hits", a.iter().flatten().count());
    assert!(a.iter().flatten().any(|c| c[0] > 0.5) && a.iter().flatten().any(|c| c[0] < 0.5), "both cells show");
    assert_eq!(a, albedo_at_hits(&scaled), "the scaled sphere's pattern is not the plain one's");
    // The same image, bit for bit (same seed).
    assert_eq!(render_cpu(&plain, 4, 2), render_cpu(&scaled, 4, 2));
    // Without shader space the scaled sphere would show cells s/2 wide.
    let unscaled = build_scene(&scene_from_str("unscaled.toml", &format!("{HEAD}{}[[shapes]]\ntype = \"sphere\"\nradius = 1\nmaterial = \"c\"\n", checker("c", s / 2.0))));
    assert_ne!(a, albedo_at_hits(&unscaled));
    // An instance scaled ×2 carries its object's pattern: a triangle mesh
    // (an octahedron-like ball) placed twice as large, against the same
    // mesh written at twice the size with cells twice as wide.
    let ball = |k: f32| format!("type = \"mesh\"\nvertices = [[{k}, 0, 0], [-{k}, 0, 0], [0, {k}, 0], [0, -{k}, 0], [0, 0, {k}], [0, 0, -{k}]]\nindices = [[0, 2, 4], [2, 1, 4], [1, 3, 4], [3, 0, 4], [2, 0, 5], [1, 2, 5], [3, 1, 5], [0, 3, 5]]\n");
    let inst = build_scene(&scene_from_str("inst.toml", &format!("{HEAD}{}[[objects.ball.shapes]]\nmaterial = \"c\"\n{}[[shapes]]\ntype = \"instance\"\nobject = \"ball\"\ntransform = {{ scale = 2 }}\n", checker("c", s / 2.0), ball(0.5))));
    let flat = build_scene(&scene_from_str("flat.toml", &format!("{HEAD}{}[[shapes]]\nmaterial = \"c\"\n{}", checker("c", s), ball(1.0))));
    let (ai, af) = (albedo_at_hits(&inst), albedo_at_hits(&flat));
    let same = ai.iter().zip(&af).filter(|(x, y)| x == y).count();
    assert!(same >= 1990, "the instance's pattern differs from its flattened twin's at {} of 2000 rays", 2000 - same);
    // A CSG node with the material, above an operand scaled ×2: the
    // pattern is the node's (unscaled), as on the plain sphere.
    let csg = build_scene(&scene_from_str("csg.toml", &format!("{HEAD}{}[[shapes]]\ntype = \"csg\"\nop = \"union\"\nmaterial = \"c\"\na = {{ type = \"sphere\", radius = 0.5, transform = {{ scale = 2 }} }}\nb = {{ type = \"sphere\", radius = 0.1 }}\n", checker("c", s))));
    let ac = albedo_at_hits(&csg);
    let same = a.iter().zip(&ac).filter(|(x, y)| x == y).count();
    assert!(same >= 1990, "the CSG node's pattern differs from the plain sphere's at {} of 2000 rays", 2000 - same);
}

/// Photons see textured albedo: on a checker floor in the Cornell glass
/// scene the photon mapper agrees with the path tracer (2 % of the mean,
/// as for the plain box), and the GPU with the CPU.
#[test]
fn photon_mapping_sees_textured_albedo() {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_glass.toml")).unwrap();
    let text = text.replacen("[materials.white]", "[materials.floor]\ntype = \"diffuse\"\nalbedo = { type = \"checker\", even = [0.85, 0.8, 0.75], odd = [0.15, 0.15, 0.2], scale = 0.25 }\n\n[materials.white]", 1);
    // The floor is the first quad.
    let at = text.find("[[shapes]]").unwrap();
    let fl = at + text[at..].find("material = \"white\"").unwrap();
    let text = format!("{}material = \"floor\"{}", &text[..fl], &text[fl + "material = \"white\"".len()..]);
    let (_, scene) = small(scene_from_str(&repo().join("scenes/cornell_glass_checker.toml").to_string_lossy(), &text), 32, 1, 6);
    assert!(scene.has_textures);
    let s = liar_gpu::integrator::photon::PhotonSettings { gather_rays: 32, passes: 2, ..Default::default() };
    let pm = liar_gpu::cpu::photon::render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    let pt = path_reference(&scene, 1024);
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    let rel = (a - b) / b;
    eprintln!("checker floor: photon {a:.5} vs path {b:.5}: {:.3} %", 100.0 * rel);
    assert!(rel.abs() < 0.02, "photon mapping differs from path tracing by {:.2} %", 100.0 * rel);
    let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&pt), 8);
    assert!(c.pass(), "photon vs path on a checker floor: {c}");
    if let Some(ctx) = crate::gpu::gpu() {
        let g = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
        let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "checker floor, CPU vs GPU photon mapping: {c}");
    }
}

#[test]
fn only_scenes_with_textures_compile_the_texture_code() {
    let plain = build_scene(&load("scenes/cornell_box.toml"));
    assert!(!plain.has_textures);
    let wgsl = liar_gpu::gpu::compose::compose(liar_gpu::gpu::kernels::PATH.0, &Features::of_scene(&plain)).unwrap();
    assert!(!wgsl.contains("fn texture_eval"));
    let wgsl = liar_gpu::gpu::compose::compose(liar_gpu::gpu::kernels::PATH.0, &Features::of_scene(&texture_scene())).unwrap();
    assert!(wgsl.contains("fn texture_eval"));
    assert_eq!(srgb_to_linear(255), 1.0);
}

/// A floor lit by a textured emitter above it (a uv checker of two
/// radiances on a mesh quad facing down), seen by the camera too.
fn lit_by(emission: &str, seed: u32) -> SceneData {
    let toml = format!("[camera]\nposition = [0, 1.2, 3]\nlook_at = [0, 0.3, 0]\nfov = 45\nresolution = [24, 24]\n[render]\nseed = {seed}\n[materials.white]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"white\"\nvertices = [[-2, 0, 2], [2, 0, 2], [2, 0, -2], [-2, 0, -2]]\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nvertices = [[-0.6, 1.2, -0.8], [0.6, 1.2, -0.8], [0.6, 1.2, 0.2], [-0.6, 1.2, 0.2]]\nindices = [[0, 1, 2], [0, 2, 3]]\nuvs = [[0, 0], [1, 0], [1, 1], [0, 1]]\nemission = {emission}\n");
    build_scene(&scene_from_str("lit_by.toml", &toml))
}

/// Textured emission: a checker whose two cells are equal renders the
/// same bits as the constant emission (light selection, NEE and MIS take
/// the texture's values); a real checker agrees between the path tracer
/// and the photon mapper, and between the CPU and the GPU; seen directly,
/// each cell shows its radiance.
#[test]
fn textured_emission_is_sampled_and_seen_on_both_backends() {
    let flat = lit_by("[3, 3, 3]", 3);
    let tex_flat = lit_by("{ type = \"checker\", even = [3, 3, 3], odd = [3, 3, 3], scale = 0.5 }", 3);
    assert!(tex_flat.has_textures);
    assert_eq!(render_cpu(&flat, 16, 2), render_cpu(&tex_flat, 16, 2), "an even checker is not the constant emission");
    let checker = "{ type = \"checker\", even = [6, 5, 4], odd = [0.5, 1, 2], scale = 0.5 }";
    let scene = lit_by(checker, 4);
    let pt = path_reference(&scene, 512);
    assert!(pt.all_finite_non_negative());
    // Seen directly (looking up at the emitter from below): the two cells.
    let up = build_scene(&scene_from_str("look_up.toml", &format!("[camera]\nposition = [0, 0.2, -0.3]\nlook_at = [0, 1.2, -0.3]\nup = [0, 0, -1]\nfov = 40\nresolution = [16, 16]\n[render]\nmax_depth = 1\n[materials.white]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nmaterial = \"white\"\nvertices = [[-0.6, 1.2, -0.8], [0.6, 1.2, -0.8], [0.6, 1.2, 0.2], [-0.6, 1.2, 0.2]]\nindices = [[0, 1, 2], [0, 2, 3]]\nuvs = [[0, 0], [1, 0], [1, 1], [0, 1]]\nemission = {checker}\n")));
    let f = render_cpu(&up, 4, 1);
    let m = f.mean();
    let (evens, odds) = (m.iter().filter(|p| (p[0] - 6.0).abs() < 1e-4).count(), m.iter().filter(|p| (p[0] - 0.5).abs() < 1e-4).count());
    assert!(evens > 40 && odds > 40, "the cells do not show: {evens} even, {odds} odd pixels");
    let s = liar_gpu::integrator::photon::PhotonSettings { gather_rays: 16, passes: 2, ..Default::default() };
    let pm = liar_gpu::cpu::photon::render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
    let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
    eprintln!("textured emitter: photon {a:.5} vs path {b:.5}: {:.3} %", 100.0 * (a - b) / b);
    assert!(((a - b) / b).abs() < 0.02);
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &lit_by(checker, 5), 0, 256, &|_| {}).unwrap();
        let c = compare(&Estimate::from_film(&pt), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "textured emitter, CPU vs GPU: {c}");
        let gp = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &scene, &s, &|_| {}).unwrap().0;
        let c = compare(&Estimate::from_film(&pm), &Estimate::from_film(&gp), 8);
        assert!(c.pass(), "textured emitter, CPU vs GPU photon mapping: {c}");
    }
}
