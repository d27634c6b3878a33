//! Progressive rendering of the path tracer in whole blocks of samples, on
//! either backend: stop at a sample count (`--spp`), when a time budget is
//! spent (`--time`), when the image's own error estimate falls below a
//! target (`--until-error`), or at a cancel request (Ctrl-C, SIGTERM).
//!
//! Each chunk renders a range of whole [`SAMPLE_BLOCK`]s after the last and
//! is added to the exact accumulator ([`Accum::merge`]), so the image has
//! the bits of `--spp N` with the N reached, whatever the chunks were.

use std::sync::atomic::{AtomicBool, Ordering};
use std::time::Instant;

use crate::film::{Accum, Film, SAMPLE_BLOCK};

static CANCEL: AtomicBool = AtomicBool::new(false);
static CANCELLABLE: AtomicBool = AtomicBool::new(false);

/// Asks running progressive renders to stop after the chunk in progress.
/// Returns false when nothing running can stop early (then the caller
/// should exit), or when a stop was already asked for.
pub fn request_cancel() -> bool {
    let first = !CANCEL.swap(true, Ordering::SeqCst);
    first && CANCELLABLE.load(Ordering::SeqCst)
}

/// Whether a render that [`request_cancel`] can stop is running.
pub fn set_cancellable(on: bool) {
    CANCELLABLE.store(on, Ordering::SeqCst);
}

pub fn cancel_requested() -> bool {
    CANCEL.load(Ordering::SeqCst)
}

/// Longest a chunk should take, seconds: a Ctrl-C, a spent budget or a
/// reached error is noticed within about this long.
pub const CHUNK_SECONDS: f64 = 2.0;

/// When to stop. `max_spp` always bounds the render; `seconds` and
/// `rel_mse` stop it earlier.
#[derive(Debug, Clone, Copy)]
pub struct StopRule {
    pub max_spp: u32,
    pub seconds: Option<f64>,
    pub rel_mse: Option<f64>,
}

#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StopReason {
    Samples,
    Time,
    Error,
    Cancelled,
}

impl StopReason {
    pub fn describe(self) -> &'static str {
        match self {
            StopReason::Samples => "the sample count",
            StopReason::Time => "the time budget",
            StopReason::Error => "the error target",
            StopReason::Cancelled => "an interrupt",
        }
    }
}

/// What a progressive render reached.
#[derive(Debug, Clone, Copy)]
pub struct Reached {
    pub spp: u32,
    pub seconds: f64,
    /// [`estimated_rel_mse`] of the image reached.
    pub rel_mse: f64,
    pub reason: StopReason,
    pub chunks: u32,
}

/// The image's own estimate of its relMSE against the converged image: the
/// mean over pixels and channels of Var(pixel mean) / (mean² + 0.01), from
/// the per-pixel variance of the mean the film keeps. It covers variance
/// only, not bias; pixels with fewer than 2 samples count as infinite.
pub fn estimated_rel_mse(film: &Film) -> f64 {
    if film.spp < 2 {
        return f64::INFINITY;
    }
    let (mean, var) = (film.mean(), film.variance_of_mean());
    let mut sum = 0.0f64;
    for (m, v) in mean.iter().zip(&var) {
        for c in 0..3 {
            sum += v[c] as f64 / (m[c] as f64 * m[c] as f64 + 0.01);
        }
    }
    sum / (3 * mean.len()).max(1) as f64
}

/// The photon mapper's estimate of its own error: samples within a pass
/// share one photon map, so the within-pass variance would underestimate;
/// the unit is the pass. After K ≥ 2 passes with pass means m_k (per pixel
/// and channel) and their mean m, Var(m) ≈ Σ(m_k − m)² / (K(K − 1)), and the
/// estimate is the mean of Var(m)/(m² + 0.01). It covers the variance
/// between passes, not the bias the radius leaves (that shrinks as passes
/// go on, but no estimate here sees it).
#[derive(Debug, Clone, Default)]
pub struct PassSpread {
    sum: Vec<[f64; 3]>,
    sum_sq: Vec<[f64; 3]>,
    /// The cumulative sums and sample count of the last film seen.
    prev: Vec<[f64; 3]>,
    prev_spp: u32,
    passes: u32,
}

