//! Delay-differential equations on [`Rodas4`]: the same method of steps as
//! [`DelayIntegrator`](super::DelayIntegrator) (steps no longer than the smallest delay,
//! restarts at the breakpoints, the past from the kept dense output) for stiff delay systems,
//! such as a muscle-driven replay with reflex loops.
//!
//! RODAS4's continuous extension is of order 3 (Hairer & Wanner 1996, §IV.7), one below the
//! method, so a delayed value read from the history carries an error of the order of the local
//! error times `h`: below the tolerance for the step sizes the controller picks.

use std::cell::RefCell;

use super::history::{Delayed, relay_hook};
#[cfg(doc)]
use super::rodas4::Rodas4;
use super::rodas4::{Rodas4Stages, RodasOutcome, RodasStepView, RosenbrockStats};
use super::{DenseHistory, IntegratorError, OdeSystem, StepControl};

/// A [`Rodas4`] for delay systems ([`Delayed`]).
pub type DelayRodas4 = Delayed<4, Rodas4Stages>;

impl DelayRodas4 {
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
        let (inner, set) = self.parts();
        let (t, stopped) = set.method_of_steps(t0, t_end, |t, t_b, stopped| {
            let mut record = |view: &RodasStepView<'_>| {
                history.borrow_mut().record(&view.dense);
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
