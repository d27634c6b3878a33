//! The CPU reference backend: the integrators of `crate::integrator` run
//! over 16×16 tiles with rayon (`render.rs`: path tracing; `photon.rs`: the
//! photon integrator's passes).

pub mod photon;
mod render;

pub use render::{render_cpu, render_cpu_exact, render_tiles, thread_pool, RenderStats, SampleFn, TILE};
