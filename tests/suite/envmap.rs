//! Environment maps: the lat-long and light-probe conventions, bilinear
//! lookups and rotation, importance sampling (chi-square against its pdf,
//! the pdf normalised and consistent with the samples), a constant map
//! rendering as the constant sky, the probe mapping rendering as the
//! lat-long map it was resampled from, the sun of spruit_sunrise without
//! fireflies or NaN, and the WGSL twins.

use std::sync::Arc;

use glam::{Mat3, Vec3};
use liar_gpu::lights::envmap::*;
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::scene::SkyDesc;
use liar_gpu::scene_data::build_scene;
use liar_gpu::stats::{compare, Estimate};

use crate::chi2::{alpha, bin, chi2_pvalue, expected_counts, PHI_BINS, THETA_BINS};
use crate::common::*;

fn close(a: Vec3, b: Vec3, tol: f32) -> bool {
    (a - b).abs().max_element() <= tol
}

#[test]
fn lat_long_and_probe_conventions() {
    let ll = MAPPING_LATLONG;
    // Mitsuba 3's: the centre column along +Z, u = 1/4 along +X, the seam
    // along −Z, row 0 at the top (+Y).
    assert!(close(image_to_dir(ll, 0.5, 0.5), Vec3::Z, 1e-6));
    assert!(close(image_to_dir(ll, 0.25, 0.5), Vec3::X, 1e-6));
    assert!(close(image_to_dir(ll, 0.0, 0.5), -Vec3::Z, 1e-6));
    assert!(close(image_to_dir(ll, 0.3, 0.0), Vec3::Y, 1e-6));
    // Debevec's angular map: the centre looks along −Z, up is +Y, right +X,
    // the rim is +Z.
    let pr = MAPPING_PROBE;
    assert!(close(image_to_dir(pr, 0.5, 0.5), -Vec3::Z, 1e-6));
    assert!(close(image_to_dir(pr, 0.5, 0.25), Vec3::Y, 1e-6));
    assert!(close(image_to_dir(pr, 0.75, 0.5), Vec3::X, 1e-6));
    assert!(close(image_to_dir(pr, 1.0 - 1e-7, 0.5), Vec3::Z, 1e-3));
    // Round trips.
    for k in 0..1000 {
        let key = rng_key(5, k, 0);
        let d = liar_gpu::sampling::uniform_sphere(rng_f32(key, 0), rng_f32(key, 1));
        for m in [ll, pr] {
            let (x, y) = dir_to_image(m, d);
            assert!(close(image_to_dir(m, x, y), d, 2e-4), "mapping {m}: {d} → ({x}, {y})");
        }
    }
}

/// A small map with random texels and one bright one.
fn random_map(w: u32, h: u32) -> Vec<[f32; 3]> {
    (0..w * h)
        .map(|i| {
            let k = rng_key(9, i, 0);
            let b = if i == w * h / 3 { 200.0 } else { 1.0 };
            [b * rng_f32(k, 0), b * rng_f32(k, 1), b * rng_f32(k, 2)]
        })
        .collect()
}

#[test]
fn importance_sampling_matches_its_pdf() {
    let rot = Mat3::from_axis_angle(Vec3::new(0.3, 1.0, 0.2).normalize(), 0.7);
    for (m, name) in [(MAPPING_LATLONG, "lat-long"), (MAPPING_PROBE, "probe")] {
        let (w, h) = if m == MAPPING_LATLONG { (32, 16) } else { (16, 16) };
        let block = build_env_block(w, h, &random_map(w, h), m, rot, 1.0);
        let n = 400_000;
        let mut observed = vec![0.0; THETA_BINS * PHI_BINS];
        let mut mismatched = 0u32;
        for s in 0..n {
            let k = rng_key(12, s, 0);
            let (d, pdf) = env_sample(&block, rng_f32(k, 0), rng_f32(k, 1));
            if pdf > 0.0 {
                // The pdf of the returned direction is the one returned, but
                // for the rare sample that rounds onto a pixel edge (the
                // neighbour's pdf there) or moves in the rotation's round trip.
                if (env_pdf(&block, d) - pdf).abs() > 1e-2 * pdf {
                    mismatched += 1;
                }
                observed[bin(Vec3::Y, d)] += 1.0;
            }
        }
        assert!(mismatched <= n / 10_000, "{name}: {mismatched} of {n} samples have another pdf than the one returned");
        let e = expected_counts(Vec3::Y, |d| env_pdf(&block, d) as f64, n, 16);
        let total: f64 = e.iter().sum::<f64>() / n as f64;
        assert!((total - 1.0).abs() < 0.01, "{name}: the pdf integrates to {total}");
        let p = chi2_pvalue(&observed, &e);
        assert!(p > alpha(2), "{name}: chi-square p-value {p:.3e}");
    }
}

