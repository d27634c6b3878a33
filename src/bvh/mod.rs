//! BVH2 over triangles and spheres, built with obvhs (spatial pre-splits,
//! PLOC, reinsertion, leaf collapse) and flattened into [`BvhNode`]s. Traversal in `traverse.rs`
//! is the twin of `shaders/bvh/traverse.wgsl`.

pub mod bvh4;
pub mod bvh8;
pub mod cwbvh;
pub mod huge_pages;
mod near_stack;
mod two_level;
mod traverse;

use glam::{Vec3, Vec3A};
use obvhs::aabb::Aabb;
use obvhs::bvh2::leaf_collapser::collapse;
use obvhs::bvh2::reinsertion::ReinsertionOptimizer;
use obvhs::ploc::PlocBuilder;
use obvhs::splits::split_aabbs_preset;
use obvhs::BvhBuildParams;

use crate::layout::{BvhNode, Sphere, Triangle};

pub use two_level::{build_two_level, Levels};
pub(crate) use traverse::{box_entry, safe_inverse, Walk, BOX_MISS};
pub use traverse::{intersect_brute_force, intersect_bvh2, intersect_one, intersect_scene, occluded, Hit, BOX_EXIT_SCALE, BOX_TIE_SCALE, STACK_SIZE};

#[derive(Debug, Clone)]
pub struct Bvh {
    pub nodes: Vec<BvhNode>,
    /// Global primitive ids in leaf order: `< num_triangles` is a triangle,
    /// otherwise sphere `id - num_triangles`.
    pub prim_refs: Vec<u32>,
}

pub fn triangle_aabb(t: &Triangle) -> Aabb {
    let mut b = Aabb::from_point(Vec3A::from(t.p0));
    b.extend(Vec3A::from(t.p1));
    b.extend(Vec3A::from(t.p2));
    b
}

pub fn sphere_aabb(s: &Sphere) -> Aabb {
    let c = Vec3A::from(s.center);
    if s.flags & crate::layout::tags::FLAG_DISK != 0 {
        // A disk reaches r·√(1 − n_i²) along axis i; padded for rounding.
        let n = Vec3A::from(crate::geometry::sphere::disk_axis(s));
        let e = (Vec3A::ONE - n * n).max(Vec3A::ZERO).powf(0.5) * (s.radius * (1.0 + 1e-5)) + c.abs() * 1e-6;
        return Aabb::new(c - e, c + e);
    }
    Aabb::new(c - s.radius, c + s.radius)
}

/// Leaf size limit (measured on the Cornell box: small leaves win there).
pub const MAX_PRIMS_PER_LEAF: u32 = 2;

/// Builds the BVH: large triangles are first split into several tight boxes
/// (obvhs's spatial pre-splits, which matter for scenes of big quads such as
/// the Cornell box), sphere boxes are appended, then PLOC, reinsertion and
/// leaf collapse with obvhs's `very_slow_build` settings up to
/// [`THOROUGH_BUILD_PRIMS`] primitives, `slow_build` above.
/// Scenes up to this many primitives get obvhs's `very_slow_build` (five
/// times the reinsertion passes). Its tree is worth the time there: the
/// bunny's shadow rays test 1.53 leaves instead of 2.58 (the same hits,
/// 0.12 s more to build); ten million triangles would take 133 s to build
/// instead of 51.
pub const THOROUGH_BUILD_PRIMS: usize = 500_000;

pub fn build_bvh(triangles: &[Triangle], spheres: &[Sphere]) -> Bvh {
    let ids: Vec<u32> = (0..triangles.len() as u32).collect();
    let extra = spheres.iter().enumerate().map(|(i, s)| (sphere_aabb(s), (triangles.len() + i) as u32)).collect();
    build_bvh_over(triangles, &ids, extra)
}

