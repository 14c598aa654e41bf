//! Adaptive Dormand–Prince 5(4) with dense output, events and a per-step hook.

use super::adaptive::{Adaptive, Stages};
use super::control::StepSizeController;
use super::dense::{AcceptedStep, Dense};
use super::tableau::*;
use super::{
    AdaptiveSettings, IntegratorError, OdeSystem, Span, Stats, check_start, eval, first_non_finite,
};

/// Settings of [`Dopri5`]: the [`AdaptiveSettings`] of an error estimate of order 5, with
/// defaults from Hairer's `DOPRI5` (`max_factor` 10, β = 0.04) except the tolerances.
pub type Dopri5Settings = AdaptiveSettings<5>;

/// Which sign changes of an event function count.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Direction {
    /// Both directions (default).
    #[default]
    Any,
    /// From negative to non-negative.
    Rising,
    /// From positive to non-positive.
    Falling,
}

/// A boxed event function `g(t, y)`.
type EventFn<'a> = Box<dyn FnMut(f64, &[f64]) -> f64 + 'a>;

/// A scalar event function `g(t, y)`; an event happens where `g` changes sign. The root is
/// located on the dense output by the Illinois variant of regula falsi to a bracket of a few ulps
/// of `t`, so its accuracy is that of the dense output (about the tolerance).
///
/// A value of exactly zero at the start is not an event; the first sign afterwards is the
/// reference. Two sign changes within one step cancel and are missed: bound `h_max` if that
/// matters.
pub struct Event<'a> {
    g: EventFn<'a>,
    /// Which sign changes count (default [`Direction::Any`]).
    pub direction: Direction,
    /// Whether the integration stops at this event (default `false`).
    pub terminal: bool,
    last: f64,
}

impl<'a> Event<'a> {
    /// A non-terminal event in both directions.
    pub fn new(g: impl FnMut(f64, &[f64]) -> f64 + 'a) -> Self {
        Self {
            g: Box::new(g),
            direction: Direction::Any,
            terminal: false,
            last: 0.0,
        }
    }
    /// The same event, stopping the integration when it happens.
    pub fn terminal(mut self) -> Self {
        self.terminal = true;
        self
    }
    /// The same event, counting only sign changes in `direction`.
    pub fn direction(mut self, direction: Direction) -> Self {
        self.direction = direction;
        self
    }
    fn triggers(&self, before: f64, after: f64) -> bool {
        if before == 0.0 {
            return false;
        }
        let rising = before < 0.0 && after >= 0.0;
        let falling = before > 0.0 && after <= 0.0;
        match self.direction {
            Direction::Any => rising || falling,
            Direction::Rising => rising,
            Direction::Falling => falling,
        }
    }
}

/// One located event.
#[derive(Clone, Debug, PartialEq)]
pub struct EventHit {
    /// Index of the event in the slice given to [`Dopri5::integrate`].
    pub index: usize,
    /// Event time, s.
    pub t: f64,
    /// State at the event (from the dense output).
    pub y: Vec<f64>,
}

/// Why an integration ended.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StopReason {
    /// `t_end` was reached.
    Completed,
    /// A terminal event happened.
    TerminalEvent {
        /// Its index.
        index: usize,
    },
    /// The step hook returned [`StepControl::Stop`].
    Hook,
}

/// Result of a successful integration; the state is left in the caller's `y`.
#[derive(Clone, Debug, PartialEq)]
pub struct Outcome {
    /// Final time, s (`t_end`, or the time of a terminal event or hook stop).
    pub t: f64,
    /// Why it stopped.
    pub stop: StopReason,
    /// Events located, in time order (a terminal event is the last one).
    pub events: Vec<EventHit>,
    /// Work counters.
    pub stats: Stats,
}

/// What the step hook wants next.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum StepControl {
    /// Carry on.
    Continue,
    /// Stop after this step ([`StopReason::Hook`]).
    Stop,
}

