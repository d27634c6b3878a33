//! GPU-shaped data: every struct here is `#[repr(C)]` + `Pod`, uploaded as is,
//! and has a WGSL twin of the same name in `shaders/shared/types.wgsl`.
//! `tests/layout.rs` parses the WGSL with naga and checks that sizes and member
//! offsets agree. No `vec3` in storage structs: 3-vectors are `[f32; 3]` ↔
//! `array<f32, 3>` (align 4), so Rust and WGSL layouts are identical by
//! construction.

use bytemuck::{Pod, Zeroable};

/// Tag values shared with WGSL (`shaders/shared/types.wgsl` has the same
/// constants; a test compares them).
pub mod tags {
    pub const MATERIAL_DIFFUSE: u32 = 0;
    pub const MATERIAL_MIRROR: u32 = 1;
    pub const MATERIAL_DIELECTRIC: u32 = 2;

    pub const LIGHT_TRIANGLE: u32 = 0;
    pub const LIGHT_SPHERE: u32 = 1;
    pub const LIGHT_SKY: u32 = 2;

    /// Primitive flag: flip the geometric normal.
    pub const FLAG_FLIP_NORMAL: u32 = 1;
    /// "No light / no primitive".
    pub const NONE: u32 = u32::MAX;
}

/// One triangle in world space. Geometric normal: `(p1 - p0) × (p2 - p0)`,
/// negated when `flags & FLAG_FLIP_NORMAL`.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Triangle {
    pub p0: [f32; 3],
    /// Index into the material array.
    pub material: u32,
    pub p1: [f32; 3],
    /// Index into the light array, or `tags::NONE`.
    pub light: u32,
    pub p2: [f32; 3],
    pub flags: u32,
}

/// An analytic sphere; geometric normal points outward unless flipped.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Sphere {
    pub center: [f32; 3],
    pub radius: f32,
    pub material: u32,
    pub light: u32,
    pub flags: u32,
    pub _pad: u32,
}

/// A material record, dispatched on `kind` (`tags::MATERIAL_*`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Material {
    pub kind: u32,
    pub _pad: [u32; 3],
    /// Linear RGB reflectance (diffuse albedo, mirror reflectance); `w` unused.
    pub albedo: [f32; 4],
    /// Kind-specific parameters: dielectric `[ior inside, ior outside, 0, 0]`.
    pub params: [f32; 4],
}

/// An emitter: an emissive triangle or sphere, or the sky.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    /// Emitted radiance, linear RGB (W·m⁻²·sr⁻¹ per channel).
    pub emission: [f32; 3],
    /// `tags::LIGHT_*`.
    pub kind: u32,
    /// Index of the triangle or sphere (unused for the sky).
    pub prim: u32,
    /// Surface area in world units² (unused for the sky).
    pub area: f32,
    /// Probability that light sampling picks this light.
    pub select_pdf: f32,
    pub _pad: u32,
}

/// A BVH2 node (32 bytes). Leaf when `count > 0`: primitives
/// `prim_refs[first .. first + count]`. Inner otherwise: children at `first`
/// and `first + 1`. Node 0 is the root.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct BvhNode {
    pub min: [f32; 3],
    pub count: u32,
    pub max: [f32; 3],
    pub first: u32,
}

/// Per-frame constants (a uniform buffer: only 16-byte vectors and scalars).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Frame {
    /// Camera position; `w` unused.
    pub cam_pos: [f32; 4],
    /// Unit view direction.
    pub cam_forward: [f32; 4],
    /// Image-right, scaled so that the right image edge is `forward + right`.
    pub cam_right: [f32; 4],
    /// Image-up, scaled so that the top image edge is `forward + up`.
    pub cam_up: [f32; 4],
    /// Sky radiance; `w` = 1 when the scene has a sky.
    pub sky: [f32; 4],
    pub width: u32,
    pub height: u32,
    pub max_depth: u32,
    pub seed: u32,
    /// First sample index of this dispatch, and how many samples it takes.
    pub sample_start: u32,
    pub sample_count: u32,
    pub num_lights: u32,
    /// Light index of the sky, or `tags::NONE`.
    pub sky_light: u32,
    /// Number of triangles: primitive ids below this are triangles, the rest spheres.
    pub num_triangles: u32,
    pub num_spheres: u32,
    /// The rows this dispatch covers: `row_start .. row_start + row_count`
    /// (the path kernel splits large images into bands).
    pub row_start: u32,
    pub row_count: u32,
}

const _: () = {
    assert!(std::mem::size_of::<Triangle>() == 48);
    assert!(std::mem::size_of::<Sphere>() == 32);
    assert!(std::mem::size_of::<Material>() == 48);
    assert!(std::mem::size_of::<Light>() == 32);
    assert!(std::mem::size_of::<BvhNode>() == 32);
    assert!(std::mem::size_of::<Frame>() == 128);
};
