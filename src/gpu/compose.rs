//! The one shader composition mechanism: a small preprocessor over the WGSL
//! files of `shaders/` (embedded by [`super::kernels`]).
//!
//! - `#import path/file.wgsl` inlines a file once (later imports of the same
//!   file are dropped), recursively;
//! - `#ifdef NAME`, `#ifndef NAME`, `#else`, `#endif` keep or drop lines by the
//!   feature set (nesting allowed);
//! - every composed shader starts with a prelude of constants generated from
//!   the Rust side (tags, RNG dimensions, integrator constants), so the two
//!   can never drift.
//!
//! Features are chosen per scene ([`Features::of_scene`]): a scene without
//! spheres compiles no sphere code, a scene without a sky no sky code, only
//! the materials it uses, and without a delta material (`HAS_CAUSTICS`) no
//! caustic-map code. `BVH_CWBVH` selects the compressed wide BVH
//! (the GPU default: faster on lavapipe, see docs/architecture.md); without
//! it the kernel traverses the BVH2, as the CPU reference does.

use std::collections::BTreeSet;

use super::kernels::source;
use crate::layout::tags;
use crate::rng::dims;
use crate::scene_data::SceneData;

/// With the feature `CSG_SMALL` (every CSG tree of the scene has at most
/// this many solids) the kernels' crossing loop keeps this many solids'
/// crossings instead of `CSG_MAX_LEAVES` (geometry/csg.wgsl).
pub const CSG_SMALL_LEAVES: u32 = 4;

/// Every feature switch the shaders know.
pub const FEATURES: &[&str] = &[
    "HAS_SPHERES",
    "HAS_SKY",
    "MAT_DIFFUSE",
    "MAT_MIRROR",
    "MAT_DIELECTRIC",
    "MAT_CONDUCTOR",
    "MAT_THIN_DIELECTRIC",
    "MAT_PLASTIC",
    "MAT_ASHIKHMIN_SHIRLEY",
    "HAS_PUNCTUAL_LIGHTS",
    "HAS_ENVMAP",
    "HAS_PORTALS",
    "HAS_CAUSTICS",
    "BVH_CWBVH",
    "HAS_INSTANCES",
    "HAS_CSG",
    "CSG_SMALL",
    "HAS_MEDIA",
    "HAS_FOG",
    "HAS_TEXTURES",
    "SPLIT_GEOMETRY",
    "HOT_GEOMETRY",
    "HOT_SHADING",
    "LEAF_WORDS",
];

/// The features that only add code reached through a scene's tags
/// (material kinds, spheres, punctual lights, caustic photons), not
/// bindings or BVH layouts: compiled in for a scene that lacks them they
/// must never change its image (tests/suite/explain.rs), only its speed
/// (benches/specialise.rs).
pub const TAG_FEATURES: &[&str] = &[
    "HAS_SPHERES",
    "MAT_DIFFUSE",
    "MAT_MIRROR",
    "MAT_DIELECTRIC",
    "MAT_CONDUCTOR",
    "MAT_THIN_DIELECTRIC",
    "MAT_PLASTIC",
    "MAT_ASHIKHMIN_SHIRLEY",
    "HAS_PUNCTUAL_LIGHTS",
    "HAS_CAUSTICS",
];

