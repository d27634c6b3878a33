//! GPU vs CPU. On a machine without an adapter these print
//! "skipped: no GPU adapter" and pass, unless LIAR_REQUIRE_GPU=1 (CI sets it
//! after installing lavapipe), which makes a missing adapter a failure.

use std::sync::OnceLock;

use glam::Vec3;
use liar_gpu::bvh::intersect_scene;
use liar_gpu::camera::camera_ray;
use liar_gpu::gpu::compose::Features;
use liar_gpu::gpu::kernels;
use liar_gpu::gpu::path_pass::BoundKernel;
use liar_gpu::gpu::readback::read_buffer;
use liar_gpu::gpu::{render_gpu, GpuContext};
use liar_gpu::rng::{rng_f32, rng_key, rng_u32};
use liar_gpu::scene_data::SceneData;
use liar_gpu::stats::{compare, Estimate};

use crate::common::*;

pub fn gpu() -> Option<&'static GpuContext> {
    static CTX: OnceLock<Option<GpuContext>> = OnceLock::new();
    let ctx = CTX.get_or_init(|| match GpuContext::new(None) {
        Ok(c) => {
            eprintln!("GPU tests on {}", c.info.name);
            Some(c)
        }
        Err(e) => {
            if std::env::var("LIAR_REQUIRE_GPU").is_ok_and(|v| v == "1") {
                panic!("LIAR_REQUIRE_GPU=1 but no GPU adapter: {e}");
            }
            None
        }
    });
    if ctx.is_none() {
        eprintln!("skipped: no GPU adapter");
    }
    ctx.as_ref()
}

/// Runs a test kernel over `scene` with `frame` and returns its output.
pub fn run(ctx: &GpuContext, scene: &SceneData, kernel: (&str, &str), frame: liar_gpu::layout::Frame, bytes: u64, groups: (u32, u32)) -> Vec<u8> {
    run_with(ctx, scene, &Features::of_scene(scene), kernel, frame, bytes, groups)
}

fn run_with(
    ctx: &GpuContext,
    scene: &SceneData,
    features: &Features,
    kernel: (&str, &str),
    frame: liar_gpu::layout::Frame,
    bytes: u64,
    groups: (u32, u32),
) -> Vec<u8> {
    let k = BoundKernel::new(ctx, scene, kernel, features, bytes).unwrap();
    k.buffers.write_frame(ctx, &frame);
    k.dispatch(ctx, groups, None).unwrap();
    read_buffer(ctx, &k.output, bytes).unwrap()
}

fn render(ctx: &GpuContext, data: &SceneData, spp: u32) -> liar_gpu::film::Film {
    let (film, _) = render_gpu(ctx, data, 0, spp, &|_| {}).unwrap();
    assert!(film.all_finite_non_negative(), "a GPU pixel is not finite or negative");
    film
}

#[test]
fn rng_gives_identical_integers_for_a_million_draws() {
    let Some(ctx) = gpu() else { return };
    let data = liar_gpu::scene_data::build_scene(&load("scenes/furnace.toml"));
    let n = 1_000_000u32;
    let mut frame = data.frame;
    frame.width = n;
    frame.seed = 0xdecafbad;
    frame.qmc_dims = liar_gpu::rng::QMC_DIMS;
    let out = run(ctx, &data, kernels::RNG_TEST, frame, n as u64 * 4, (n.div_ceil(64), 1));
    let gpu: &[u32] = bytemuck::cast_slice(&out);
    let mut mismatches = 0;
    for i in 0..n {
        let cpu = if i & 1 == 1 {
            rng_u32(rng_key(frame.seed, i / 64, i % 64), (i * 13) % 1000)
        } else {
            let k = liar_gpu::rng::path_key(frame.seed, i / 64, i % 64, frame.qmc_dims);
            let d = (i * 7) % 50;
            if i & 3 == 0 { liar_gpu::rng::path_f32(k, d) } else { liar_gpu::rng::path_uv(k, d).1 }.to_bits()
        };
        if gpu[i as usize] != cpu {
            mismatches += 1;
        }
    }
    assert_eq!(mismatches, 0, "GPU and CPU RNG differ in {mismatches} of {n} draws");
}