impl PassSpread {
    /// Adds the pass that took the cumulative image from the last one seen
    /// to `film` (sums over all samples so far).
    pub fn add(&mut self, film: &Film) {
        let n = film.sum.len();
        if self.prev.is_empty() {
            *self = Self { sum: vec![[0.0; 3]; n], sum_sq: vec![[0.0; 3]; n], prev: vec![[0.0; 3]; n], prev_spp: 0, passes: 0 };
        }
        let g = film.spp.saturating_sub(self.prev_spp).max(1) as f64;
        for i in 0..n {
            for c in 0..3 {
                let s = film.sum[i][c] as f64;
                let m = (s - self.prev[i][c]) / g;
                self.sum[i][c] += m;
                self.sum_sq[i][c] += m * m;
                self.prev[i][c] = s;
            }
        }
        self.prev_spp = film.spp;
        self.passes += 1;
    }

    pub fn passes(&self) -> u32 {
        self.passes
    }

    /// The estimate; infinite before two passes.
    pub fn rel_mse(&self) -> f64 {
        if self.passes < 2 {
            return f64::INFINITY;
        }
        let k = self.passes as f64;
        let mut e = 0.0f64;
        for (s, q) in self.sum.iter().zip(&self.sum_sq) {
            for c in 0..3 {
                let m = s[c] / k;
                let var = ((q[c] - s[c] * s[c] / k) / (k * (k - 1.0))).max(0.0);
                e += var / (m * m + 0.01);
            }
        }
        e / (3 * self.sum.len()).max(1) as f64
    }
}

/// The photon mapper under a [`StopRule`], checked after every pass:
/// `max_spp` is the number of passes; the error is the spread between
/// passes ([`PassSpread`], the image read only under a target or a
/// budget, where the estimate is reported); no pass is started that the last one's time says would
/// overrun the budget; a cancel request stops it.
pub struct PhotonStopper {
    rule: StopRule,
    start: Instant,
    last: f64,
    passes: u32,
    spread: PassSpread,
    reason: StopReason,
}

impl PhotonStopper {
    pub fn new(rule: StopRule) -> Self {
        Self { rule, start: Instant::now(), last: 0.0, passes: 0, spread: PassSpread::default(), reason: StopReason::Samples }
    }

    /// What was reached, for the image `film` made in `seconds`.
    pub fn reached(&self, film: &Film, seconds: f64) -> Reached {
        let rel_mse = self.spread.rel_mse();
        Reached { spp: film.spp, seconds, rel_mse, reason: self.reason, chunks: self.passes }
    }
}

impl crate::cpu::photon::PassHook for PhotonStopper {
    fn needs_film(&self) -> bool {
        self.rule.rel_mse.is_some() || self.rule.seconds.is_some()
    }

    /// The budget counts from [`PhotonStopper::new`], set-up included; the
    /// first pass's time, which predicts the next, counts from here.
    fn before_passes(&mut self) {
        self.last = self.start.elapsed().as_secs_f64();
    }

    fn after_pass(&mut self, passes: u32, film: Option<&Film>) -> bool {
        if let Some(f) = film {
            self.spread.add(f);
        }
        self.passes = passes;
        let now = self.start.elapsed().as_secs_f64();
        let pass_time = now - std::mem::replace(&mut self.last, now);
        let reason = if cancel_requested() {
            Some(StopReason::Cancelled)
        } else if self.rule.rel_mse.is_some_and(|e| self.spread.rel_mse() <= e) {
            Some(StopReason::Error)
        } else if self.rule.seconds.is_some_and(|t| now + pass_time > t) {
            Some(StopReason::Time)
        } else {
            None
        };
        if let Some(r) = reason {
            self.reason = r;
            return true;
        }
        passes >= self.rule.max_spp
    }
}

