//! Render farms: a render split into sample-range shards ([`shard`]) that
//! run as separate processes (a Kubernetes Indexed Job, a Slurm array),
//! each writing a part file ([`part`]), merged exactly ([`merge`]) into the
//! image one machine makes. See docs/render-farms.md.

pub mod merge;
pub mod part;
pub mod shard;

use sha2::{Digest, Sha256};

use crate::scene_data::SceneData;

/// SHA-256 (hex) of everything the renderer reads from the scene: the flat
/// primitive, material and light arrays, the BVH and the frame constants
/// (camera, sky), without the seed, resolution and depth (which parts
/// compare as settings of their own) and the per-dispatch sample and row
/// range. Two renders with the same hash, settings, backend and sample range
/// give the same bits.
pub fn scene_hash(scene: &SceneData, integrator: &str) -> String {
    let mut h = Sha256::new();
    let mut put = |label: &str, bytes: &[u8]| {
        h.update(label.as_bytes());
        h.update((bytes.len() as u64).to_le_bytes());
        h.update(bytes);
    };
    put("integrator", integrator.as_bytes());
    put("triangles", bytemuck::cast_slice(&scene.triangles));
    put("spheres", bytemuck::cast_slice(&scene.spheres));
    put("materials", bytemuck::cast_slice(&scene.materials));
    put("lights", bytemuck::cast_slice(&scene.lights));
    put("light_cdf", bytemuck::cast_slice(&scene.light_cdf));
    put("bvh_nodes", bytemuck::cast_slice(&scene.bvh.nodes));
    put("bvh_prims", bytemuck::cast_slice(&scene.bvh.prim_refs));
    put("instances", bytemuck::cast_slice(&scene.instances));
    // Seed, size and depth are compared as settings of their own (so that a
    // merge names them), not through the hash.
    let mut frame = scene.frame;
    frame.seed = 0;
    frame.width = 0;
    frame.height = 0;
    frame.max_depth = 0;
    frame.sample_start = 0;
    frame.sample_count = 0;
    frame.row_start = 0;
    frame.row_count = 0;
    put("frame", bytemuck::bytes_of(&frame));
    h.finalize().iter().map(|b| format!("{b:02x}")).collect()
}

/// The backend as a part file names it: renders agree bit for bit only on
/// the same backend (and the same build of liar-gpu).
pub fn cpu_backend_name() -> String {
    format!("cpu ({} {})", std::env::consts::ARCH, std::env::consts::OS)
}

pub fn gpu_backend_name(info: &wgpu::AdapterInfo) -> String {
    format!("gpu ({}, {:?}, {} {})", info.name, info.backend, info.driver, info.driver_info)
}
