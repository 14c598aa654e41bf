//! Delay-differential equations on [`Dopri5`]: the past from the dense output of kept steps.
//!
//! A system with delays, `y'(t) = f(t, y(t), y(t − τ_1), …)`, reads `y(t − τ)` from a
//! [`DenseHistory`]: the continuous extensions of the accepted steps that cover the longest
//! delay, plus a constant initial function `y(t) = y(t0)` for `t ≤ t0`. The right-hand side
//! holds a shared reference to the history (a `RefCell`) and the [`DelayIntegrator`] records
//! every accepted step into it from the step hook.
//!
//! Two rules make this the method of steps rather than an approximation (Bellen & Zennaro,
//! *Numerical Methods for Delay Differential Equations*, 2003, ch. 3–4):
//! * steps are no longer than the smallest delay (`h ≤ τ_min/1.02`), so every delayed argument
//!   of a stage lies in an already accepted step (no iteration is needed);
//! * the integration restarts at the breakpoints `t0 + Σ n_i·τ_i` (`Σ n_i ≤ 5`), where the
//!   solution's derivatives jump because the initial function does not satisfy the equation;
//!   beyond order 5 the jumps are below the order of the method.
//!
//! The dense output is the 4th-order extension, so the delayed values carry an error of the
//! order of the tolerance, like the solution itself.

use std::cell::RefCell;
use std::collections::VecDeque;
use std::ops::AddAssign;

use super::adaptive::{Adaptive, Stages};
use super::dopri5::{Dopri5, Dopri5Stages, Outcome, StepControl, StepHook, StopReason};
use super::{AcceptedStep, AdaptiveSettings, Dense, IntegratorError, OdeSystem, Span, Stats};

/// One kept step: `[t_prev, t_prev + h]` and its coefficients, five per component, interleaved.
#[derive(Clone, Debug)]
struct KeptStep {
    t_prev: f64,
    h: f64,
    coef: Vec<f64>,
}

/// The past of a delay system: a constant initial function before `t0`, then the dense output
/// of the recorded steps, kept over a horizon (the longest delay) and recycled without
/// allocation once the ring has grown to the number of steps the horizon needs.
#[derive(Clone, Debug)]
pub struct DenseHistory {
    n: usize,
    t0: f64,
    initial: Vec<f64>,
    horizon: f64,
    steps: VecDeque<KeptStep>,
    spare: Vec<KeptStep>,
}

impl DenseHistory {
    /// A history of dimension `initial.len()` with `y(t) = initial` for `t ≤ t0`, keeping steps
    /// back to `horizon` seconds (the longest delay) before the latest one.
    pub fn new(t0: f64, initial: &[f64], horizon: f64) -> Self {
        Self {
            n: initial.len(),
            t0,
            initial: initial.to_vec(),
            horizon,
            steps: VecDeque::new(),
            spare: Vec::new(),
        }
    }

    /// Forgets every recorded step and restarts at `(t0, initial)` (same dimension), keeping
    /// the buffers.
    pub fn reset(&mut self, t0: f64, initial: &[f64]) {
        assert_eq!(initial.len(), self.n, "history dimension");
        self.t0 = t0;
        self.initial.copy_from_slice(initial);
        while let Some(s) = self.steps.pop_front() {
            self.spare.push(s);
        }
    }

    /// State dimension.
    pub fn dimension(&self) -> usize {
        self.n
    }

    /// Start of the history, s (the initial function holds before it).
    pub fn t0(&self) -> f64 {
        self.t0
    }

    /// End of the latest recorded step (`t0` if none).
    pub fn t_last(&self) -> f64 {
        self.steps.back().map_or(self.t0, |s| s.t_prev + s.h)
    }

    /// Records an accepted step of [`Dopri5`] or [`Rodas4`](super::Rodas4) (its continuous
    /// extension in the nested form of [`DenseHistory::record_raw`], RODAS4's cubic with
    /// `r5 = 0`) and drops the steps that ended more than the horizon before it.
    pub fn record<const M: usize>(&mut self, dense: &Dense<'_, M>) {
        let c = dense.coefficients();
        self.keep(
            dense.t_prev(),
            dense.h(),
            |i, j| if j < M { c[j][i] } else { 0.0 },
        );
    }

