//! Delay-differential equations on [`Rodas4`]: the same method of steps as
//! [`DelayIntegrator`](super::DelayIntegrator) (steps no longer than the smallest delay,
//! restarts at the breakpoints, the past from the kept dense output) for stiff delay systems,
//! such as a muscle-driven replay with reflex loops.
//!
//! RODAS4's continuous extension is of order 3 (Hairer & Wanner 1996, §IV.7), one below the
//! method, so a delayed value read from the history carries an error of the order of the local
//! error times `h`: below the tolerance for the step sizes the controller picks.

use std::cell::RefCell;

use super::history::{DelaySet, relay_hook};
use super::rodas4::{Rodas4, Rodas4Settings, RodasOutcome, RodasStepView, RosenbrockStats};
use super::{DenseHistory, IntegratorError, OdeSystem, StepControl};

impl DenseHistory {
    /// Records an accepted [`Rodas4`] step (its cubic `y0 + s·(y1 − y0 + (1 − s)·(r2 + s·r3))`
    /// in the nested form of [`DenseHistory::record_raw`]) and drops the steps that ended more
    /// than the horizon before it.
    pub fn record_rodas(&mut self, dense: &super::RodasDense<'_>, zeros: &[f64]) {
        let [y0, dy, r2, r3] = dense.coefficients();
        self.record_raw(dense.t_prev(), dense.h(), [y0, dy, r2, r3, zeros]);
    }
}

/// A [`Rodas4`] for delay systems: steps limited to `min(delays)/1.02`, restarts at the
/// breakpoints `t0 + Σ n_i·τ_i` (`Σ n_i ≤ 5`), every accepted step recorded into the
/// [`DenseHistory`] the system reads.
pub struct DelayRodas4 {
    inner: Rodas4,
    set: DelaySet,
    zeros: Vec<f64>,
}

impl DelayRodas4 {
    /// An integrator of dimension `n` for the positive `delays` (s), after validating both.
    /// `settings.h_max` is lowered to `min(delays)/1.02` if larger.
    pub fn new(
        n: usize,
        mut settings: Rodas4Settings,
        delays: &[f64],
    ) -> Result<Self, IntegratorError> {
        let set = DelaySet::new(delays)?;
        settings.h_max = set.cap(settings.h_max);
        Ok(Self {
            inner: Rodas4::new(n, settings)?,
            set,
            zeros: vec![0.0; n],
        })
    }

    /// The distinct delays, ascending.
    pub fn delays(&self) -> &[f64] {
        self.set.delays()
    }

    /// Integrates from `(t0, y)` to `t_end`, recording steps into `history` (which the system
    /// reads) and calling `hook` after each accepted step. The history should have been
    /// created or [`DenseHistory::reset`] at `(t0, y)`.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t0: f64,
        y: &mut [f64],
        t_end: f64,
        history: &RefCell<DenseHistory>,
        mut hook: Option<&mut dyn FnMut(&RodasStepView<'_>) -> StepControl>,
    ) -> Result<RodasOutcome, IntegratorError> {
        let mut stats = RosenbrockStats::default();
        let (inner, zeros) = (&mut self.inner, &self.zeros);
        let (t, stopped) = self.set.method_of_steps(t0, t_end, |t, t_b, stopped| {
            let mut record = |view: &RodasStepView<'_>| {
                history.borrow_mut().record_rodas(&view.dense, zeros);
                relay_hook(hook.as_deref_mut().map(|h| h(view)), stopped)
            };
            let out = inner.integrate(system, t, y, t_b, Some(&mut record))?;
            stats.steps += out.stats.steps;
            stats.jacobians += out.stats.jacobians;
            stats.decompositions += out.stats.decompositions;
            Ok(out.t)
        })?;
        Ok(RodasOutcome {
            t,
            stopped_by_hook: stopped,
            stats,
        })
    }
}
