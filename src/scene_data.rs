//! The flattened scene both backends render: flat Pod arrays (see
//! [`crate::layout`]) plus the BVH, built once on the host from a
//! [`SceneDesc`]. The CPU reference reads these arrays exactly as the WGSL
//! kernels read their storage buffers.

use glam::Vec3;

use crate::bvh::{build_bvh, Bvh};
use crate::layout::{tags, Frame, Light, Material, Sphere, Triangle};
use crate::scene::{CameraDesc, Geometry, MaterialDesc, SceneDesc};

#[derive(Debug, Clone)]
pub struct SceneData {
    pub triangles: Vec<Triangle>,
    pub spheres: Vec<Sphere>,
    pub materials: Vec<Material>,
    pub lights: Vec<Light>,
    /// Inclusive cumulative light-selection probabilities; last entry is 1.
    pub light_cdf: Vec<f32>,
    pub bvh: Bvh,
    /// The same primitives in a compressed wide BVH, when asked for
    /// ([`SceneData::with_cwbvh`]; used by the GPU kernel with `BVH_CWBVH`).
    pub cwbvh: Option<crate::bvh::cwbvh::CwBvh>,
    /// The BVH2 folded four-wide for the CPU backend (`bvh::bvh4`), which
    /// traverses it by default; `None` makes the CPU use the BVH2 itself.
    pub bvh4: Option<crate::bvh::bvh4::Bvh4>,
    /// The BVH2 folded eight-wide, built where the processor has AVX2
    /// (`bvh::bvh8`); the CPU backend then traverses it instead of the BVH4.
    pub bvh8: Option<crate::bvh::bvh8::Bvh8>,
    /// Frame constants for sample range 0..0; the renderer fills the range.
    pub frame: Frame,
    /// The environment map's block (`lights::envmap`), empty without one;
    /// uploaded after `light_cdf` in the same buffer (the sky light's
    /// `prim` is its offset there).
    pub env_data: Vec<f32>,
    /// Placed copies of objects (`bvh::build_two_level`); empty without.
    pub instances: Vec<crate::layout::Instance>,
    /// Triangles below this index are in world space; the objects' follow.
    pub world_triangles: u32,
    /// Each object's triangles: (first, count), in object space.
    pub object_triangles: Vec<(u32, u32)>,
    /// Per-corner texture coordinates (u0, v0, u1, v1, u2, v2) of the
    /// triangles whose `uv` is not `tags::NONE`; uploaded after the
    /// instances in the auxiliary words (`aux_words`, binding 5), at `frame.uv_base`.
    pub uvs: Vec<[f32; 6]>,
    /// Spheres below this index are in the top-level BVH; those after
    /// belong to CSG solids.
    pub world_spheres: u32,
    /// CSG solids (`geometry::csg`); their meshes' triangles follow the
    /// objects', their spheres the world's.
    pub csgs: Vec<crate::layout::Csg>,
    /// Per CSG solid, per leaf: a mesh's (first, count) triangles (for
    /// brute-force tests; spheres (0, 0)).
    pub csg_leaf_triangles: Vec<[(u32, u32); crate::layout::CSG_MAX_LEAVES as usize]>,
    /// Homogeneous media (`[media.NAME]`), uploaded after the CSG records in
    /// the auxiliary words, at `frame.media_base`.
    pub media: Vec<crate::layout::Medium>,
    /// The integrators run their medium code (Beer's law, the medium
    /// stack, skipped interfaces): `integrator::medium::scene_has_media`.
    pub has_media: bool,
    /// A medium scatters: the path tracer samples free flights
    /// (`integrator::medium::scene_has_fog`).
    pub has_fog: bool,
    /// The texture block (`texture::texture_words`), uploaded after the
    /// media at `frame.texture_base`; empty without textures.
    pub texture_words: Vec<f32>,
    /// The shader spaces (`texture::SPACE_WORDS` each), at `frame.space_base`.
    pub space_words: Vec<f32>,
    /// A material has a texture (`HAS_TEXTURES`).
    pub has_textures: bool,
    /// The sky's portals (`lights::portal`), after the shader spaces at
    /// `frame.portal_base`; empty without.
    pub portals: Vec<crate::layout::Portal>,
}