    /// Records a step of any integrator whose continuous extension over `[t_prev, t_prev + h]`
    /// has the nested form `y = r1 + s·(r2 + (1−s)·(r3 + s·(r4 + (1−s)·r5)))`, `s = (t −
    /// t_prev)/h` (Dopri5's; a Rosenbrock cubic `(1−s)·y0 + s·(y1 + (1−s)·(c2 + s·c3))` is
    /// `r = [y0, y1 − y0, c2, c3, 0]`).
    pub fn record_raw(&mut self, t_prev: f64, h: f64, r: [&[f64]; 5]) {
        self.keep(t_prev, h, |i, j| r[j][i]);
    }

    /// Keeps the step `[t_prev, t_prev + h]` with coefficient `j` of component `i` from
    /// `coef(i, j)`, and drops the steps that ended more than the horizon before it.
    fn keep(&mut self, t_prev: f64, h: f64, coef: impl Fn(usize, usize) -> f64) {
        let n = self.n;
        let mut kept = self.spare.pop().unwrap_or_else(|| KeptStep {
            t_prev: 0.0,
            h: 0.0,
            coef: vec![0.0; 5 * n],
        });
        kept.t_prev = t_prev;
        kept.h = h;
        for i in 0..n {
            for j in 0..5 {
                kept.coef[5 * i + j] = coef(i, j);
            }
        }
        let t_end = kept.t_prev + kept.h;
        self.steps.push_back(kept);
        while let Some(front) = self.steps.front() {
            if front.t_prev + front.h < t_end - self.horizon && self.steps.len() > 1 {
                let s = self.steps.pop_front().expect("non-empty");
                self.spare.push(s);
            } else {
                break;
            }
        }
    }

    fn step_at(&self, t: f64) -> &KeptStep {
        // The first step whose end is ≥ t; past the last one, the last (a rounding-level
        // extrapolation); before the first kept one, the first (the caller asked beyond the
        // horizon, a bug caught in debug builds).
        let k = self.steps.partition_point(|s| s.t_prev + s.h < t);
        let k = k.min(self.steps.len() - 1);
        let s = &self.steps[k];
        debug_assert!(
            t >= s.t_prev - 1e-9 * s.h.max(1.0),
            "history asked for t = {t} before its horizon (first kept step starts at {})",
            s.t_prev
        );
        s
    }

    /// Component `i` of `y(t)`: the initial function for `t ≤ t0`, else the dense output of the
    /// step containing `t`.
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        if t <= self.t0 || self.steps.is_empty() {
            return self.initial[i];
        }
        let s = self.step_at(t);
        let x = (t - s.t_prev) / s.h;
        let x1 = 1.0 - x;
        let c = &s.coef[5 * i..5 * i + 5];
        c[0] + x * (c[1] + x1 * (c[2] + x * (c[3] + x1 * c[4])))
    }

    /// Time derivative of component `i` at `t` (the derivative of the continuous extension; 0
    /// for `t ≤ t0`, where the initial function is constant).
    pub fn derivative_component(&self, t: f64, i: usize) -> f64 {
        if t <= self.t0 || self.steps.is_empty() {
            return 0.0;
        }
        let s = self.step_at(t);
        let x = (t - s.t_prev) / s.h;
        let x1 = 1.0 - x;
        let c = &s.coef[5 * i..5 * i + 5];
        // p(x) = c0 + x·(c1 + x1·g(x)), g = c2 + x·(c3 + x1·c4).
        let g = c[2] + x * (c[3] + x1 * c[4]);
        let dg = c[3] + (x1 - x) * c[4];
        let dp = c[1] + (x1 - x) * g + x * x1 * dg;
        dp / s.h
    }

    /// `y(t)` into `out` (length n).
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.eval_component(t, i);
        }
    }
}

/// The distinct delays of a delay system and its breakpoints, shared by the delay integrators.
#[derive(Clone, Debug)]
pub(crate) struct DelaySet {
    min_delay: f64,
    delays: Vec<f64>,
    breakpoints: Vec<f64>,
}