/// [`build_bvh`] over the triangles `tri_ids` of `triangles` (pre-split)
/// and `extra` boxes with their primitive ids (spheres, instances).
pub fn build_bvh_over(triangles: &[Triangle], tri_ids: &[u32], extra: Vec<(Aabb, u32)>) -> Bvh {
    if tri_ids.is_empty() && extra.is_empty() {
        // Traversal checks for an empty primitive list before touching this.
        let empty = BvhNode { min: [0.0; 3], max: [0.0; 3], count: 0, first: 0 };
        return Bvh { nodes: vec![empty], prim_refs: Vec::new() };
    }
    let prims = tri_ids.len() + extra.len();
    let params = if prims <= THOROUGH_BUILD_PRIMS { BvhBuildParams::very_slow_build() } else { BvhBuildParams::slow_build() };
    // obvhs wants primitive ids 0..n: build on positions in this list, then
    // map back to the scene's ids (the same for a scene without instances).
    let global: Vec<u32> = tri_ids.iter().copied().chain(extra.iter().map(|e| e.1)).collect();
    let local = extra.into_iter().enumerate().map(|(k, (b, _))| (b, (tri_ids.len() + k) as u32)).collect();
    let local_tris: Vec<Triangle> = tri_ids.iter().map(|&i| triangles[i as usize]).collect();
    let ids: Vec<u32> = (0..tri_ids.len() as u32).collect();
    let mut bvh2 = build_bvh2_over(&local_tris, &ids, local, &params);
    collapse(&mut bvh2, MAX_PRIMS_PER_LEAF, params.collapse_traversal_cost);
    ReinsertionOptimizer::default().run(
        &mut bvh2,
        params.reinsertion_batch_ratio * params.post_collapse_reinsertion_batch_ratio_multiplier,
        None,
    );
    let nodes = bvh2
        .nodes
        .iter()
        .map(|n| BvhNode { min: n.aabb.min.into(), max: n.aabb.max.into(), count: n.prim_count, first: n.first_index })
        .collect();
    Bvh { nodes, prim_refs: bvh2.primitive_indices.iter().map(|&i| global[i as usize]).collect() }
}

/// Pre-split triangle boxes and sphere boxes → PLOC → reinsertion (shared by
/// the BVH2 and the CWBVH builds). Primitive ids are global (spheres after
/// triangles). Needs at least one primitive.
pub(crate) fn build_bvh2_presplit(triangles: &[Triangle], spheres: &[Sphere], params: &BvhBuildParams) -> obvhs::bvh2::Bvh2 {
    let ids: Vec<u32> = (0..triangles.len() as u32).collect();
    let extra = spheres.iter().enumerate().map(|(i, s)| (sphere_aabb(s), (triangles.len() + i) as u32)).collect();
    build_bvh2_over(triangles, &ids, extra, params)
}

fn build_bvh2_over(triangles: &[Triangle], tri_ids: &[u32], extra: Vec<(Aabb, u32)>, params: &BvhBuildParams) -> obvhs::bvh2::Bvh2 {
    let mut aabbs: Vec<Aabb> = tri_ids.iter().map(|&i| triangle_aabb(&triangles[i as usize])).collect();
    let mut indices: Vec<u32> = tri_ids.to_vec();
    if !tri_ids.is_empty() && params.pre_split {
        let tris: Vec<obvhs::triangle::Triangle> = triangles
            .iter()
            .map(|t| obvhs::triangle::Triangle { v0: t.p0.into(), v1: t.p1.into(), v2: t.p2.into() })
            .collect();
        let areas = aabbs.iter().map(|b| b.half_area());
        let largest = areas.clone().fold(0.0f32, f32::max);
        let avg = areas.sum::<f32>() / aabbs.len() as f32;
        if avg.is_finite() && largest.is_finite() {
            split_aabbs_preset(&mut aabbs, &mut indices, &tris, avg, largest);
        }
    }
    for (b, id) in extra {
        aabbs.push(b);
        indices.push(id);
    }
    let mut bvh2 = PlocBuilder::with_capacity(aabbs.len()).build(
        params.ploc_search_distance,
        &aabbs,
        indices,
        params.sort_precision,
        params.search_depth_threshold,
    );
    bvh2.uses_spatial_splits = params.pre_split;
    ReinsertionOptimizer::default().run(&mut bvh2, params.reinsertion_batch_ratio, None);
    bvh2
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
