//! Eight lanes of floats and vectors (`[f32; LANES]`, written as loops
//! over lane arrays that the compiler turns into vector instructions),
//! the operations of glam and of the renderer's numbers per lane, each
//! the same IEEE operations in the same order as the scalar code's: what
//! the SIMD stages of the packet drivers (`packet_diffuse.rs`,
//! `packet_photon.rs`) are written in.

use std::f32::consts::PI;

use glam::Vec3;

use super::packet::LANES;
use crate::layout::{tags, Triangle};
use crate::rng::{path_f32_lanes, path_uv_lanes, PathKey};

pub type F = [f32; LANES];

#[derive(Clone, Copy)]
pub struct V {
    pub x: F,
    pub y: F,
    pub z: F,
}

#[inline(always)]
pub fn lanes<T: Copy + Default>(mut f: impl FnMut(usize) -> T) -> [T; LANES] {
    let mut a = [T::default(); LANES];
    for (i, x) in a.iter_mut().enumerate() {
        *x = f(i);
    }
    a
}

#[inline(always)]
pub fn v3(f: impl Fn(usize) -> Vec3) -> V {
    let mut v = V { x: [0.0; LANES], y: [0.0; LANES], z: [0.0; LANES] };
    for i in 0..LANES {
        let a = f(i);
        (v.x[i], v.y[i], v.z[i]) = (a.x, a.y, a.z);
    }
    v
}

impl V {
    #[inline(always)]
    pub fn at(&self, i: usize) -> Vec3 {
        Vec3::new(self.x[i], self.y[i], self.z[i])
    }
    #[inline(always)]
    pub fn sub(&self, o: &V) -> V {
        V { x: lanes(|i| self.x[i] - o.x[i]), y: lanes(|i| self.y[i] - o.y[i]), z: lanes(|i| self.z[i] - o.z[i]) }
    }
    /// glam's `dot`: (x·x' + y·y') + z·z'.
    #[inline(always)]
    pub fn dot(&self, o: &V) -> F {
        lanes(|i| (self.x[i] * o.x[i]) + (self.y[i] * o.y[i]) + (self.z[i] * o.z[i]))
    }
    /// glam's `cross`.
    #[inline(always)]
    pub fn cross(&self, o: &V) -> V {
        V {
            x: lanes(|i| self.y[i] * o.z[i] - o.y[i] * self.z[i]),
            y: lanes(|i| self.z[i] * o.x[i] - o.z[i] * self.x[i]),
            z: lanes(|i| self.x[i] * o.y[i] - o.x[i] * self.y[i]),
        }
    }
    /// glam's `normalize`: self · (1 / √(self·self)).
    #[inline(always)]
    pub fn normalize(&self) -> V {
        let d = self.dot(self);
        let r: F = lanes(|i| 1.0 / d[i].sqrt());
        self.scale(&r)
    }
    #[inline(always)]
    pub fn scale(&self, s: &F) -> V {
        V { x: lanes(|i| self.x[i] * s[i]), y: lanes(|i| self.y[i] * s[i]), z: lanes(|i| self.z[i] * s[i]) }
    }
    #[inline(always)]
    pub fn neg_where(&self, m: &[bool; LANES]) -> V {
        V {
            x: lanes(|i| if m[i] { -self.x[i] } else { self.x[i] }),
            y: lanes(|i| if m[i] { -self.y[i] } else { self.y[i] }),
            z: lanes(|i| if m[i] { -self.z[i] } else { self.z[i] }),
        }
    }
}

/// `path_f32(key, dim)` per lane.
#[inline(always)]
pub fn rng(key: &[PathKey; LANES], dim: &[u32; LANES]) -> F {
    path_f32_lanes(key, dim)
}

/// `path_uv(key, dim)` per lane.
#[inline(always)]
pub fn rng_uv(key: &[PathKey; LANES], dim: &[u32; LANES]) -> (F, F) {
    path_uv_lanes(key, dim)
}

/// `trig::sin_cos(x[i])` per lane: eight at once with AVX2 and FMA
/// where the processor has them (the same bits).
#[inline(always)]
pub fn sin_cos(x: &F) -> (F, F) {
    #[cfg(target_arch = "x86_64")]
    if crate::bvh::bvh8::available() {
        // SAFETY: `available()` says the processor has AVX2 and FMA.
        return unsafe { crate::trig::x86::sin_cos8(x) };
    }
    let sc: [(f32, f32); LANES] = lanes(|i| crate::trig::sin_cos(x[i]));
    (lanes(|i| sc[i].0), lanes(|i| sc[i].1))
}

