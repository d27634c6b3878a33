//! Lights: sphere lights sampled by their subtended cone (uniform in the
//! cone, every sample on the visible side, the pdf the one MIS uses), point,
//! spot and directional lights against their closed forms on both
//! backends, two-sided area lights, and photon emission from every kind
//! (photon mapping agrees with path tracing).

use glam::Vec3;
use liar_gpu::layout::tags;
use liar_gpu::lights::{area_light_pdf, sample_light};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene_data::{build_scene, SceneData};

use crate::chi2::chi2_pvalue;
use crate::common::*;

fn scene(toml: &str) -> SceneData {
    build_scene(&scene_from_str("lights.toml", toml))
}

/// p-value of the chi-square test that directions are uniform in the cone
/// of half-angle acos(`cos_max`) about `axis` (20 × 20 cells in (cos θ, φ)).
fn cone_uniformity_pvalue(dirs: &[Vec3], axis: Vec3, cos_max: f32) -> f64 {
    let (t, b) = liar_gpu::sampling::onb(axis);
    let mut counts = vec![0.0f64; 400];
    for d in dirs {
        let i = (((d.dot(axis) - cos_max) / (1.0 - cos_max)) as f64 * 20.0).clamp(0.0, 19.0) as usize;
        let phi = d.dot(b).atan2(d.dot(t)).rem_euclid(std::f32::consts::TAU);
        let j = ((phi / std::f32::consts::TAU) as f64 * 20.0).min(19.0) as usize;
        counts[i * 20 + j] += 1.0;
    }
    chi2_pvalue(&counts, &vec![dirs.len() as f64 / 400.0; 400])
}

const CAMERA: &str = "[camera]\nposition = [0, 3, 0.001]\nlook_at = [0, 0, 0]\nup = [0, 0, -1]\nfov = 60\nresolution = [32, 32]\n";

#[test]
fn sphere_lights_are_sampled_uniformly_in_their_cone() {
    let s = scene(&format!("{CAMERA}[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.3, 2, -0.5]\nradius = 0.7\nmaterial = \"m\"\nemission = [1, 1, 1]\n"));
    let p = Vec3::new(0.1, -0.2, 0.4);
    let c = Vec3::new(0.3, 2.0, -0.5);
    let axis = (c - p).normalize();
    let d2 = (c - p).length_squared();
    let cos_max = (1.0 - 0.49 / d2).sqrt();
    let n = 200_000u32;
    let mut dirs = Vec::with_capacity(n as usize);
    for k in 0..n {
        let key = rng_key(3, k, 0);
        let ls = sample_light(&s, p, rng_f32(key, 0), rng_f32(key, 1), rng_f32(key, 2));
        assert!(ls.pdf > 0.0 && ls.radiance.x > 0.0, "every cone sample must see the light: {ls:?}");
        let cos = ls.wi.dot(axis);
        assert!(cos >= cos_max - 1e-5, "a sample outside the cone: cos {cos} < {cos_max}");
        // The pdf MIS uses for a BSDF-sampled hit there is the same.
        let hit = p + ls.wi * ls.dist;
        let nrm = (hit - c).normalize();
        let mis = area_light_pdf(&s, &s.lights[0], p, ls.dist, -nrm.dot(ls.wi));
        assert!((mis - ls.pdf).abs() <= 1e-4 * ls.pdf, "MIS pdf {mis} vs sampled {}", ls.pdf);
        dirs.push(ls.wi);
    }
    let p_value = cone_uniformity_pvalue(&dirs, axis, cos_max);
    assert!(p_value > 0.01, "cone samples are not uniform: p = {p_value:.3e}");
    // Inside the sphere the light falls back to area sampling, still valid.
    let inside = sample_light(&s, c + Vec3::new(0.1, 0.0, 0.0), 0.5, 0.3, 0.7);
    assert!(inside.pdf.is_finite());
}