#[derive(Debug, Clone, PartialEq, Eq, Default)]
pub struct Features(pub BTreeSet<&'static str>);

impl Features {
    pub fn of_scene(scene: &SceneData) -> Self {
        let mut f = BTreeSet::new();
        if !scene.spheres.is_empty() {
            f.insert("HAS_SPHERES");
        }
        if scene.frame.sky_light != tags::NONE {
            f.insert("HAS_SKY");
        }
        for (kind, name) in [
            (tags::MATERIAL_DIFFUSE, "MAT_DIFFUSE"),
            (tags::MATERIAL_MIRROR, "MAT_MIRROR"),
            (tags::MATERIAL_DIELECTRIC, "MAT_DIELECTRIC"),
            (tags::MATERIAL_CONDUCTOR, "MAT_CONDUCTOR"),
            (tags::MATERIAL_THIN_DIELECTRIC, "MAT_THIN_DIELECTRIC"),
            (tags::MATERIAL_PLASTIC, "MAT_PLASTIC"),
            (tags::MATERIAL_ASHIKHMIN_SHIRLEY, "MAT_ASHIKHMIN_SHIRLEY"),
        ] {
            if scene.materials.iter().any(|m| m.kind == kind) {
                f.insert(name);
            }
        }
        if !scene.env_data.is_empty() {
            f.insert("HAS_ENVMAP");
        }
        if !scene.portals.is_empty() {
            f.insert("HAS_PORTALS");
        }
        if scene.lights.iter().any(|l| matches!(l.kind, tags::LIGHT_POINT | tags::LIGHT_SPOT | tags::LIGHT_DIRECTIONAL)) {
            f.insert("HAS_PUNCTUAL_LIGHTS");
        }
        // Caustic photons need a delta surface to leave a light path.
        if scene.materials.iter().any(crate::bsdf::bsdf_has_delta_lobe) {
            f.insert("HAS_CAUSTICS");
        }
        // Measured faster on lavapipe (docs/architecture.md); two-level for
        // instances and CSG solids (bvh/cwbvh.wgsl).
        f.insert("BVH_CWBVH");
        if !scene.instances.is_empty() {
            f.insert("HAS_INSTANCES");
        }
        if !scene.csgs.is_empty() {
            f.insert("HAS_CSG");
            // Trees of at most CSG_SMALL_LEAVES solids: the crossing loop's
            // arrays that small (geometry/csg.wgsl, CSG_LEAVES).
            if scene.csgs.iter().all(|c| c.num_leaves <= CSG_SMALL_LEAVES) {
                f.insert("CSG_SMALL");
            }
        }
        if scene.has_media {
            f.insert("HAS_MEDIA");
        }
        if scene.has_fog {
            f.insert("HAS_FOG");
        }
        if scene.has_textures {
            f.insert("HAS_TEXTURES");
        }
        Self(f)
    }

    /// A covering set of feature combinations for validation: none, all,
    /// each feature alone and each feature left out. Every pair of features
    /// appears in all four on/off combinations (all off, all on, one alone
    /// on, one alone off), so an error that needs two switches set in a
    /// particular way is caught, in 2n + 2 variants instead of 2ⁿ.
    pub fn all_variants() -> Vec<Self> {
        let set = |pred: &dyn Fn(usize) -> bool| Self(FEATURES.iter().enumerate().filter(|(i, _)| pred(*i)).map(|(_, f)| *f).collect());
        let mut v = vec![set(&|_| false), set(&|_| true)];
        for k in 0..FEATURES.len() {
            v.push(set(&|i| i == k));
            v.push(set(&|i| i != k));
        }
        v
    }

    /// These features and every one of [`TAG_FEATURES`].
    pub fn with_all_tag_features(&self) -> Self {
        let mut f = self.clone();
        f.0.extend(TAG_FEATURES.iter().copied());
        f
    }

    pub fn all() -> Self {
        Self(FEATURES.iter().copied().collect())
    }

    pub fn names(&self) -> Vec<&'static str> {
        self.0.iter().copied().collect()
    }
}

