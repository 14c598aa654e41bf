//! Delay-differential equations on [`Rodas4`]: the same method of steps as
//! [`DelayIntegrator`](super::DelayIntegrator) (steps no longer than the smallest delay,
//! restarts at the breakpoints, the past from the kept dense output) for stiff delay systems,
//! such as a muscle-driven replay with reflex loops.
//!
//! RODAS4's continuous extension is of order 3 (Hairer & Wanner 1996, §IV.7), one below the
//! method, so a delayed value read from the history carries an error of the order of the local
//! error times `h`: below the tolerance for the step sizes the controller picks.

use super::history::{DelayMethod, Delayed};
use super::rodas4::{Rodas4, Rodas4Stages, RodasHook, RodasOutcome, RosenbrockStats};
use super::{IntegratorError, OdeSystem, Span};

/// A [`Rodas4`] for delay systems ([`Delayed`]).
pub type DelayRodas4 = Delayed<4, Rodas4Stages>;

impl DelayMethod<4, 4> for Rodas4Stages {
    type Counters = RosenbrockStats;
    type Outcome = RodasOutcome;

    fn segment<S: OdeSystem + ?Sized>(
        integrator: &mut Rodas4,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        hook: &mut RodasHook<'_>,
    ) -> Result<(f64, RosenbrockStats), IntegratorError> {
        let out = integrator.integrate(system, span, y, Some(hook))?;
        Ok((out.t, out.stats))
    }

    fn outcome(t: f64, stopped_by_hook: bool, stats: RosenbrockStats) -> RodasOutcome {
        RodasOutcome {
            t,
            stopped_by_hook,
            stats,
        }
    }
}
