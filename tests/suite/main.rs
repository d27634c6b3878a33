//! One integration-test binary (one link of wgpu for all of them).

mod cli_render;
mod cli_stops;
mod common;

mod bvh;
mod binding_limit;
mod instancing;
mod csg;
mod uvs;
mod chi2;
mod cpu_render;
mod envmap;
mod exr_roundtrip;
mod explain;
mod farm;
mod fuzz_corpus;
mod gpu;
mod hard_cases;
mod layout;
mod lights;
mod materials;
mod media;
mod robustness;
mod sampling;
mod scene_errors;
mod shaders;
mod shading_normals;
mod photon;
mod portals;
mod photon_importance;
mod png_output;
mod references;
mod specular;
mod scene_rules;
mod subdivision;
mod textures;