impl DelaySet {
    /// The positive, finite `delays` (duplicates within 1e-12 relative merged), sorted.
    pub(crate) fn new(delays: &[f64]) -> Result<Self, IntegratorError> {
        let mut ds: Vec<f64> = Vec::with_capacity(delays.len());
        for &d in delays {
            if !(d.is_finite() && d > 0.0) {
                return Err(IntegratorError::InvalidSetting {
                    field: "delay",
                    value: d,
                    requirement: "must be finite and > 0 (a zero delay is an ordinary ODE term)",
                });
            }
            if !ds.iter().any(|&e| (e - d).abs() <= 1e-12 * d) {
                ds.push(d);
            }
        }
        ds.sort_by(f64::total_cmp);
        let min_delay = ds.first().copied().unwrap_or(f64::INFINITY);
        Ok(Self {
            min_delay,
            delays: ds,
            breakpoints: Vec::new(),
        })
    }

    /// The largest step that keeps every delayed argument in an accepted step:
    /// `min(delays)/1.02`, combined with a given `h_max`.
    pub(crate) fn cap(&self, h_max: Option<f64>) -> Option<f64> {
        let cap = self.min_delay / 1.02;
        if cap.is_finite() {
            Some(h_max.map_or(cap, |h| h.min(cap)))
        } else {
            h_max
        }
    }

    /// The breakpoints in `(t0, t_end)`: `t0 + Σ n_i·τ_i` with `1 ≤ Σ n_i ≤ 5`, sorted.
    pub(crate) fn breakpoints(&mut self, t0: f64, t_end: f64) -> &[f64] {
        // Level by level in one buffer (no allocation once it has grown): level L holds the
        // sums of L delays, read by index while level L + 1 is appended.
        let span = t_end - t0;
        let bp = &mut self.breakpoints;
        bp.clear();
        bp.extend(self.delays.iter().copied().filter(|&d| d < span));
        let (mut lo, mut hi) = (0, bp.len());
        for _ in 1..5 {
            for i in lo..hi {
                for &d in &self.delays {
                    let v = bp[i] + d;
                    if v < span {
                        bp.push(v);
                    }
                }
            }
            (lo, hi) = (hi, bp.len());
        }
        bp.sort_by(f64::total_cmp);
        bp.dedup_by(|a, b| (*a - *b).abs() <= 1e-12 * (1.0 + b.abs()));
        for v in bp.iter_mut() {
            *v += t0;
        }
        bp
    }

    /// The end of segment `k` (0-based) after [`DelaySet::breakpoints`]: breakpoint `k`, or
    /// `t_end` past the last.
    pub(crate) fn segment_end(&self, k: usize, t_end: f64) -> f64 {
        self.breakpoints.get(k).copied().unwrap_or(t_end)
    }

    /// The method of steps over `span`: one `segment(Span::new(t, t_b), stopped)` call per
    /// interval between breakpoints, each integrating from `t` to `t_b` and returning the time
    /// reached, until `t_end` is reached or a segment sets `stopped` (by [`relay_hook`]).
    /// Returns the final time and whether a hook stopped the integration.
    pub(crate) fn method_of_steps(
        &mut self,
        span: Span,
        mut segment: impl FnMut(Span, &mut bool) -> Result<f64, IntegratorError>,
    ) -> Result<(f64, bool), IntegratorError> {
        let Span { t0, t_end } = span;
        self.breakpoints(t0, t_end);
        let mut t = t0;
        let mut k = 0;
        loop {
            let t_b = self.segment_end(k, t_end);
            k += 1;
            let mut stopped = false;
            t = segment(Span::new(t, t_b), &mut stopped)?;
            if stopped || t_b >= t_end {
                return Ok((t, stopped));
            }
        }
    }

    /// The distinct delays, ascending.
    pub(crate) fn delays(&self) -> &[f64] {
        &self.delays
    }

    /// The smallest delay (infinite without delays), s.
    pub(crate) fn min_delay(&self) -> f64 {
        self.min_delay
    }
}

/// What the user's hook answered for an accepted step (`None`: no hook, so continue), noting
/// in `stopped` that it asked to stop.
pub(crate) fn relay_hook(answer: Option<StepControl>, stopped: &mut bool) -> StepControl {
    let c = answer.unwrap_or(StepControl::Continue);
    if c == StepControl::Stop {
        *stopped = true;
    }
    c
}

/// An adaptive integrator for delay systems: steps limited to `min(delays)/1.02`, restarts at
/// the breakpoints `t0 + Σ n_i·τ_i` (`Σ n_i ≤ 5`), and every accepted step recorded into the
/// [`DenseHistory`] the system reads ([`DelayIntegrator`] on DOPRI5,
/// [`DelayRodas4`](super::DelayRodas4) on RODAS4).
pub struct Delayed<const P: u32, W> {
    inner: Adaptive<P, W>,
    set: DelaySet,
}