fn check_primary_hits(name: &str, data: &SceneData) {
    // Both GPU traversals (CWBVH, the default, and BVH2) against the CPU's BVH2.
    let cw = Features::of_scene(data);
    assert!(cw.0.contains("BVH_CWBVH"));
    check_primary_hits_with(&format!("{name} (CWBVH)"), data, &cw);
    let mut bvh2 = cw.clone();
    bvh2.0.remove("BVH_CWBVH");
    check_primary_hits_with(&format!("{name} (BVH2)"), data, &bvh2);
}

fn check_primary_hits_with(name: &str, data: &SceneData, features: &Features) {
    let Some(ctx) = gpu() else { return };
    let f = data.frame;
    let (w, h) = (f.width, f.height);
    let out = run_with(ctx, data, features, kernels::PRIMARY_HITS, f, (w * h) as u64 * 16, (w.div_ceil(8), h.div_ceil(8)));
    let gpu: &[[u32; 4]] = bytemuck::cast_slice(&out);
    let (mut prim_diff, mut ties, mut t_diff) = (0, 0, 0);
    for y in 0..h {
        for x in 0..w {
            let g = gpu[(y * w + x) as usize];
            let ray = camera_ray(&f, x as f32 + 0.5, y as f32 + 0.5);
            let c = intersect_scene(data, &ray, f32::MAX);
            if (g[0], g[3]) != (c.prim, c.inst) && g[0] == c.prim {
                // The same object triangle in another instance.
                eprintln!("{name}: pixel ({x}, {y}): GPU instance {}, CPU instance {}", g[3], c.inst);
                prim_diff += 1;
            } else if g[0] != c.prim {
                // A tie: a ray through an edge that two triangles share hits
                // both at the same distance, and either answer is right. The
                // symmetric Cornell box puts pixel centres exactly on quad
                // diagonals and wall corners.
                let gt = f32::from_bits(g[1]);
                let none = liar_gpu::layout::tags::NONE;
                let tie = g[0] != none
                    && c.prim != none
                    && (gt - c.t).abs() <= 1e-5 * c.t.abs().max(1.0)
                    && share_edge(data, g[0], c.prim);
                if tie {
                    ties += 1;
                } else {
                    eprintln!("{name}: pixel ({x}, {y}): GPU prim {} t {gt}, CPU prim {} t {}", g[0], c.prim, c.t);
                    prim_diff += 1;
                }
            } else if c.prim != liar_gpu::layout::tags::NONE {
                let gt = f32::from_bits(g[1]);
                if (gt - c.t).abs() > 1e-4 * c.t.abs().max(1.0) {
                    t_diff += 1;
                }
            }
        }
    }
    eprintln!("{name}: {prim_diff} primary hits differ, {ties} ties on shared edges, of {}", w * h);
    let allowed = ((w * h) as f64 * 1e-4).floor() as u32;
    assert!(prim_diff <= allowed, "{name}: {prim_diff} of {} primary hits differ (allowed {allowed})", w * h);
    assert_eq!(t_diff, 0, "{name}: hit distances differ beyond 1e-4");
}

/// Two triangles with two vertices in common.
fn share_edge(data: &SceneData, a: u32, b: u32) -> bool {
    let n = data.triangles.len() as u32;
    if a >= n || b >= n {
        return false;
    }
    let (ta, tb) = (&data.triangles[a as usize], &data.triangles[b as usize]);
    let common = [ta.p0, ta.p1, ta.p2].iter().filter(|p| [tb.p0, tb.p1, tb.p2].contains(p)).count();
    common >= 2
}

#[test]
fn primary_hits_agree_exactly() {
    let (_, cb) = small(load("scenes/cornell_box.toml"), 128, 1, 0);
    check_primary_hits("cornell box", &cb);
    let (_, f) = small(load("scenes/furnace.toml"), 128, 1, 0);
    check_primary_hits("furnace", &f);
}