impl SceneData {
    /// Also builds the CWBVH of the scene (two-level for instances and CSG
    /// solids).
    pub fn with_cwbvh(mut self) -> Self {
        self.cwbvh = self.build_cwbvh();
        self
    }

    /// The scene's CWBVH ([`SceneData::with_cwbvh`]).
    pub fn build_cwbvh(&self) -> Option<crate::bvh::cwbvh::CwBvh> {
        if !self.two_level() {
            Some(crate::bvh::cwbvh::build_cwbvh(&self.triangles, &self.spheres))
        } else {
            Some(crate::bvh::cwbvh::build_cwbvh_levels(&self.bvh, &self.triangles, &self.spheres, &self.instances, &self.csgs))
        }
    }

    /// The auxiliary block (`aux_words`, binding 5): the light CDF, the
    /// environment map, the instances (at `frame.instance_base`), the
    /// texture coordinates (at `frame.uv_base`) and the CSG solids (at
    /// `frame.csg_base`), the media (at `frame.media_base`), the textures
    /// (at `frame.texture_base`), the shader spaces (at `frame.space_base`)
    /// and the portals (at `frame.portal_base`).
    pub fn aux_words(&self) -> Vec<f32> {
        self.aux_words_with(None)
    }

    /// [`SceneData::aux_words`] for a kernel walking `cw`: each instance's
    /// root is its object's root there (`CwBvh::inst_roots`), and each CSG
    /// mesh's root its root there (`CwBvh::csgs`).
    pub fn aux_words_with(&self, cw: Option<&crate::bvh::cwbvh::CwBvh>) -> Vec<f32> {
        let mut instances = self.instances.clone();
        let mut csgs = &self.csgs;
        if let Some(cw) = cw {
            debug_assert!(cw.inst_roots.len() == instances.len() && cw.csgs.len() == self.csgs.len(), "a CWBVH of another scene");
            for (i, &r) in instances.iter_mut().zip(&cw.inst_roots) {
                i.root = r;
            }
            csgs = &cw.csgs;
        }
        let pad = vec![0.0f32; (self.frame.csg_base - self.frame.uv_base) as usize - 6 * self.uvs.len()];
        [self.light_cdf.as_slice(), self.env_data.as_slice(), bytemuck::cast_slice(&instances), bytemuck::cast_slice(&self.uvs), &pad, bytemuck::cast_slice(csgs), bytemuck::cast_slice(&self.media), &self.texture_words, &self.space_words, bytemuck::cast_slice(&self.portals)].concat()
    }

    /// The scene has two levels (instances or CSG solids): the BVH4 is
    /// one-level, so a CPU without AVX2 walks the two-level BVH2; the BVH8
    /// and the GPU's CWBVH hold both levels (on the CPU, CSG solids' meshes
    /// are walked as BVH2s; on the GPU as subtrees of the CWBVH).
    pub fn two_level(&self) -> bool {
        !self.instances.is_empty() || !self.csgs.is_empty()
    }

    /// Drops the wide BVHs, so that the CPU traverses the BVH2 (benches, tests).
    pub fn without_wide_bvh(mut self) -> Self {
        self.bvh4 = None;
        self.bvh8 = None;
        self
    }

    /// Drops the BVH8, so that the CPU traverses the BVH4 (benches, tests).
    pub fn without_bvh8(mut self) -> Self {
        self.bvh8 = None;
        self
    }

    pub fn num_prims(&self) -> usize {
        self.triangles.len() + self.spheres.len()
    }
}

/// A triangle's record: corners `p`, optional corner normals (octahedral,
/// `FLAG_SHADING_NORMALS`) and corner uvs (appended to `uvs`).
fn triangle_record(p: [Vec3; 3], normals: Option<[Vec3; 3]>, corner_uvs: Option<[[f32; 2]; 3]>, material: u32, light: u32, flags: u32, uvs: &mut Vec<[f32; 6]>) -> Triangle {
    let n = normals.map_or([0; 3], |ns| ns.map(crate::sampling::oct_encode));
    let flags = if normals.is_some() { flags | tags::FLAG_SHADING_NORMALS } else { flags };
    Triangle { p0: p[0].into(), p1: p[1].into(), p2: p[2].into(), material, light, flags, n0: n[0], n1: n[1], n2: n[2], uv: push_uvs(uvs, corner_uvs) }
}

