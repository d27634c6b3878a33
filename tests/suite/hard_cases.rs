//! Hard cases that must stay finite and unbiased (issue 21, item 4). So
//! far: the Cornell box at extreme scales, in the path tracer (CPU and
//! GPU) and the photon mapper (CPU), whose radius "auto" must follow the
//! scale. A scene scaled by s renders the same image as at scale 1.

use liar_gpu::cpu::photon::render_photon_cpu;
use liar_gpu::film::Film;
use liar_gpu::gpu::render_gpu;
use liar_gpu::integrator::photon::PhotonSettings;
use liar_gpu::scene::parse_scene;
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;
use crate::gpu::gpu;

/// `toml` with every length multiplied by `s`: quad vertices, the camera's
/// position and target, and every transform's scale and translation.
fn scaled_toml(toml: &str, s: f64) -> String {
    fn mul(v: &mut toml::Value, s: f64) {
        match v {
            toml::Value::Float(f) => *f *= s,
            toml::Value::Integer(i) => *v = toml::Value::Float(*i as f64 * s),
            toml::Value::Array(a) => a.iter_mut().for_each(|x| mul(x, s)),
            _ => {}
        }
    }
    fn walk(v: &mut toml::Value, s: f64) {
        match v {
            toml::Value::Table(t) => {
                for (k, x) in t.iter_mut() {
                    match k.as_str() {
                        "vertices" | "position" | "look_at" | "translate" => mul(x, s),
                        "scale" if x.is_array() => mul(x, s),
                        _ => walk(x, s),
                    }
                }
            }
            toml::Value::Array(a) => a.iter_mut().for_each(|x| walk(x, s)),
            _ => {}
        }
    }
    let mut v: toml::Value = toml::from_str(toml).unwrap();
    walk(&mut v, s);
    toml::to_string(&v).unwrap()
}

fn cornell_at(scale: f64, size: u32, spp: u32, seed: u32) -> (liar_gpu::scene::SceneDesc, liar_gpu::scene_data::SceneData) {
    let text = std::fs::read_to_string(repo().join("scenes/cornell_box.toml")).unwrap();
    let desc = parse_scene(&repo().join("scenes/cornell_box.toml"), &scaled_toml(&text, scale)).unwrap_or_else(|e| panic!("{e}"));
    small(desc, size, spp, seed)
}

fn check_same(what: &str, scaled: &Film, unit: &Film) {
    let (a, b) = (mean_luminance(scaled), mean_luminance(unit));
    let c = compare(&Estimate::from_film(scaled), &Estimate::from_film(unit), 8);
    eprintln!("{what}: mean {a:.5} vs {b:.5} at scale 1; {c}");
    assert!(scaled.all_finite_non_negative(), "{what}: non-finite or negative pixels");
    if !c.pass() {
        dump(&format!("hard_{}", what.replace([' ', '.'], "_")), scaled);
    }
    assert!(c.pass(), "{what} differs from scale 1: {c}");
}

#[test]
fn the_scaler_scales_every_length() {
    let (_, unit) = cornell_at(1.0, 8, 1, 0);
    let (_, tiny) = cornell_at(1e-2, 8, 1, 0);
    let (a, b) = (unit.bvh.bounds_radius(), tiny.bvh.bounds_radius());
    assert!((b / a - 1e-2).abs() < 1e-4, "bounds radius {a} -> {b}");
    let cam = |d: &liar_gpu::scene_data::SceneData| glam::Vec4::from(d.frame.cam_pos).truncate().length();
    assert!((cam(&tiny) / cam(&unit) - 1e-2).abs() < 1e-4);
}

/// The regression: at 1e-2 the shadow rays' fixed near-origin offset
/// outgrew their relative margin and they hit their own light (13 %
/// darker); 1e4 checks the other end.
#[test]
fn the_cornell_box_renders_the_same_at_any_scale_on_the_cpu() {
    let (_, unit) = cornell_at(1.0, 32, 256, 1);
    let unit = render_cpu(&unit, 256, 2);
    for s in [1e-4, 1e-2, 1e4] {
        let (_, scene) = cornell_at(s, 32, 256, 2);
        check_same(&format!("path tracer, cpu, scale {s:e}"), &render_cpu(&scene, 256, 2), &unit);
    }
}

