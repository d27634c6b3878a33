//! glTF 2.0 import (`.gltf` and `.glb`, read by the `gltf` crate): a whole
//! file as a scene (`liar-gpu render model.glb`) or placed inside a TOML
//! scene (`[[shapes]] type = "gltf"`). The mapping is in
//! docs/scene-format.md ("glTF"); in short:
//!
//! - the default scene's node tree, each node's matrix or TRS; triangle
//!   primitives (positions, normals, TEXCOORD_0, indices); a mesh that
//!   several nodes use becomes an object with instances (unless it emits);
//! - metallic–roughness materials: transmission ≥ ½
//!   (KHR_materials_transmission) → a smooth dielectric of KHR_materials_ior
//!   (1.5); metallic ≥ ½ → a GGX conductor whose η, k give the base colour
//!   at normal incidence (Gulbrandsen 2014, edge tint = base colour),
//!   α = roughness²; else a plastic (ior 1.5, α = roughness²) of the base
//!   colour, its texture (sRGB) times the factor when there is one;
//!   emissive factor × KHR_materials_emissive_strength → a one-sided
//!   Lambertian emitter;
//! - KHR_lights_punctual point, spot and directional lights (colour ×
//!   intensity, taken as W/sr and W/m²);
//! - the first camera in the tree (perspective yfov, its aspect).
//!
//! What does not map (normal, occlusion, metallic-roughness and emissive
//! textures, alpha blending and masks, non-triangle primitives, orthographic
//! cameras) is named in one warning per material or primitive kind, never
//! dropped silently.

use std::path::Path;

use glam::{Mat3, Mat4, Vec3};

use super::{CameraDesc, Geometry, LightDesc, MaterialDesc, ShapeDesc};
use crate::texture::TextureDesc;

/// What one glTF file adds to a scene; material, texture and object
/// indices start at the offsets given to [`import`].
#[derive(Debug, Default)]
pub struct GltfImport {
    pub shapes: Vec<ShapeDesc>,
    pub materials: Vec<(String, MaterialDesc)>,
    pub material_textures: Vec<[Option<u32>; 2]>,
    pub textures: Vec<TextureDesc>,
    pub objects: Vec<(String, Vec<ShapeDesc>)>,
    pub lights: Vec<LightDesc>,
    /// The first camera: position, look-at point, up, vertical fov in
    /// degrees, aspect (None: the file's, or 1).
    pub camera: Option<(Vec3, Vec3, Vec3, f32, Option<f32>)>,
    /// World bounds of every vertex (for a default framing).
    pub bounds: Option<(Vec3, Vec3)>,
    /// What could not be mapped, one line each.
    pub warnings: Vec<String>,
}

/// Indices already taken in the scene the file goes into.
#[derive(Clone, Copy, Debug, Default)]
pub struct Offsets {
    pub materials: u32,
    pub textures: u32,
    pub objects: u32,
}

/// The plastic of a primitive without a material (glTF's default: white,
/// metallic 1 and roughness 1 would be an odd grey metal; a diffuse-looking
/// white plastic is what viewers show).
fn default_material() -> MaterialDesc {
    MaterialDesc::Plastic { albedo: [0.8; 3], ior: 1.5, alpha: 1.0 }
}

/// Gulbrandsen 2014: the η and k whose normal-incidence reflectance is `r`
/// with edge tint `g` (per channel).
pub fn artist_conductor(r: [f32; 3], g: [f32; 3]) -> ([f32; 3], [f32; 3]) {
    let mut eta = [0.0; 3];
    let mut k = [0.0; 3];
    for c in 0..3 {
        let r = r[c].clamp(0.0, 0.99);
        let g = g[c].clamp(0.0, 1.0);
        let sr = r.sqrt();
        let n = g * (1.0 - r) / (1.0 + r) + (1.0 - g) * (1.0 + sr) / (1.0 - sr);
        let k2 = (r * (n + 1.0) * (n + 1.0) - (n - 1.0) * (n - 1.0)) / (1.0 - r);
        eta[c] = n;
        k[c] = k2.max(0.0).sqrt();
    }
    (eta, k)
}

fn srgb_to_linear(c: u8) -> f32 {
    let c = c as f32 / 255.0;
    if c <= 0.04045 {
        c / 12.92
    } else {
        ((c + 0.055) / 1.055).powf(2.4)
    }
}

