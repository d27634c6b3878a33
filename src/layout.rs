//! GPU-shaped data: every struct here is `#[repr(C)]` + `Pod`, uploaded as is,
//! and has a WGSL twin of the same name in `shaders/shared/types.wgsl`.
//! `tests/suite/layout.rs` parses the WGSL with naga and checks that sizes,
//! member offsets and array strides agree. No glam `Vec3` here: 3-vectors
//! are `[f32; 3]`, each followed by a 4-byte member at 12 mod 16, so that
//! WGSL's `vec3<f32>` (align 16) lands on the same offsets. WGSL stores the
//! most-read structs as vec4 words of these bytes (`TriangleWords`, …).

use bytemuck::{Pod, Zeroable};

/// Tag values shared with WGSL (`shaders/shared/types.wgsl` has the same
/// constants; a test compares them).
pub mod tags {
    pub const MATERIAL_DIFFUSE: u32 = 0;
    pub const MATERIAL_MIRROR: u32 = 1;
    pub const MATERIAL_DIELECTRIC: u32 = 2;
    pub const MATERIAL_CONDUCTOR: u32 = 3;
    pub const MATERIAL_THIN_DIELECTRIC: u32 = 4;
    pub const MATERIAL_PLASTIC: u32 = 5;
    pub const MATERIAL_ASHIKHMIN_SHIRLEY: u32 = 6;

    pub const LIGHT_TRIANGLE: u32 = 0;
    pub const LIGHT_SPHERE: u32 = 1;
    pub const LIGHT_SKY: u32 = 2;
    pub const LIGHT_POINT: u32 = 3;
    pub const LIGHT_SPOT: u32 = 4;
    pub const LIGHT_DIRECTIONAL: u32 = 5;
    /// An analytic disk (a `Sphere` record with `FLAG_DISK`).
    pub const LIGHT_DISK: u32 = 6;
    /// `Light::flags`: an area light emitting on both sides.
    pub const LIGHT_TWO_SIDED: u32 = 1;
    /// A spot whose edge falls linearly in angle (Mitsuba 3's), not smoothly in cosine.
    pub const LIGHT_ANGLE_FALLOFF: u32 = 2;

    /// Primitive flag: flip the geometric normal.
    pub const FLAG_FLIP_NORMAL: u32 = 1;
    /// `Triangle::flags`: n0, n1, n2 hold vertex normals to interpolate.
    pub const FLAG_SHADING_NORMALS: u32 = 2;
    /// `Sphere::flags`: the record is a disk of `radius` about `center`,
    /// its normal `Sphere::axis`.
    pub const FLAG_DISK: u32 = 4;
    /// Photon grids, in `PhotonParams::grids` order.
    pub const GRID_CAUSTIC: u32 = 0;
    pub const GRID_GLOBAL: u32 = 1;
    pub const GRID_RECORDS: u32 = 2;

    /// "No light / no primitive".
    pub const NONE: u32 = u32::MAX;
    /// `Hit::inst` of a CSG surface seen from its solid's other side (a
    /// difference's inner wall): world space, normals negated.
    pub const INST_TURNED: u32 = u32::MAX - 1;
    /// `Hit::inst` of a scattering event sampled in a medium (the CPU path
    /// tracer's `integrator::medium::trace_media`): no surface, `t` its
    /// distance along the ray.
    pub const INST_VOLUME: u32 = u32::MAX - 2;
    /// `Csg::program` codes above the leaf indices 0..CSG_MAX_LEAVES.
    pub const CSG_UNION: u32 = 8;
    pub const CSG_INTERSECTION: u32 = 9;
    pub const CSG_DIFFERENCE: u32 = 10;
    /// `Csg::leaves`: a sphere (the low bits its index), else a BVH root.
    pub const CSG_LEAF_SPHERE: u32 = 1 << 31;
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
    /// Vertex normals, octahedral-encoded (`sampling::oct_encode`), when
    /// `flags & FLAG_SHADING_NORMALS`.
    pub n0: u32,
    pub n1: u32,
    pub n2: u32,
    /// Index of its corner texture coordinates (`SceneData::uvs`), or
    /// `tags::NONE`.
    pub uv: u32,
}

/// An analytic shape: a sphere (geometric normal outward unless flipped),
/// or with `FLAG_DISK` a disk of `radius` about `center` whose geometric
/// normal is `axis` (unless flipped).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Sphere {
    pub center: [f32; 3],
    pub radius: f32,
    pub material: u32,
    pub light: u32,
    pub flags: u32,
    /// A disk's unit normal, octahedral (`sampling::oct_encode`); 0 for spheres.
    pub axis: u32,
}

