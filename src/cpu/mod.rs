//! The CPU reference backend: the path tracer of `crate::integrator::path`
//! run over 16×16 tiles with rayon.

mod render;

pub use render::{render_cpu, RenderStats, TILE};
