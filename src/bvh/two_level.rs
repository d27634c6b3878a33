//! Instancing: a bottom-level BVH2 per object over its triangles in object
//! space, and a top-level BVH2 over the world's own primitives and one box
//! per instance (the object's root box carried to world space). All levels
//! share the scene's node and reference arrays: the bottom levels follow
//! the top level, their indices offset, so both backends bind them as one
//! BVH. A top-level leaf reference of `num_triangles + num_spheres + k` is
//! instance k (`traverse.rs` and `shaders/bvh/traverse.wgsl` walk into it).

use glam::{Mat4, Vec3, Vec3A};
use obvhs::aabb::Aabb;

use super::{build_bvh_over, sphere_aabb, Bvh};
use crate::layout::{Instance, Sphere, Triangle};

/// What the two-level build takes: the scene's triangles (the world's
/// below `world_triangles`), spheres (the world's below `world_spheres`),
/// each object's triangle range, the instances as (object,
/// object-to-world), and the CSG solids: their meshes' triangle ranges
/// (world space, each its own bottom level) and one box per solid.
pub struct Levels<'a> {
    pub triangles: &'a [Triangle],
    pub world_triangles: u32,
    pub spheres: &'a [Sphere],
    pub world_spheres: u32,
    pub objects: &'a [(u32, u32)],
    pub placed: &'a [(u32, Mat4)],
    pub csg_meshes: &'a [(u32, u32)],
    pub csg_boxes: &'a [Aabb],
}

/// The scene's BVH, its instance records, and the BVH root of each CSG
/// mesh. Top-level references: primitives, then `nprims + k` for instance
/// k, then `nprims + instances + c` for CSG solid c.
pub fn build_two_level(l: &Levels) -> (Bvh, Vec<Instance>, Vec<u32>) {
    let (triangles, spheres, placed) = (l.triangles, l.spheres, l.placed);
    if l.world_triangles == 0 && l.world_spheres == 0 && placed.is_empty() && l.csg_boxes.is_empty() {
        // Nothing placed: the empty BVH (unused objects are left out).
        return (build_bvh_over(triangles, &[], Vec::new()), Vec::new(), Vec::new());
    }
    let bottom = |&(first, count): &(u32, u32)| {
        let ids: Vec<u32> = (first..first + count).collect();
        build_bvh_over(triangles, &ids, Vec::new())
    };
    let bottoms: Vec<Bvh> = l.objects.iter().map(bottom).collect();
    let csg_bottoms: Vec<Bvh> = l.csg_meshes.iter().map(bottom).collect();
    let nprims = (triangles.len() + spheres.len()) as u32;
    let world: Vec<u32> = (0..l.world_triangles).collect();
    let mut extra: Vec<(Aabb, u32)> = spheres[..l.world_spheres as usize].iter().enumerate().map(|(i, s)| (sphere_aabb(s), (triangles.len() + i) as u32)).collect();
    for (k, (object, m)) in placed.iter().enumerate() {
        let root = &bottoms[*object as usize].nodes[0];
        extra.push((world_box(m, Vec3::from(root.min), Vec3::from(root.max)), nprims + k as u32));
    }
    for (c, b) in l.csg_boxes.iter().enumerate() {
        extra.push((*b, nprims + (placed.len() + c) as u32));
    }
    let mut bvh = build_bvh_over(triangles, &world, extra);
    let roots: Vec<u32> = bottoms.iter().map(|b| append(&mut bvh, b)).collect();
    let csg_roots: Vec<u32> = csg_bottoms.iter().map(|b| append(&mut bvh, b)).collect();
    let rows = |m: &Mat4| {
        let r = |i: usize| m.row(i).to_array();
        [r(0), r(1), r(2)]
    };
    let instances = placed
        .iter()
        .map(|(object, m)| Instance { to_object: rows(&m.inverse()), to_world: rows(m), root: roots[*object as usize], object: *object, _pad: [0; 2] })
        .collect();
    (bvh, instances, csg_roots)
}

/// The boxes of the top level's references after the primitives: each
/// instance's (its object's root box carried to world space, as the top
/// level was built over), then each CSG tree's.
pub(crate) fn top_ref_boxes(bvh: &Bvh, instances: &[Instance], csgs: &[crate::layout::Csg]) -> Vec<Aabb> {
    let placed = instances.iter().map(|i| {
        let r = |k: usize| glam::Vec4::from(i.to_world[k]);
        let m = Mat4::from_cols(r(0), r(1), r(2), glam::Vec4::W).transpose();
        let root = &bvh.nodes[i.root as usize];
        world_box(&m, Vec3::from(root.min), Vec3::from(root.max))
    });
    placed.chain(csgs.iter().map(|c| Aabb::new(Vec3A::from(c.lo), Vec3A::from(c.hi)))).collect()
}

/// The world box of an object box under `m`: its eight corners carried
/// over, padded by a relative 1e-6 for the rounding of the transform (the
/// box only culls; primitives are tested exactly in object space).
fn world_box(m: &Mat4, lo: Vec3, hi: Vec3) -> Aabb {
    let mut b = Aabb::empty();
    for k in 0..8 {
        let c = Vec3::new(if k & 1 == 0 { lo.x } else { hi.x }, if k & 2 == 0 { lo.y } else { hi.y }, if k & 4 == 0 { lo.z } else { hi.z });
        b.extend(Vec3A::from(m.transform_point3(c)));
    }
    let pad = (b.max - b.min).max_element().max(b.max.abs().max_element()) * 1e-6;
    Aabb::new(b.min - pad, b.max + pad)
}

/// Appends `src`'s nodes and references to `dst` (indices offset) and
/// returns the index of its root there.
fn append(dst: &mut Bvh, src: &Bvh) -> u32 {
    let (node_off, ref_off) = (dst.nodes.len() as u32, dst.prim_refs.len() as u32);
    dst.nodes.extend(src.nodes.iter().map(|n| {
        let mut n = *n;
        n.first += if n.count > 0 { ref_off } else { node_off };
        n
    }));
    dst.prim_refs.extend_from_slice(&src.prim_refs);
    node_off
}