/// A glTF image as linear RGB (colour data is sRGB), times `factor`.
fn image_texture(img: &gltf::image::Data, factor: [f32; 3]) -> Result<TextureDesc, String> {
    use gltf::image::Format as F;
    let channels = match img.format {
        F::R8 => 1,
        F::R8G8 => 2,
        F::R8G8B8 => 3,
        F::R8G8B8A8 => 4,
        other => return Err(format!("a base colour image of format {other:?} (8-bit images only)")),
    };
    let texels = img
        .pixels
        .chunks_exact(channels)
        .map(|p| {
            let (r, g, b) = if channels >= 3 { (p[0], p[1], p[2]) } else { (p[0], p[0], p[0]) };
            [srgb_to_linear(r) * factor[0], srgb_to_linear(g) * factor[1], srgb_to_linear(b) * factor[2]]
        })
        .collect();
    Ok(TextureDesc::Image { width: img.width, height: img.height, texels: std::sync::Arc::new(texels), wrap: crate::texture::WRAP_REPEAT })
}

/// Reads `path` and places it by `xf`.
pub fn import(path: &Path, xf: Mat4, at: Offsets) -> Result<GltfImport, String> {
    let (doc, buffers, images) = gltf::import(path).map_err(|e| format!("cannot read glTF `{}`: {e}", path.display()))?;
    let mut out = GltfImport::default();
    // Materials, in the file's order, then the default one.
    let mut emission: Vec<Option<[f32; 3]>> = Vec::new();
    for (i, m) in doc.materials().enumerate() {
        let name = m.name().map(str::to_string).unwrap_or_else(|| format!("material {i}"));
        let mut lost = Vec::new();
        let pbr = m.pbr_metallic_roughness();
        let base = pbr.base_color_factor();
        let colour = [base[0], base[1], base[2]];
        let alpha = (pbr.roughness_factor() * pbr.roughness_factor()).clamp(0.0, 1.0);
        let transmission = m.transmission().map_or(0.0, |t| t.transmission_factor());
        let mut texture = None;
        let desc = if transmission >= 0.5 {
            MaterialDesc::Dielectric { ior: m.ior().unwrap_or(1.5), ior_outside: 1.0, medium: None }
        } else if pbr.metallic_factor() >= 0.5 {
            let (eta, k) = artist_conductor(colour, colour);
            if pbr.base_color_texture().is_some() {
                lost.push("base colour texture (on a metal)");
            }
            MaterialDesc::Conductor { eta, k, alpha: [alpha; 2], tangent: None }
        } else {
            if let Some(info) = pbr.base_color_texture() {
                if info.tex_coord() != 0 {
                    lost.push("base colour texture on TEXCOORD_1+");
                } else {
                    match image_texture(&images[info.texture().source().index()], colour) {
                        Ok(t) => {
                            texture = Some(at.textures + out.textures.len() as u32);
                            out.textures.push(t);
                        }
                        Err(_) => lost.push("base colour texture (not 8-bit)"),
                    }
                }
            }
            MaterialDesc::Plastic { albedo: colour, ior: 1.5, alpha }
        };
        if pbr.metallic_roughness_texture().is_some() {
            lost.push("metallic-roughness texture");
        }
        if m.normal_texture().is_some() {
            lost.push("normal texture");
        }
        if m.occlusion_texture().is_some() {
            lost.push("occlusion texture");
        }
        if m.emissive_texture().is_some() {
            lost.push("emissive texture");
        }
        if m.alpha_mode() != gltf::material::AlphaMode::Opaque {
            lost.push("alpha mode (rendered opaque)");
        }
        if transmission > 0.0 && transmission < 0.5 {
            lost.push("partial transmission (rendered opaque)");
        }
        if !lost.is_empty() {
            out.warnings.push(format!("glTF material `{name}`: not mapped: {}", lost.join(", ")));
        }
        let e = m.emissive_factor();
        let s = m.emissive_strength().unwrap_or(1.0);
        emission.push(if e.iter().any(|&c| c > 0.0) { Some([e[0] * s, e[1] * s, e[2] * s]) } else { None });
        out.materials.push((format!("gltf:{name}"), desc));
        out.material_textures.push([texture, None]);
    }
    let default_index = out.materials.len() as u32;
    out.materials.push(("gltf:default".into(), default_material()));
    out.material_textures.push([None, None]);
    emission.push(None);

    let scene = doc.default_scene().or_else(|| doc.scenes().next()).ok_or_else(|| format!("glTF `{}` has no scene", path.display()))?;
    // How many nodes use each mesh: those used more than once become objects.
    let mut uses = vec![0u32; doc.meshes().len()];
    fn count(n: gltf::Node, uses: &mut [u32]) {
        if let Some(m) = n.mesh() {
            uses[m.index()] += 1;
        }
        for c in n.children() {
            count(c, uses);
        }
    }
    for n in scene.nodes() {
        count(n, &mut uses);
    }
    let mut object_of: Vec<Option<u32>> = vec![None; doc.meshes().len()];
    let mut stack: Vec<(gltf::Node, Mat4)> = scene.nodes().map(|n| (n, xf)).collect();
    stack.reverse();
    while let Some((node, parent)) = stack.pop() {
        let world = parent * Mat4::from_cols_array_2d(&node.transform().matrix());
        for c in node.children().collect::<Vec<_>>().into_iter().rev() {
            stack.push((c, world));
        }
        if let Some(cam) = node.camera() {
            if out.camera.is_none() {
                match cam.projection() {
                    gltf::camera::Projection::Perspective(p) => {
                        let pos = world.transform_point3(Vec3::ZERO);
                        let fwd = world.transform_vector3(-Vec3::Z).normalize();
                        let up = world.transform_vector3(Vec3::Y).normalize();
                        out.camera = Some((pos, pos + fwd, up, p.yfov().to_degrees(), p.aspect_ratio()));
                    }
                    gltf::camera::Projection::Orthographic(_) => out.warnings.push("glTF orthographic camera: not mapped (a perspective framing instead)".into()),
                }
            }
        }
        if let Some(light) = node.light() {
            let c = light.color();
            let i = light.intensity();
            let power = [c[0] * i, c[1] * i, c[2] * i];
            let position = world.transform_point3(Vec3::ZERO);
            let direction = world.transform_vector3(-Vec3::Z).normalize();
            use gltf::khr_lights_punctual::Kind;
            out.lights.push(match light.kind() {
                Kind::Point => LightDesc::Point { position, intensity: power },
                Kind::Directional => LightDesc::Directional { direction, irradiance: power },
                Kind::Spot { inner_cone_angle, outer_cone_angle } => LightDesc::Spot { position, direction, intensity: power, cos_outer: outer_cone_angle.cos(), cos_inner: inner_cone_angle.cos(), linear_angle: false },
            });
        }
        let Some(mesh) = node.mesh() else { continue };
        let shared = uses[mesh.index()] > 1 && !mesh.primitives().any(|p| p.material().index().and_then(|i| emission[i]).is_some());
        if shared {
            let obj = match object_of[mesh.index()] {
                Some(o) => o,
                None => {
                    let shapes = mesh_shapes(&mesh, &buffers, Mat4::IDENTITY, default_index, at, &emission, &mut out)?;
                    let o = at.objects + out.objects.len() as u32;
                    out.objects.push((format!("gltf:{}", mesh.name().unwrap_or("mesh")), shapes));
                    object_of[mesh.index()] = Some(o);
                    o
                }
            };
            grow_bounds(&mut out.bounds, &out.objects[(obj - at.objects) as usize].1, world);
            out.shapes.push(ShapeDesc { geometry: Geometry::Instance { object: obj, to_world: world }, material: at.materials + default_index, emission: None, emission_texture: None, flip_normals: false, two_sided: false, space: world.inverse() });
        } else {
            let shapes = mesh_shapes(&mesh, &buffers, world, default_index, at, &emission, &mut out)?;
            grow_bounds(&mut out.bounds, &shapes, Mat4::IDENTITY);
            out.shapes.extend(shapes);
        }
    }
    Ok(out)
}

