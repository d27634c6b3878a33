//! The render plan: what a scene calls for and what therefore runs and is
//! compiled, derived once for both backends (`liar-gpu render --explain`).
//!
//! - **Effects**: the BSDF kinds in use, delta surfaces (caustics),
//!   emitters by kind, the sky and its map, instancing, CSG, subdivision,
//!   each with the material or shape that caused it and its file:line:col.
//! - **Passes**: the path tracer's camera pass, or the photon mapper's
//!   photon tracing, global map, caustic map (only with a delta surface that
//!   light can leave through), irradiance records and final gather (only
//!   with final gathering on and a non-delta surface to gather from).
//! - **Features**: the WGSL feature switches the GPU kernels are composed
//!   with ([`Features::of_scene`], the very set the renderer uses) and the
//!   CPU backend's specialised paths.
//! - **Buffers** with their sizes, and the memory they need against the
//!   host's and (when there is an adapter) the device's limits.
//!
//! The JSON form's schema is in docs/explain.md.

use serde::Serialize;

use crate::gpu::compose::Features;
use crate::layout::Material;
use crate::scene::{Geometry, Integrator, LightDesc, MaterialDesc, SceneDesc, SkyDesc};
use crate::scene_data::SceneData;

#[derive(Debug, Clone, Serialize)]
pub struct Effect {
    pub name: String,
    /// Why: the material, shape, light or table that caused it.
    pub reason: String,
    /// `file:line:col` of that material, shape, light or table.
    pub at: Option<String>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Pass {
    pub name: String,
    pub runs: bool,
    pub reason: String,
}

#[derive(Debug, Clone, Serialize)]
pub struct Buffer {
    pub name: String,
    pub bytes: u64,
}

#[derive(Debug, Clone, Serialize)]
pub struct Memory {
    /// The scene's flat buffers, the film and (photon mapper) the estimated
    /// photon data, bytes.
    pub total_bytes: u64,
    /// The largest single buffer, bytes (against the storage-binding limit).
    pub largest_buffer_bytes: u64,
    /// MemAvailable of /proc/meminfo, where there is one.
    pub host_available_bytes: Option<u64>,
    /// The GPU adapter the plan was checked against, if any.
    pub device: Option<String>,
    pub device_storage_binding_limit: Option<u64>,
    pub device_max_buffer_size: Option<u64>,
}

#[derive(Debug, Clone, Serialize)]
pub struct Plan {
    pub scene: String,
    pub integrator: String,
    pub effects: Vec<Effect>,
    pub passes: Vec<Pass>,
    /// The GPU kernels' feature switches.
    pub features: Vec<String>,
    /// The CPU backend's specialised code paths, with why.
    pub cpu_paths: Vec<Pass>,
    pub buffers: Vec<Buffer>,
    pub memory: Memory,
}

/// Where things are in the scene file, found by their table headers.
struct Locator<'a> {
    path: String,
    text: &'a str,
}

impl Locator<'_> {
    fn at_offset(&self, offset: usize) -> String {
        let line = self.text[..offset].matches('\n').count() + 1;
        let col = offset - self.text[..offset].rfind('\n').map_or(0, |i| i + 1) + 1;
        format!("{}:{line}:{col}", self.path)
    }

    /// The `n`-th (0-based) line that starts with `header`.
    fn header(&self, header: &str, n: usize) -> Option<String> {
        let mut offset = 0;
        let mut seen = 0;
        for line in self.text.split_inclusive('\n') {
            if line.trim_start().starts_with(header) {
                if seen == n {
                    return Some(self.at_offset(offset + (line.len() - line.trim_start().len())));
                }
                seen += 1;
            }
            offset += line.len();
        }
        None
    }

    fn material(&self, name: &str) -> Option<String> {
        self.header(&format!("[materials.{name}]"), 0).or_else(|| self.header(&format!("[materials.\"{name}\"]"), 0))
    }

    fn shape(&self, index: usize) -> Option<String> {
        self.header("[[shapes]]", index)
    }
}

fn material_kind(m: &MaterialDesc) -> &'static str {
    match m {
        MaterialDesc::Diffuse { .. } => "diffuse",
        MaterialDesc::Mirror { .. } => "mirror",
        MaterialDesc::Dielectric { .. } => "dielectric",
        MaterialDesc::Conductor { .. } => "conductor",
        MaterialDesc::ThinDielectric { .. } => "thin_dielectric",
        MaterialDesc::Plastic { .. } => "plastic",
        MaterialDesc::AshikhminShirley { .. } => "ashikhmin_shirley",
    }
}

fn geometry_kind(g: &Geometry) -> &'static str {
    match g {
        Geometry::Sphere { .. } => "sphere",
        Geometry::Disk { .. } => "disk",
        Geometry::Instance { .. } => "instance",
        Geometry::Triangles { .. } => "triangles",
        Geometry::Csg(_) => "csg",
    }
}