/// Renders samples `first_sample ..` in chunks of whole blocks through
/// `chunk(start, count)` until `rule` says stop; returns the accumulator
/// (samples `first_sample .. first_sample + spp`) and what was reached.
/// `rule.max_spp` need not be a multiple of [`SAMPLE_BLOCK`]: the last
/// chunk ends there. The first chunk is one block (it measures the speed);
/// later ones are sized to take about [`CHUNK_SECONDS`], and with a time
/// budget no chunk is started that is predicted to overrun it.
pub fn render_progressive<E>(
    width: u32,
    height: u32,
    first_sample: u32,
    rule: StopRule,
    chunk: &mut dyn FnMut(u32, u32) -> Result<Accum, E>,
) -> Result<(Accum, Reached), E> {
    let start = Instant::now();
    let mut acc = Accum::new(width, height, first_sample, first_sample);
    let mut done = 0u32;
    let mut chunks = 0u32;
    // Seconds per sample per pixel, once measured.
    let mut per_sample: Option<f64> = None;
    let mut rel_mse = f64::INFINITY;
    let reason = loop {
        if done >= rule.max_spp {
            break StopReason::Samples;
        }
        if cancel_requested() {
            break StopReason::Cancelled;
        }
        // (Infinite before the first chunk.)
        if rule.rel_mse.is_some_and(|target| rel_mse <= target) {
            break StopReason::Error;
        }
        let elapsed = start.elapsed().as_secs_f64();
        // Samples up to the next block boundary, then whole blocks.
        let s0 = first_sample + done;
        let to_boundary = (SAMPLE_BLOCK - s0 % SAMPLE_BLOCK) % SAMPLE_BLOCK;
        let mut n = match per_sample {
            None => {
                if to_boundary > 0 {
                    to_boundary
                } else {
                    SAMPLE_BLOCK
                }
            }
            Some(t) => {
                let block = t * SAMPLE_BLOCK as f64;
                let head = to_boundary as f64 * t;
                let mut budget = CHUNK_SECONDS;
                if let Some(total) = rule.seconds {
                    let left = total - elapsed;
                    // No chunk that is predicted to overrun the budget.
                    if head + block > left {
                        break StopReason::Time;
                    }
                    budget = budget.min(left);
                }
                let mut blocks = (((budget - head) / block).floor() as u32).max(1);
                // The estimate falls as 1/samples: no more blocks than the
                // target is predicted to need.
                if let Some(target) = rule.rel_mse.filter(|_| rel_mse.is_finite()) {
                    let needed = (done as f64 * (rel_mse / target - 1.0)).max(1.0);
                    blocks = blocks.min(((needed - to_boundary as f64) / SAMPLE_BLOCK as f64).ceil().max(1.0) as u32);
                }
                to_boundary + blocks * SAMPLE_BLOCK
            }
        };
        if let Some(total) = rule.seconds {
            if elapsed >= total {
                break StopReason::Time;
            }
        }
        n = n.min(rule.max_spp - done);
        let t = Instant::now();
        let part = chunk(s0, n)?;
        let dt = t.elapsed().as_secs_f64();
        acc.merge(&part);
        done += n;
        chunks += 1;
        per_sample = Some((dt / n as f64).max(1e-9));
        if rule.rel_mse.is_some() {
            rel_mse = estimated_rel_mse(&acc.to_film());
        }
    };
    if rule.rel_mse.is_none() && done > 0 {
        rel_mse = estimated_rel_mse(&acc.to_film());
    }
    Ok((acc, Reached { spp: done, seconds: start.elapsed().as_secs_f64(), rel_mse, reason, chunks }))
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn the_pass_spread_is_the_variance_of_the_mean_of_the_passes() {
        // One pixel, passes of 2 samples with means 1, 3, 2, 2 (all channels).
        let mut film = Film::new(1, 1);
        let mut spread = PassSpread::default();
        for m in [1.0f32, 3.0, 2.0, 2.0] {
            film.spp += 2;
            for c in 0..3 {
                film.sum[0][c] += 2.0 * m;
            }
            spread.add(&film);
        }
        // Var of the pass means (1, 3, 2, 2) is 2/3; of their mean, 2/3/4.
        let expected = (2.0 / 3.0 / 4.0) / (4.0 + 0.01);
        assert!((spread.rel_mse() - expected).abs() < 1e-12, "{} vs {expected}", spread.rel_mse());
        assert_eq!(spread.passes(), 4);
    }

    /// A chunk that fills every pixel with a known value per sample.
    fn fake(start: u32, n: u32) -> Accum {
        let mut a = Accum::new(2, 1, start, start + n);
        for (s0, s1) in crate::film::accum::blocks(start, start + n) {
            for i in 0..2 {
                let (mut sum, mut sq) = ([0.0f32; 4], [0.0f32; 4]);
                for s in s0..s1 {
                    let v = ((s * 7 + i as u32) % 5) as f32 * 0.25;
                    for c in 0..3 {
                        sum[c] += v;
                        sq[c] += v * v;
                    }
                }
                a.add_block(i, sum, sq);
            }
        }
        a
    }

    #[test]
    fn chunks_add_up_to_one_render_of_the_same_samples() {
        let rule = StopRule { max_spp: 100, seconds: None, rel_mse: None };
        let mut calls = Vec::new();
        let (acc, r) = render_progressive::<()>(2, 1, 0, rule, &mut |s, n| {
            calls.push((s, n));
            Ok(fake(s, n))
        })
        .unwrap();
        assert_eq!(r.spp, 100);
        assert_eq!(r.reason, StopReason::Samples);
        assert_eq!((acc.sample_start, acc.sample_end), (0, 100));
        assert_eq!(acc, fake(0, 100));
        // Every chunk but the last starts and ends on block boundaries.
        for &(s, n) in &calls[..calls.len() - 1] {
            assert_eq!(s % SAMPLE_BLOCK, 0);
            assert_eq!((s + n) % SAMPLE_BLOCK, 0);
        }
    }

    #[test]
    fn an_error_target_stops_once_the_estimate_is_below_it() {
        let rule = StopRule { max_spp: 1 << 20, seconds: None, rel_mse: Some(1e-3) };
        let (acc, r) = render_progressive::<()>(2, 1, 0, rule, &mut |s, n| Ok(fake(s, n))).unwrap();
        assert_eq!(r.reason, StopReason::Error);
        assert!(r.rel_mse <= 1e-3, "{r:?}");
        assert!(r.spp < 1 << 20);
        // The estimate is the film's, and the film is the samples rendered.
        assert_eq!(estimated_rel_mse(&acc.to_film()), r.rel_mse);
        assert_eq!(acc, fake(0, r.spp));
    }

    #[test]
    fn the_first_pass_predicts_the_next_without_the_set_up() {
        use crate::cpu::photon::PassHook;
        // 0.3 s of set-up, then a short pass, under a 0.5 s budget: the
        // set-up counts against the budget but does not predict the next
        // pass (0.3 + 0.3 would overrun; 0.3 + the pass does not).
        let mut stopper = PhotonStopper::new(StopRule { max_spp: 100, seconds: Some(0.5), rel_mse: None });
        std::thread::sleep(std::time::Duration::from_millis(300));
        stopper.before_passes();
        std::thread::sleep(std::time::Duration::from_millis(5));
        assert!(!stopper.after_pass(1, None), "the set-up was taken for the first pass's time");
        // A pass that would overrun still stops it.
        std::thread::sleep(std::time::Duration::from_millis(150));
        assert!(stopper.after_pass(2, None));
        assert_eq!(stopper.reason, StopReason::Time);
    }
}
