//! Exposure and tone mapping for PNG output (the EXR stays linear):
//! `[render] exposure = EV`, `tonemap = "clamp" | "aces" | "agx"` (or
//! `--exposure`, `--tonemap`). Each curve maps scene-linear RGB, scaled by
//! 2^EV, to display-linear RGB in [0, 1], which the PNG writer encodes to
//! sRGB.
//!
//! - `clamp`: each channel clamped to [0, 1] (the default, as before);
//! - `aces`: Narkowicz's 2015 fit of the ACES filmic curve,
//!   x(2.51x + 0.03) / (x(2.43x + 0.59) + 0.14), per channel;
//! - `agx`: Sobotka's AgX base look as the widely used "minimal"
//!   approximation: a 3 × 3 inset towards the achromatic axis, log2 encoding
//!   over [−12.47393, 4.026069] EV, a sixth-degree sigmoid fit, the inverse
//!   of the inset, and the display's 2.2 power to linear.

/// A tone curve.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum Curve {
    #[default]
    Clamp,
    Aces,
    Agx,
}

impl Curve {
    pub const NAMES: &'static [&'static str] = &["clamp", "aces", "agx"];

    pub fn from_name(name: &str) -> Option<Self> {
        match name {
            "clamp" => Some(Curve::Clamp),
            "aces" => Some(Curve::Aces),
            "agx" => Some(Curve::Agx),
            _ => None,
        }
    }
}

/// What the PNG writer applies to the mean image.
#[derive(Debug, Clone, Copy, PartialEq, Default)]
pub struct ToneMap {
    /// Stops: the image is scaled by 2^exposure first.
    pub exposure: f32,
    pub curve: Curve,
}

impl ToneMap {
    /// Display-linear RGB in [0, 1] of scene-linear `rgb`.
    pub fn apply(&self, rgb: [f32; 3]) -> [f32; 3] {
        let k = self.exposure.exp2();
        // NaN shows black, +∞ white (as the plain clamp always did).
        let x = rgb.map(|c| if c.is_nan() { 0.0 } else { (c * k).max(0.0) });
        match self.curve {
            Curve::Clamp => x.map(|c| c.min(1.0)),
            Curve::Aces => x.map(aces),
            Curve::Agx => agx(x),
        }
    }
}

fn aces(x: f32) -> f32 {
    if !x.is_finite() {
        return 1.0;
    }
    (x * (2.51 * x + 0.03) / (x * (2.43 * x + 0.59) + 0.14)).clamp(0.0, 1.0)
}

/// The AgX inset matrix, by rows (out = M · in), with every published digit.
#[allow(clippy::excessive_precision)]
const AGX_INSET: [[f32; 3]; 3] = [
    [0.842479062253094, 0.0784335999999992, 0.0792237451477643],
    [0.0423282422610123, 0.878468636469772, 0.0791661274605434],
    [0.0423756549057051, 0.0784336, 0.879142973793104],
];
/// Its inverse, by rows.
#[allow(clippy::excessive_precision)]
const AGX_OUTSET: [[f32; 3]; 3] = [
    [1.19687900512017, -0.0980208811401368, -0.0990297440797205],
    [-0.0528968517574562, 1.15190312990417, -0.0989611768448433],
    [-0.0529716355144438, -0.0980434501171241, 1.15107367264116],
];
const AGX_MIN_EV: f32 = -12.47393;
const AGX_MAX_EV: f32 = 4.026069;

fn mul(m: &[[f32; 3]; 3], v: [f32; 3]) -> [f32; 3] {
    m.map(|r| r[0] * v[0] + r[1] * v[1] + r[2] * v[2])
}

fn agx(x: [f32; 3]) -> [f32; 3] {
    let v = mul(&AGX_INSET, x).map(|c| {
        let ev = c.max(1e-10).log2().clamp(AGX_MIN_EV, AGX_MAX_EV);
        let t = (ev - AGX_MIN_EV) / (AGX_MAX_EV - AGX_MIN_EV);
        // The sigmoid fit, in display encoding.
        let (t2, t4) = (t * t, t * t * t * t);
        15.5 * t4 * t2 - 40.14 * t4 * t + 31.96 * t4 - 6.868 * t2 * t + 0.4298 * t2 + 0.1191 * t - 0.00232
    });
    mul(&AGX_OUTSET, v).map(|c| c.max(0.0).powf(2.2).min(1.0))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn curves_are_monotonic_bounded_and_exposure_doubles() {
        for curve in [Curve::Clamp, Curve::Aces, Curve::Agx] {
            let t = ToneMap { exposure: 0.0, curve };
            let mut last = -1.0f32;
            for i in 0..=4000 {
                let x = (i as f32 / 200.0 - 10.0).exp2();
                let y = t.apply([x; 3])[0];
                assert!((0.0..=1.0).contains(&y), "{curve:?}({x}) = {y}");
                assert!(y >= last - 1e-6, "{curve:?} falls at {x}: {y} after {last}");
                last = y;
            }
            assert!(t.apply([0.0; 3])[0] <= 1e-3, "{curve:?}(0)");
            assert!(t.apply([1e6; 3])[0] >= 0.95, "{curve:?} does not reach white");
            assert_eq!(ToneMap { exposure: 1.0, curve }.apply([0.1, 0.2, 0.3]), t.apply([0.2, 0.4, 0.6]));
        }
        // Clamp is the identity on [0, 1]; ACES and AgX compress.
        assert_eq!(ToneMap::default().apply([0.25, 0.5, 1.5]), [0.25, 0.5, 1.0]);
        assert!(ToneMap { exposure: 0.0, curve: Curve::Aces }.apply([2.0; 3])[0] < 1.0);
        // AgX desaturates a pure, very bright primary towards white.
        let c = ToneMap { exposure: 0.0, curve: Curve::Agx }.apply([64.0, 0.0, 0.0]);
        assert!(c[1] > 0.05 && c[0] > c[1], "{c:?}");
    }
}