fn bytes_of<T>(v: &[T]) -> u64 {
    std::mem::size_of_val(v) as u64
}

/// A bound on the photon data of one pass: every path stores at most one
/// photon per bounce; the global and caustic maps, their grids and the
/// records are each at most that many photons (an estimate: the buffers
/// grow on demand to what a pass stores).
pub const PHOTON_STORES_PER_PATH: u64 = 4;

/// The plan of `desc` (built into `scene`), read against the scene file's
/// text `source` for locations, and against `device` when given.
pub fn plan(desc: &SceneDesc, scene: &SceneData, source: &str, device: Option<&crate::gpu::GpuContext>) -> Plan {
    let loc = Locator { path: desc.path.display().to_string(), text: source };
    let features = Features::of_scene(scene);
    let mut effects = Vec::new();
    let mut effect = |name: &str, reason: String, at: Option<String>| effects.push(Effect { name: name.into(), reason, at });

    // Materials that shapes use, in file order, with their first user.
    let mut used: Vec<(usize, usize)> = Vec::new(); // (material, shape)
    let mut note_use = |m: u32, s: usize| {
        if !used.iter().any(|&(k, _)| k == m as usize) {
            used.push((m as usize, s));
        }
    };
    for (i, s) in desc.shapes.iter().enumerate() {
        note_use(s.material, i);
    }
    // Objects' shapes (seen through instances) count as their first instance's.
    if let Some(first) = desc.shapes.iter().position(|s| matches!(s.geometry, Geometry::Instance { .. })) {
        for (_, shapes) in &desc.objects {
            for s in shapes {
                note_use(s.material, first);
            }
        }
    }
    used.sort();
    let mut kinds_seen: Vec<&str> = Vec::new();
    for &(m, shape) in &used {
        let Some((name, md)) = desc.materials.get(m) else { continue };
        let kind = material_kind(md);
        if !kinds_seen.contains(&kind) {
            kinds_seen.push(kind);
            effect(&format!("bsdf:{kind}"), format!("material `{name}` (type \"{kind}\"), first used by shape {shape}"), loc.material(name));
        }
    }
    // Caustics: a delta surface that light can leave through.
    // One entry per delta material in use.
    for &(m, shape) in used.iter().filter(|&&(m, _)| scene.materials.get(m).is_some_and(crate::bsdf::bsdf_has_delta_lobe)) {
        let (name, md) = &desc.materials[m];
        effect("caustics", format!("material `{name}` (type \"{}\") has a delta lobe and is used by shape {shape}", material_kind(md)), loc.material(name));
    }
    for (i, s) in desc.shapes.iter().enumerate() {
        if s.emission.is_some() {
            effect("area_light", format!("shape {i} ({}) has `emission`", geometry_kind(&s.geometry)), loc.shape(i));
        }
    }
    for (i, l) in desc.lights.iter().enumerate() {
        let kind = match l {
            LightDesc::Point { .. } => "point",
            LightDesc::Spot { .. } => "spot",
            LightDesc::Directional { .. } => "directional",
        };
        effect(&format!("{kind}_light"), format!("light {i} has type \"{kind}\""), loc.header("[[lights]]", i));
    }
    match &desc.sky {
        Some(SkyDesc::Constant(_)) => effect("sky", "[sky] with a constant radiance".into(), loc.header("[sky]", 0)),
        Some(SkyDesc::Map { width, height, .. }) => effect("environment_map", format!("[sky] has a {width}×{height} map, importance-sampled"), loc.header("[sky]", 0)),
        None => {}
    }
    if !scene.portals.is_empty() {
        let n = scene.portals.len();
        effect("portals", format!("the sky enters through {n} portal{}: its samples and photons start there", if n == 1 { "" } else { "s" }), loc.header("[[portals]]", 0));
    }
    if !scene.instances.is_empty() {
        let first = desc.shapes.iter().position(|s| matches!(s.geometry, Geometry::Instance { .. }));
        effect("instancing", format!("{} instances of {} objects: a two-level BVH", scene.instances.len(), desc.objects.len()), first.and_then(|i| loc.shape(i)));
    }
    if !scene.csgs.is_empty() {
        let first = desc.shapes.iter().position(|s| matches!(s.geometry, Geometry::Csg(_)));
        effect("csg", format!("{} CSG solids", scene.csgs.len()), first.and_then(|i| loc.shape(i)));
    }
    // Media: each dielectric in use that holds one, the camera's, and the
    // index-matched dielectrics (no surface at all).
    if scene.has_media {
        if let Some(m) = desc.render.medium {
            effect("medium", format!("[render] medium = \"{}\" fills the space around the camera (Beer's law)", desc.media[m as usize].0), loc.header("[render]", 0));
        }
        for &(m, shape) in &used {
            if let Some((name, MaterialDesc::Dielectric { ior, ior_outside, medium })) = desc.materials.get(m) {
                if let Some(k) = medium {
                    effect("medium", format!("material `{name}` holds medium `{}` (Beer's law, nested by priority), used by shape {shape}", desc.media[*k as usize].0), loc.material(name));
                } else if ior == ior_outside {
                    effect("medium", format!("material `{name}` is index-matched (ior = ior_outside): no surface, skipped by every ray"), loc.material(name));
                }
            }
        }
    }
    // Textures: one entry per material in use that has one.
    for &(m, shape) in &used {
        let (Some((name, _)), Some(slots)) = (desc.materials.get(m), desc.material_textures.get(m)) else { continue };
        for t in slots.iter().flatten() {
            let kind = match desc.textures[*t as usize] {
                crate::texture::TextureDesc::Image { width, height, .. } => format!("a {width}×{height} image"),
                crate::texture::TextureDesc::Checker { .. } => "a uv checker".into(),
                crate::texture::TextureDesc::CheckerVolume { .. } => "a 3D checker in shader space".into(),
            };
            effect("texture", format!("material `{name}` has {kind}, used by shape {shape}"), loc.material(name));
        }
    }
    // Subdivision is applied while reading; its trace is the `levels` key.
    if let Some(at) = subdivided_shape(source) {
        effect("subdivision", format!("shape {at} has `levels` (Loop subdivision, applied on the host)"), loc.shape(at));
    }

    // Passes.
    let mut passes = Vec::new();
    let mut pass = |name: &str, runs: bool, reason: &str| passes.push(Pass { name: name.into(), runs, reason: reason.into() });
    let caustics = features.0.contains("HAS_CAUSTICS");
    let gather_from = scene.materials.iter().any(|m: &Material| !crate::bsdf::bsdf_is_delta(m));
    match desc.render.integrator {
        Integrator::Path => {
            pass("camera (path tracer)", true, "the integrator is \"path\"");
        }
        Integrator::Photon => {
            let p = &desc.photons;
            pass("photon tracing", true, "the integrator is \"photon\"");
            pass(
                "photon importance",
                p.importance && scene.frame.num_lights > 0,
                if p.importance { "[photons] importance: passes after the first steer half their photons to what the camera sees" } else { "[photons] importance = false: uniform shooting" },
            );
            pass("global photon map", true, "photons on non-delta surfaces after at least one bounce");
            pass(
                "caustic map",
                caustics,
                if caustics { "a delta surface can form caustics (see the caustics effect)" } else { "no delta surface: no light path can form a caustic" },
            );
            let records = p.final_gather && gather_from;
            let why = if !p.final_gather {
                "[photons] final_gather = false"
            } else if !gather_from {
                "no non-delta surface to gather from"
            } else {
                "final gathering reads cached irradiance (Christensen 1999)"
            };
            pass("irradiance records", records, why);
            pass("final gather (camera)", true, if records { "gather rays read the records" } else { "the camera pass reads the maps directly" });
        }
    }
    let aovs: Vec<&str> = desc.render.aovs.iter().map(|a| a.name()).collect();
    pass(
        "AOV layers",
        !aovs.is_empty(),
        &if aovs.is_empty() { "no [render] aovs or --aov".to_string() } else { format!("{}: one pass of camera rays after the render (docs/aovs.md)", aovs.join(", ")) },
    );

    let cpu_paths = vec![
        Pass {
            name: "diffuse packet path (AVX2, 8 paths at a time)".into(),
            runs: desc.render.integrator == Integrator::Path && crate::cpu::packet_diffuse::applies(scene),
            reason: "diffuse triangles lit by area lights, no sky, spheres, instances, CSG or shading normals".into(),
        },
        Pass {
            name: match (&scene.bvh8, &scene.bvh4) {
                (Some(_), _) if scene.two_level() => "two-level BVH8 traversal (AVX2)".into(),
                (Some(_), _) => "BVH8 traversal (AVX2)".into(),
                (None, Some(_)) => "BVH4 traversal".into(),
                _ => "BVH2 traversal (two-level or CSG)".into(),
            },
            runs: true,
            reason: match (scene.two_level(), scene.bvh8.is_some()) {
                (true, true) => "two levels: the instances' objects in the BVH8 too; CSG solids walk their BVH2s".into(),
                (true, false) => "instances or CSG walk the two-level BVH2".into(),
                _ => "a one-level scene".into(),
            },
        },
    ];

    // Buffers (the scene's flat arrays as both backends hold them).
    let mut buffers = vec![
        Buffer { name: "triangles".into(), bytes: bytes_of(&scene.triangles) },
        Buffer { name: "spheres".into(), bytes: bytes_of(&scene.spheres) },
        Buffer { name: "materials".into(), bytes: bytes_of(&scene.materials) },
        Buffer { name: "lights".into(), bytes: bytes_of(&scene.lights) },
        Buffer { name: "light cdf".into(), bytes: bytes_of(&scene.light_cdf) },
        Buffer { name: "bvh2 nodes".into(), bytes: bytes_of(&scene.bvh.nodes) },
        Buffer { name: "primitive references".into(), bytes: bytes_of(&scene.bvh.prim_refs) },
    ];
    if let Some(cw) = &scene.cwbvh {
        buffers.push(Buffer { name: "cwbvh nodes (GPU)".into(), bytes: bytes_of(&cw.nodes) });
    }
    for (name, bytes) in [
        ("environment map", bytes_of(&scene.env_data)),
        ("instances", bytes_of(&scene.instances)),
        ("uvs", bytes_of(&scene.uvs)),
        ("csg records", bytes_of(&scene.csgs)),
    ] {
        if bytes > 0 {
            buffers.push(Buffer { name: name.into(), bytes });
        }
    }
    let pixels = scene.frame.width as u64 * scene.frame.height as u64;
    buffers.push(Buffer { name: "film (exact sums, host)".into(), bytes: pixels * (crate::film::accum::CHANNELS as u64 * 16 + 8) });
    buffers.push(Buffer { name: "film (block sums, GPU)".into(), bytes: pixels * 32 });
    if desc.render.integrator == Integrator::Photon {
        let photons = desc.photons.count as u64 * PHOTON_STORES_PER_PATH * crate::gpu::photon_buffers::PHOTON_BYTES;
        buffers.push(Buffer { name: "photon maps, grids and records (one pass, estimate)".into(), bytes: photons * 3 });
    }
    let total_bytes = buffers.iter().map(|b| b.bytes).sum();
    let largest_buffer_bytes = buffers.iter().map(|b| b.bytes).max().unwrap_or(0);
    let memory = Memory {
        total_bytes,
        largest_buffer_bytes,
        host_available_bytes: host_available(),
        device: device.map(|c| c.device_label()),
        device_storage_binding_limit: device.map(|c| c.max_storage_binding()),
        device_max_buffer_size: device.map(|c| c.device.limits().max_buffer_size),
    };
    Plan {
        scene: desc.path.display().to_string(),
        integrator: match desc.render.integrator {
            Integrator::Path => "path".into(),
            Integrator::Photon => "photon".into(),
        },
        effects,
        passes,
        features: features.names().into_iter().map(String::from).collect(),
        cpu_paths,
        buffers,
        memory,
    }
}