/// Instances on the GPU's two-level CWBVH (and its two-level BVH2): the
/// same primitive of the same instance as the CPU.
#[test]
fn primary_hits_agree_on_instances() {
    let (_, data) = small(load("scenes/instances.toml"), 96, 1, 0);
    assert!(!data.instances.is_empty());
    check_primary_hits("instances", &data);
}

#[test]
fn primary_hits_agree_on_the_bunny() {
    let Some(assets) = shared_assets() else {
        eprintln!("skipped: ../shared/assets not found");
        return;
    };
    let toml = format!(
        "[camera]\nposition = [-0.02, 0.11, 0.25]\nlook_at = [-0.02, 0.1, 0]\nfov = 35\nresolution = [100, 100]\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"mesh\"\nfile = \"{}\"\nmaterial = \"m\"\n",
        assets.join("meshes/stanford_bunny/bun_zipper_res2.ply").display()
    );
    let data = liar_gpu::scene_data::build_scene(&scene_from_str("bunny.toml", &toml));
    check_primary_hits("bunny", &data);
}

#[test]
fn sampling_and_bsdf_functions_agree_on_4096_inputs() {
    use liar_gpu::bsdf::diffuse::{diffuse_eval, diffuse_pdf, diffuse_sample};
    use liar_gpu::geometry::offset_ray_origin;
    use liar_gpu::sampling::*;
    let Some(ctx) = gpu() else { return };
    let data = liar_gpu::scene_data::build_scene(&load("scenes/furnace.toml"));
    let n = 4096u32;
    let mut frame = data.frame;
    frame.width = n;
    frame.seed = 5;
    // A scaled near-origin offset rule (a scene of size 1/64).
    frame.cam_pos[3] = 1.0 / 64.0;
    let out = run(ctx, &data, kernels::FUNCTIONS, frame, n as u64 * 11 * 16, (n.div_ceil(64), 1));
    let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
    let m = liar_gpu::layout::Material { albedo: [0.3, 0.5, 0.7, 0.0], ..Default::default() };
    let mut worst: (f32, String) = (0.0, String::new());
    // Transcendental tolerance of TESTING.md: 1e-3 + 1e-4 |x|; pure arithmetic: 1e-5 max(1, |x|).
    let mut check = |what: &str, i: u32, cpu: &[f32], gpu: &[f32], pure: bool| {
        for (k, (&c, &gv)) in cpu.iter().zip(gpu).enumerate() {
            let tol = if pure { 1e-5 * c.abs().max(1.0) } else { 1e-3 + 1e-4 * c.abs() };
            let err = (c - gv).abs() / tol;
            assert!(err <= 1.0, "{what}[{k}] input {i}: cpu {c} gpu {gv}");
            if err > worst.0 {
                worst = (err, format!("{what} input {i}"));
            }
        }
    };
    for i in 0..n {
        let r = &g[(11 * i) as usize..(11 * i + 11) as usize];
        let key = rng_key(frame.seed, i, 0);
        let (u, v) = (rng_f32(key, 0), rng_f32(key, 1));
        let nn = uniform_sphere(rng_f32(key, 2), rng_f32(key, 3));
        let wi = uniform_sphere(rng_f32(key, 4), rng_f32(key, 5));
        let wo = uniform_sphere(rng_f32(key, 6), rng_f32(key, 7));
        let c = cosine_hemisphere(u, v);
        check("cosine_hemisphere", i, &[c.x, c.y, c.z, c.z * std::f32::consts::FRAC_1_PI], &r[0], false);
        let s = uniform_sphere(u, v);
        check("uniform_sphere", i, &[s.x, s.y, s.z], &r[1][..3], false);
        check("power_heuristic", i, &[power_heuristic(u, v)], &r[1][3..], true);
        let (t, b) = onb(nn);
        let (b1, b2) = uniform_triangle(u, v);
        check("onb.t", i, &t.to_array(), &r[2][..3], false);
        check("onb.b", i, &b.to_array(), &r[3][..3], false);
        check("uniform_triangle", i, &[b1, b2], &[r[2][3], r[3][3]], false);
        let e = diffuse_eval(&m, nn, wo, wi);
        check("diffuse_eval", i, &[e.x, e.y, e.z, diffuse_pdf(&m, nn, wo, wi)], &r[4], false);
        let ds = diffuse_sample(&m, nn, wo, u, v);
        check("diffuse_sample", i, &[ds.wi.x, ds.wi.y, ds.wi.z, ds.pdf], &r[5], false);
        check("diffuse_sample.weight", i, &ds.weight.to_array(), &r[7][..3], true);
        let glass = liar_gpu::layout::Material { kind: liar_gpu::layout::tags::MATERIAL_DIELECTRIC, params: [1.5, 1.0, 0.0, 0.0], ..Default::default() };
        let nw = if nn.dot(wo) >= 0.0 { nn } else { -nn };
        let gs = liar_gpu::bsdf::dielectric::dielectric_sample(&glass, nw, wo, i & 1 == 0, i & 2 == 0, u);
        // A u within rounding of F may pick the other lobe on one side.
        let (f, _) = liar_gpu::bsdf::dielectric::fresnel_dielectric(nw.dot(wo).clamp(0.0, 1.0), if i & 1 == 0 { 1.0 } else { 1.5 }, if i & 1 == 0 { 1.5 } else { 1.0 });
        if (u - f).abs() > 1e-4 {
            check("dielectric_sample", i, &[gs.wi.x, gs.wi.y, gs.wi.z, gs.pdf], &r[9], false);
            check("dielectric_sample.weight", i, &[gs.weight.x, gs.weight.y, gs.weight.z, 1.0], &r[10], false);
        }
        // The ray offset is integer arithmetic on the bits: given the GPU's
        // normal and point, it must agree to the last bit.
        let gn = Vec3::new(r[8][0], r[8][1], r[8][2]);
        let scale = r[8][3];
        let p = (Vec3::new(u, v, rng_f32(key, 9)) - 0.5) * scale;
        let o = offset_ray_origin(p, gn, frame.cam_pos[3]);
        assert_eq!(o.to_array(), [r[6][0], r[6][1], r[6][2]], "offset_ray_origin input {i} (p {p}, n {gn})");
    }
    eprintln!("worst relative error / tolerance: {:.3} ({})", worst.0, worst.1);
}

