//! The tangent frame of anisotropic BSDFs: the material's explicit tangent
//! when it has one (`tangent.w` = 1), else the shape's parameterisation
//! direction ∂p/∂u from the hit, made orthogonal to `n`; the orthonormal
//! basis of `n` when both are degenerate. Twin of `shaders/bsdf/frame.wgsl`.

use glam::Vec3;

use crate::layout::Material;
use crate::sampling::onb;

/// (t, b, n): an orthonormal frame with `n` the (turned) normal.
#[derive(Clone, Copy, Debug)]
pub struct TangentFrame {
    pub t: Vec3,
    pub b: Vec3,
    pub n: Vec3,
}

impl TangentFrame {
    pub fn to_local(&self, w: Vec3) -> Vec3 {
        Vec3::new(w.dot(self.t), w.dot(self.b), w.dot(self.n))
    }
    pub fn to_world(&self, l: Vec3) -> Vec3 {
        self.t * l.x + self.b * l.y + self.n * l.z
    }
}

pub fn shading_frame(m: &Material, n: Vec3, dpdu: Vec3) -> TangentFrame {
    let dir = if m.tangent[3] > 0.0 { Vec3::new(m.tangent[0], m.tangent[1], m.tangent[2]) } else { dpdu };
    let t = dir - n * n.dot(dir);
    let len2 = t.length_squared();
    if len2 > 1e-12 * dir.length_squared().max(1e-30) && len2 > 0.0 {
        let t = t / len2.sqrt();
        return TangentFrame { t, b: n.cross(t), n };
    }
    let (t, b) = onb(n);
    TangentFrame { t, b, n }
}