/// Hairer's 4th-order continuous extension over the last accepted step `[t_prev, t_prev + h]`:
/// `y(t_prev + s·h) = r1 + s·(r2 + (1−s)·(r3 + s·(r4 + (1−s)·r5)))`.
pub type DenseStep<'a> = Dense<'a, 5>;

/// What the hook of [`Dopri5::integrate`] sees after each accepted step (after event
/// truncation).
pub type StepView<'a> = AcceptedStep<'a, 5>;

/// A per-step callback: called after every accepted step; return [`StepControl::Stop`] to end.
pub type StepHook<'a> = dyn FnMut(&StepView<'_>) -> StepControl + 'a;

/// Adaptive Dormand–Prince 5(4) integrator with its preallocated [`Dopri5Stages`]. Build once
/// per state dimension ([`Adaptive::new`]); [`Dopri5::integrate`] does not allocate except to
/// record located events.
pub type Dopri5 = Adaptive<5, Dopri5Stages>;

/// The buffers of [`Dopri5`]: seven stage vectors, error and dense-output buffers, all of the
/// state dimension.
pub struct Dopri5Stages {
    k: [Vec<f64>; 7],
    y1: Vec<f64>,
    ystage: Vec<f64>,
    err: Vec<f64>,
    rcont: [Vec<f64>; 5],
    scratch: Vec<f64>,
}

impl Stages for Dopri5Stages {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            k: std::array::from_fn(|_| v()),
            y1: v(),
            ystage: v(),
            err: v(),
            rcont: std::array::from_fn(|_| v()),
            scratch: v(),
        }
    }
}