fn tier2(name: &str, cpu: &SceneData, gpu_scene: &SceneData, spp: u32, tile: u32) {
    let Some(ctx) = gpu() else { return };
    let a = render_cpu(cpu, spp, 2);
    let b = render(ctx, gpu_scene, spp);
    let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&b), tile);
    if !c.pass() {
        dump(&format!("{name}_cpu"), &a);
        dump(&format!("{name}_gpu"), &b);
    }
    assert!(c.pass(), "{name}: CPU vs GPU: {c}");
}

#[test]
fn cornell_box_cpu_and_gpu_agree_with_independent_seeds() {
    let (_, cpu) = small(load("scenes/cornell_box.toml"), 32, 64, 11);
    let (_, gpu) = small(load("scenes/cornell_box.toml"), 32, 64, 12);
    tier2("cornell_box", &cpu, &gpu, 64, 8);
}

#[test]
fn cornell_glass_cpu_and_gpu_agree_with_independent_seeds() {
    let (_, cpu) = small(load("scenes/cornell_glass.toml"), 32, 64, 13);
    let (_, gpu) = small(load("scenes/cornell_glass.toml"), 32, 64, 14);
    tier2("cornell_glass", &cpu, &gpu, 64, 8);
}

/// Every material scene of issue 7 renders the same on both backends.
#[test]
fn material_scenes_cpu_and_gpu_agree_with_independent_seeds() {
    for (k, name) in ["cornell_pane", "metal_spheres", "anisotropic_spheres", "plastic_spheres", "cornell_lights"].iter().enumerate() {
        let (_, cpu) = small(load(&format!("scenes/{name}.toml")), 32, 64, 60 + 2 * k as u32);
        let (_, gpu) = small(load(&format!("scenes/{name}.toml")), 32, 64, 61 + 2 * k as u32);
        tier2(name, &cpu, &gpu, 64, 8);
    }
}