fn grow_bounds(bounds: &mut Option<(Vec3, Vec3)>, shapes: &[ShapeDesc], to_world: Mat4) {
    for s in shapes {
        if let Geometry::Triangles { positions, .. } = &s.geometry {
            for p in positions {
                let p = to_world.transform_point3(*p);
                let (lo, hi) = bounds.get_or_insert((p, p));
                *lo = lo.min(p);
                *hi = hi.max(p);
            }
        }
    }
}

/// The triangle primitives of `mesh`, placed by `xf` (object space for
/// an object: identity).
fn mesh_shapes(mesh: &gltf::Mesh, buffers: &[gltf::buffer::Data], xf: Mat4, default_index: u32, at: Offsets, emission: &[Option<[f32; 3]>], out: &mut GltfImport) -> Result<Vec<ShapeDesc>, String> {
    let normal_xf = Mat3::from_mat4(xf).inverse().transpose();
    let mirrors = Mat3::from_mat4(xf).determinant() < 0.0;
    let mut shapes = Vec::new();
    for prim in mesh.primitives() {
        if prim.mode() != gltf::mesh::Mode::Triangles {
            let w = format!("glTF primitive mode {:?}: not mapped (triangles only)", prim.mode());
            if !out.warnings.contains(&w) {
                out.warnings.push(w);
            }
            continue;
        }
        let reader = prim.reader(|b| Some(&buffers[b.index()]));
        let Some(pos) = reader.read_positions() else { continue };
        let positions: Vec<Vec3> = pos.map(|p| xf.transform_point3(Vec3::from(p))).collect();
        let idx: Vec<u32> = match reader.read_indices() {
            Some(i) => i.into_u32().collect(),
            None => (0..positions.len() as u32).collect(),
        };
        if idx.iter().any(|&i| i as usize >= positions.len()) {
            return Err(format!("glTF mesh `{}`: an index past its {} vertices", mesh.name().unwrap_or("?"), positions.len()));
        }
        let indices: Vec<[u32; 3]> = idx.chunks_exact(3).map(|t| [t[0], t[1], t[2]]).collect();
        let vnormals: Option<Vec<Vec3>> = reader.read_normals().map(|n| n.map(|n| (normal_xf * Vec3::from(n)).normalize_or_zero()).collect());
        let normals = vnormals.filter(|n| n.len() == positions.len()).map(|n| indices.iter().map(|t| [n[t[0] as usize], n[t[1] as usize], n[t[2] as usize]]).collect());
        // glTF's v runs down the image, ours up.
        let vuvs: Option<Vec<[f32; 2]>> = reader.read_tex_coords(0).map(|t| t.into_f32().map(|[u, v]| [u, 1.0 - v]).collect());
        let uvs = vuvs.filter(|u| u.len() == positions.len()).map(|u| indices.iter().map(|t| [u[t[0] as usize], u[t[1] as usize], u[t[2] as usize]]).collect());
        let local = prim.material().index().map_or(default_index, |i| i as u32);
        shapes.push(ShapeDesc {
            geometry: Geometry::Triangles { positions, indices, normals, uvs },
            material: at.materials + local,
            emission: emission[local as usize],
            emission_texture: None,
            flip_normals: mirrors,
            two_sided: false,
            space: xf.inverse(),
        });
    }
    Ok(shapes)
}