/// A material record, dispatched on `kind` (`tags::MATERIAL_*`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Material {
    pub kind: u32,
    /// A dielectric's interior medium: an index into the media records
    /// (`frame.media_base`), or `tags::NONE` for a clear interior.
    pub medium: u32,
    /// A dielectric's priority where shapes overlap (its medium's).
    pub priority: i32,
    /// The textures of the two colour slots (`albedo` in the low 16 bits,
    /// `extra` in the high; `texture::NO_TEXTURE`: none).
    pub textures: u32,
    /// Linear RGB colour: diffuse albedo, mirror reflectance, conductor η,
    /// thin-dielectric transmittance τ, plastic albedo, Ashikhmin–Shirley Rd;
    /// `w` unused.
    pub albedo: [f32; 4],
    /// Kind-specific numbers: dielectric `[ior inside, ior outside, 0, 0]`,
    /// conductor `[αu, αv, 0, 0]`, thin dielectric `[ior, 0, 0, 0]`, plastic
    /// `[ior, α, Fdr inside, 0]`, Ashikhmin–Shirley `[nu, nv, 0, 0]`.
    pub params: [f32; 4],
    /// A second colour: conductor k, Ashikhmin–Shirley Rs; `w` unused.
    pub extra: [f32; 4],
    /// An explicit world-space tangent (anisotropic materials) when `w` = 1;
    /// otherwise the shape's own parameterisation gives it.
    pub tangent: [f32; 4],
}

/// An emitter: an emissive triangle or sphere, the sky, or a point, spot
/// or directional light.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Light {
    /// Emitted radiance, linear RGB (W·m⁻²·sr⁻¹ per channel); point and spot:
    /// intensity (W·sr⁻¹); directional: irradiance (W·m⁻²).
    pub emission: [f32; 3],
    /// `tags::LIGHT_*`.
    pub kind: u32,
    /// Index of the triangle or sphere (area lights).
    pub prim: u32,
    /// Surface area in world units² (area lights).
    pub area: f32,
    /// Probability that light sampling picks this light.
    pub select_pdf: f32,
    /// `tags::LIGHT_TWO_SIDED`, `tags::LIGHT_ANGLE_FALLOFF`; from bit 16 up, 1 + the index of the
    /// emission's texture (area lights; 0: none).
    pub flags: u32,
    /// Point and spot: the position.
    pub position: [f32; 3],
    /// Spot: cos of the cone's half-angle (intensity 0 beyond).
    pub cos_outer: f32,
    /// Spot, directional: the unit direction the light travels in.
    pub direction: [f32; 3],
    /// Spot: cos of the angle where the falloff starts (full intensity within).
    pub cos_inner: f32,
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
    /// Instances: how many, and where their records start in the
    /// auxiliary words (`aux_words`, binding 5; after the environment map's block).
    pub num_instances: u32,
    pub instance_base: u32,
    /// Where the triangles' texture coordinates start in that buffer.
    pub uv_base: u32,
    /// CSG solids: how many, and where their records start in that buffer
    /// (a multiple of 4: the kernels read them as vec4s, `aux_quads`).
    pub num_csgs: u32,
    pub csg_base: u32,
    /// With `SPLIT_GEOMETRY`: log2 of the triangles and BVH nodes per
    /// chunk binding (written by the upload, `SceneBuffers::write_frame`).
    pub tri_shift: u32,
    pub node_shift: u32,
    /// The first image row the film buffer holds (films above the binding
    /// limit are rendered in bands of rows).
    pub film_row: u32,
    /// Media: how many, where their records start in the auxiliary words
    /// ([`MEDIUM_WORDS`] each), and the one the camera and the lights sit
    /// in (`tags::NONE`: vacuum).
    pub num_media: u32,
    pub media_base: u32,
    pub camera_medium: u32,
    /// Where the texture block (`texture::texture_words`) and the shader
    /// spaces (`texture::SPACE_WORDS` each) start in the auxiliary words.
    pub texture_base: u32,
    pub space_base: u32,
    /// Portals (`[[portals]]`): how many, and where their records start in
    /// the auxiliary words ([`PORTAL_WORDS`] each, after the shader spaces).
    pub num_portals: u32,
    pub portal_base: u32,
    /// Camera dimensions drawn from Sobol sequences (`rng::QMC_DIMS`, or 0
    /// with `[render] sampler = "independent"`).
    pub qmc_dims: u32,
}