#[test]
fn the_cornell_box_renders_the_same_at_any_scale_on_the_gpu() {
    let Some(ctx) = gpu() else { return };
    let (_, unit) = cornell_at(1.0, 32, 256, 1);
    let unit = render_cpu(&unit, 256, 2);
    for s in [1e-4, 1e4] {
        let (_, scene) = cornell_at(s, 32, 256, 2);
        let film = render_gpu(ctx, &scene, 0, 256, &|_| {}).unwrap().0;
        check_same(&format!("path tracer, gpu, scale {s:e}"), &film, &unit);
    }
}

/// The photon mapper's radius "auto" follows the scene's size, so the
/// image (bias included) is the same at every scale: compared with the
/// unit-scale photon render of another seed.
#[test]
fn the_photon_mapper_renders_the_same_at_any_scale() {
    let settings = PhotonSettings { count: 20_000, passes: 2, gather_rays: 16, ..Default::default() };
    let (_, unit) = cornell_at(1.0, 32, 1, 1);
    let unit = render_photon_cpu(&unit, &settings, Some(2), &|_| {}).unwrap().0;
    for s in [1e-4, 1e-2, 1e4] {
        let (_, scene) = cornell_at(s, 32, 1, 2);
        let film = render_photon_cpu(&scene, &settings, Some(2), &|_| {}).unwrap().0;
        let (a, b) = (mean_luminance(&film), mean_luminance(&unit));
        eprintln!("photon mapper, scale {s:e}: mean {a:.5} vs {b:.5}");
        assert!(film.all_finite_non_negative());
        assert!(((a - b) / b).abs() < 0.03, "photon mapper at scale {s:e}: mean {a:.5} vs {b:.5} at scale 1");
    }
}

/// A floor under a quad light, with `extra` shapes, at 16 × 16.
fn lit_floor(extra: &str, render: &str) -> String {
    format!(
        "[camera]\nposition = [0, 1, 4]\nlook_at = [0, 0, 0]\nresolution = [16, 16]\n[render]\nspp = 16\n{render}\n\
         [materials.w]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]\n\
         [materials.glass]\ntype = \"dielectric\"\nior = 1.5\n\
         [[shapes]]\ntype = \"quad\"\nmaterial = \"w\"\nvertices = [[-3, 0, 3], [3, 0, 3], [3, 0, -3], [-3, 0, -3]]\n\
         [[shapes]]\ntype = \"quad\"\nmaterial = \"w\"\nvertices = [[-0.5, 3, -0.5], [0.5, 3, -0.5], [0.5, 3, 0.5], [-0.5, 3, 0.5]]\nemission = [10, 10, 10]\n{extra}"
    )
}

/// Renders `toml` with the path tracer on the CPU and (when there is one)
/// the GPU, and with the photon mapper on the CPU; every pixel must be
/// finite and ≥ 0. Returns the CPU path-traced film.
fn all_finite(name: &str, toml: &str) -> Film {
    let desc = scene_from_str(&format!("{name}.toml"), toml);
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let spp = desc.render.spp;
    let cpu = render_cpu(&scene, spp, 2);
    assert!(cpu.all_finite_non_negative(), "{name}: the CPU path tracer made a non-finite or negative pixel");
    if let Some(ctx) = gpu() {
        let g = render_gpu(ctx, &scene, 0, spp, &|_| {}).unwrap().0;
        assert!(g.all_finite_non_negative(), "{name}: the GPU path tracer made a non-finite or negative pixel");
    }
    let settings = PhotonSettings { count: 5_000, passes: 1, gather_rays: 4, ..desc.photons.clone() };
    let pm = render_photon_cpu(&scene, &settings, Some(2), &|_| {}).unwrap().0;
    assert!(pm.all_finite_non_negative(), "{name}: the photon mapper made a non-finite or negative pixel");
    if let Some(ctx) = gpu() {
        let g = liar_gpu::gpu::photon_pass::render_photon_gpu(ctx, &scene, &settings, &|_| {}).unwrap().0;
        assert!(g.all_finite_non_negative(), "{name}: the GPU photon mapper made a non-finite or negative pixel");
    }
    cpu
}

