//! Sampling the dense output on a prescribed time grid from a step hook.

use super::dopri5::{StepControl, StepView};

/// The output grid of a replay: `t0, t0 + dt, …` every `interval` seconds, closed by `t_end`
/// itself (`⌈(t_end − t0)/interval⌉ + 1` times, at least two).
pub(crate) fn uniform_grid(t0: f64, t_end: f64, interval: f64) -> Vec<f64> {
    let steps = ((t_end - t0) / interval).ceil().max(1.0) as usize;
    (0..=steps)
        .map(|k| {
            if k == steps {
                t_end
            } else {
                t0 + k as f64 * interval
            }
        })
        .collect()
}

/// Fills the state at prescribed times from the dense output of each accepted step, e.g. to
/// compare a replay with the measured trajectory at its sample instants. Use
/// [`GridSampler::on_step`] inside the hook given to
/// [`Dopri5::integrate`](super::Dopri5::integrate).
///
/// Times must be non-decreasing; a time before the first step's start, or after the end of the
/// integration, is left as NaN in the output.
pub struct GridSampler<'a> {
    times: &'a [f64],
    out: &'a mut [f64],
    n: usize,
    next: usize,
}

impl<'a> GridSampler<'a> {
    /// A sampler writing `y(times[k])` into `out[k·n .. (k+1)·n]`; `out` is filled with NaN
    /// first. Returns `None` if `out.len() != times.len() · n` or `times` is not sorted.
    pub fn new(times: &'a [f64], n: usize, out: &'a mut [f64]) -> Option<Self> {
        if out.len() != times.len() * n || times.windows(2).any(|w| w[1] < w[0]) {
            return None;
        }
        out.fill(f64::NAN);
        Some(Self {
            times,
            out,
            n,
            next: 0,
        })
    }

    /// Writes every grid time inside `[view.t_prev, view.t]`; always returns
    /// [`StepControl::Continue`].
    pub fn on_step(&mut self, view: &StepView<'_>) -> StepControl {
        while self.next < self.times.len() && self.times[self.next] <= view.t {
            let t = self.times[self.next];
            if t >= view.t_prev {
                let k = self.next;
                view.dense
                    .eval(t, &mut self.out[k * self.n..(k + 1) * self.n]);
            }
            self.next += 1;
        }
        StepControl::Continue
    }

    /// Number of grid times passed so far (filled, or skipped because they came before the
    /// first step).
    pub fn passed(&self) -> usize {
        self.next
    }
}