/// A homogeneous medium as the auxiliary words hold it: σa (xyz) and the
/// Henyey–Greenstein g (w), then σs (xyz) and 0.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Medium {
    pub absorption: [f32; 3],
    pub phase_g: f32,
    pub scattering: [f32; 3],
    pub _pad: f32,
}

/// A portal as the auxiliary words hold it (`lights::portal`): the
/// rectangle `corner + a·edge1 + b·edge2` (a, b ∈ [0, 1], edges
/// perpendicular) and its unit `normal` into the scene; `cdf`: the
/// inclusive CDF of the portals' areas at this one, `total_area` of all.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Portal {
    pub corner: [f32; 3],
    pub cdf: f32,
    pub edge1: [f32; 3],
    pub area: f32,
    pub edge2: [f32; 3],
    pub total_area: f32,
    pub normal: [f32; 3],
    pub _pad: f32,
}

/// Words per [`Portal`] in the auxiliary block.
pub const PORTAL_WORDS: u32 = 16;

/// Words per [`Medium`] in the auxiliary block.
pub const MEDIUM_WORDS: u32 = 8;

/// One placed copy of an object (`[objects.NAME]`): its triangles live once,
/// in object space, under their own BVH (the bottom level); the top-level
/// BVH holds this instance's world box. 28 words, uploaded as f32 (u32s by
/// bit pattern) after the environment block of the auxiliary words (`aux_words`, binding 5).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Instance {
    /// World → object, three rows of an affine 3 × 4 matrix.
    pub to_object: [[f32; 4]; 3],
    /// Object → world, three rows.
    pub to_world: [[f32; 4]; 3],
    /// BVH node index of the object's bottom-level root.
    pub root: u32,
    /// Index of the object (`SceneDesc::objects`).
    pub object: u32,
    pub _pad: [u32; 2],
}

/// Words of one [`Instance`] in the auxiliary words (`aux_words`, binding 5).
pub const INSTANCE_WORDS: u32 = 28;
/// The word of [`Instance::root`] within a record.
pub const INSTANCE_ROOT_WORD: u32 = (std::mem::offset_of!(Instance, root) / 4) as u32;

/// Most solids (spheres and closed meshes) in one CSG tree.
pub const CSG_MAX_LEAVES: u32 = 8;
/// Most surface crossings one ray walks through a CSG solid before it is
/// taken as missed (a bound for the GPU's loop; closed solids of a few
/// thousand faces along one ray stay far below).
pub const CSG_MAX_EVENTS: u32 = 4096;

/// A CSG solid (`type = "csg"`): its solids and its boolean tree. The
/// top-level BVH holds its box as reference `num_triangles + num_spheres +
/// num_instances + index`. 28 words, after the instances in the
/// auxiliary words (`aux_words`, binding 5; `Frame::csg_base`).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Csg {
    /// Per solid: `tags::CSG_LEAF_SPHERE | sphere index`, or the BVH node
    /// of a closed mesh's own root (its triangles outside the top level).
    pub leaves: [u32; 8],
    /// The tree in postfix, 4 bits a code, first code in the lowest bits:
    /// k < `CSG_MAX_LEAVES` pushes "inside solid k"; `tags::CSG_UNION`,
    /// `CSG_INTERSECTION`, `CSG_DIFFERENCE` pop b, then a, and push a ∘ b.
    pub program: [u32; 2],
    pub num_leaves: u32,
    pub num_codes: u32,
    /// The tree's box (its top-level reference's): a ray that misses it
    /// skips the crossing loop, however the BVH's leaf grouped the solid.
    pub lo: [f32; 3],
    pub hi: [f32; 3],
    /// The program's answer for every mask of solids inside (bit m of the
    /// 256: mask m), so that a crossing looks its answer up instead of
    /// running the program.
    pub table: [u32; 8],
    /// Bit k: solid k is convex (a sphere, or a mesh that lies behind each
    /// of its faces' planes), so that a ray that has left it does not enter
    /// it again, and the crossing loop walks it no further.
    pub convex: u32,
    /// To 28 words: the kernels read a record as seven `vec4<u32>`
    /// (`aux_quads`, binding 45; `Frame::csg_base` is a multiple of 4).
    pub _pad: u32,
}

/// Words of one [`Csg`] in the auxiliary words (`aux_words`, binding 5).
pub const CSG_WORDS: u32 = 28;
/// The word of [`Csg::convex`] in a record (the kernels read it by this
/// offset).
pub const CSG_CONVEX_WORD: u32 = (std::mem::offset_of!(Csg, convex) / 4) as u32;

