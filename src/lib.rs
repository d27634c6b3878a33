//! liar-gpu: a physically based renderer whose main path runs as WGSL compute
//! kernels on wgpu, with a CPU reference integrator written as the twin of the
//! kernels (same algorithm, same flat data, same RNG stream).
//!
//! Map of the crate (each CPU module has a WGSL twin of the same name under
//! `shaders/`):
//! - [`scene`]: TOML scene format → validated description; [`scene_data`]:
//!   flattened Pod buffers + BVH; [`layout`]: the Pod structs.
//! - [`rng`], [`sampling`], [`geometry`], [`bvh`], [`bsdf`], [`lights`],
//!   [`camera`], [`integrator`]: the rendering algorithm.
//! - [`cpu`]: the CPU reference driver; [`film`], [`image_io`]: output.

pub mod bench_util;
pub mod bsdf;
pub mod bvh;
pub mod camera;
pub mod converge;
pub mod cpu;
pub mod farm;
pub mod film;
pub mod fuzzing;
pub mod geometry;
pub mod gpu;
pub mod image_io;
pub mod integrator;
pub mod layout;
pub mod lights;
pub mod limits;
pub mod plan;
pub mod preview;
pub mod progressive;
pub mod rng;
pub mod sampling;
pub mod scene;
pub mod scene_data;
pub mod stats;
pub mod texture;
pub mod tonemap;
pub mod trig;