/// Constants shared with Rust, emitted at the top of every composed shader.
pub fn prelude() -> String {
    let u = |name: &str, v: u32| format!("const {name}: u32 = {v}u;\n");
    let mut s = String::from("// Generated from the Rust side by src/gpu/compose.rs.\n");
    s += &u("MATERIAL_DIFFUSE", tags::MATERIAL_DIFFUSE);
    s += &u("MATERIAL_MIRROR", tags::MATERIAL_MIRROR);
    s += &u("MATERIAL_DIELECTRIC", tags::MATERIAL_DIELECTRIC);
    s += &u("MATERIAL_CONDUCTOR", tags::MATERIAL_CONDUCTOR);
    s += &u("MATERIAL_THIN_DIELECTRIC", tags::MATERIAL_THIN_DIELECTRIC);
    s += &u("MATERIAL_PLASTIC", tags::MATERIAL_PLASTIC);
    s += &u("MATERIAL_ASHIKHMIN_SHIRLEY", tags::MATERIAL_ASHIKHMIN_SHIRLEY);
    s += &u("LIGHT_TRIANGLE", tags::LIGHT_TRIANGLE);
    s += &u("LIGHT_SPHERE", tags::LIGHT_SPHERE);
    s += &u("LIGHT_SKY", tags::LIGHT_SKY);
    s += &u("LIGHT_POINT", tags::LIGHT_POINT);
    s += &u("LIGHT_SPOT", tags::LIGHT_SPOT);
    s += &u("LIGHT_DIRECTIONAL", tags::LIGHT_DIRECTIONAL);
    s += &u("LIGHT_DISK", tags::LIGHT_DISK);
    s += &u("LIGHT_TWO_SIDED", tags::LIGHT_TWO_SIDED);
    s += &u("LIGHT_ANGLE_FALLOFF", tags::LIGHT_ANGLE_FALLOFF);
    s += &u("FLAG_FLIP_NORMAL", tags::FLAG_FLIP_NORMAL);
    s += &u("FLAG_SHADING_NORMALS", tags::FLAG_SHADING_NORMALS);
    s += &u("FLAG_DISK", tags::FLAG_DISK);
    s += &u("NONE", tags::NONE);
    s += &u("SOBOL_BITS", crate::rng::SOBOL_BITS);
    s += &u("DIM_PIXEL", dims::PIXEL);
    s += &u("DIM_BOUNCE", dims::BOUNCE);
    s += &u("DIM_PER_BOUNCE", dims::PER_BOUNCE);
    s += &u("DIM_LIGHT_SELECT", dims::LIGHT_SELECT);
    s += &u("DIM_LIGHT_UV", dims::LIGHT_UV);
    s += &u("DIM_BSDF_UV", dims::BSDF_UV);
    s += &u("DIM_ROULETTE", dims::ROULETTE);
    s += &u("DIM_QMC_END", dims::QMC_END);
    s += &u("DIM_MEDIUM", dims::MEDIUM);
    s += &u("DIM_PER_MEDIUM", dims::PER_MEDIUM);
    s += &u("RR_DEPTH", crate::integrator::path::RR_DEPTH);
    {
        use crate::integrator::photon as ph;
        use crate::rng::{gather_dims as g, photon_dims as pd, streams};
        for (name, v) in [
            ("PDIM_LIGHT_SELECT", pd::LIGHT_SELECT),
            ("PDIM_LIGHT_POS", pd::LIGHT_POS),
            ("PDIM_LIGHT_DIR", pd::LIGHT_DIR),
            ("PDIM_BOUNCE", pd::BOUNCE),
            ("PDIM_PER_BOUNCE", pd::PER_BOUNCE),
            ("PDIM_BSDF_UV", pd::BSDF_UV),
            ("PDIM_STORE", pd::STORE),
            ("PDIM_ROULETTE", pd::ROULETTE),
            ("PDIM_QMC_END", pd::QMC_END),
            ("PDIM_MEDIUM", pd::MEDIUM),
            ("PDIM_PER_MEDIUM", pd::PER_MEDIUM),
            ("PDIM_GUIDE", pd::GUIDE),
            ("GDIM_MARCH", g::MARCH),
            ("MAX_MARCH_STEPS", ph::MAX_MARCH_STEPS),
            ("GATHER_MARCH_STEPS", ph::GATHER_MARCH_STEPS),
            ("GDIM_PIXEL", g::PIXEL),
            ("GDIM_CAMERA_CHAIN", g::CAMERA_CHAIN),
            ("GDIM_NEE", g::NEE),
            ("GDIM_LEVEL", g::LEVEL),
            ("GDIM_PER_LEVEL", g::PER_LEVEL),
            ("GDIM_BSDF_UV", g::BSDF_UV),
            ("GDIM_CHAIN", g::CHAIN),
            ("GDIM_CORNER_NEE", g::CORNER_NEE),
            ("GDIM_QMC_END", g::QMC_END),
            ("STREAM_PHOTON", streams::PHOTON),
            ("STREAM_RECORD", streams::RECORD),
            ("STREAM_AOV", streams::AOV),
            ("MAX_AOV_CHAIN", crate::integrator::aov::MAX_AOV_CHAIN),
            ("MAX_PHOTON_BOUNCES", ph::MAX_PHOTON_BOUNCES),
            ("MAX_CAMERA_CHAIN", ph::MAX_CAMERA_CHAIN),
            ("MAX_GATHER_CHAIN", ph::MAX_GATHER_CHAIN),
            ("MAX_CORNER_LEVELS", ph::MAX_CORNER_LEVELS),
            ("GRID_CAUSTIC", tags::GRID_CAUSTIC),
            ("GRID_GLOBAL", tags::GRID_GLOBAL),
            ("GRID_RECORDS", tags::GRID_RECORDS),
        ] {
            s += &u(name, v);
        }
        s += &format!("const CORNER_FACTOR: f32 = {:?};\n", ph::CORNER_FACTOR);
        s += &format!("const NORMAL_COS: f32 = {:?};\n", ph::NORMAL_COS);
        s += &format!("const CAUSTIC_PLANE: f32 = {:?};\n", ph::estimate::CAUSTIC_PLANE);
        s += &format!("const CAUSTIC_MIN_RADIUS: f32 = {:?};\n", ph::estimate::CAUSTIC_MIN_RADIUS);
        s += &format!("const MARCH_OPTICAL_DEPTH: f32 = {:?};\n", ph::MARCH_OPTICAL_DEPTH);
    }
    s += &u("BVH_STACK_SIZE", crate::bvh::STACK_SIZE as u32);
    s += &u("CW_STACK_SIZE", 32);
    s += &u("HOT_NODES", super::upload::HOT_NODES as u32);
    s += &u("HOT_TRIS", super::upload::HOT_TRIS as u32);
    s += &u("HOT_REFS", super::upload::HOT_REFS as u32);
    s += &u("HOT_MATERIALS", super::upload::HOT_MATERIALS as u32);
    s += &u("HOT_LIGHTS", super::upload::HOT_LIGHTS as u32);
    s += &u("PATH_WG_X", super::path_pass::PATH_WG.0);
    s += &u("PATH_WG_Y", super::path_pass::PATH_WG.1);
    s += &format!("const SHADOW_EPS: f32 = {:e};\n", crate::integrator::path::SHADOW_EPS);
    s += &format!("const BOX_EXIT_SCALE: f32 = {:?};\n", crate::bvh::BOX_EXIT_SCALE);
    s += &format!("const BOX_TIE_SCALE: f32 = {:?};\n", crate::bvh::BOX_TIE_SCALE);
    s += &format!("const CW_SLAB_ERROR: f32 = {:?};\n", crate::bvh::cwbvh::CW_SLAB_ERROR);
    s += &u("INSTANCE_WORDS", crate::layout::INSTANCE_WORDS);
    s += &u("INSTANCE_ROOT_WORD", crate::layout::INSTANCE_ROOT_WORD);
    s += &u("CSG_WORDS", crate::layout::CSG_WORDS);
    s += &u("CSG_CONVEX_WORD", crate::layout::CSG_CONVEX_WORD);
    s += &u("MEDIUM_WORDS", crate::layout::MEDIUM_WORDS);
    s += &u("PORTAL_WORDS", crate::layout::PORTAL_WORDS);
    s += &u("GUIDE_BINS", crate::integrator::photon::guide::GUIDE_BINS);
    s += &format!("const GUIDE_BELOW_EDGE: f32 = {:e};\n", crate::integrator::photon::guide::BELOW_EDGE);
    for (d, r) in crate::integrator::photon::guide::GUIDE_RES.iter().enumerate() {
        s += &format!("const GUIDE_RES_{d}: u32 = {r}u;\n");
    }
    {
        use crate::texture as tx;
        for (name, v) in [
            ("TEXTURE_IMAGE", tx::TEXTURE_IMAGE),
            ("TEXTURE_CHECKER", tx::TEXTURE_CHECKER),
            ("TEXTURE_CHECKER_VOLUME", tx::TEXTURE_CHECKER_VOLUME),
            ("WRAP_CLAMP", tx::WRAP_CLAMP),
            ("TEXTURE_WORDS", tx::TEXTURE_WORDS),
            ("SPACE_WORDS", tx::SPACE_WORDS),
            ("NO_TEXTURE", tx::NO_TEXTURE),
            ("SPACE_SHIFT", tx::SPACE_SHIFT),
        ] {
            s += &u(name, v);
        }
    }
    s += &u("MAX_SKIPPED", crate::integrator::medium::MAX_SKIPPED);
    s += &u("CSG_MAX_LEAVES", crate::layout::CSG_MAX_LEAVES);
    s += &u("CSG_SMALL_LEAVES", CSG_SMALL_LEAVES);
    s += &u("CSG_MAX_EVENTS", crate::layout::CSG_MAX_EVENTS);
    s += &u("CSG_UNION", tags::CSG_UNION);
    s += &u("CSG_INTERSECTION", tags::CSG_INTERSECTION);
    s += &u("CSG_DIFFERENCE", tags::CSG_DIFFERENCE);
    s += &u("CSG_LEAF_SPHERE", tags::CSG_LEAF_SPHERE);
    s += &u("INST_TURNED", tags::INST_TURNED);
    // f32::MAX, exactly, as a hex float.
    s += "const F32_MAX: f32 = 0x1.fffffep+127f;\n";
    s += "const BOX_MISS: f32 = F32_MAX;\n";
    s
}