/// The image of a diffuse floor (albedo 0.5) under one delta light with
/// `max_depth = 2` (direct light only, 64 spp) against the closed form
/// L = ρ/π · E(x) averaged over each pixel (8 × 8 positions; the camera's
/// box filter). The only noise is the pixel jitter: every pixel must agree
/// within 5 standard errors of its own mean plus 0.2 % (and 1e-4, for
/// pixels on the spot's edge that no jitter sample reached).
fn check_direct(name: &str, light: &str, irradiance: &dyn Fn(Vec3) -> f32) {
    let toml = format!(
        "{CAMERA}[render]\nspp = 64\nmax_depth = 2\n[materials.m]\ntype = \"diffuse\"\nalbedo = [0.5, 0.5, 0.5]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-4, 0, 4], [4, 0, 4], [4, 0, -4], [-4, 0, -4]]\n{light}"
    );
    let s = scene(&toml);
    let f = s.frame;
    let check = |film: &liar_gpu::film::Film, tag: &str| {
        let mean = film.mean();
        let var = film.variance_of_mean();
        let mut worst = 0.0f32;
        for y in 0..f.height {
            for x in 0..f.width {
                let mut want = 0.0;
                for k in 0..64 {
                    let (sx, sy) = ((k % 8) as f32 + 0.5, (k / 8) as f32 + 0.5);
                    let ray = liar_gpu::camera::camera_ray(&f, x as f32 + sx / 8.0, y as f32 + sy / 8.0);
                    let t = -ray.origin.y / ray.dir.y;
                    want += 0.5 / std::f32::consts::PI * irradiance(ray.origin + ray.dir * t) / 64.0;
                }
                let i = (y * f.width + x) as usize;
                let got = mean[i][0];
                let tol = 5.0 * var[i][0].sqrt() + 2e-3 * want + 1e-4;
                let err = (got - want).abs() / tol.max(1e-6);
                worst = worst.max(err);
                assert!(err <= 1.0, "{name} ({tag}) pixel ({x}, {y}): {got} vs closed form {want} (tolerance {tol})");
            }
        }
        eprintln!("{name} ({tag}): worst error / tolerance {worst:.3}");
    };
    check(&render_cpu(&s, 64, 2), "cpu");
    if let Some(ctx) = crate::gpu::gpu() {
        let (film, _) = liar_gpu::gpu::render_gpu(ctx, &s, 0, 64, &|_| {}).unwrap();
        check(&film, "gpu");
    }
}

#[test]
fn point_spot_and_directional_lights_match_their_closed_forms() {
    let pl = Vec3::new(0.4, 1.5, -0.2);
    check_direct("point", "[[lights]]\ntype = \"point\"\nposition = [0.4, 1.5, -0.2]\nintensity = [2, 2, 2]\n", &|x| {
        let d = pl - x;
        2.0 * d.y / d.length().powi(3)
    });
    // A spot straight down, 30° half-angle, 40 % blend: full inside 18°,
    // zero beyond 30°, smoothstep in cos θ between.
    let (co, ci) = (30f32.to_radians().cos(), 18f32.to_radians().cos());
    check_direct(
        "spot",
        "[[lights]]\ntype = \"spot\"\nposition = [0.4, 1.5, -0.2]\ndirection = [0, -1, 0]\nintensity = [2, 2, 2]\nangle = 30\nblend = 0.4\n",
        &|x| {
            let d = pl - x;
            let cos = d.y / d.length();
            let t = ((cos - co) / (ci - co)).clamp(0.0, 1.0);
            2.0 * d.y / d.length().powi(3) * t * t * (3.0 - 2.0 * t)
        },
    );
    // Mitsuba 3's spot (`falloff = "linear_angle"`): linear in θ from
    // 18° to 30°, as `liar-gpu render` imports its beam_width and cutoff.
    check_direct(
        "spot (linear in angle)",
        "[[lights]]\ntype = \"spot\"\nposition = [0.4, 1.5, -0.2]\ndirection = [0, -1, 0]\nintensity = [2, 2, 2]\nangle = 30\nblend = 0.4\nfalloff = \"linear_angle\"\n",
        &|x| {
            let d = pl - x;
            let theta = (d.y / d.length()).acos().to_degrees();
            2.0 * d.y / d.length().powi(3) * ((30.0 - theta) / 12.0).clamp(0.0, 1.0)
        },
    );
    let dir = Vec3::new(0.3, -1.0, 0.2).normalize();
    check_direct("directional", "[[lights]]\ntype = \"directional\"\ndirection = [0.3, -1, 0.2]\nirradiance = [1.5, 1.5, 1.5]\n", &|_| 1.5 * -dir.y);
}

