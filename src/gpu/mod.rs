//! The GPU backend: headless wgpu compute, the same algorithm as the CPU
//! reference in WGSL (`shaders/`). `compose` builds a kernel for the feature
//! set a scene needs; `context` picks an adapter and opens a device;
//! `upload` turns a [`crate::scene_data::SceneData`] into buffers;
//! `path_pass` runs the path-tracing megakernel in chunks of samples.

pub mod aov_pass;
pub mod compose;
pub mod context;
mod error;
pub mod kernels;
pub mod path_pass;
pub mod photon_buffers;
pub mod photon_emit;
pub mod photon_grid;
pub mod photon_pass;
pub mod readback;
pub mod upload;
pub mod wavefront;

pub use context::{adapter_report, GpuContext};
pub use error::GpuError;
pub use path_pass::{render_gpu, GpuStats};