#[test]
fn degenerate_triangles_render_finite() {
    // A zero-area triangle, one with coincident vertices, and a sliver.
    let mesh = "[[shapes]]\ntype = \"mesh\"\nmaterial = \"w\"\nvertices = [[0, 0.5, 0], [1, 0.5, 0], [2, 0.5, 0], [0, 1, 0], [0, 1, 0], [1e-7, 1, 1e-7], [0.5, 1, 0.5]]\nindices = [[0, 1, 2], [3, 4, 5], [3, 5, 6]]\n";
    all_finite("degenerate", &lit_floor(mesh, ""));
    // Computed vertex normals of degenerate triangles: zero-length sums.
    all_finite("degenerate_smooth", &lit_floor(&format!("{mesh}smooth = true\n"), ""));
}

/// A thin dielectric at grazing incidence, from both sides, for camera
/// paths and photons: finite, unit directions, positive pdfs; a smooth
/// dielectric from inside beyond the critical angle is in specular.rs.
#[test]
fn a_thin_dielectric_at_grazing_incidence_stays_finite() {
    let desc = scene_from_str("thin.toml", &lit_floor("[materials.pane]\ntype = \"thin_dielectric\"\nior = 1.5\n[[shapes]]\ntype = \"quad\"\nmaterial = \"pane\"\nvertices = [[-1, 0.5, -1], [1, 0.5, -1], [1, 0.5, 1], [-1, 0.5, 1]]\n", ""));
    let scene = liar_gpu::scene_data::build_scene(&desc);
    let m = scene.materials.iter().find(|m| m.kind == liar_gpu::layout::tags::MATERIAL_THIN_DIELECTRIC).expect("the pane's material");
    let n = glam::Vec3::Z;
    for cos_o in [0.0f32, 1e-30, 1e-12, 1e-7, 1e-3, 0.5, 1.0] {
        let wo = glam::Vec3::new((1.0 - cos_o * cos_o).max(0.0).sqrt(), 0.0, cos_o).normalize();
        for front in [true, false] {
            for u in [0.0, 0.5, 0.999_999] {
                for radiance in [true, false] {
                    let bs = liar_gpu::bsdf::bsdf_sample(m, n, glam::Vec3::X, wo, front, radiance, u, 0.5);
                    assert!(bs.wi.is_finite() && bs.weight.is_finite() && bs.pdf.is_finite() && bs.pdf > 0.0, "cos {cos_o}: {bs:?}");
                    // Up to rounding (a weight of 1 + 7e-6 was seen at cos 1e-3).
                    assert!(bs.weight.max_element() <= 1.0 + 1e-4, "a thin pane created energy: {bs:?}");
                    assert!((bs.wi.length() - 1.0).abs() < 1e-4);
                }
            }
        }
    }
    all_finite("thin_pane", &lit_floor("[materials.pane]\ntype = \"thin_dielectric\"\nior = 1.5\n[[shapes]]\ntype = \"quad\"\nmaterial = \"pane\"\nvertices = [[-1, 0.5, -1], [1, 0.5, -1], [1, 0.5, 1], [-1, 0.5, 1]]\n", ""));
}

#[test]
fn max_depth_one_shows_only_emitters_and_1024_stays_finite() {
    let one = all_finite("depth_1", &lit_floor("", "max_depth = 1"));
    // Only the light's own pixels (if any are seen) are lit: the floor is black.
    let floor_pixel = one.mean()[(15 * 16 + 8) as usize];
    assert_eq!(floor_pixel, [0.0; 3], "max_depth 1 lit the floor");
    all_finite("depth_1024", &lit_floor("", "max_depth = 1024"));
}

#[test]
fn a_camera_inside_a_closed_mesh_sees_nothing_of_a_light_outside() {
    let cube = "[[shapes]]\ntype = \"cube\"\nmaterial = \"w\"\ntransform = { scale = 0.5, translate = [0, 1, 4] }\n";
    let film = all_finite("inside", &lit_floor(cube, ""));
    assert!(film.mean().iter().all(|p| *p == [0.0; 3]), "light leaked into a closed cube");
}

