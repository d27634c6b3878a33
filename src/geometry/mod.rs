//! Rays and ray–primitive intersection. Twins in `shaders/geometry/`.

pub mod csg;
pub mod mesh;
pub mod ray;
pub mod sphere;
pub mod subdivision;
pub mod triangle;

pub use ray::{offset_ray_origin, Ray};
