//! Every struct uploaded to the GPU has the size and member offsets of its
//! WGSL twin (read from the composed shader with naga), and the WGSL tag
//! constants are generated from Rust.

use std::mem::{offset_of, size_of};

use liar_gpu::gpu::compose::{compose, validate, Features};
use liar_gpu::layout::*;

macro_rules! rust_layout {
    ($t:ty; $($f:ident),*) => {
        (stringify!($t), size_of::<$t>() as u32, vec![$((stringify!($f), offset_of!($t, $f) as u32)),*])
    };
}

#[test]
fn rust_structs_match_wgsl_structs() {
    check_layouts("integrator/path.wgsl", vec![
        rust_layout!(Triangle; p0, material, p1, light, p2, flags, n0, n1, n2, uv),
        rust_layout!(Sphere; center, radius, material, light, flags, axis),
        rust_layout!(Material; kind, medium, priority, textures, albedo, params, extra, tangent),
        rust_layout!(Light; emission, kind, prim, area, select_pdf, flags, position, cos_outer, direction, cos_inner),
        rust_layout!(BvhNode; min, count, max, first),
        rust_layout!(Portal; corner, cdf, edge1, area, edge2, total_area, normal, _pad),
        rust_layout!(Frame; cam_pos, cam_forward, cam_right, cam_up, sky, width, height, max_depth, seed,
            sample_start, sample_count, num_lights, sky_light, num_triangles, num_spheres, row_start, row_count, num_instances, instance_base, uv_base, num_csgs, csg_base, tri_shift, node_shift, film_row, num_media, media_base, camera_medium, texture_base, space_base, num_portals, portal_base, qmc_dims),
    ], &[
        // The stored forms, decoded in member order by triangle(), light(), ...
        ("TriangleWords", size_of::<Triangle>()),
        ("SphereWords", size_of::<Sphere>()),
        ("MaterialWords", size_of::<Material>()),
        ("LightWords", size_of::<Light>()),
        ("BvhNodeWords", size_of::<BvhNode>()),
    ]);
    check_layouts("integrator/photon/gather.wgsl", vec![
        rust_layout!(Photon; pos, id, power, dir, normal, neighbours),
        rust_layout!(GridRange; start_off, item_off, mask, inv_cell),
        rust_layout!(PhotonParams; scene_sphere, pass_index, paths, capacity, q, radius, caustic_radius, record_fraction,
            final_gather, num_caustic, num_global, build_grid, build_n, emit_base, guided, _pad1, caustic_k, grids),
    ], &[("PhotonWords", size_of::<Photon>())]);
}

/// The structs `rust` (size and member offsets) and the stored forms
/// `stored` (array stride) of the composed kernel against Rust.
fn check_layouts(kernel: &str, rust: Vec<(&str, u32, Vec<(&str, u32)>)>, stored: &[(&str, usize)]) {
    let wgsl = compose(kernel, &Features::all()).unwrap();
    let module = validate(&wgsl).unwrap();
    let mut layouter = naga::proc::Layouter::default();
    layouter.update(module.to_ctx()).unwrap();
    for (name, size, fields) in rust {
        let (handle, ty) = module
            .types
            .iter()
            .find(|(_, t)| t.name.as_deref() == Some(name))
            .unwrap_or_else(|| panic!("no WGSL struct {name}"));
        let naga::TypeInner::Struct { members, span } = &ty.inner else { panic!("{name} is not a struct") };
        assert_eq!(*span, size, "{name}: WGSL size {span}, Rust {size}");
        assert_eq!(layouter[handle].size, size, "{name}");
        // (vec3 members make a struct 16-aligned: its array stride must
        // still be the Rust size.)
        assert_eq!(layouter[handle].to_stride(), size, "{name}: WGSL array stride");
        let wgsl_fields: Vec<(&str, u32)> = members.iter().map(|m| (m.name.as_deref().unwrap_or("?"), m.offset)).collect();
        assert_eq!(wgsl_fields, fields, "{name}: (member, offset) differ");
    }
    for &(name, size) in stored {
        let (handle, _) = module.types.iter().find(|(_, t)| t.name.as_deref() == Some(name)).unwrap_or_else(|| panic!("no WGSL struct {name}"));
        assert_eq!(layouter[handle].to_stride() as usize, size, "{name}: WGSL stride, Rust size");
    }
}

#[test]
fn wgsl_tag_constants_come_from_rust() {
    let prelude = liar_gpu::gpu::compose::prelude();
    assert!(prelude.contains(&format!("const MATERIAL_DIFFUSE: u32 = {}u;", tags::MATERIAL_DIFFUSE)));
    assert!(prelude.contains(&format!("const NONE: u32 = {}u;", tags::NONE)));
    // No shader file defines a tag of its own.
    for (path, src) in liar_gpu::gpu::kernels::SOURCES {
        for c in ["MATERIAL_", "LIGHT_TRIANGLE", "LIGHT_SPHERE", "LIGHT_SKY", "FLAG_", "DIM_", "RR_DEPTH"] {
            assert!(!src.contains(&format!("const {c}")), "{path} defines {c}; it must come from the prelude");
        }
    }
}

/// The one constant a shader file keeps for itself (so that only kernels
/// with CSG change when it does) equals its CPU twin's.
#[test]
fn the_csg_pending_list_is_as_long_as_the_cpus() {
    let src = liar_gpu::gpu::kernels::SOURCES.iter().find(|(p, _)| p.ends_with("bvh/cwbvh.wgsl")).expect("cwbvh.wgsl").1;
    assert!(src.contains(&format!("const CSG_PENDING: u32 = {}u;", liar_gpu::bvh::cwbvh::CSG_PENDING)));
}

#[test]
fn the_grid_scan_block_is_as_large_as_the_hosts() {
    let src = liar_gpu::gpu::kernels::SOURCES.iter().find(|(p, _)| p.ends_with("photon/grid_build.wgsl")).expect("grid_build.wgsl").1;
    assert!(src.contains("const SCAN_BLOCK: u32 = SCAN_WG * SCAN_RUN;"));
    assert!(src.contains("const SCAN_WG: u32 = 256u;") && src.contains("const SCAN_RUN: u32 = 16u;"));
    assert_eq!(liar_gpu::gpu::photon_grid::SCAN_BLOCK, 256 * 16, "the host's SCAN_BLOCK is SCAN_WG * SCAN_RUN");
}