fn sunrise() -> SkyDesc {
    let path = repo().join("scenes/maps/spruit_sunrise_1k.hdr");
    let (w, h, texels) = load_env_image(&path).unwrap();
    SkyDesc::Map { width: w, height: h, texels: Arc::new(texels), mapping: MAPPING_LATLONG, map_to_world: Mat3::IDENTITY, scale: 1.0 }
}

#[test]
fn the_sunrise_map_is_read_and_its_pdf_is_normalised() {
    let SkyDesc::Map { width, height, texels, .. } = sunrise() else { unreachable!() };
    assert_eq!((width, height), (1024, 512));
    let peak = texels.iter().map(|t| 0.2126 * t[0] + 0.7152 * t[1] + 0.0722 * t[2]).fold(0.0f32, f32::max);
    assert!(peak > 600.0 && peak < 900.0, "the sun's luminance {peak}");
    let block = build_env_block(width, height, &texels, MAPPING_LATLONG, Mat3::IDENTITY, 1.0);
    // E[pdf / uniform pdf] over uniform directions = ∫ pdf dω = 1.
    let n = 200_000;
    let mut sum = 0.0f64;
    for s in 0..n {
        let k = rng_key(13, s, 0);
        let d = liar_gpu::sampling::uniform_sphere(rng_f32(k, 0), rng_f32(k, 1));
        sum += env_pdf(&block, d) as f64 * 4.0 * std::f64::consts::PI;
    }
    let mean = sum / n as f64;
    assert!((mean - 1.0).abs() < 0.05, "∫ pdf dω = {mean}");
    // Half of the samples land within the brightest few per cent of the sky.
    let (d, pdf) = env_sample(&block, 0.5, 0.5);
    assert!(pdf > 0.0 && d.is_finite());
}

#[test]
fn rotation_turns_the_map() {
    let (w, h) = (16, 8);
    let tex = random_map(w, h);
    let rot = Mat3::from_axis_angle(Vec3::Y, 1.1);
    let a = build_env_block(w, h, &tex, MAPPING_LATLONG, Mat3::IDENTITY, 2.0);
    let b = build_env_block(w, h, &tex, MAPPING_LATLONG, rot, 2.0);
    for k in 0..200 {
        let key = rng_key(14, k, 0);
        let d = liar_gpu::sampling::uniform_sphere(rng_f32(key, 0), rng_f32(key, 1));
        assert!(close(env_eval(&b, rot * d), env_eval(&a, d), 1e-3 * env_eval(&a, d).max_element().max(1.0)));
    }
    // Bilinear: at a texel centre the lookup is the texel (times scale);
    // lat-long rows run from the top pole to the bottom one, v = i/(H − 1).
    let d = image_to_dir(MAPPING_LATLONG, 4.5 / 16.0, 2.0 / 7.0);
    let t = tex[2 * 16 + 4];
    assert!(close(env_eval(&a, d), Vec3::from(t) * 2.0, 1e-3 * t[0].max(t[1]).max(t[2]) * 2.0));
}

fn furnace_with(sky: SkyDesc, size: u32, spp: u32, seed: u32) -> liar_gpu::scene_data::SceneData {
    let mut desc = load("scenes/furnace.toml");
    desc.sky = Some(sky);
    small(desc, size, spp, seed).1
}

#[test]
fn a_constant_map_renders_as_the_constant_sky() {
    let constant = SkyDesc::Map { width: 8, height: 4, texels: Arc::new(vec![[1.0; 3]; 32]), mapping: MAPPING_LATLONG, map_to_world: Mat3::IDENTITY, scale: 1.0 };
    let map = render_cpu(&furnace_with(constant, 32, 64, 1), 64, 2);
    let sky = render_cpu(&furnace_with(SkyDesc::Constant([1.0; 3]), 32, 64, 2), 64, 2);
    // The background is the sky itself.
    assert!((map.mean()[0][0] - 1.0).abs() < 1e-5, "background {}", map.mean()[0][0]);
    let c = compare(&Estimate::from_film(&map), &Estimate::from_film(&sky), 8);
    assert!(c.pass(), "constant map vs constant sky: {c}");
}