#[test]
fn two_sided_area_lights_glow_on_both_sides() {
    // The camera looks at the back of a quad light (its normal points away).
    let quad = |two: bool| {
        format!(
            "{CAMERA}[render]\nspp = 4\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-4, 0, -4], [4, 0, -4], [4, 0, 4], [-4, 0, 4]]\nemission = [2, 3, 4]\n{}",
            if two { "two_sided = true\n" } else { "" }
        )
    };
    let one = render_cpu(&scene(&quad(false)), 4, 2);
    let two = render_cpu(&scene(&quad(true)), 4, 2);
    let center = (16 * 32 + 16) as usize;
    assert_eq!(one.mean()[center], [0.0; 3], "a one-sided light is black from behind");
    assert_eq!(two.mean()[center], [2.0, 3.0, 4.0], "a two-sided light shows its emission from behind");
    let s = scene(&quad(true));
    assert_eq!(s.lights[0].flags & tags::LIGHT_TWO_SIDED, tags::LIGHT_TWO_SIDED);
    // Light sampling from behind sees it too.
    let ls = sample_light(&s, Vec3::new(0.0, 1.0, 0.0), 0.5, 0.5, 0.5);
    assert!(ls.pdf > 0.0 && ls.radiance.x == 2.0, "{ls:?}");
}

/// Photons from spot, point, directional and two-sided area lights and an
/// environment map (importance-sampled) light the scene as path tracing
/// does (the 2 % bound of photon.rs).
#[test]
fn photons_leave_every_light_kind() {
    use liar_gpu::cpu::photon::render_photon_cpu;
    use liar_gpu::integrator::photon::PhotonSettings;
    let mut cases = vec![("cornell_lights", small(load("scenes/cornell_lights.toml"), 32, 1, 9).1)];
    cases.push((
        "directional and two-sided",
        scene(
            "[camera]\nposition = [0, 1.5, 4]\nlook_at = [0, 0.3, 0]\nfov = 40\nresolution = [32, 32]\n[materials.m]\ntype = \"diffuse\"\nalbedo = [0.7, 0.7, 0.7]\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-2, 0, 2], [2, 0, 2], [2, 0, -2], [-2, 0, -2]]\n[[shapes]]\ntype = \"sphere\"\ncenter = [0, 0.5, 0]\nradius = 0.5\nmaterial = \"m\"\n[[shapes]]\ntype = \"quad\"\nmaterial = \"m\"\nvertices = [[-1.5, 0.2, -1], [-0.5, 0.2, -1], [-0.5, 1.2, -1], [-1.5, 1.2, -1]]\nemission = [1, 0.8, 0.6]\ntwo_sided = true\n[[lights]]\ntype = \"directional\"\ndirection = [0.5, -1, -0.3]\nirradiance = [0.8, 0.8, 1]\n",
        ),
    ));
    let mut sun = load("scenes/sunrise_glass.toml");
    sun.shapes.remove(1);
    cases.push(("environment map", small(sun, 32, 1, 11).1));
    for (name, s) in cases {
        let pm = render_photon_cpu(&s, &PhotonSettings { gather_rays: 32, ..Default::default() }, Some(2), &|_| {}).unwrap().0;
        let pt = path_reference(&s, 512);
        let (a, b) = (mean_luminance(&pm), mean_luminance(&pt));
        let rel = (a - b) / b;
        eprintln!("{name}: photon {a:.5} vs path {b:.5}: {:.3} %", 100.0 * rel);
        assert!(rel.abs() < 0.02, "{name}: photon mapping differs from path tracing by {:.2} %", 100.0 * rel);
    }
}