/// Appends the triangles of a triangle shape (records and corner uvs);
/// `light(prim, corners)` gives each one's light (or `NONE`).
fn push_triangles(triangles: &mut Vec<Triangle>, uvs: &mut Vec<[f32; 6]>, shape: &crate::scene::ShapeDesc, space: u32, light: &mut dyn FnMut(u32, [Vec3; 3]) -> u32) {
    let Geometry::Triangles { positions, indices, normals, uvs: corner_uvs } = &shape.geometry else { return };
    let flags = if shape.flip_normals { tags::FLAG_FLIP_NORMAL } else { 0 } | space;
    for (k, t) in indices.iter().enumerate() {
        let p = t.map(|i| positions[i as usize]);
        let l = light(triangles.len() as u32, p);
        triangles.push(triangle_record(p, normals.as_ref().map(|n| n[k]), corner_uvs.as_ref().map(|c| c[k]), shape.material, l, flags, uvs));
    }
}

/// The shader spaces of the shapes whose materials have a 3D texture
/// (`texture::to_shader_space`), gathered as the primitives are built.
struct Spaces {
    /// Per material: it has a `checker_volume`.
    needed: Vec<bool>,
    rows: Vec<[f32; 12]>,
}

impl Spaces {
    /// The flags bits naming `shape`'s shader space (0: the identity).
    fn bits(&mut self, shape: &crate::scene::ShapeDesc) -> u32 {
        let volume_emission = matches!(shape.emission_texture, Some(crate::texture::TextureDesc::CheckerVolume { .. }));
        let needed = volume_emission || self.needed.get(shape.material as usize).copied().unwrap_or(false);
        if !needed || shape.space == glam::Mat4::IDENTITY || self.rows.len() >= crate::texture::MAX_SPACES {
            return 0;
        }
        self.rows.push(crate::texture::space_rows(&shape.space));
        (self.rows.len() as u32) << crate::texture::SPACE_SHIFT
    }
}

/// Appends a triangle's corner uvs and returns their index, or `NONE`.
fn push_uvs(uvs: &mut Vec<[f32; 6]>, corner: Option<[[f32; 2]; 3]>) -> u32 {
    match corner {
        Some(c) => {
            uvs.push([c[0][0], c[0][1], c[1][0], c[1][1], c[2][0], c[2][1]]);
            (uvs.len() - 1) as u32
        }
        None => tags::NONE,
    }
}

/// An explicit tangent (normalised, w = 1) or none (w = 0).
fn tangent_of(t: &Option<[f32; 3]>) -> [f32; 4] {
    match t {
        Some(d) => {
            let v = Vec3::from(*d).normalize();
            [v.x, v.y, v.z, 1.0]
        }
        None => [0.0; 4],
    }
}