/// The index of the first `[[shapes]]` table with a `levels` key, if any.
fn subdivided_shape(source: &str) -> Option<usize> {
    let value: toml::Value = toml::from_str(source).ok()?;
    let shapes = value.get("shapes")?.as_array()?;
    shapes.iter().position(|s| s.get("levels").is_some())
}

use crate::limits::{host_available, human};

impl std::fmt::Display for Plan {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        writeln!(f, "plan for {} (integrator \"{}\")", self.scene, self.integrator)?;
        writeln!(f, "effects:")?;
        for e in &self.effects {
            writeln!(f, "  {:<18} {}{}", e.name, e.reason, e.at.as_ref().map(|a| format!("  [{a}]")).unwrap_or_default())?;
        }
        writeln!(f, "passes:")?;
        for p in &self.passes {
            writeln!(f, "  {} {:<22} {}", if p.runs { "runs   " } else { "skipped" }, p.name, p.reason)?;
        }
        writeln!(f, "GPU kernels compiled with: {}", self.features.join(", "))?;
        writeln!(f, "CPU backend:")?;
        for p in &self.cpu_paths {
            writeln!(f, "  {} {} ({})", if p.runs { "uses   " } else { "not    " }, p.name, p.reason)?;
        }
        writeln!(f, "buffers:")?;
        for b in self.buffers.iter().filter(|b| b.bytes > 0) {
            writeln!(f, "  {:<52} {:>12}", b.name, human(b.bytes))?;
        }
        let m = &self.memory;
        write!(f, "memory: {} in all, largest buffer {}", human(m.total_bytes), human(m.largest_buffer_bytes))?;
        if let Some(h) = m.host_available_bytes {
            write!(f, "; host has {} available{}", human(h), if m.total_bytes > h { " (TOO LITTLE)" } else { "" })?;
        }
        match (&m.device, m.device_storage_binding_limit) {
            (Some(d), Some(l)) => write!(
                f,
                "; device {d}: storage-binding limit {}{}",
                human(l),
                if m.largest_buffer_bytes > l { " (exceeded: split over bindings where the kernels allow it, else refused)" } else { "" }
            )?,
            _ => write!(f, "; no GPU adapter to check against")?,
        }
        writeln!(f)
    }
}