/// The WGSL twin of light sampling, from one point: a sphere light seen
/// from outside (cone sampling), a random environment map and the sunrise
/// map (importance sampling). Each GPU sample equals the CPU's (tier 1),
/// and the GPU's own directions pass the chi-square test against the CPU
/// pdf (the sunrise map's sun is too small for the bins: there the
/// comparison is per sample only).
#[test]
fn the_wgsl_light_sampler_agrees_and_matches_its_pdf() {
    use crate::chi2::{alpha, bin, expected_counts, PHI_BINS, THETA_BINS};
    use liar_gpu::gpu::kernels;
    use liar_gpu::scene::SkyDesc;
    let Some(ctx) = crate::gpu::gpu() else { return };
    let sphere = scene(&format!("{CAMERA}[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"sphere\"\ncenter = [0.3, 2, -0.5]\nradius = 0.7\nmaterial = \"m\"\nemission = [1, 2, 3]\n"));
    let random_sky = |w: u32, h: u32| -> SkyDesc {
        let texels = (0..w * h).map(|i| {
            let k = rng_key(21, i, 0);
            // Moderate contrast: the bins' expected counts come from
            // sub-sampling the pdf, which is discontinuous at pixel edges.
            let b = if i % 37 == 5 { 8.0 } else { 1.0 };
            [b * rng_f32(k, 0), b * rng_f32(k, 1), b * rng_f32(k, 2)]
        });
        SkyDesc::Map { width: w, height: h, texels: std::sync::Arc::new(texels.collect()), mapping: liar_gpu::lights::envmap::MAPPING_LATLONG, map_to_world: glam::Mat3::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 0.4), scale: 1.5 }
    };
    let mut env = load("scenes/furnace.toml");
    env.sky = Some(random_sky(32, 16));
    let env = build_scene(&env);
    let mut sun = load("scenes/sunrise_glass.toml");
    sun.shapes.remove(1);
    let sun = build_scene(&sun);
    let disk = scene(&format!("{CAMERA}[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"disk\"\ncenter = [0.3, 2, -0.5]\nradius = 0.7\nnormal = [0.2, -1, 0.3]\nmaterial = \"m\"\nemission = [1, 2, 3]\n"));
    let p = Vec3::new(0.1, -0.2, 0.4);
    for (name, s, chi) in [("sphere cone", &sphere, true), ("disk", &disk, false), ("random map", &env, true), ("sunrise", &sun, false)] {
        let n = 200_000u32;
        let mut frame = s.frame;
        frame.width = n;
        frame.seed = 31;
        frame.cam_pos = [p.x, p.y, p.z, 0.0];
        let out = crate::gpu::run(ctx, s, kernels::LIGHT_TEST, frame, n as u64 * 32, (n.div_ceil(64), 1));
        let g: &[[f32; 4]] = bytemuck::cast_slice(&out);
        let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
        let mut compared = 0;
        for i in 0..n {
            let key = rng_key(frame.seed, i, 0);
            let c = sample_light(s, p, rng_f32(key, 0), rng_f32(key, 1), rng_f32(key, 2));
            let (gw, gp) = (Vec3::new(g[2 * i as usize][0], g[2 * i as usize][1], g[2 * i as usize][2]), g[2 * i as usize][3]);
            if gp > 0.0 {
                observed[bin(Vec3::Y, gw)] += 1.0;
            }
            // Tier 1; an environment sample on a pixel boundary may land in
            // the neighbour on one side.
            let same = (gw - c.wi).abs().max_element() <= 2e-3 && (gp - c.pdf).abs() <= 2e-3 * c.pdf.max(1e-3);
            if same {
                compared += 1;
            }
        }
        assert!(compared as f64 >= 0.999 * n as f64, "{name}: only {compared} of {n} GPU light samples equal the CPU's");
        if chi && s.lights[0].kind != liar_gpu::layout::tags::LIGHT_SKY {
            // Uniform in the cone: 20 × 20 cells in (cos θ, φ) about its axis.
            let c = Vec3::new(0.3, 2.0, -0.5);
            let axis = (c - p).normalize();
            let cos_max = (1.0 - 0.49 / (c - p).length_squared()).sqrt();
            let dirs: Vec<Vec3> = (0..n as usize).map(|i| Vec3::new(g[2 * i][0], g[2 * i][1], g[2 * i][2])).collect();
            let pv = cone_uniformity_pvalue(&dirs, axis, cos_max);
            assert!(pv > alpha(2), "{name}: chi-square of the GPU's cone samples p = {pv:.3e}");
            continue;
        }
        if chi {
            let light = &s.lights[0];
            let pdf = |d: Vec3| liar_gpu::lights::sky_light_pdf(s, light, glam::Vec3::ZERO, d) as f64;
            // 16 × 16 sub-samples: the pdf jumps at the map's pixel edges.
            let e = expected_counts(Vec3::Y, pdf, n, 16);
            let pv = crate::chi2::chi2_pvalue(&observed, &e);
            assert!(pv > alpha(2), "{name}: chi-square of the GPU's samples p = {pv:.3e}");
        }
    }
}

