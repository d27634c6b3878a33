//! Geometry robustness (TESTING.md §4): watertight edges and vertices, no
//! self-intersection of spawned rays at extreme scales.

use glam::{Mat3, Vec3};
use liar_gpu::bvh::intersect_scene;
use liar_gpu::geometry::ray::spawn_ray;
use liar_gpu::geometry::triangle::{intersect_triangle, ray_shear, triangle_normal, triangle_point};
use liar_gpu::geometry::Ray;
use liar_gpu::layout::{tags, Triangle};
use liar_gpu::rng::{rng_f32, rng_key};
use liar_gpu::sampling::uniform_sphere;
use liar_gpu::scene_data::build_scene;

use crate::common::*;

fn closed_mesh_scene(scale: f32) -> liar_gpu::scene_data::SceneData {
    // An octahedron-like closed mesh plus a rotated, scaled cube.
    let toml = format!(
        r#"
        [camera]
        position = [0, 0, 10]
        look_at = [0, 0, 0]
        resolution = [4, 4]
        [materials.m]
        type = "diffuse"
        [[shapes]]
        type = "cube"
        material = "m"
        transform = {{ scale = [{s}, {t}, {u}], rotate = {{ axis = [1, 2, 3], angle = 37 }} }}
        "#,
        s = scale,
        t = scale * 0.7,
        u = scale * 1.3
    );
    build_scene(&scene_from_str("closed.toml", &toml))
}

#[test]
fn rays_from_inside_aimed_at_vertices_and_edges_always_hit() {
    for scale in [1e-3f32, 1.0, 1e4] {
        let data = closed_mesh_scene(scale);
        let tris = &data.triangles;
        let mut targets = Vec::new();
        for t in tris {
            let p = [Vec3::from(t.p0), Vec3::from(t.p1), Vec3::from(t.p2)];
            targets.extend(p);
            for (a, b) in [(0, 1), (1, 2), (2, 0)] {
                for k in 1..8 {
                    targets.push(p[a].lerp(p[b], k as f32 / 8.0));
                }
            }
        }
        let mut misses = 0;
        for (i, target) in targets.iter().enumerate() {
            for j in 0..8u32 {
                let key = rng_key(1, i as u32, j);
                let o = (Vec3::new(rng_f32(key, 0), rng_f32(key, 1), rng_f32(key, 2)) - 0.5) * 0.5 * scale;
                let ray = Ray { origin: o, dir: (*target - o).normalize() };
                if intersect_scene(&data, &ray, f32::MAX).prim == tags::NONE {
                    let brute = liar_gpu::bvh::intersect_brute_force(&data, &ray, f32::MAX).prim != tags::NONE;
                    eprintln!("scale {scale}: ray at {target} escaped (brute force hits: {brute})");
                    misses += 1;
                }
            }
        }
        assert_eq!(misses, 0, "scale {scale}: {misses} of {} rays escaped the closed mesh", targets.len() * 8);
    }
}

#[test]
fn spawned_rays_never_hit_their_own_triangle() {
    // 1000 random triangles spanning 1e-8 … 1e8, 1000 rays spawned from each.
    let mut self_hits = 0;
    for i in 0..1000u32 {
        let key = rng_key(7, i, 0);
        let scale = 10f32.powf(-8.0 + 16.0 * rng_f32(key, 0));
        let centre = (Vec3::new(rng_f32(key, 1), rng_f32(key, 2), rng_f32(key, 3)) - 0.5) * scale * 4.0;
        let rot = Mat3::from_axis_angle(uniform_sphere(rng_f32(key, 4), rng_f32(key, 5)), rng_f32(key, 6) * 6.28);
        let p = |k: u32| centre + rot * (uniform_sphere(rng_f32(key, 10 + 2 * k), rng_f32(key, 11 + 2 * k)) * scale);
        let tri = Triangle { p0: p(0).into(), p1: p(1).into(), p2: p(2).into(), ..Default::default() };
        let n = triangle_normal(&tri);
        if !n.is_finite() {
            continue;
        }
        // As a scene of this one triangle would have it.
        let offset_scale = liar_gpu::geometry::ray::ray_offset_scale(p(0).abs().max(p(1).abs()).max(p(2).abs()).max_element());
        for j in 0..1000u32 {
            let k = rng_key(8, i, j);
            let (b1, b2) = liar_gpu::sampling::uniform_triangle(rng_f32(k, 0), rng_f32(k, 1));
            let x = triangle_point(&tri, b1, b2);
            let d = uniform_sphere(rng_f32(k, 2), rng_f32(k, 3));
            let ray = spawn_ray(x, n, d, offset_scale);
            if intersect_triangle(&tri, &ray, &ray_shear(ray.dir), f32::MAX).is_some() {
                self_hits += 1;
            }
        }
    }
    assert_eq!(self_hits, 0, "{self_hits} spawned rays hit the triangle they left");
}

#[test]
fn spawned_rays_never_hit_their_own_sphere() {
    let mut self_hits = 0;
    for i in 0..200u32 {
        let key = rng_key(9, i, 0);
        let radius = 10f32.powf(-6.0 + 12.0 * rng_f32(key, 0));
        let c = (Vec3::new(rng_f32(key, 1), rng_f32(key, 2), rng_f32(key, 3)) - 0.5) * radius * 10.0;
        let s = liar_gpu::layout::Sphere { center: c.into(), radius, ..Default::default() };
        let offset_scale = liar_gpu::geometry::ray::ray_offset_scale(c.abs().max_element() + radius);
        for j in 0..500u32 {
            let k = rng_key(10, i, j);
            let raw = c + uniform_sphere(rng_f32(k, 0), rng_f32(k, 1)) * radius;
            let (n, x) = liar_gpu::geometry::sphere::sphere_normal_and_point(&s, raw);
            // Leave to the outside (reflection) only: towards the inside the
            // sphere is legitimately hit again on its far side.
            let mut d = uniform_sphere(rng_f32(k, 2), rng_f32(k, 3));
            if d.dot(n) < 0.0 {
                d = -d;
            }
            let ray = spawn_ray(x, n, d, offset_scale);
            if liar_gpu::geometry::sphere::intersect_sphere(&s, &ray, f32::MAX).is_some() {
                self_hits += 1;
            }
        }
    }
    assert_eq!(self_hits, 0, "{self_hits} spawned rays hit the sphere they left");
}