/// Triangles `prim[i]`: their corners in lanes.
pub struct Triangles {
    p0: V,
    p1: V,
    p2: V,
    flip: [bool; LANES],
}

impl Triangles {
    #[inline(always)]
    pub fn gather(tris: &[Triangle], prim: &[usize; LANES]) -> Self {
        Triangles {
            p0: v3(|i| Vec3::from(tris[prim[i]].p0)),
            p1: v3(|i| Vec3::from(tris[prim[i]].p1)),
            p2: v3(|i| Vec3::from(tris[prim[i]].p2)),
            flip: lanes(|i| tris[prim[i]].flags & tags::FLAG_FLIP_NORMAL != 0),
        }
    }

    /// `triangle_normal` per lane.
    #[inline(always)]
    pub fn normal(&self) -> V {
        self.p1.sub(&self.p0).cross(&self.p2.sub(&self.p0)).normalize().neg_where(&self.flip)
    }

    /// `triangle_point(tri, u[i], v[i])` per lane.
    #[inline(always)]
    pub fn point(&self, u: &F, v: &F) -> V {
        let (p0, p1, p2) = (&self.p0, &self.p1, &self.p2);
        let w0: F = lanes(|i| 1.0 - u[i] - v[i]);
        V {
            x: lanes(|i| p0.x[i] * w0[i] + p1.x[i] * u[i] + p2.x[i] * v[i]),
            y: lanes(|i| p0.y[i] * w0[i] + p1.y[i] * u[i] + p2.y[i] * v[i]),
            z: lanes(|i| p0.z[i] * w0[i] + p1.z[i] * u[i] + p2.z[i] * v[i]),
        }
    }
}

/// `cosine_hemisphere(u[i], v[i])` turned into the frame `onb(n[i])` and
/// normalized, as `diffuse_sample` makes its direction; with the local
/// sample's z (the pdf is z/π).
#[inline(always)]
pub fn cosine_about(n: &V, u: &F, v: &F) -> (V, F) {
    let r: F = lanes(|i| u[i].sqrt());
    let phi: F = lanes(|i| 2.0 * PI * v[i]);
    let z: F = lanes(|i| (1.0 - u[i]).max(0.0).sqrt());
    let (sin, cos) = sin_cos(&phi);
    let lx: F = lanes(|i| r[i] * cos[i]);
    let ly: F = lanes(|i| r[i] * sin[i]);
    // onb(n).
    let sg: F = lanes(|i| if n.z[i] >= 0.0 { 1.0 } else { -1.0 });
    let a: F = lanes(|i| -1.0 / (sg[i] + n.z[i]));
    let b: F = lanes(|i| n.x[i] * n.y[i] * a[i]);
    let t = V { x: lanes(|i| 1.0 + sg[i] * n.x[i] * n.x[i] * a[i]), y: lanes(|i| sg[i] * b[i]), z: lanes(|i| -sg[i] * n.x[i]) };
    let bb = V { x: b, y: lanes(|i| sg[i] + n.y[i] * n.y[i] * a[i]), z: lanes(|i| -n.y[i]) };
    let d = V {
        x: lanes(|i| t.x[i] * lx[i] + bb.x[i] * ly[i] + n.x[i] * z[i]),
        y: lanes(|i| t.y[i] * lx[i] + bb.y[i] * ly[i] + n.y[i] * z[i]),
        z: lanes(|i| t.z[i] * lx[i] + bb.z[i] * ly[i] + n.z[i] * z[i]),
    };
    (d.normalize(), z)
}

/// Defines `fn NAME(ARGS) -> RET` that runs `ANY(ARGS)` compiled with the
/// target features `FEATURES` (AVX2 and its kin) when the processor has
/// AVX2 and FMA (`bvh8::available`, checked once per process), else as the
/// crate is built: the run-time dispatch of every SIMD stage.
macro_rules! simd_dispatch {
    ($features:literal, $(#[$meta:meta])* $vis:vis fn $name:ident($($arg:ident: $ty:ty),* $(,)?) $(-> $ret:ty)? = $any:ident) => {
        $(#[$meta])*
        $vis fn $name($($arg: $ty),*) $(-> $ret)? {
            #[cfg(target_arch = "x86_64")]
            #[target_feature(enable = $features)]
            fn avx2($($arg: $ty),*) $(-> $ret)? {
                $any($($arg),*)
            }
            #[cfg(target_arch = "x86_64")]
            if crate::bvh::bvh8::available() {
                // SAFETY: `available()` says the processor has AVX2 and FMA.
                return unsafe { avx2($($arg),*) };
            }
            $any($($arg),*)
        }
    };
}
pub(crate) use simd_dispatch;