/// A disk area light on the axis above a point gives the closed-form
/// irradiance of a Lambertian disk, E = π L r² / (r² + h²), by light
/// sampling: the analytic disk within 3 standard errors of the estimate,
/// the 128-gon (`segments = 128`) within its area deficit and the noise.
#[test]
fn disk_lights_give_the_closed_form_irradiance() {
    let disk = |extra: &str| scene(&format!("{CAMERA}[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"disk\"\ncenter = [0, 1.5, 0]\nradius = 0.8\nnormal = [0, -1, 0]\nmaterial = \"m\"\nemission = [2, 2, 2]\n{extra}"));
    let irradiance = |s: &SceneData| {
        let n = 400_000u32;
        let (mut e, mut e2) = (0.0f64, 0.0f64);
        for k in 0..n {
            let key = rng_key(4, k, 0);
            let ls = sample_light(s, Vec3::ZERO, rng_f32(key, 0), rng_f32(key, 1), rng_f32(key, 2));
            if ls.pdf > 0.0 {
                let x = (ls.radiance.x * ls.wi.y.max(0.0) / ls.pdf) as f64;
                e += x;
                e2 += x * x;
            }
        }
        let mean = e / n as f64;
        (mean, ((e2 / n as f64 - mean * mean) / n as f64).sqrt())
    };
    let (r, h) = (0.8f64, 1.5f64);
    let want = std::f64::consts::PI * 2.0 * r * r / (r * r + h * h);

    let analytic = disk("");
    assert_eq!((analytic.triangles.len(), analytic.spheres.len()), (0, 1));
    assert_eq!(analytic.lights[0].kind, tags::LIGHT_DISK);
    let (e, se) = irradiance(&analytic);
    assert!((e - want).abs() < 3.0 * se + 1e-6 * want, "analytic disk irradiance {e} ± {se} vs closed form {want}");

    let polygon = disk("segments = 128\n");
    assert_eq!(polygon.triangles.len(), 128);
    assert!((liar_gpu::geometry::triangle::triangle_normal(&polygon.triangles[0]) - Vec3::new(0.0, -1.0, 0.0)).length() < 1e-5, "the disk faces its normal");
    let (e, _) = irradiance(&polygon);
    assert!((e / want - 1.0).abs() < 0.005, "128-gon irradiance {e} vs closed form {want}");
}