impl Dopri5 {
    /// Integrates `y' = f(t, y)` over `span` from `(t0, y)` without events or hook; `y` holds
    /// the final state on success.
    pub fn solve<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        span: Span,
        y: &mut [f64],
    ) -> Result<Outcome, IntegratorError> {
        self.integrate(system, span, y, &mut [], None)
    }

    /// Integrates `y' = f(t, y)` over `span` from `(t0, y)` towards `t_end`, locating `events` and calling
    /// `hook` after every accepted step. `y` holds the state at [`Outcome::t`] on success.
    ///
    /// Errors carry the time reached: non-finite initial state or derivative, a trial step that
    /// stays non-finite down to the underflow limit, step-size underflow, `max_steps`, a failing
    /// right-hand side, or a non-finite event value.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        events: &mut [Event<'_>],
        mut hook: Option<&mut StepHook<'_>>,
    ) -> Result<Outcome, IntegratorError> {
        let n = self.n;
        check_start(y, n, span)?;
        let mut control = StepSizeController::new(&self.settings, span);
        let t0 = span.t0;
        let mut stats = Stats::default();
        let mut outcome_events = Vec::new();

        let [k1, k2, k3, k4, k5, k6, k7] = &mut self.work.k;
        eval(system, t0, y, k1, &mut stats)?;
        if let Some((component, value)) = first_non_finite(k1) {
            return Err(IntegratorError::NonFinite {
                what: "derivative",
                t: t0,
                component,
                value,
            });
        }
        for (index, e) in events.iter_mut().enumerate() {
            let g = (e.g)(t0, y);
            if !g.is_finite() {
                return Err(IntegratorError::EventNonFinite {
                    index,
                    t: t0,
                    value: g,
                });
            }
            e.last = g;
        }
        control.start(match self.settings.h_init {
            Some(h) => h,
            None => initial_step(
                system,
                &self.settings,
                t0,
                y,
                k1,
                control.h_max(),
                (&mut self.work.y1, &mut self.work.ystage),
                &mut stats,
            )?,
        });

        let mut t = t0;
        loop {
            let trial = control.next_trial(t, &stats)?;
            let (h, t_new, last) = (trial.h, trial.t_new, trial.last);
            // Stages.
            let ys = &mut self.work.ystage;
            for i in 0..n {
                ys[i] = y[i] + h * A21 * k1[i];
            }
            eval(system, t + C2 * h, ys, k2, &mut stats)?;
            for i in 0..n {
                ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
            }
            eval(system, t + C3 * h, ys, k3, &mut stats)?;
            for i in 0..n {
                ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
            }
            eval(system, t + C4 * h, ys, k4, &mut stats)?;
            for i in 0..n {
                ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
            }
            eval(system, t + C5 * h, ys, k5, &mut stats)?;
            for i in 0..n {
                ys[i] = y[i]
                    + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
            }
            eval(system, t_new, ys, k6, &mut stats)?;
            let y1 = &mut self.work.y1;
            for i in 0..n {
                y1[i] = y[i]
                    + h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
            }
            eval(system, t_new, y1, k7, &mut stats)?;
            // Error estimate (Hairer's norm).
            for i in 0..n {
                self.work.err[i] = h
                    * (E1 * k1[i] + E3 * k3[i] + E4 * k4[i] + E5 * k5[i] + E6 * k6[i] + E7 * k7[i]);
            }
            let err = self.settings.error_norm(y, y1, &self.work.err);
            let finite = first_non_finite(y1)
                .or_else(|| first_non_finite(k7))
                .or_else(|| first_non_finite(&self.work.err));
            if finite.is_some() || !err.is_finite() {
                // A trial that left the domain of f: shrink hard and retry.
                control.retry_smaller(finite.or(Some((0, err))), &mut stats);
                continue;
            }
            if control.judge(err, &mut stats) {
                // Dense output coefficients on [t, t_new].
                let [r1, r2, r3, r4, r5] = &mut self.work.rcont;
                for i in 0..n {
                    let ydiff = y1[i] - y[i];
                    let bspl = h * k1[i] - ydiff;
                    r1[i] = y[i];
                    r2[i] = ydiff;
                    r3[i] = bspl;
                    r4[i] = ydiff - h * k7[i] - bspl;
                    r5[i] = h
                        * (D1 * k1[i]
                            + D3 * k3[i]
                            + D4 * k4[i]
                            + D5 * k5[i]
                            + D6 * k6[i]
                            + D7 * k7[i]);
                }
                std::mem::swap(k1, k7);
                y.copy_from_slice(y1);
                let t_prev = t;
                t = t_new;
                let dense = DenseStep::new(t_prev, h, &self.work.rcont);
                // Events.
                let mut stop = None;
                if !events.is_empty() {
                    let first = outcome_events.len();
                    let mut t_stop = f64::INFINITY;
                    for (index, e) in events.iter_mut().enumerate() {
                        let g_new = (e.g)(t, y);
                        if !g_new.is_finite() {
                            return Err(IntegratorError::EventNonFinite {
                                index,
                                t,
                                value: g_new,
                            });
                        }
                        let g_old = e.last;
                        if g_old == 0.0 {
                            e.last = g_new;
                            continue;
                        }
                        if e.triggers(g_old, g_new) {
                            let te = locate_root(
                                &mut *e.g,
                                &dense,
                                (t_prev, g_old),
                                (t, g_new),
                                &mut self.work.scratch,
                            );
                            if e.terminal && te < t_stop {
                                t_stop = te;
                                stop = Some(index);
                            }
                            dense.eval(te, &mut self.work.scratch);
                            outcome_events.push(EventHit {
                                index,
                                t: te,
                                y: self.work.scratch.clone(),
                            });
                        }
                        e.last = g_new;
                    }
                    if let Some(index) = stop {
                        // Keep the events up to the terminal one, in time order.
                        let tail = &mut outcome_events[first..];
                        tail.sort_by(|a, b| a.t.total_cmp(&b.t));
                        let keep = first
                            + tail
                                .iter()
                                .position(|e| e.index == index && e.t == t_stop)
                                .map_or(tail.len(), |p| p + 1);
                        outcome_events.truncate(keep);
                        t = t_stop;
                        dense.eval(t, y);
                    } else {
                        outcome_events[first..].sort_by(|a, b| a.t.total_cmp(&b.t));
                    }
                }
                if let Some(hook) = hook.as_deref_mut() {
                    let view = StepView {
                        t_prev,
                        t,
                        y,
                        dense,
                        stats,
                    };
                    if hook(&view) == StepControl::Stop && stop.is_none() {
                        return Ok(Outcome {
                            t,
                            stop: StopReason::Hook,
                            events: outcome_events,
                            stats,
                        });
                    }
                }
                if let Some(index) = stop {
                    return Ok(Outcome {
                        t,
                        stop: StopReason::TerminalEvent { index },
                        events: outcome_events,
                        stats,
                    });
                }
                if last {
                    return Ok(Outcome {
                        t,
                        stop: StopReason::Completed,
                        events: outcome_events,
                        stats,
                    });
                }
            }
        }
    }
}