#[test]
fn furnace_cpu_and_gpu_agree_with_independent_seeds() {
    let (_, cpu) = small(load("scenes/furnace.toml"), 32, 64, 21);
    let (_, gpu) = small(load("scenes/furnace.toml"), 32, 64, 22);
    tier2("furnace", &cpu, &gpu, 64, 8);
}

#[test]
fn gpu_is_deterministic_and_chunking_does_not_matter() {
    let Some(ctx) = gpu() else { return };
    let (_, data) = small(load("scenes/cornell_box.toml"), 24, 6, 3);
    let a = render(ctx, &data, 6);
    let b = render(ctx, &data, 6);
    assert_eq!(a, b, "same seed, same GPU: bitwise identical");
    // 6 samples as 2 + 4 from sample index 2 on must accumulate to the same
    // per-sample values: check via the ray counts and a tight tolerance.
    let (first, _) = render_gpu(ctx, &data, 0, 2, &|_| {}).unwrap();
    let (rest, _) = render_gpu(ctx, &data, 2, 4, &|_| {}).unwrap();
    for i in 0..a.sum.len() {
        for c in 0..4 {
            let merged = first.sum[i][c] + rest.sum[i][c];
            assert!((merged - a.sum[i][c]).abs() <= 1e-5 * a.sum[i][c].abs().max(1.0), "pixel {i}");
        }
    }
}

#[test]
fn a_scene_too_large_for_a_binding_is_refused_with_the_limit_named() {
    let Some(_) = gpu() else { return };
    let mut ctx = GpuContext::new(None).unwrap();
    ctx.storage_limit = 1024;
    let data = liar_gpu::scene_data::build_scene(&load("scenes/cornell_box.toml"));
    // The triangles split into chunks now (tests/suite/binding_limit.rs),
    // but one row of the film, 256 pixels × 32 bytes, cannot be cut.
    let err = render_gpu(&ctx, &data, 0, 1, &|_| {}).unwrap_err().to_string();
    assert!(err.contains("1024 bytes") && err.contains("film") && err.contains("8192"), "{err}");
}

#[test]
fn without_an_adapter_gpu_is_an_error_and_auto_falls_back_to_the_cpu() {
    let scene = output_dir().join("no_adapter.toml");
    std::fs::write(&scene, "[camera]\nposition = [0, 0, 4]\nlook_at = [0, 0, 0]\nresolution = [8, 8]\n[render]\nspp = 1\n[sky]\nradiance = [1, 1, 1]\n").unwrap();
    let out = output_dir().join("no_adapter.png");
    let (o, s) = (out.to_str().unwrap(), scene.to_str().unwrap());
    // An ICD list that names nothing hides every Vulkan driver.
    let hide = [("VK_ICD_FILENAMES", "/nonexistent.json"), ("VK_DRIVER_FILES", "/nonexistent.json"), ("LIAR_ADAPTER", "")];
    let (code, err) = cli(&["render", s, "-o", o, "--backend", "gpu"], &hide);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("mesa-vulkan-drivers"), "{err}");
    let (code, err) = cli(&["render", s, "-o", o, "--backend", "auto"], &hide);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("rendering on the CPU") && err.contains("on cpu"), "{err}");
}

#[test]
fn a_scene_too_large_for_the_gpu_falls_back_to_the_cpu_under_auto() {
    let Some(ctx) = gpu() else { return };
    let scene = repo().join("scenes/furnace.toml");
    let out = output_dir().join("too_large.png");
    // Name the adapter: `auto` only uses a software one when asked for.
    let name = ctx.info.name.clone();
    let args = |b: &'static str| vec!["render", scene.to_str().unwrap(), "-o", out.to_str().unwrap(), "--spp", "1", "--backend", b, "--adapter", &name];
    let small = [("LIAR_MAX_STORAGE_BINDING", "64")];
    let (code, err) = cli(&args("gpu"), &small);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("64 bytes") && err.contains("storage-binding limit"), "{err}");
    let (code, err) = cli(&args("auto"), &small);
    assert_eq!(code, Some(0), "{err}");
    assert!(err.contains("rendering on the CPU") && err.contains("on cpu"), "{err}");
}