/// The analytic disk as geometry: seen by the camera it covers exactly the
/// pixels whose rays pass within its radius (one-sided emission, black from
/// behind); a shadow ray through it is blocked and one past its rim is not;
/// its transform moves, turns and scales it; a shear is refused.
#[test]
fn analytic_disks_are_hit_where_they_are() {
    use liar_gpu::bvh::{intersect_scene, occluded};
    use liar_gpu::geometry::Ray;
    let toml = |normal: &str, extra: &str| format!("{CAMERA}[render]\nspp = 1\n[materials.m]\ntype = \"diffuse\"\n[[shapes]]\ntype = \"disk\"\ncenter = [0.2, 0.5, -0.1]\nradius = 0.6\nnormal = {normal}\nmaterial = \"m\"\nemission = [1, 1, 1]\n{extra}");
    let up = scene(&toml("[0, 1, 0]", ""));
    let film = render_cpu(&up, 1, 1);
    let f = up.frame;
    let mean = film.mean();
    for y in 0..f.height {
        for x in 0..f.width {
            let ray = liar_gpu::camera::camera_ray(&f, x as f32 + 0.5, y as f32 + 0.5);
            let t = (0.5 - ray.origin.y) / ray.dir.y;
            let q = ray.origin + ray.dir * t - Vec3::new(0.2, 0.5, -0.1);
            let d = q.length();
            let got = mean[(y * f.width + x) as usize][0];
            // Pixels well inside see the emission, well outside nothing (no
            // other geometry); pixels within their jitter (a pixel is 0.09
            // wide there) of the rim are skipped.
            if d < 0.6 - 0.07 {
                assert_eq!(got, 1.0, "pixel ({x}, {y}) at {d} from the centre");
            } else if d > 0.6 + 0.07 {
                assert_eq!(got, 0.0, "pixel ({x}, {y}) at {d} from the centre");
            }
        }
    }
    let down = scene(&toml("[0, -1, 0]", ""));
    assert!(render_cpu(&down, 1, 1).mean().iter().all(|p| p[0] == 0.0), "a one-sided disk is black from behind");

    let from = Vec3::new(0.2, 2.0, -0.1);
    let hit = intersect_scene(&up, &Ray { origin: from, dir: -Vec3::Y }, f32::MAX);
    assert!((hit.t - 1.5).abs() < 1e-6 && hit.prim == 0, "{hit:?}");
    assert!(occluded(&up, &Ray { origin: from + Vec3::X * 0.59, dir: -Vec3::Y }, 3.0));
    assert!(!occluded(&up, &Ray { origin: from + Vec3::X * 0.61, dir: -Vec3::Y }, 3.0));

    // Turned by 90° about Z (normal +Y → −X), scaled by 2, moved by +1 in x.
    let moved = scene(&toml("[0, 1, 0]", "transform = { scale = 2, rotate = { axis = [0, 0, 1], angle = 90 }, translate = [1, 0, 0] }\n"));
    let s = moved.spheres[0];
    let c = Vec3::from(s.center);
    assert!((c - Vec3::new(0.0, 0.4, -0.2)).length() < 1e-5 && (s.radius - 1.2).abs() < 1e-6, "{s:?}");
    assert!((liar_gpu::geometry::sphere::disk_axis(&s) - Vec3::new(-1.0, 0.0, 0.0)).length() < 1e-4);
    let sheared = liar_gpu::scene::parse_scene(std::path::Path::new("disk.toml"), &toml("[0, 1, 0]", "transform = { scale = [1, 2, 1] }\n"));
    let msg = sheared.expect_err("a non-uniform scale is refused").to_string();
    assert!(msg.contains("keep it a disk"), "{msg}");
}
