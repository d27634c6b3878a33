//! The CPU reference backend: the integrators of `crate::integrator` run
//! over 16×16 tiles with rayon (`render.rs`: path tracing; `photon.rs`: the
//! photon integrator's passes).

pub mod photon;
mod lanes;
mod packet;
pub mod packet_diffuse;
mod packet_photon;
mod render;

pub use render::{render_cpu, render_cpu_exact, render_tile_sums, render_tiles, thread_pool, RenderStats, SampleFn, Tile, TileFn, TILE};
pub use packet::{path_tile, LANES};
pub use packet_diffuse::applies as packet_applies;
