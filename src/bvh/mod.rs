//! BVH2 over triangles and spheres, built with obvhs (PLOC + reinsertion +
//! leaf collapse) and flattened into [`BvhNode`]s. Traversal in `traverse.rs`
//! is the twin of `shaders/bvh/traverse.wgsl`.

mod traverse;

use std::time::Duration;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::{BvhBuildParams, Boundable};

use crate::layout::{BvhNode, Sphere, Triangle};

pub use traverse::{intersect_brute_force, intersect_scene, occluded, Hit};

#[derive(Debug, Clone)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    /// Global primitive ids in leaf order: `< num_triangles` is a triangle,
    /// otherwise sphere `id - num_triangles`.
    pub prim_refs: Vec<u32>,
}

struct PrimBox(Aabb);

impl Boundable for PrimBox {
    fn aabb(&self) -> Aabb {
        self.0
    }
}

pub fn triangle_aabb(t: &Triangle) -> Aabb {
    let mut b = Aabb::from_point(Vec3A::from(t.p0));
    b.extend(Vec3A::from(t.p1));
    b.extend(Vec3A::from(t.p2));
    b
}

pub fn sphere_aabb(s: &Sphere) -> Aabb {
    let c = Vec3A::from(s.center);
    Aabb::new(c - s.radius, c + s.radius)
}

/// Builds the BVH (obvhs's `medium_build` preset, at most 4 primitives a leaf).
pub fn build_bvh(triangles: &[Triangle], spheres: &[Sphere]) -> Bvh {
    let boxes: Vec<PrimBox> =
        triangles.iter().map(|t| PrimBox(triangle_aabb(t))).chain(spheres.iter().map(|s| PrimBox(sphere_aabb(s)))).collect();
    if boxes.is_empty() {
        // An inverted box that no ray hits.
        let empty = BvhNode { min: [f32::MAX; 3], max: [f32::MIN; 3], count: 0, first: 0 };
        return Bvh { nodes: vec![empty], prim_refs: Vec::new() };
    }
    let mut params = BvhBuildParams::medium_build();
    params.max_prims_per_leaf = 4;
    let mut build_time = Duration::ZERO;
    let bvh2 = obvhs::bvh2::builder::build_bvh2(&boxes, params, &mut build_time);
    let nodes = bvh2
        .nodes
        .iter()
        .map(|n| BvhNode { min: n.aabb.min.into(), max: n.aabb.max.into(), count: n.prim_count, first: n.first_index })
        .collect();
    Bvh { nodes, prim_refs: bvh2.primitive_indices.clone() }
}

impl Bvh {
    /// Radius of a sphere about the scene-box centre that holds the scene.
    pub fn bounds_radius(&self) -> f32 {
        let n = &self.nodes[0];
        if self.prim_refs.is_empty() {
            return 0.0;
        }
        0.5 * (Vec3::from(n.max) - Vec3::from(n.min)).length()
    }
}
