//! What accuracy costs in time (`liar-gpu converge`): ladders of effort for
//! each integrator and backend, each run's error against a reference, and
//! the curves' slopes and crossings. The method is in docs/accuracy.md.
//!
//! - [`metrics`]: RMSE and relMSE of an image against a reference whose
//!   own noise (its per-pixel variance of the mean) is subtracted, over the
//!   whole image, a crop, and the worst 16 × 16 tile.
//! - [`Run`]: one rung of a ladder, as a CSV row.
//! - [`fit_slope`], [`reach_times`]: what the curves say.
//! - [`plot`]: the log–log SVG (plotters).

pub mod plot;

use crate::stats::Estimate;

/// Pixel rectangle `x0 .. x1`, `y0 .. y1`.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Crop {
    pub x0: u32,
    pub x1: u32,
    pub y0: u32,
    pub y1: u32,
}

impl Crop {
    /// `X0:X1,Y0:Y1`.
    pub fn parse(s: &str) -> Result<Self, String> {
        let bad = || format!("`{s}` is not a crop X0:X1,Y0:Y1 (pixels, X0 < X1, Y0 < Y1)");
        let (x, y) = s.split_once(',').ok_or_else(bad)?;
        let range = |r: &str| -> Result<(u32, u32), String> {
            let (a, b) = r.split_once(':').ok_or_else(bad)?;
            let (a, b) = (a.trim().parse::<u32>().map_err(|_| bad())?, b.trim().parse::<u32>().map_err(|_| bad())?);
            if a < b { Ok((a, b)) } else { Err(bad()) }
        };
        let ((x0, x1), (y0, y1)) = (range(x)?, range(y)?);
        Ok(Self { x0, x1, y0, y1 })
    }

    pub fn contains(&self, x: u32, y: u32) -> bool {
        (self.x0..self.x1).contains(&x) && (self.y0..self.y1).contains(&y)
    }

    pub fn fits(&self, width: u32, height: u32) -> bool {
        self.x1 <= width && self.y1 <= height
    }
}

/// The error of one image against the reference.
#[derive(Debug, Clone, Copy, Default)]
pub struct Metrics {
    /// sqrt(mean (x − r)² − mean Var(r)), over pixels and channels.
    pub rmse: f64,
    /// mean over pixels and channels of ((x − r)² − Var(r)) / (r² + 0.01).
    pub rel_mse: f64,
    /// The same over the crop (the whole image without one).
    pub rel_mse_crop: f64,
    /// The largest relMSE of a 16 × 16 tile, and that tile's corner.
    pub worst_tile: f64,
    pub worst_tile_at: (u32, u32),
}

/// The reference's own noise in the relMSE: mean over pixels and channels
/// of Var(r)/(r² + 0.01), where `pick` keeps the pixel. No image can score
/// below it against this reference (`converge.svg` draws it dashed).
pub fn reference_floor(reference: &Estimate, pick: impl Fn(u32, u32) -> bool) -> f64 {
    let (mut s, mut n) = (0.0f64, 0usize);
    for (i, (r, v)) in reference.mean.iter().zip(&reference.var_of_mean).enumerate() {
        let (x, y) = (i as u32 % reference.width, i as u32 / reference.width);
        if pick(x, y) {
            for c in 0..3 {
                s += v[c] as f64 / (r[c] as f64 * r[c] as f64 + 0.01);
                n += 1;
            }
        }
    }
    s / n.max(1) as f64
}

pub const TILE: u32 = 16;

/// The error of `image` (means) against `reference`, its variance removed.
pub fn metrics(image: &[[f32; 3]], reference: &Estimate, crop: Option<Crop>) -> Metrics {
    let (w, h) = (reference.width, reference.height);
    assert_eq!(image.len(), (w * h) as usize, "image and reference sizes differ");
    let (tw, th) = (w.div_ceil(TILE), h.div_ceil(TILE));
    let mut tiles = vec![(0.0f64, 0usize); (tw * th) as usize];
    let (mut sq, mut rel, mut n) = (0.0f64, 0.0f64, 0usize);
    let (mut rel_c, mut n_c) = (0.0f64, 0usize);
    for (i, ((x, r), v)) in image.iter().zip(&reference.mean).zip(&reference.var_of_mean).enumerate() {
        let (px, py) = (i as u32 % w, i as u32 / w);
        let tile = &mut tiles[((py / TILE) * tw + px / TILE) as usize];
        for c in 0..3 {
            let d = x[c] as f64 - r[c] as f64;
            let e = d * d - v[c] as f64;
            let re = e / (r[c] as f64 * r[c] as f64 + 0.01);
            sq += e;
            rel += re;
            n += 1;
            tile.0 += re;
            tile.1 += 1;
            if crop.is_none_or(|c| c.contains(px, py)) {
                rel_c += re;
                n_c += 1;
            }
        }
    }
    let (mut worst, mut at) = (f64::NEG_INFINITY, (0, 0));
    for (k, (s, m)) in tiles.iter().enumerate() {
        let e = s / (*m).max(1) as f64;
        if e > worst {
            worst = e;
            at = ((k as u32 % tw) * TILE, (k as u32 / tw) * TILE);
        }
    }
    let n = n.max(1) as f64;
    Metrics { rmse: (sq / n).max(0.0).sqrt(), rel_mse: rel / n, rel_mse_crop: rel_c / n_c.max(1) as f64, worst_tile: worst, worst_tile_at: at }
}

/// Wall seconds of one run, split by pass.
#[derive(Debug, Clone, Copy, Default)]
pub struct Times {
    pub camera: f64,
    pub photon_trace: f64,
    pub grids: f64,
    pub records: f64,
    pub gather: f64,
    pub total: f64,
}

