//! The adaptive caustic radius (`[photons] caustic_neighbours`: every
//! caustic photon at its own radius, `estimate::photon_radius`) on known
//! caustics: photons spread evenly over a disk of radius R on a floor,
//! irradiance N Φ / (π R²) inside and none outside, and a dense caustic's
//! edge on a dim one. It is sharper than the fixed radius where photons
//! are dense, it keeps an edge's photons on their side, and it never leaks:
//! not onto a wall standing at the caustic's edge (the normal test), not
//! onto a plate 1 cm above the floor (the tangent-plane bound), where the
//! fixed radius does.

use glam::Vec3;
use liar_gpu::integrator::photon::estimate::{caustic_irradiance, count_caustic_neighbours, photon_radius};
use liar_gpu::integrator::photon::grid::PhotonGrid;
use liar_gpu::layout::Photon;
use liar_gpu::rng::{rng_f32, rng_key};

const N: u32 = 4000;
const R: f32 = 0.05;
const POWER: f32 = 1e-3;
const RC: f32 = 0.1;
const K: u32 = 16;

/// The grid of `photons` at radius `rc`, with their neighbour counts for k = K.
fn caustic_grid(photons: &[Photon], rc: f32) -> PhotonGrid {
    let mut g = PhotonGrid::build(photons, rc);
    count_caustic_neighbours(&mut g, rc, K);
    g
}

fn disk_caustic() -> PhotonGrid {
    let photons: Vec<Photon> = (0..N)
        .map(|i| {
            let k = rng_key(31, i, 0);
            let (r, phi) = (R * rng_f32(k, 0).sqrt(), 2.0 * std::f32::consts::PI * rng_f32(k, 1));
            Photon { pos: [r * phi.cos(), 0.0, r * phi.sin()], id: i, power: [POWER; 3], normal: [0.0, 1.0, 0.0], ..Default::default() }
        })
        .collect();
    caustic_grid(&photons, RC)
}

#[test]
fn the_adaptive_radius_is_sharper_inside_a_dense_caustic() {
    let g = disk_caustic();
    let truth = N as f32 * POWER / (std::f32::consts::PI * R * R);
    let up = Vec3::Y;
    // The photons near the disk's centre.
    let centre = g.items.iter().filter(|p| Vec3::from(p.pos).length() < R / 4.0).map(|p| photon_radius(RC, K, p.neighbours));
    let r = centre.fold(0.0f32, f32::max);
    assert!(r > 0.0 && r < RC / 4.0, "the radius did not adapt: {r}");
    // Mean over points well inside the disk (the adaptive radius stays inside it).
    let pts: Vec<Vec3> = (0..64).map(|i| { let k = rng_key(32, i, 0); Vec3::new((rng_f32(k, 0) - 0.5) * R, 0.0, (rng_f32(k, 1) - 0.5) * R) }).collect();
    let mean = |k: u32| pts.iter().map(|&x| caustic_irradiance(&g, x, up, RC, k).x).sum::<f32>() / pts.len() as f32;
    let (fixed, adaptive) = (mean(0), mean(K));
    eprintln!("disk caustic: truth {truth:.1}, fixed radius {fixed:.1} ({:+.1} %), adaptive {adaptive:.1} ({:+.1} %), r = {r:.4}", 100.0 * (fixed / truth - 1.0), 100.0 * (adaptive / truth - 1.0));
    assert!((adaptive / truth - 1.0).abs() < 0.05, "adaptive {adaptive} vs {truth}");
    assert!(fixed < 0.8 * truth, "the fixed radius was expected to blur the disk: {fixed} vs {truth}");
}

#[test]
fn the_adaptive_radius_does_not_leak_onto_a_wall_or_a_plate() {
    let g = disk_caustic();
    // A wall at the disk's edge, facing the caustic.
    for k in [0, K] {
        let e = caustic_irradiance(&g, Vec3::new(R + 0.005, 0.01, 0.0), -Vec3::X, RC, k);
        assert_eq!(e, Vec3::ZERO, "k = {k}: the caustic leaked onto the wall");
    }
    // A plate 1 cm above the floor, over the caustic.
    let plate = Vec3::new(0.0, 0.01, 0.0);
    let fixed = caustic_irradiance(&g, plate, Vec3::Y, RC, 0);
    let adaptive = caustic_irradiance(&g, plate, Vec3::Y, RC, K);
    eprintln!("plate 1 cm above: fixed {:.2}, adaptive {:.2}", fixed.x, adaptive.x);
    assert!(fixed.x > 0.0, "the fixed radius was expected to leak here");
    assert_eq!(adaptive, Vec3::ZERO, "the adaptive radius leaked onto the plate");
}