#[test]
fn info_names_the_adapter_and_a_bad_filter_is_an_error() {
    let Some(ctx) = gpu() else { return };
    let (code, out) = cli(&["info"], &[]);
    assert_eq!(code, Some(0));
    assert!(out.contains(&format!("chosen: {}", ctx.info.name)) && out.contains("max_storage_buffer_binding_size"), "{out}");
    let scene = repo().join("scenes/furnace.toml");
    let (code, err) = cli(&["render", scene.to_str().unwrap(), "--backend", "gpu", "--adapter", "no-such-gpu", "--spp", "1"], &[]);
    assert_eq!(code, Some(2), "{err}");
    assert!(err.contains("no-such-gpu"), "{err}");
}

#[test]
fn wavefront_variant_agrees_with_the_cpu() {
    let Some(ctx) = gpu() else { return };
    let (_, cpu) = small(load("scenes/cornell_box.toml"), 32, 64, 31);
    let (_, gpu_scene) = small(load("scenes/cornell_box.toml"), 32, 64, 32);
    let f = Features::of_scene(&gpu_scene);
    let (b, _) = liar_gpu::gpu::wavefront::render_gpu_wavefront(ctx, &gpu_scene, &f, 0, 64, &|_| {}).unwrap();
    assert!(b.all_finite_non_negative());
    let a = render_cpu(&cpu, 64, 2);
    let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&b), 8);
    assert!(c.pass(), "wavefront vs CPU: {c}");
    // Same seed: the wavefront and the megakernel run the same path_step.
    let (m, _) = render_gpu(ctx, &gpu_scene, 0, 4, &|_| {}).unwrap();
    let (wf, _) = liar_gpu::gpu::wavefront::render_gpu_wavefront(ctx, &gpu_scene, &f, 0, 4, &|_| {}).unwrap();
    let close = m.sum.iter().zip(&wf.sum).filter(|(x, y)| (0..4).all(|k| (x[k] - y[k]).abs() <= 1e-3 * x[k].abs().max(1.0))).count();
    assert!(close as f64 >= 0.999 * m.sum.len() as f64, "only {close} of {} pixels match the megakernel", m.sum.len());
}

/// With the same seed the two backends draw the same random numbers and so
/// trace the same paths: pixels agree to float rounding, except where a
/// rounding difference flips a branch and a path goes elsewhere. This catches
/// any drift between the twins that the statistical tests would only see
/// as extra noise.
#[test]
fn same_seed_cpu_and_gpu_trace_the_same_paths() {
    let Some(ctx) = gpu() else { return };
    for scene in ["scenes/cornell_box.toml", "scenes/furnace.toml", "scenes/cornell_glass.toml"] {
        let (_, data) = small(load(scene), 32, 16, 77);
        let a = render_cpu(&data, 16, 2);
        let b = render(ctx, &data, 16);
        let (ma, mb) = (a.mean(), b.mean());
        let close = ma.iter().zip(&mb).filter(|(x, y)| (0..3).all(|c| (x[c] - y[c]).abs() <= 1e-4 * x[c].abs().max(1e-3))).count();
        let frac = close as f64 / ma.len() as f64;
        assert!(frac >= 0.99, "{scene}: only {:.2}% of pixels agree to 1e-4", 100.0 * frac);
        let rays_a: f64 = a.sum.iter().map(|p| p[3] as f64).sum();
        let rays_b: f64 = b.sum.iter().map(|p| p[3] as f64).sum();
        assert!((rays_a - rays_b).abs() <= 0.01 * rays_a, "{scene}: ray counts {rays_a} vs {rays_b}");
    }
}
