//! The adaptive caustic radius (`[photons] caustic_neighbours`,
//! `estimate::caustic_radius`) on a known caustic: photons spread evenly
//! over a disk of radius R on a floor, irradiance N Φ / (π R²) inside and
//! none outside. It is sharper than the fixed radius where photons are
//! dense, and it never leaks: not onto a wall standing at the caustic's
//! edge (the normal test), not onto a plate 1 cm above the floor (the
//! tangent-plane bound), where the fixed radius does.

use glam::Vec3;
use liar_gpu::integrator::photon::estimate::{caustic_irradiance, caustic_radius};
use liar_gpu::integrator::photon::grid::PhotonGrid;
use liar_gpu::layout::Photon;
use liar_gpu::rng::{rng_f32, rng_key};

const N: u32 = 4000;
const R: f32 = 0.05;
const POWER: f32 = 1e-3;
const RC: f32 = 0.1;

fn disk_caustic() -> PhotonGrid {
    let photons: Vec<Photon> = (0..N)
        .map(|i| {
            let k = rng_key(31, i, 0);
            let (r, phi) = (R * rng_f32(k, 0).sqrt(), 2.0 * std::f32::consts::PI * rng_f32(k, 1));
            Photon { pos: [r * phi.cos(), 0.0, r * phi.sin()], id: i, power: [POWER; 3], normal: [0.0, 1.0, 0.0], ..Default::default() }
        })
        .collect();
    PhotonGrid::build(&photons, RC)
}

#[test]
fn the_adaptive_radius_is_sharper_inside_a_dense_caustic() {
    let g = disk_caustic();
    let truth = N as f32 * POWER / (std::f32::consts::PI * R * R);
    let up = Vec3::Y;
    let r = caustic_radius(&g, Vec3::ZERO, up, RC, 16);
    assert!(r < RC / 4.0, "the radius did not adapt: {r}");
    // Mean over points well inside the disk (the adaptive radius stays inside it).
    let pts: Vec<Vec3> = (0..64).map(|i| { let k = rng_key(32, i, 0); Vec3::new((rng_f32(k, 0) - 0.5) * R, 0.0, (rng_f32(k, 1) - 0.5) * R) }).collect();
    let mean = |k: u32| pts.iter().map(|&x| caustic_irradiance(&g, x, up, RC, k).x).sum::<f32>() / pts.len() as f32;
    let (fixed, adaptive) = (mean(0), mean(16));
    eprintln!("disk caustic: truth {truth:.1}, fixed radius {fixed:.1} ({:+.1} %), adaptive {adaptive:.1} ({:+.1} %), r = {r:.4}", 100.0 * (fixed / truth - 1.0), 100.0 * (adaptive / truth - 1.0));
    assert!((adaptive / truth - 1.0).abs() < 0.05, "adaptive {adaptive} vs {truth}");
    assert!(fixed < 0.8 * truth, "the fixed radius was expected to blur the disk: {fixed} vs {truth}");
}

#[test]
fn the_adaptive_radius_does_not_leak_onto_a_wall_or_a_plate() {
    let g = disk_caustic();
    // A wall at the disk's edge, facing the caustic.
    for k in [0, 16] {
        let e = caustic_irradiance(&g, Vec3::new(R + 0.005, 0.01, 0.0), -Vec3::X, RC, k);
        assert_eq!(e, Vec3::ZERO, "k = {k}: the caustic leaked onto the wall");
    }
    // A plate 1 cm above the floor, over the caustic.
    let plate = Vec3::new(0.0, 0.01, 0.0);
    let fixed = caustic_irradiance(&g, plate, Vec3::Y, RC, 0);
    let adaptive = caustic_irradiance(&g, plate, Vec3::Y, RC, 16);
    eprintln!("plate 1 cm above: fixed {:.2}, adaptive {:.2}", fixed.x, adaptive.x);
    assert!(fixed.x > 0.0, "the fixed radius was expected to leak here");
    assert_eq!(adaptive, Vec3::ZERO, "the adaptive radius leaked onto the plate");
}

/// Photons spread evenly over a 1 × 1 floor, about `per_disk` within the
/// caustic radius of a point: the adaptive lookup (round or, where the few
/// photons it finds happen to lie along a line, elliptic) stays unbiased.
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
        let g = PhotonGrid::build(&photons, RC_S);
        let truth = n as f32 * POWER;
        let m = 20_000u32;
        let (mut fixed, mut adaptive) = (0.0f64, 0.0f64);
        for i in 0..m {
            let k = rng_key(42, i, 0);
            let x = Vec3::new(0.8 * (rng_f32(k, 0) - 0.5), 0.0, 0.8 * (rng_f32(k, 1) - 0.5));
            fixed += caustic_irradiance(&g, x, Vec3::Y, RC_S, 0).x as f64;
            adaptive += caustic_irradiance(&g, x, Vec3::Y, RC_S, 16).x as f64;
        }
        let (fixed, adaptive) = (fixed / m as f64 / truth as f64, adaptive / m as f64 / truth as f64);
        eprintln!("{per_disk} photons within rc: fixed {:+.2} %, adaptive {:+.2} %", 100.0 * (fixed - 1.0), 100.0 * (adaptive - 1.0));
        assert!((fixed - 1.0).abs() < 0.01, "fixed radius: {fixed}");
        assert!((adaptive - 1.0).abs() < 0.02, "adaptive radius: {adaptive}");
    }
}