/// Photons spread evenly over a 1 × 1 floor, about `per_disk` within the
/// caustic radius of a point: the adaptive estimate stays unbiased.
#[test]
fn a_sparse_even_caustic_stays_unbiased() {
    const RC_S: f32 = 0.02;
    for per_disk in [3.0f32, 6.0, 12.0, 40.0] {
        let n = (per_disk / (std::f32::consts::PI * RC_S * RC_S)) as u32;
        let photons: Vec<Photon> = (0..n)
            .map(|i| {
                let k = rng_key(41, i, 0);
                Photon { pos: [rng_f32(k, 0) - 0.5, 0.0, rng_f32(k, 1) - 0.5], id: i, power: [POWER; 3], normal: [0.0, 1.0, 0.0], ..Default::default() }
            })
            .collect();
        let g = caustic_grid(&photons, RC_S);
        let truth = n as f32 * POWER;
        let m = 20_000u32;
        let (mut fixed, mut adaptive) = (0.0f64, 0.0f64);
        for i in 0..m {
            let k = rng_key(42, i, 0);
            let x = Vec3::new(0.8 * (rng_f32(k, 0) - 0.5), 0.0, 0.8 * (rng_f32(k, 1) - 0.5));
            fixed += caustic_irradiance(&g, x, Vec3::Y, RC_S, 0).x as f64;
            adaptive += caustic_irradiance(&g, x, Vec3::Y, RC_S, K).x as f64;
        }
        let (fixed, adaptive) = (fixed / m as f64 / truth as f64, adaptive / m as f64 / truth as f64);
        eprintln!("{per_disk} photons within rc: fixed {:+.2} %, adaptive {:+.2} %", 100.0 * (fixed - 1.0), 100.0 * (adaptive - 1.0));
        assert!((fixed - 1.0).abs() < 0.01, "fixed radius: {fixed}");
        assert!((adaptive - 1.0).abs() < 0.02, "adaptive radius: {adaptive}");
    }
}

/// A caustic's sharp edge: photons 15× as dense as the dim caustic around
/// them fill the half-plane x < 0 (64 within rc of a photon inside it, 4k).
/// On the dim side, 0.4 rc to 0.75 rc from the edge, a query's rc-disk
/// holds few of them, so a radius chosen from the density around the query
/// (the balloon estimate) stays wide there and reaches into the edge's
/// light. Each photon at its own radius (≈ 0.7 rc at the edge, smaller
/// inside) keeps the dense photons where they are: the band reads the dim
/// caustic's irradiance (measured +8 %, bound 25 %), where the balloon
/// reads 2.02× and the fixed radius 2.18× (the test asserts > 1.5×).
#[test]
fn a_caustic_edge_does_not_bleed_onto_the_dim_floor_beside_it() {
    const RC_E: f32 = 0.03;
    const LEN: f32 = 5.0;
    let density = 64.0 / (std::f32::consts::PI * RC_E * RC_E);
    let (dense, dim) = ((density * 0.25 * LEN) as u32, (density / 15.0 * 0.5 * LEN) as u32);
    let photons: Vec<Photon> = (0..dense + dim)
        .map(|i| {
            let k = rng_key(51, i, 0);
            let (u, v) = (rng_f32(k, 0), LEN * (rng_f32(k, 1) - 0.5));
            let x = if i < dense { -0.25 * u } else { 0.5 * u - 0.25 };
            Photon { pos: [x, 0.0, v], id: i, power: [POWER; 3], normal: [0.0, 1.0, 0.0], ..Default::default() }
        })
        .collect();
    let g = caustic_grid(&photons, RC_E);
    let truth = density / 15.0 * POWER;
    let queries: Vec<Vec3> = (0..8000)
        .map(|i| {
            let q = rng_key(52, i, 0);
            Vec3::new(RC_E * (0.4 + 0.35 * rng_f32(q, 0)), 0.0, (LEN - 4.0 * RC_E) * (rng_f32(q, 1) - 0.5))
        })
        .collect();
    let mean = |e: &dyn Fn(Vec3) -> f32| queries.iter().map(|&x| e(x) as f64).sum::<f64>() / queries.len() as f64 / truth as f64;
    let fixed = mean(&|x| caustic_irradiance(&g, x, Vec3::Y, RC_E, 0).x);
    let adaptive = mean(&|x| caustic_irradiance(&g, x, Vec3::Y, RC_E, K).x);
    // The balloon estimate: one cone radius from the count within rc around the query.
    let balloon = mean(&|x| {
        let mut count = 0;
        g.for_each_near(x, RC_E, |_, _| count += 1);
        let r = photon_radius(RC_E, K, count);
        let mut e = 0.0;
        g.for_each_near(x, r, |p, d2| e += p.power[0] * 3.0 * (1.0 - d2.sqrt() / r) / (std::f32::consts::PI * r * r));
        e
    });
    eprintln!("beside a caustic's edge: fixed radius {fixed:.2}×, balloon {balloon:.2}×, own radii {adaptive:.2}× the dim caustic's irradiance");
    assert!(balloon > 1.5 && fixed > 1.5, "the balloon and the fixed radius were expected to bleed here: {balloon}, {fixed}");
    assert!((adaptive - 1.0).abs() < 0.25, "the caustic's edge bled onto the floor beside it: {adaptive}× the truth");
}

/// The adaptive radius's cap is the pass's progressive radius r (photons
/// shrink their radius where the caustic is dense); the fixed caustic
/// radius is r/√Q.
#[test]
fn the_adaptive_radius_is_capped_by_the_progressive_radius() {
    use liar_gpu::cpu::photon::pass_params;
    use liar_gpu::integrator::photon::PhotonSettings;
    let (_, scene) = crate::common::small(crate::common::load("scenes/cornell_glass.toml"), 16, 1, 1);
    for pass in [0, 3] {
        let s = PhotonSettings { caustic_quality: 4.0, ..Default::default() };
        let adaptive = pass_params(&scene, &PhotonSettings { caustic_neighbours: K, ..s }, pass);
        let fixed = pass_params(&scene, &PhotonSettings { caustic_neighbours: 0, ..s }, pass);
        assert_eq!((adaptive.radius, adaptive.caustic_radius), (fixed.radius, fixed.radius), "pass {pass}");
        assert_eq!(fixed.caustic_radius, fixed.radius / 2.0, "pass {pass}: the fixed radius is r/√Q");
    }
}