#[test]
fn a_light_inside_glass_renders_finite() {
    let lamp = "[[shapes]]\ntype = \"sphere\"\nmaterial = \"w\"\ncenter = [0, 1, 0]\nradius = 0.1\nemission = [50, 50, 50]\n[[shapes]]\ntype = \"sphere\"\nmaterial = \"glass\"\ncenter = [0, 1, 0]\nradius = 0.5\n";
    all_finite("lamp_in_glass", &lit_floor(lamp, ""));
}

#[test]
fn csg_operands_that_share_a_face_render_finite() {
    let csg = "[[shapes]]\ntype = \"csg\"\nop = \"union\"\nmaterial = \"glass\"\na = { type = \"cube\", transform = { scale = 0.3, translate = [-0.3, 0.3, 0] } }\nb = { type = \"cube\", transform = { scale = 0.3, translate = [0.3, 0.3, 0] } }\n\
               [[shapes]]\ntype = \"csg\"\nop = \"difference\"\nmaterial = \"w\"\na = { type = \"cube\", transform = { scale = 0.3, translate = [0, 0.3, 1] } }\nb = { type = \"cube\", transform = { scale = [0.3, 0.3, 0.15], translate = [0, 0.3, 1.15] } }\n";
    all_finite("csg_shared_face", &lit_floor(csg, ""));
}

#[test]
fn photon_radii_from_tiny_to_huge_render_finite() {
    let (_, scene) = cornell_at(1.0, 16, 1, 4);
    for radius in [1e-6, 1e3] {
        let s = PhotonSettings { count: 5_000, passes: 2, gather_rays: 4, radius: Some(radius), ..Default::default() };
        let film = render_photon_cpu(&scene, &s, Some(2), &|_| {}).unwrap().0;
        assert!(film.all_finite_non_negative(), "radius {radius}");
    }
}

/// A sun of one texel, 1e6 times the sky, above a white floor: next-event
/// estimation finds it through the map's importance sampling, so no pixel
/// of the floor is a firefly: each stays within 4× the floor's mean.
#[test]
fn a_tiny_bright_sun_in_an_environment_map_makes_no_fireflies() {
    let (w, h) = (64u32, 32u32);
    let mut film = Film::new(w, h);
    film.spp = 1;
    for (i, p) in film.sum.iter_mut().enumerate() {
        let (x, y) = (i as u32 % w, i as u32 / w);
        let v = if (x, y) == (16, 5) { 1e6 } else { 1.0 };
        *p = [v, v, v, 0.0];
    }
    let map = output_dir().join("tiny_sun.exr");
    liar_gpu::image_io::write_exr(&map, &film).unwrap();
    let toml = format!(
        "[camera]\nposition = [0, 3, 0.01]\nlook_at = [0, 0, 0]\nfov = 30\nresolution = [16, 16]\n[render]\nspp = 64\n[sky]\nmap = \"{}\"\n\
         [materials.w]\ntype = \"diffuse\"\nalbedo = [0.8, 0.8, 0.8]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"w\"\nvertices = [[-3, 0, 3], [3, 0, 3], [3, 0, -3], [-3, 0, -3]]\n",
        map.display()
    );
    let floor = all_finite("tiny_sun", &toml);
    let lum: Vec<f64> = floor.mean().iter().map(|p| liar_gpu::scene_data::luminance(*p) as f64).collect();
    let mean = lum.iter().sum::<f64>() / lum.len() as f64;
    let max = lum.iter().cloned().fold(0.0, f64::max);
    assert!(mean > 0.0 && max <= 4.0 * mean, "firefly: max {max} against a mean of {mean}");
}