/// One photon stored on a non-delta surface, or one precomputed irradiance
/// record (same shape: `power` then holds the irradiance). 48 bytes.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct Photon {
    pub pos: [f32; 3],
    /// Unique, order-independent id: path index × `MAX_PHOTON_BOUNCES` +
    /// bounce (photons), or the photon's grid slot (records); `tags::NONE`
    /// marks an unused slot.
    pub id: u32,
    /// Flux, W per channel (photons); irradiance E, W·m⁻² (records).
    pub power: [f32; 3],
    /// Photons: the direction they arrived from (towards the light),
    /// octahedral-encoded (`sampling::oct_encode`); records: 0.
    pub dir: u32,
    /// Unit surface normal turned to the side the photon arrived from
    /// (records: to the side their estimate looked at).
    pub normal: [f32; 3],
    /// Caustic photons with an adaptive radius (`caustic_neighbours` > 0):
    /// the caustic photons within the map's radius, itself included, which
    /// set its own radius (`estimate::photon_radius`); else 0.
    pub neighbours: u32,
}

/// Where one photon grid lives in the shared grid buffers, and its cells.
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct GridRange {
    /// First entry of this grid's bucket starts in `grid_start`.
    pub start_off: u32,
    /// First entry of this grid's items in `grid_items`.
    pub item_off: u32,
    /// Bucket count − 1 (a power of two minus one).
    pub mask: u32,
    /// 1 / cell width.
    pub inv_cell: f32,
}

/// Constants of one photon-mapping pass (a storage buffer on the GPU).
#[repr(C)]
#[derive(Clone, Copy, Debug, Default, PartialEq, Pod, Zeroable)]
pub struct PhotonParams {
    /// Scene bounding sphere (centre, radius): where sky photons start.
    pub scene_sphere: [f32; 4],
    /// Progressive pass index (keys the photon RNG).
    pub pass_index: u32,
    /// Photon paths emitted this pass.
    pub paths: u32,
    /// Storage slots of each raw map (GPU).
    pub capacity: u32,
    /// Caustic quality Q: global photons are kept with probability 1/Q.
    pub q: f32,
    /// Lookup radius of the global map and the irradiance records.
    pub radius: f32,
    /// Lookup radius of the caustic map.
    pub caustic_radius: f32,
    /// Share of global photons that carry an irradiance record.
    pub record_fraction: f32,
    /// 1 = final gather, 0 = show the photon maps at the first diffuse hit.
    pub final_gather: u32,
    /// Photons in the caustic and global maps (after emission).
    pub num_caustic: u32,
    pub num_global: u32,
    /// GPU build steps: the grid being built (`GRID_*`), its source length,
    /// and the first photon path of an emission dispatch.
    pub build_grid: u32,
    pub build_n: u32,
    pub emit_base: u32,
    /// 1: emission is guided by the importance CDF, which the GPU holds in
    /// the grid-build scratch (`scratch_bucket`, free until the grids are
    /// built; `integrator::photon::guide`).
    pub guided: u32,
    pub _pad1: u32,
    /// Adaptive caustic radius: about this many photons (0: the map's
    /// radius; `estimate::caustic_radius`).
    pub caustic_k: u32,
    /// The caustic, global and record grids (`GRID_CAUSTIC`, …).
    pub grids: [GridRange; 3],
}

const _: () = {
    assert!(std::mem::size_of::<Triangle>() == 64);
    assert!(std::mem::size_of::<Sphere>() == 32);
    assert!(std::mem::size_of::<Material>() == 80);
    assert!(std::mem::size_of::<Light>() == 64);
    assert!(std::mem::size_of::<BvhNode>() == 32);
    assert!(std::mem::size_of::<Frame>() == 192);
    assert!(std::mem::size_of::<Medium>() == 4 * MEDIUM_WORDS as usize);
    assert!(std::mem::size_of::<Portal>() == 4 * PORTAL_WORDS as usize);
    assert!(std::mem::size_of::<Csg>() == 4 * CSG_WORDS as usize);
    assert!(std::mem::size_of::<Instance>() == 4 * INSTANCE_WORDS as usize);
    assert!(std::mem::size_of::<Photon>() == 48);
    assert!(std::mem::size_of::<GridRange>() == 16);
    assert!(std::mem::size_of::<PhotonParams>() == 128);
};
