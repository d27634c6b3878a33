//! Scene description: what a TOML scene file says, validated and resolved
//! (mesh files loaded, transforms composed), before it is flattened into the
//! GPU-shaped buffers of [`crate::scene_data`]. The format is documented in
//! `docs/scene-format.md`; every key there is parsed in `parse/`, one module per table.

mod error;
pub mod gltf;
pub mod mesh_file;
pub mod mitsuba;
pub mod parse;
mod reader;
mod transform;

use std::path::{Path, PathBuf};

use glam::Vec3;

pub use error::SceneError;
pub use parse::{check_output_ext, keys, parse_scene, MAX_DEPTH, MAX_PHOTONS, MAX_RESOLUTION, MAX_SPP};

#[derive(Debug, Clone, PartialEq)]
pub struct CameraDesc {
    pub position: Vec3,
    pub look_at: Vec3,
    pub up: Vec3,
    /// Full vertical field of view, degrees.
    pub fov_deg: f32,
    pub width: u32,
    pub height: u32,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Integrator {
    /// Unidirectional path tracing with NEE and MIS.
    Path,
    /// Photon mapping with final gathering and precomputed irradiance.
    Photon,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Backend {
    Auto,
    Cpu,
    Gpu,
}

#[derive(Debug, Clone, PartialEq)]
pub struct RenderSettings {
    pub spp: u32,
    /// Longest path in vertices after the camera, as Mitsuba counts it:
    /// 1 = emitters seen directly, 2 = direct lighting, 65 = up to 64 bounces.
    pub max_depth: u32,
    pub seed: u32,
    pub integrator: Integrator,
    pub backend: Backend,
    /// Output files; the format follows the extension (`.exr` or `.png`).
    pub outputs: Vec<PathBuf>,
    /// The medium the camera (and every light) sits in: an index into
    /// [`SceneDesc::media`], or `None` for vacuum.
    pub medium: Option<u32>,
    /// Exposure and tone curve of the PNG outputs.
    pub tone: crate::tonemap::ToneMap,
    /// AOV layers added to the outputs (`[render] aovs`), in name order.
    pub aovs: Vec<crate::integrator::aov::AovKind>,
    /// How a camera sample's first dimensions are drawn (`[render] sampler`).
    pub sampler: Sampler,
}

/// `[render] sampler`: scrambled Sobol sequences over each pixel's samples
/// for a camera sample's first dimensions (the default), or the hash for
/// every dimension (independent samples, whose s²/n is the variance of the
/// mean: for references whose noise is taken out, docs/testing.md).
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Sampler {
    Sobol,
    Independent,
}

/// A homogeneous participating medium (`[media.NAME]`): coefficients per
/// unit length, per channel.
#[derive(Debug, Clone, PartialEq)]
pub struct MediumDesc {
    pub absorption: [f32; 3],
    /// Above 0: fog.
    pub scattering: [f32; 3],
    /// Henyey–Greenstein asymmetry, in (−1, 1).
    pub phase_g: f32,
    /// Where media overlap, the higher priority fills the overlap.
    pub priority: i32,
}

#[derive(Debug, Clone, PartialEq)]
pub enum MaterialDesc {
    Diffuse { albedo: [f32; 3] },
    Mirror { reflectance: [f32; 3] },
    /// A smooth interface; `ior` inside (opposite the geometric normal),
    /// which holds medium `medium` (an index into [`SceneDesc::media`]).
    Dielectric { ior: f32, ior_outside: f32, medium: Option<u32> },
    /// Complex index η + ik per channel; GGX α per tangent axis (0: smooth).
    Conductor { eta: [f32; 3], k: [f32; 3], alpha: [f32; 2], tangent: Option<[f32; 3]> },
    /// A pane: index `ior`, internal transmittance τ at normal incidence.
    ThinDielectric { ior: f32, transmittance: [f32; 3] },
    /// A dielectric coat (GGX α, 0: smooth) over a Lambertian base.
    Plastic { albedo: [f32; 3], ior: f32, alpha: f32 },
    AshikhminShirley { diffuse: [f32; 3], specular: [f32; 3], nu: f32, nv: f32, tangent: Option<[f32; 3]> },
}

#[derive(Debug, Clone, PartialEq)]
pub enum Geometry {
    Sphere { center: Vec3, radius: f32 },
    /// An analytic disk: `radius` about `center` in the plane of the unit
    /// `normal`, which is its geometric normal (the emitting side).
    Disk { center: Vec3, radius: f32, normal: Vec3 },
    /// A copy of `SceneDesc::objects[object]`, placed by `to_world`.
    Instance { object: u32, to_world: glam::Mat4 },
    /// Triangles in world space (quads, cubes and meshes all end up here).
    /// Optional shading normals per triangle corner (world space, unit).
    /// Optional texture coordinates per triangle corner.
    Triangles { positions: Vec<Vec3>, indices: Vec<[u32; 3]>, normals: Option<Vec<[Vec3; 3]>>, uvs: Option<Vec<[[f32; 2]; 3]>> },
    /// Constructive solid geometry over closed solids (`type = "csg"`).
    Csg(CsgTree),
}

/// A boolean operation of [`CsgTree`].
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum CsgOp {
    Union,
    Intersection,
    /// `a` with `b` taken away.
    Difference,
}

/// A CSG solid: a closed solid (a sphere, or a closed, consistently
/// oriented triangle mesh with outward normals, `flip_normals` set where
/// the file's were inward), or an operation on two CSG solids. World space.
#[derive(Debug, Clone, PartialEq)]
pub enum CsgTree {
    Solid(Box<ShapeDesc>),
    Op(CsgOp, Box<CsgTree>, Box<CsgTree>),
}

impl CsgTree {
    /// The solids, left to right (the order of `Csg::leaves`).
    pub fn solids(&self) -> Vec<&ShapeDesc> {
        match self {
            CsgTree::Solid(s) => vec![s],
            CsgTree::Op(_, a, b) => [a.solids(), b.solids()].concat(),
        }
    }
}

#[derive(Debug, Clone, PartialEq)]
pub struct ShapeDesc {
    pub geometry: Geometry,
    /// Index into [`SceneDesc::materials`].
    pub material: u32,
    /// Radiance emitted on the side of the geometric normal (one-sided
    /// Lambertian area light), or `None`.
    pub emission: Option<[f32; 3]>,
    /// A texture for the emission (`emission` then holds its mean).
    pub emission_texture: Option<crate::texture::TextureDesc>,
    /// Flip the geometric normal (emission side and shading side): the
    /// scene's `flip_normals`, turned again for triangles placed by a
    /// mirroring transform (so that they keep their sides).
    pub flip_normals: bool,
    /// Emit on both sides (an area light seen from behind glows too).
    pub two_sided: bool,
    /// Object (or world) to shader space's inverse: the transform of the
    /// node the material is attached to (the shape's own, or the CSG
    /// node's that gave it its material), for 3D textures.
    pub space: glam::Mat4,
}

/// The `[sky]`.
#[derive(Debug, Clone, PartialEq)]
pub enum SkyDesc {
    /// The same radiance from every direction.
    Constant([f32; 3]),
    /// An environment map (texels row-major, row 0 at the top), turned by
    /// `map_to_world`, its radiance times `scale`.
    Map { width: u32, height: u32, texels: std::sync::Arc<Vec<[f32; 3]>>, mapping: u32, map_to_world: glam::Mat3, scale: f32 },
}

/// A portal (`[[portals]]`): a rectangle `corner + a·edge1 + b·edge2`, a,
/// b ∈ [0, 1]; the sky enters the scene through it along `edge1 × edge2`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct PortalDesc {
    pub corner: Vec3,
    pub edge1: Vec3,
    pub edge2: Vec3,
}

/// A light that is not a shape: `[[lights]]`.
#[derive(Debug, Clone, PartialEq)]
pub enum LightDesc {
    /// Radiant intensity `intensity` (W/sr per channel) from a point.
    Point { position: Vec3, intensity: [f32; 3] },
    /// A point light restricted to a cone of half-angle `angle` about
    /// `direction`, its intensity falling to 0 over the outer `blend`
    /// fraction of the angle: smoothly in cos θ, or with `linear_angle`
    /// linearly in θ (Mitsuba 3's spot).
    Spot { position: Vec3, direction: Vec3, intensity: [f32; 3], cos_outer: f32, cos_inner: f32, linear_angle: bool },
    /// Parallel light travelling along `direction`, irradiance `irradiance`
    /// (W/m² per channel) on a surface facing it.
    Directional { direction: Vec3, irradiance: [f32; 3] },
}

#[derive(Debug, Clone, PartialEq)]
pub struct SceneDesc {
    pub path: PathBuf,
    pub camera: CameraDesc,
    pub render: RenderSettings,
    /// `[media.NAME]`, in file order.
    pub media: Vec<(String, MediumDesc)>,
    pub materials: Vec<(String, MaterialDesc)>,
    /// Per material, the textures of its two colour slots (an index into
    /// `textures`): the albedo slot (diffuse albedo, mirror reflectance,
    /// plastic albedo, Ashikhmin–Shirley diffuse) and the second
    /// (Ashikhmin–Shirley specular).
    pub material_textures: Vec<[Option<u32>; 2]>,
    pub textures: Vec<crate::texture::TextureDesc>,
    pub shapes: Vec<ShapeDesc>,
    /// `[objects.NAME]`: shapes defined once, in object space, and placed
    /// by `type = "instance"` shapes (triangles only, no emission).
    pub objects: Vec<(String, Vec<ShapeDesc>)>,
    /// Radiance arriving from infinity: constant, or an environment map.
    pub sky: Option<SkyDesc>,
    /// `[[portals]]`: where the sky enters (`lights::portal`).
    pub portals: Vec<PortalDesc>,
    /// Point, spot and directional lights.
    pub lights: Vec<LightDesc>,
    /// The `[photons]` table (defaults when absent).
    pub photons: crate::integrator::photon::PhotonSettings,
}

/// Reads and parses a scene file.
pub fn load_scene(path: &Path) -> Result<SceneDesc, SceneError> {
    if matches!(path.extension().and_then(|e| e.to_str()).map(|e| e.to_ascii_lowercase()).as_deref(), Some("gltf" | "glb")) {
        return gltf::scene_from_gltf(path);
    }
    if path.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml")) {
        return mitsuba::scene_from_mitsuba(path);
    }
    let source = mesh_file::read_input(path, "scene file").map_err(|e| SceneError::file(path, e))?;
    let source = String::from_utf8(source).map_err(|e| {
        let text = String::from_utf8_lossy(e.as_bytes()).into_owned();
        let at = e.utf8_error().valid_up_to();
        SceneError::at(path, &text, at..at + 1, "scene file is not valid UTF-8").expected("UTF-8 text")
    })?;
    parse_scene(path, &source)
}