pub fn build_scene(desc: &SceneDesc) -> SceneData {
    let materials = desc
        .materials
        .iter()
        .map(|(_, m)| match m {
            MaterialDesc::Diffuse { albedo } => Material {
                kind: tags::MATERIAL_DIFFUSE,
                albedo: [albedo[0], albedo[1], albedo[2], 0.0],
                ..Default::default()
            },
            MaterialDesc::Mirror { reflectance: r } => {
                Material { kind: tags::MATERIAL_MIRROR, albedo: [r[0], r[1], r[2], 0.0], ..Default::default() }
            }
            MaterialDesc::Dielectric { ior, ior_outside, medium } => Material {
                kind: tags::MATERIAL_DIELECTRIC,
                albedo: [1.0, 1.0, 1.0, 0.0],
                params: [*ior, *ior_outside, 0.0, 0.0],
                medium: medium.unwrap_or(tags::NONE),
                priority: medium.map_or(0, |m| desc.media[m as usize].1.priority),
                ..Default::default()
            },
            MaterialDesc::Conductor { eta, k, alpha, tangent } => Material {
                kind: tags::MATERIAL_CONDUCTOR,
                albedo: [eta[0], eta[1], eta[2], 0.0],
                params: [alpha[0], alpha[1], 0.0, 0.0],
                extra: [k[0], k[1], k[2], 0.0],
                tangent: tangent_of(tangent),
                ..Default::default()
            },
            MaterialDesc::ThinDielectric { ior, transmittance: t } => Material {
                kind: tags::MATERIAL_THIN_DIELECTRIC,
                albedo: [t[0], t[1], t[2], 0.0],
                params: [*ior, 0.0, 0.0, 0.0],
                ..Default::default()
            },
            MaterialDesc::Plastic { albedo, ior, alpha } => crate::bsdf::plastic::plastic_material(*albedo, *ior, *alpha),
            MaterialDesc::AshikhminShirley { diffuse, specular, nu, nv, tangent } => Material {
                kind: tags::MATERIAL_ASHIKHMIN_SHIRLEY,
                albedo: [diffuse[0], diffuse[1], diffuse[2], 0.0],
                params: [*nu, *nv, 0.0, 0.0],
                extra: [specular[0], specular[1], specular[2], 0.0],
                tangent: tangent_of(tangent),
                ..Default::default()
            },
        })
        .zip(&desc.material_textures)
        .map(|(m, t)| {
            let slot = |s: Option<u32>| s.unwrap_or(crate::texture::NO_TEXTURE);
            Material { medium: if m.kind == tags::MATERIAL_DIELECTRIC { m.medium } else { tags::NONE }, textures: slot(t[0]) | slot(t[1]) << 16, ..m }
        })
        .collect();
    let media: Vec<crate::layout::Medium> = desc
        .media
        .iter()
        .map(|(_, m)| crate::layout::Medium { absorption: m.absorption, phase_g: m.phase_g, scattering: m.scattering, _pad: 0.0 })
        .collect();
    let mut triangles = Vec::new();
    let mut spheres = Vec::new();
    let mut lights = Vec::new();
    let mut weights = Vec::new();
    // Instances: (object, object-to-world), in shape order.
    let mut placed = Vec::new();
    let mut csg_trees = Vec::new();
    // Texture coordinates of the triangles that have them (`Triangle::uv`).
    let mut uvs: Vec<[f32; 6]> = Vec::new();
    let volume = |t: &Option<u32>| t.is_some_and(|t| matches!(desc.textures[t as usize], crate::texture::TextureDesc::CheckerVolume { .. }));
    let mut spaces = Spaces { needed: desc.material_textures.iter().map(|s| s.iter().any(volume)).collect(), rows: Vec::new() };
    // The materials' textures, then the emitters'.
    let mut all_textures = desc.textures.clone();
    for shape in &desc.shapes {
        let space = spaces.bits(shape);
        let flags = if shape.flip_normals { tags::FLAG_FLIP_NORMAL } else { 0 } | space;
        let emission = shape.emission.filter(|e| e.iter().any(|&c| c > 0.0));
        // A two-sided emitter sends out twice the power.
        let (mut light_flags, sides) = if shape.two_sided { (tags::LIGHT_TWO_SIDED, 2.0) } else { (0, 1.0) };
        if let (Some(t), Some(_)) = (&shape.emission_texture, emission) {
            all_textures.push(t.clone());
            light_flags |= (all_textures.len() as u32) << crate::texture::SPACE_SHIFT;
        }
        // The shape's area light on primitive `prim`, when it emits.
        let mut area_light = |kind: u32, prim: u32, area: f32| match emission.filter(|_| area > 0.0 && area.is_finite()) {
            Some(e) => {
                lights.push(Light { emission: e, kind, prim, area, flags: light_flags, ..Default::default() });
                weights.push(luminance(e) * area * sides);
                (lights.len() - 1) as u32
            }
            None => tags::NONE,
        };
        match &shape.geometry {
            Geometry::Triangles { .. } => push_triangles(&mut triangles, &mut uvs, shape, space, &mut |prim, p| area_light(tags::LIGHT_TRIANGLE, prim, 0.5 * (p[1] - p[0]).cross(p[2] - p[0]).length())),
            Geometry::Sphere { center, radius } => {
                let light = area_light(tags::LIGHT_SPHERE, spheres.len() as u32, 4.0 * std::f32::consts::PI * radius * radius);
                spheres.push(Sphere { center: (*center).into(), radius: *radius, material: shape.material, light, flags, axis: 0 });
            }
            Geometry::Disk { center, radius, normal } => {
                let light = area_light(tags::LIGHT_DISK, spheres.len() as u32, std::f32::consts::PI * radius * radius);
                let (flags, axis) = (flags | tags::FLAG_DISK, crate::sampling::oct_encode(*normal));
                spheres.push(Sphere { center: (*center).into(), radius: *radius, material: shape.material, light, flags, axis });
            }
            Geometry::Instance { object, to_world } => placed.push((*object, *to_world)),
            Geometry::Csg(tree) => csg_trees.push(tree),
        }
    }
    // Objects: their triangles once, in object space, after the world's
    // (none when nothing is placed).
    let world_triangles = triangles.len() as u32;
    let mut object_triangles = Vec::new();
    for (_, shapes) in desc.objects.iter().filter(|_| !placed.is_empty()) {
        let start = triangles.len() as u32;
        for shape in shapes {
            let space = spaces.bits(shape);
            push_triangles(&mut triangles, &mut uvs, shape, space, &mut |_, _| tags::NONE);
        }
        object_triangles.push((start, triangles.len() as u32 - start));
    }
    // CSG solids: their meshes' triangles after the objects', their
    // spheres after the world's, none of them in the top level.
    let world_spheres = spheres.len() as u32;
    let (mut csgs, mut csg_boxes, mut csg_meshes, mut csg_leaf_triangles) = (Vec::new(), Vec::new(), Vec::new(), Vec::new());
    for tree in &csg_trees {
        let mut ranges = [(0, 0); crate::layout::CSG_MAX_LEAVES as usize];
        let (rec, b) = crate::geometry::csg::compile(tree, &mut |k, shape| {
            let space = spaces.bits(shape);
            if let Geometry::Sphere { center, radius } = shape.geometry {
                spheres.push(Sphere { center: center.into(), radius, material: shape.material, light: tags::NONE, flags: space, axis: 0 });
                return (tags::CSG_LEAF_SPHERE | (spheres.len() - 1) as u32, crate::bvh::sphere_aabb(spheres.last().unwrap()), true);
            }
            let start = triangles.len();
            push_triangles(&mut triangles, &mut uvs, shape, space, &mut |_, _| tags::NONE);
            let b = triangles[start..].iter().fold(obvhs::aabb::Aabb::empty(), |b, t| b.union(&crate::bvh::triangle_aabb(t)));
            ranges[k as usize] = (start as u32, (triangles.len() - start) as u32);
            csg_meshes.push(ranges[k as usize]);
            // The mesh's ordinal until its BVH root is known.
            ((csg_meshes.len() - 1) as u32, b, crate::geometry::csg::convex_mesh(&triangles[start..]))
        });
        csgs.push(rec);
        csg_boxes.push(b);
        csg_leaf_triangles.push(ranges);
    }
    // Sphere lights refer to sphere indices; the global primitive id of
    // sphere i is num_triangles + i (see `Frame::num_triangles`); ids from
    // num_triangles + num_spheres on are instances, then CSG solids.
    let (bvh, instances) = if placed.is_empty() && csgs.is_empty() {
        (build_bvh(&triangles, &spheres), Vec::new())
    } else {
        let levels = crate::bvh::Levels {
            triangles: &triangles,
            world_triangles,
            spheres: &spheres,
            world_spheres,
            objects: &object_triangles,
            placed: &placed,
            csg_meshes: &csg_meshes,
            csg_boxes: &csg_boxes,
        };
        let (bvh, instances, roots) = crate::bvh::build_two_level(&levels);
        for rec in &mut csgs {
            for k in 0..rec.num_leaves as usize {
                if rec.leaves[k] & tags::CSG_LEAF_SPHERE == 0 {
                    rec.leaves[k] = roots[rec.leaves[k] as usize];
                }
            }
        }
        (bvh, instances)
    };
    let mut sky_light = tags::NONE;
    let mut sky = [0.0; 4];
    let mut env_data = Vec::new();
    // ∫ luminance dω of the sky; its selection weight is set below.
    let mut sky_integral = 0.0f64;
    match &desc.sky {
        Some(crate::scene::SkyDesc::Constant(s)) if s.iter().any(|&c| c > 0.0) => {
            sky = [s[0], s[1], s[2], 1.0];
            sky_light = lights.len() as u32;
            lights.push(Light { emission: *s, kind: tags::LIGHT_SKY, prim: tags::NONE, ..Default::default() });
            sky_integral = luminance(*s) as f64 * 4.0 * std::f64::consts::PI;
            weights.push(0.0);
        }
        Some(crate::scene::SkyDesc::Map { width, height, texels, mapping, map_to_world, scale }) => {
            let block = crate::lights::envmap::build_env_block(*width, *height, texels, *mapping, *map_to_world, *scale);
            sky_integral = crate::lights::envmap::env_luminance_integral(&block);
            if sky_integral > 0.0 {
                sky = [*scale, *scale, *scale, 1.0];
                sky_light = lights.len() as u32;
                // prim is fixed up to the block's offset once the CDF is known.
                lights.push(Light { emission: [*scale; 3], kind: tags::LIGHT_SKY, prim: 0, ..Default::default() });
                weights.push(0.0);
                env_data = block;
            }
        }
        _ => {}
    }
    // Point, spot and directional lights, weighted by the power they send
    // out (directional: through the scene's bounding disk).
    for l in &desc.lights {
        use crate::scene::LightDesc as L;
        let (light, power) = match l {
            L::Point { position, intensity } => (
                Light { emission: *intensity, kind: tags::LIGHT_POINT, position: (*position).into(), ..Default::default() },
                4.0 * std::f32::consts::PI * luminance(*intensity),
            ),
            L::Spot { position, direction, intensity, cos_outer, cos_inner, linear_angle } => (
                Light {
                    emission: *intensity,
                    kind: tags::LIGHT_SPOT,
                    flags: if *linear_angle { tags::LIGHT_ANGLE_FALLOFF } else { 0 },
                    position: (*position).into(),
                    direction: (*direction).into(),
                    cos_outer: *cos_outer,
                    cos_inner: *cos_inner,
                    ..Default::default()
                },
                // The cone's solid angle to the middle of the falloff.
                2.0 * std::f32::consts::PI * (1.0 - 0.5 * (cos_outer + cos_inner)) * luminance(*intensity),
            ),
            L::Directional { direction, irradiance } => {
                let r = bvh.bounds_radius().max(1e-3);
                let area = std::f32::consts::PI * r * r;
                (Light { emission: *irradiance, kind: tags::LIGHT_DIRECTIONAL, direction: (*direction).into(), area, ..Default::default() }, area * luminance(*irradiance))
            }
        };
        if light.emission.iter().any(|&c| c > 0.0) {
            lights.push(light);
            weights.push(power);
        }
    }
    let light_cdf = select_by_power(&mut lights, &weights);
    let mut frame = camera_frame(&desc.camera);
    frame.sky = sky;
    frame.sky_light = sky_light;
    frame.num_lights = lights.len() as u32;
    frame.num_triangles = triangles.len() as u32;
    frame.num_spheres = spheres.len() as u32;
    frame.max_depth = desc.render.max_depth;
    frame.qmc_dims = match desc.render.sampler {
        crate::scene::Sampler::Sobol => crate::rng::QMC_DIMS,
        crate::scene::Sampler::Independent => 0,
    };
    frame.row_count = desc.camera.height;
    frame.seed = desc.render.seed;
    // The near-origin rule of the ray offset follows the scene's size
    // (1 for scenes of unit size and above: geometry::ray::ray_offset_scale).
    frame.cam_pos[3] = crate::geometry::ray::ray_offset_scale(max_abs_coordinate(&bvh));
    // The BVH4 is one-level: instanced and CSG scenes traverse the
    // two-level BVH2 there. The BVH8 folds both levels (the instances'
    // bottom levels too; CSG solids still walk their BVH2s); the GPU's
    // CWBVH is built at upload (SceneData::build_cwbvh).
    let one_level = instances.is_empty() && csgs.is_empty();
    let bvh4 = if one_level { crate::bvh::bvh4::Bvh4::from_bvh2(&bvh, &triangles) } else { None };
    let inst_roots: Vec<u32> = instances.iter().map(|i| i.root).collect();
    let bvh8 = if crate::bvh::bvh8::available() { crate::bvh::bvh8::Bvh8::from_levels(&bvh, &triangles, (triangles.len() + spheres.len()) as u32, &inst_roots) } else { None };
    frame.num_instances = instances.len() as u32;
    frame.num_csgs = csgs.len() as u32;
    frame.num_media = media.len() as u32;
    frame.camera_medium = desc.render.medium.unwrap_or(tags::NONE);
    let mut scene = SceneData {
        triangles,
        spheres,
        materials,
        lights,
        light_cdf,
        bvh4,
        bvh8,
        bvh,
        cwbvh: None,
        frame,
        env_data,
        instances,
        world_triangles,
        object_triangles,
        uvs,
        world_spheres,
        csgs,
        csg_leaf_triangles,
        media,
        has_media: false,
        has_fog: false,
        has_textures: !all_textures.is_empty(),
        texture_words: crate::texture::texture_words(&all_textures),
        space_words: spaces.rows.iter().flatten().copied().collect(),
        portals: if sky_light != tags::NONE { crate::lights::portal::portal_records(&desc.portals) } else { Vec::new() },
    };
    scene.has_media = crate::integrator::medium::scene_has_media(&scene);
    scene.has_fog = crate::integrator::medium::scene_has_fog(&scene);
    if sky_light != tags::NONE {
        // The sky's power over the scene: ∫L dω times the scene's mean
        // projected area (measured by parallel rays), not the bounding
        // sphere's.
        // Through portals: the power they let in.
        let power = if scene.portals.is_empty() { sky_integral * mean_projected_area(&scene) } else { crate::lights::portal::sky_power(sky_integral, &scene.portals) };
        weights[sky_light as usize] = power as f32;
        scene.light_cdf = select_by_power(&mut scene.lights, &weights);
        if !scene.env_data.is_empty() {
            scene.lights[sky_light as usize].prim = scene.light_cdf.len() as u32;
        }
    }
    scene.frame.instance_base = (scene.light_cdf.len() + scene.env_data.len()) as u32;
    scene.frame.uv_base = scene.frame.instance_base + scene.instances.len() as u32 * crate::layout::INSTANCE_WORDS;
    // A multiple of 4, so that the kernels read the records as vec4s
    // (`aux_quads`); `aux_words_with` pads up to it.
    scene.frame.csg_base = (scene.frame.uv_base + 6 * scene.uvs.len() as u32).next_multiple_of(4);
    scene.frame.media_base = scene.frame.csg_base + scene.csgs.len() as u32 * crate::layout::CSG_WORDS;
    scene.frame.texture_base = scene.frame.media_base + scene.media.len() as u32 * crate::layout::MEDIUM_WORDS;
    scene.frame.space_base = scene.frame.texture_base + scene.texture_words.len() as u32;
    scene.frame.portal_base = scene.frame.space_base + scene.space_words.len() as u32;
    scene.frame.num_portals = scene.portals.len() as u32;
    scene
}