/// Traces `rays` (origin, direction, tmax) through the GPU's traversal
/// (`shaders/tests/ray_hits.wgsl`); returns each hit's primitive.
fn gpu_hits(ctx: &liar_gpu::gpu::GpuContext, scene: &liar_gpu::scene_data::SceneData, rays: &[(glam::Vec3, glam::Vec3, f32)]) -> Vec<u32> {
    use liar_gpu::gpu::compose::Features;
    use liar_gpu::gpu::path_pass::BoundKernel;
    let bytes = rays.len() as u64 * 32;
    let k = BoundKernel::new(ctx, scene, liar_gpu::gpu::kernels::RAY_HITS, &Features::of_scene(scene), bytes).unwrap();
    let words: Vec<[f32; 4]> = rays.iter().flat_map(|(o, d, t)| [[o.x, o.y, o.z, *t], [d.x, d.y, d.z, 0.0]]).collect();
    ctx.queue.write_buffer(&k.output, 0, bytemuck::cast_slice(&words));
    let mut frame = scene.frame;
    frame.width = rays.len() as u32;
    frame.height = 1;
    k.buffers.write_frame(ctx, &frame);
    k.dispatch(ctx, ((rays.len() as u32).div_ceil(64), 1), None).unwrap();
    let out = liar_gpu::gpu::readback::read_buffer(ctx, &k.output, bytes).unwrap();
    let w: &[[u32; 4]] = bytemuck::cast_slice(&out);
    (0..rays.len()).map(|i| w[2 * i][0]).collect()
}

/// A rotated box (12 triangles) at `scale`.
fn closed_box(scale: f32) -> liar_gpu::scene_data::SceneData {
    let toml = format!(
        "[camera]\nposition = [0, 0, 10]\nlook_at = [0, 0, 0]\nresolution = [4, 4]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"cube\"\nmaterial = \"m\"\n\
         transform = {{ scale = [{}, {}, {}], rotate = {{ axis = [1, 2, 3], angle = 37 }} }}\n",
        scale,
        scale * 0.7,
        scale * 1.3
    );
    liar_gpu::scene_data::build_scene(&scene_from_str("box.toml", &toml))
}

/// The GPU twin of robustness.rs: from inside a closed box at 1e-3, 1 and
/// 1e4, rays aimed exactly at its vertices and along its edges all hit it
/// (zero escapes); rays spawned (spawn_ray, the twin of the kernels') from
/// points on its faces out into the open never hit it again.
#[test]
fn on_the_gpu_no_ray_escapes_a_closed_mesh_and_none_hits_its_own_surface() {
    use liar_gpu::rng::{rng_f32, rng_key};
    let Some(ctx) = gpu() else { return };
    for scale in [1e-3f32, 1.0, 1e4] {
        let scene = closed_box(scale);
        let mut inward = Vec::new();
        let mut outward = Vec::new();
        for (ti, t) in scene.triangles.iter().enumerate() {
            let p = [glam::Vec3::from(t.p0), glam::Vec3::from(t.p1), glam::Vec3::from(t.p2)];
            let mut targets = p.to_vec();
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                for k in 1..8 {
                    targets.push(p[a].lerp(p[b], k as f32 / 8.0));
                }
            }
            for (i, target) in targets.iter().enumerate() {
                for j in 0..4u32 {
                    let key = rng_key(11, (ti * 64 + i) as u32, j);
                    let o = (glam::Vec3::new(rng_f32(key, 0), rng_f32(key, 1), rng_f32(key, 2)) - 0.5) * 0.5 * scale;
                    inward.push((o, (*target - o).normalize(), f32::MAX));
                }
            }
            let n = liar_gpu::geometry::triangle::triangle_normal(t);
            for j in 0..64u32 {
                let key = rng_key(12, ti as u32, j);
                let (b1, b2) = liar_gpu::sampling::uniform_triangle(rng_f32(key, 0), rng_f32(key, 1));
                let x = liar_gpu::geometry::triangle::triangle_point(t, b1, b2);
                let mut d = liar_gpu::sampling::uniform_sphere(rng_f32(key, 2), rng_f32(key, 3));
                if d.dot(n) < 0.0 {
                    d = -d;
                }
                let ray = liar_gpu::geometry::ray::spawn_ray(x, n, d, scene.frame.cam_pos[3]);
                outward.push((ray.origin, ray.dir, f32::MAX));
            }
        }
        let none = liar_gpu::layout::tags::NONE;
        let escapes = gpu_hits(ctx, &scene, &inward).iter().filter(|&&p| p == none).count();
        assert_eq!(escapes, 0, "scale {scale}: {escapes} of {} rays aimed at vertices and edges escaped on the GPU", inward.len());
        let self_hits = gpu_hits(ctx, &scene, &outward).iter().filter(|&&p| p != none).count();
        assert_eq!(self_hits, 0, "scale {scale}: {self_hits} of {} spawned rays hit the box again on the GPU", outward.len());
    }
}