/// One rung of a ladder.
#[derive(Debug, Clone)]
pub struct Run {
    pub integrator: &'static str,
    pub backend: &'static str,
    pub device: String,
    /// "spp" (path tracer), "passes" or "passes, 4x photons".
    pub ladder: String,
    pub spp: u32,
    pub passes: u32,
    pub photons_per_pass: u32,
    pub gather_rays: u32,
    pub seed: u32,
    pub times: Times,
    pub metrics: Metrics,
}

impl Run {
    /// The curve this run belongs to (one per integrator, backend and ladder).
    pub fn curve(&self) -> String {
        match self.integrator {
            "path" => format!("path tracer, {}", self.backend),
            _ if self.ladder.contains("4x") => format!("photon mapper (4x photons), {}", self.backend),
            _ => format!("photon mapper, {}", self.backend),
        }
    }
}

pub const CSV_HEADER: &str = "integrator,backend,device,ladder,spp,passes,photons_per_pass,gather_rays,seed,camera_s,photon_trace_s,grids_s,records_s,gather_s,total_s,rmse,relmse,relmse_crop,worst_tile_relmse,worst_tile_x,worst_tile_y,reference";

fn csv_field(s: &str) -> String {
    if s.contains([',', '"', '\n']) { format!("\"{}\"", s.replace('"', "\"\"")) } else { s.to_string() }
}

/// `runs` as CSV (one row per run), each row naming the reference.
pub fn to_csv(runs: &[Run], reference: &str) -> String {
    let mut s = String::from(CSV_HEADER);
    s.push('\n');
    for r in runs {
        let (t, m) = (&r.times, &r.metrics);
        s += &format!(
            "{},{},{},{},{},{},{},{},{},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6},{:.6e},{:.6e},{:.6e},{:.6e},{},{},{}\n",
            r.integrator,
            r.backend,
            csv_field(&r.device),
            csv_field(&r.ladder),
            r.spp,
            r.passes,
            r.photons_per_pass,
            r.gather_rays,
            r.seed,
            t.camera,
            t.photon_trace,
            t.grids,
            t.records,
            t.gather,
            t.total,
            m.rmse,
            m.rel_mse,
            m.rel_mse_crop,
            m.worst_tile,
            m.worst_tile_at.0,
            m.worst_tile_at.1,
            csv_field(reference)
        );
    }
    s
}

/// Least-squares slope k of log relMSE against log seconds (error ∝ time^k)
/// over the points with positive error and time; `None` with fewer than 2.
pub fn fit_slope(points: &[(f64, f64)]) -> Option<f64> {
    let p: Vec<(f64, f64)> = points.iter().filter(|(t, e)| *t > 0.0 && *e > 0.0).map(|(t, e)| (t.ln(), e.ln())).collect();
    if p.len() < 2 {
        return None;
    }
    let n = p.len() as f64;
    let (mx, my) = (p.iter().map(|q| q.0).sum::<f64>() / n, p.iter().map(|q| q.1).sum::<f64>() / n);
    let (sxy, sxx) = p.iter().fold((0.0, 0.0), |(a, b), q| (a + (q.0 - mx) * (q.1 - my), b + (q.0 - mx) * (q.0 - mx)));
    (sxx > 0.0).then(|| sxy / sxx)
}

/// The curves of `runs`, in the order they first appear.
pub fn curves(runs: &[Run]) -> Vec<String> {
    let mut c: Vec<String> = Vec::new();
    for r in runs {
        if !c.contains(&r.curve()) {
            c.push(r.curve());
        }
    }
    c
}

/// Every curve's first run at or below `target`, soonest first.
pub fn reach_times(runs: &[Run], target: f64) -> Vec<(String, f64)> {
    let mut best: Vec<(String, f64)> = Vec::new();
    for r in runs.iter().filter(|r| r.metrics.rel_mse <= target) {
        let c = r.curve();
        match best.iter_mut().find(|b| b.0 == c) {
            Some(b) => b.1 = b.1.min(r.times.total),
            None => best.push((c, r.times.total)),
        }
    }
    best.sort_by(|a, b| a.1.total_cmp(&b.1));
    best
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_slope_of_an_unbiased_estimator_is_minus_one() {
        let pts: Vec<(f64, f64)> = (0..6).map(|k| (2f64.powi(k), 0.1 / 2f64.powi(k))).collect();
        assert!((fit_slope(&pts).unwrap() + 1.0).abs() < 1e-12);
        assert_eq!(fit_slope(&pts[..1]), None);
    }

    #[test]
    fn the_reference_noise_is_not_error() {
        // An image equal to the truth scores the floor's negative against a
        // noisy reference whose noise is known: the subtraction removes it
        // in expectation. Here: image = reference mean, so error = -floor.
        let r = Estimate { width: 2, height: 1, spp: 16, mean: vec![[1.0; 3], [0.5; 3]], var_of_mean: vec![[0.01; 3], [0.04; 3]] };
        let m = metrics(&r.mean.clone(), &r, None);
        let floor = reference_floor(&r, |_, _| true);
        assert!((m.rel_mse + floor).abs() < 1e-9, "{m:?} {floor}");
        assert!(m.rmse == 0.0);
    }

    #[test]
    fn crops_parse_and_are_checked() {
        assert_eq!(Crop::parse("1:5,2:9").unwrap(), Crop { x0: 1, x1: 5, y0: 2, y1: 9 });
        assert!(Crop::parse("5:1,2:9").is_err() && Crop::parse("1:5").is_err() && Crop::parse("a:b,c:d").is_err());
    }
}