/// Selection by power: sets each light's `select_pdf` from `weights` and
/// returns the inclusive CDF. A light whose weight underflows to 0 is never
/// picked by NEE; BSDF sampling still finds it, with full MIS weight since
/// its light pdf is 0, so the image stays unbiased. (Zero-area triangles and
/// all-zero emission are not lights at all.)
fn select_by_power(lights: &mut [Light], weights: &[f32]) -> Vec<f32> {
    let total: f64 = weights.iter().map(|&w| w as f64).sum();
    let mut light_cdf = Vec::with_capacity(lights.len());
    let mut acc = 0.0f64;
    for (l, w) in lights.iter_mut().zip(weights) {
        let p = if total > 0.0 { *w as f64 / total } else { 1.0 / weights.len() as f64 };
        l.select_pdf = p as f32;
        acc += p;
        light_cdf.push(acc as f32);
    }
    if let Some(last) = light_cdf.last_mut() {
        *last = 1.0;
    }
    light_cdf
}

/// The scene's projected area averaged over directions: for 64 directions
/// (a spherical Fibonacci set) the fraction of 16 × 16 parallel rays
/// through the bounding disk that hit anything, times the disk's area.
fn mean_projected_area(scene: &SceneData) -> f64 {
    if scene.num_prims() == 0 {
        return 0.0;
    }
    let n = &scene.bvh.nodes[0];
    let c = (Vec3::from(n.min) + Vec3::from(n.max)) * 0.5;
    let r = scene.bvh.bounds_radius().max(1e-3) * 1.001;
    let (dirs, grid) = (64u32, 16u32);
    let mut hits = 0u64;
    for k in 0..dirs {
        let z = 1.0 - (2.0 * k as f32 + 1.0) / dirs as f32;
        let phi = k as f32 * 2.399_963_2;
        let s = (1.0 - z * z).max(0.0).sqrt();
        let (sin, cos) = crate::trig::sin_cos(phi);
        let d = Vec3::new(s * cos, s * sin, z);
        let (t, b) = crate::sampling::onb(d);
        for i in 0..grid {
            for j in 0..grid {
                let (x, y) = (2.0 * (i as f32 + 0.5) / grid as f32 - 1.0, 2.0 * (j as f32 + 0.5) / grid as f32 - 1.0);
                if x * x + y * y > 1.0 {
                    continue;
                }
                let o = c - d * r + (t * x + b * y) * r;
                let ray = crate::geometry::Ray { origin: o, dir: d };
                if crate::bvh::occluded(scene, &ray, 2.0 * r) {
                    hits += 1;
                }
            }
        }
    }
    // Rays per direction: those inside the disk (π/4 of the grid).
    let inside = (0..grid * grid)
        .filter(|&q| {
            let (x, y) = (2.0 * ((q / grid) as f32 + 0.5) / grid as f32 - 1.0, 2.0 * ((q % grid) as f32 + 0.5) / grid as f32 - 1.0);
            x * x + y * y <= 1.0
        })
        .count() as f64;
    hits as f64 / (inside * dirs as f64) * std::f64::consts::PI * (r as f64) * (r as f64)
}

pub fn luminance(c: [f32; 3]) -> f32 {
    0.2126 * c[0] + 0.7152 * c[1] + 0.0722 * c[2]
}

/// The largest coordinate magnitude of the scene's bounding box (world
/// space, instances and CSG included: the root of the BVH2).
fn max_abs_coordinate(bvh: &Bvh) -> f32 {
    if bvh.prim_refs.is_empty() && bvh.nodes.len() <= 1 {
        return 0.0;
    }
    let n = &bvh.nodes[0];
    Vec3::from(n.min).abs().max(Vec3::from(n.max).abs()).max_element()
}

fn camera_frame(c: &CameraDesc) -> Frame {
    let forward = (c.look_at - c.position).normalize();
    let right = forward.cross(c.up).normalize();
    let up = right.cross(forward);
    let tan = (c.fov_deg.to_radians() * 0.5).tan();
    let aspect = c.width as f32 / c.height as f32;
    let v4 = |v: Vec3| [v.x, v.y, v.z, 0.0];
    Frame {
        cam_pos: v4(c.position),
        cam_forward: v4(forward),
        cam_right: v4(right * tan * aspect),
        cam_up: v4(up * tan),
        width: c.width,
        height: c.height,
        ..Default::default()
    }
}