/// A [`Dopri5`] for delay systems ([`Delayed`]).
pub type DelayIntegrator = Delayed<5, Dopri5Stages>;

impl<const P: u32, W: Stages> Delayed<P, W> {
    /// An integrator of dimension `n` for the positive `delays` (s), after validating both.
    /// `settings.h_max` is lowered to `min(delays)/1.02` if larger.
    pub fn new(
        n: usize,
        mut settings: AdaptiveSettings<P>,
        delays: &[f64],
    ) -> Result<Self, IntegratorError> {
        let set = DelaySet::new(delays)?;
        settings.h_max = set.cap(settings.h_max);
        Ok(Self {
            inner: Adaptive::new(n, settings)?,
            set,
        })
    }

    /// The distinct delays, ascending.
    pub fn delays(&self) -> &[f64] {
        self.set.delays()
    }

    /// The smallest delay (infinite without delays), s.
    pub fn min_delay(&self) -> f64 {
        self.set.min_delay()
    }

    /// The breakpoints in `(t0, t_end)`: `t0 + Σ n_i·τ_i` with `1 ≤ Σ n_i ≤ 5`, sorted.
    pub fn breakpoints(&mut self, t0: f64, t_end: f64) -> &[f64] {
        self.set.breakpoints(t0, t_end)
    }
}

impl<const P: u32, W> Delayed<P, W> {
    /// Integrates over `span` from `(t0, y)`, recording steps into `history` (which the system
    /// reads) and calling `hook` after each accepted step. The history should have been
    /// created or [`DenseHistory::reset`] at `(t0, y)`.
    pub fn integrate<const M: usize, S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        history: &RefCell<DenseHistory>,
        mut hook: Option<&mut dyn FnMut(&AcceptedStep<'_, M>) -> StepControl>,
    ) -> Result<W::Outcome, IntegratorError>
    where
        W: DelayMethod<P, M>,
    {
        let mut counters = W::Counters::default();
        let inner = &mut self.inner;
        let (t, stopped) = self.set.method_of_steps(span, |segment, stopped| {
            let mut record = |view: &AcceptedStep<'_, M>| {
                history.borrow_mut().record(&view.dense);
                relay_hook(hook.as_deref_mut().map(|h| h(view)), stopped)
            };
            let (t, more) = W::segment(inner, system, segment, y, &mut record)?;
            counters += more;
            Ok(t)
        })?;
        Ok(W::outcome(t, stopped, counters))
    }
}

/// What [`Delayed`] needs of its method (DOPRI5's [`Dopri5Stages`], RODAS4's
/// [`Rodas4Stages`](super::Rodas4Stages)), whose dense output has `M` coefficients: one
/// segment's integration with a step hook, and the outcome of the whole integration.
pub trait DelayMethod<const P: u32, const M: usize>: Stages + Sized {
    /// Work counters, added over the segments.
    type Counters: Default + AddAssign;
    /// The result of an integration.
    type Outcome;
    /// Integrates one segment over `span`, calling `hook` after each accepted step; returns
    /// the time reached and the segment's counters.
    fn segment<S: OdeSystem + ?Sized>(
        integrator: &mut Adaptive<P, Self>,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        hook: &mut dyn FnMut(&AcceptedStep<'_, M>) -> StepControl,
    ) -> Result<(f64, Self::Counters), IntegratorError>;
    /// The outcome of an integration that reached `t`, stopped by the hook or not.
    fn outcome(t: f64, stopped: bool, counters: Self::Counters) -> Self::Outcome;
}

impl DelayMethod<5, 5> for Dopri5Stages {
    type Counters = Stats;
    type Outcome = Outcome;

    fn segment<S: OdeSystem + ?Sized>(
        integrator: &mut Dopri5,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        hook: &mut StepHook<'_>,
    ) -> Result<(f64, Stats), IntegratorError> {
        // No events: a segment ends at its end or where the hook stops it.
        let out = integrator.integrate(system, span, y, &mut [], Some(hook))?;
        Ok((out.t, out.stats))
    }

    fn outcome(t: f64, stopped: bool, stats: Stats) -> Outcome {
        Outcome {
            t,
            stop: if stopped {
                StopReason::Hook
            } else {
                StopReason::Completed
            },
            events: Vec::new(),
            stats,
        }
    }
}