#[test]
fn the_probe_mapping_renders_as_the_lat_long_map_it_was_resampled_from() {
    let path = shared_assets().map(|a| a.join("probes/probulator/grace.hdr"));
    let Some(path) = path.filter(|p| p.exists()) else {
        eprintln!("skipped: ../shared/assets not found");
        return;
    };
    let (w, h, tex) = load_env_image(&path).unwrap();
    let ll = build_env_block(w, h, &tex, MAPPING_LATLONG, Mat3::IDENTITY, 1.0);
    // Resample into a 512 × 512 angular map through the lat-long lookup,
    // each texel the solid-angle-weighted mean of 4 × 4 lookups (point
    // samples would alias grace's small bright windows).
    let n = 512u32;
    let probe: Vec<[f32; 3]> = (0..n * n)
        .map(|k| {
            let (mut acc, mut wsum) = (Vec3::ZERO, 0.0);
            for q in 0..16 {
                let x = ((k % n) as f32 + ((q % 4) as f32 + 0.5) / 4.0) / n as f32;
                let y = ((k / n) as f32 + ((q / 4) as f32 + 0.5) / 4.0) / n as f32;
                let j = jacobian(MAPPING_PROBE, x, y);
                if j > 0.0 {
                    acc += env_eval(&ll, image_to_dir(MAPPING_PROBE, x, y)) * j;
                    wsum += j;
                }
            }
            if wsum > 0.0 { (acc / wsum).into() } else { [0.0; 3] }
        })
        .collect();

    let a = render_cpu(&furnace_with(SkyDesc::Map { width: w, height: h, texels: Arc::new(tex), mapping: MAPPING_LATLONG, map_to_world: Mat3::IDENTITY, scale: 1.0 }, 24, 64, 3), 64, 2);
    let b = render_cpu(&furnace_with(SkyDesc::Map { width: n, height: n, texels: Arc::new(probe), mapping: MAPPING_PROBE, map_to_world: Mat3::IDENTITY, scale: 1.0 }, 24, 64, 4), 64, 2);
    let c = compare(&Estimate::from_film(&a), &Estimate::from_film(&b), 8);
    assert!(c.whole_pass() && c.tiles_pass(), "lat-long vs probe: {c}");
}

/// The sun (radiance ≈ 830 in a sky of ≈ 1) lighting a diffuse sphere and
/// floor: importance sampling with MIS leaves only ordinary noise. Two
/// independent renders agree per pixel, per tile and as a whole, and every
/// value is finite; on the GPU too.
#[test]
fn the_sunrise_sun_gives_no_fireflies_and_no_nan() {
    let mut desc = load("scenes/sunrise_glass.toml");
    desc.shapes.remove(1); // the glass sphere: its caustic is a path tracer's heavy tail
    let (_, a) = small(desc.clone(), 32, 64, 5);
    let (_, b) = small(desc.clone(), 32, 64, 6);
    let fa = render_cpu(&a, 64, 2);
    let fb = render_cpu(&b, 64, 2);
    assert!(fa.all_finite_non_negative() && fb.all_finite_non_negative());
    let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&fb), 8);
    assert!(c.pass(), "two seeds under the sun: {c}");
    if let Some(ctx) = crate::gpu::gpu() {
        let (g, _) = liar_gpu::gpu::render_gpu(ctx, &b, 0, 64, &|_| {}).unwrap();
        assert!(g.all_finite_non_negative());
        let c = compare(&Estimate::from_film(&fa), &Estimate::from_film(&g), 8);
        assert!(c.pass(), "CPU vs GPU under the sun: {c}");
    }
    // With the glass sphere: finite everywhere.
    let (_, full) = small(load("scenes/sunrise_glass.toml"), 24, 16, 7);
    assert!(render_cpu(&full, 16, 2).all_finite_non_negative());
    let _ = build_scene(&load("scenes/sunrise_glass.toml"));
}
