//! Integrators. `path.rs` is the CPU twin of `shaders/integrator/path.wgsl`.

pub mod aov;
pub mod medium;
pub mod path;
pub mod photon;
pub mod surface;