/// Hairer's starting step (`HINIT` in `DOPRI5`, order 5): a guess `0.01·‖y‖/‖f‖`, refined by an
/// estimate of the second derivative from one explicit Euler step.
#[allow(clippy::too_many_arguments)]
fn initial_step<S: OdeSystem + ?Sized>(
    system: &mut S,
    settings: &Dopri5Settings,
    t0: f64,
    y: &[f64],
    f0: &[f64],
    h_max: f64,
    (y1, f1): (&mut [f64], &mut [f64]),
    stats: &mut Stats,
) -> Result<f64, IntegratorError> {
    let n = y.len();
    let sk = |i: usize| settings.atol.get(i) + settings.rtol.get(i) * y[i].abs();
    let (mut dnf, mut dny) = (0.0, 0.0);
    for i in 0..n {
        let s = sk(i);
        dnf += (f0[i] / s).powi(2);
        dny += (y[i] / s).powi(2);
    }
    let mut h = if dnf <= 1e-10 || dny <= 1e-10 || !(dnf / dny).is_finite() {
        1e-6
    } else {
        (dny / dnf).sqrt() * 0.01
    };
    h = h.min(h_max);
    for i in 0..n {
        y1[i] = y[i] + h * f0[i];
    }
    eval(system, t0 + h, y1, f1, stats)?;
    let mut der2 = 0.0;
    for i in 0..n {
        der2 += ((f1[i] - f0[i]) / sk(i)).powi(2);
    }
    let der2 = der2.sqrt() / h;
    let der12 = der2.abs().max(dnf.sqrt());
    let h1 = if der12 <= 1e-15 || !der12.is_finite() {
        (h * 1e-3).max(1e-6)
    } else {
        (0.01 / der12).powf(0.2)
    };
    Ok((100.0 * h).min(h1).min(h_max))
}

/// Illinois (modified regula falsi) root of `g(t, y_dense(t))` bracketed by `(ta, ga)`,
/// `(tb, gb)` with `ga ≠ 0` and `gb` of the other sign or zero. Returns a time on the `tb` side
/// of the sign change, within a few ulps of the root of the interpolant.
fn locate_root(
    g: &mut dyn FnMut(f64, &[f64]) -> f64,
    dense: &DenseStep<'_>,
    (mut ta, mut ga): (f64, f64),
    (mut tb, mut gb): (f64, f64),
    scratch: &mut [f64],
) -> f64 {
    if gb == 0.0 {
        return tb;
    }
    let mut side = 0i8;
    for _ in 0..200 {
        let width = tb - ta;
        if width.abs() <= 4.0 * f64::EPSILON * ta.abs().max(tb.abs()).max(f64::MIN_POSITIVE) {
            break;
        }
        let mut tc = (ta * gb - tb * ga) / (gb - ga);
        let lo = ta.min(tb);
        let hi = ta.max(tb);
        if !(tc > lo && tc < hi) {
            tc = 0.5 * (ta + tb);
            if !(tc > lo && tc < hi) {
                break;
            }
        }
        dense.eval(tc, scratch);
        let gc = g(tc, scratch);
        if gc == 0.0 || !gc.is_finite() {
            return tc;
        }
        if (gc > 0.0) == (gb > 0.0) {
            tb = tc;
            gb = gc;
            if side == -1 {
                ga *= 0.5;
            }
            side = -1;
        } else {
            ta = tc;
            ga = gc;
            if side == 1 {
                gb *= 0.5;
            }
            side = 1;
        }
    }
    tb
}