/// Composes the kernel rooted at `entry` (a path under `shaders/`).
pub fn compose(entry: &str, features: &Features) -> Result<String, String> {
    let mut out = prelude();
    let mut seen = BTreeSet::new();
    include(entry, features, &mut seen, &mut out, 0)?;
    Ok(out)
}

fn include(path: &str, features: &Features, seen: &mut BTreeSet<String>, out: &mut String, depth: u32) -> Result<(), String> {
    if !seen.insert(path.to_string()) {
        return Ok(());
    }
    if depth > 32 {
        return Err(format!("imports nested too deeply at {path}"));
    }
    let src = source(path).ok_or_else(|| format!("unknown shader file `{path}`"))?;
    // Stack of (this branch is active, some branch already taken).
    let mut stack: Vec<(bool, bool)> = Vec::new();
    let active = |stack: &[(bool, bool)]| stack.iter().all(|&(a, _)| a);
    out.push_str(&format!("// ---- {path}\n"));
    for (i, line) in src.lines().enumerate() {
        let t = line.trim();
        let at = || format!("{path}:{}", i + 1);
        if let Some(name) = t.strip_prefix("#ifdef ") {
            let on = features.0.contains(name.trim());
            stack.push((on, on));
        } else if let Some(name) = t.strip_prefix("#ifndef ") {
            let on = !features.0.contains(name.trim());
            stack.push((on, on));
        } else if t == "#else" {
            let top = stack.last_mut().ok_or_else(|| format!("{}: #else without #ifdef", at()))?;
            *top = (!top.1, true);
        } else if t == "#endif" {
            stack.pop().ok_or_else(|| format!("{}: #endif without #ifdef", at()))?;
        } else if let Some(file) = t.strip_prefix("#import ") {
            if active(&stack) {
                include(file.trim(), features, seen, out, depth + 1).map_err(|e| format!("{}: {e}", at()))?;
            }
        } else if t.starts_with('#') {
            return Err(format!("{}: unknown directive `{t}`", at()));
        } else if active(&stack) {
            out.push_str(line);
            out.push('\n');
        }
    }
    if !stack.is_empty() {
        return Err(format!("{path}: #ifdef without #endif"));
    }
    Ok(())
}

/// Parses and validates composed WGSL with naga (no device needed).
pub fn validate(wgsl: &str) -> Result<naga::Module, String> {
    let module = naga::front::wgsl::parse_str(wgsl).map_err(|e| e.emit_to_string(wgsl))?;
    naga::valid::Validator::new(naga::valid::ValidationFlags::all(), naga::valid::Capabilities::default())
        .validate(&module)
        .map_err(|e| e.emit_to_string(wgsl))?;
    Ok(module)
}