/// A camera for a file without one: looking down −Z at the bounds' centre
/// from 1.2 bounding diameters away, 40° vertical field of view.
pub fn default_framing(bounds: Option<(Vec3, Vec3)>) -> (Vec3, Vec3, Vec3, f32) {
    let (lo, hi) = bounds.unwrap_or((Vec3::splat(-1.0), Vec3::splat(1.0)));
    let c = (lo + hi) * 0.5;
    let d = (hi - lo).length().max(1e-3);
    (c + Vec3::new(0.0, 0.0, 1.2 * d), c, Vec3::Y, 40.0)
}

/// Adds an import to a scene whose materials, textures and objects it was
/// offset for (`Offsets` = their counts before), printing its warnings.
pub fn merge(desc: &mut super::SceneDesc, import: GltfImport) {
    for w in &import.warnings {
        eprintln!("warning: {w}");
    }
    desc.shapes.extend(import.shapes);
    desc.materials.extend(import.materials);
    desc.material_textures.extend(import.material_textures);
    desc.textures.extend(import.textures);
    desc.objects.extend(import.objects);
    desc.lights.extend(import.lights);
}

/// A whole glTF file as a scene: its camera (or [`default_framing`]), its
/// lights (or, without any light or emitter, a white sky of radiance 1),
/// 512 pixels wide at the camera's aspect, the TOML defaults otherwise;
/// outputs `NAME.exr` and `NAME.png` in the current directory.
pub fn scene_from_gltf(path: &Path) -> Result<super::SceneDesc, super::SceneError> {
    let stem = path.file_stem().and_then(|s| s.to_str()).unwrap_or("gltf").replace(['"', '\\'], "_");
    let toml = format!("[camera]\nposition = [0, 0, 1]\nlook_at = [0, 0, 0]\nresolution = [512, 512]\n[render]\noutput = [\"{stem}.exr\", \"{stem}.png\"]\n");
    let mut desc = super::parse_scene(path, &toml)?;
    let import = import(path, Mat4::IDENTITY, Offsets::default()).map_err(|e| super::SceneError::file(path, e))?;
    let (position, look_at, up, fov, aspect) = match import.camera {
        Some(c) => c,
        None => {
            let (p, l, u, f) = default_framing(import.bounds);
            (p, l, u, f, None)
        }
    };
    let width = 512u32;
    let height = ((width as f32 / aspect.unwrap_or(1.0)).round() as u32).clamp(1, super::parse::MAX_RESOLUTION);
    desc.camera = CameraDesc { position, look_at, up, fov_deg: fov, width, height };
    merge(&mut desc, import);
    if desc.lights.is_empty() && !desc.shapes.iter().any(|s| s.emission.is_some()) {
        desc.sky = Some(super::SkyDesc::Constant([1.0; 3]));
    }
    Ok(desc)
}
