//! Hand-written explicit Runge–Kutta integrators for the forward-replay checker.
//!
//! * [`Dopri5`]: adaptive Dormand–Prince 5(4) after Hairer, Nørsett & Wanner, *Solving Ordinary
//!   Differential Equations I* (2nd ed., 1993), §II.4–II.6 and their code `DOPRI5`: first same as
//!   last (FSAL), a mixed absolute/relative error norm per component, a step-size controller
//!   with safety factor, min/max factors and Lund (PI) stabilisation, Hairer's initial step
//!   selection, dense output by the 4th-order continuous extension (§II.6), event location on
//!   the dense output, and a per-step hook.
//! * [`FixedStep`]: classical RK4 and the 5th-order Dormand–Prince formula without control, for
//!   order-of-convergence tests and simple fixed-step replays.
//! * [`GridSampler`]: the dense output at prescribed times, from the step hook.
//! * [`DelayIntegrator`] and [`DenseHistory`]: delay-differential equations `y' = f(t, y(t),
//!   y(t − τ_i))`, the past read from the kept dense output of earlier steps; [`DelayRodas4`]
//!   the same on RODAS4 for stiff delay systems.
//! * [`Rodas4`]: the stiffly accurate Rosenbrock method RODAS4 (Hairer & Wanner 1996, §IV.7)
//!   with finite-difference Jacobian and 3rd-order dense output, for stiff systems (the
//!   Virtual Muscle's tendon).
//!
//! Systems are `y' = f(t, y)` over `&[f64]` state; the right-hand side writes into a caller
//! buffer ([`OdeSystem`]), so no step allocates: every stage buffer lives in the integrator,
//! which is built once for a state dimension and reused.
//!
//! Every `integrate` takes the system, the time interval ([`Span`]) and the state `y` (the
//! initial state in, the final one out), then what is particular to the method. Only forward
//! integration (`t_end > t0`) is supported.

mod adaptive;
mod control;
mod delay_rodas;
mod dense;
mod dopri5;
mod fixed;
mod history;
mod rodas4;
mod sampler;

pub use adaptive::{Adaptive, Stages};
pub use control::AdaptiveSettings;
pub use delay_rodas::DelayRodas4;
pub use dense::{AcceptedStep, Dense};
pub use dopri5::{
    DenseStep, Direction, Dopri5, Dopri5Settings, Dopri5Stages, Event, EventHit, Outcome,
    StepControl, StepHook, StepView, StopReason,
};
pub use fixed::{FixedMethod, FixedStep};
pub use history::{DelayIntegrator, DelayMethod, Delayed, DenseHistory};
pub use rodas4::{
    Rodas4, Rodas4Settings, Rodas4Stages, RodasDense, RodasHook, RodasOutcome, RodasStepView,
    RosenbrockStats,
};
pub use sampler::GridSampler;
pub(crate) use sampler::uniform_grid;

use std::fmt::Display;

/// A first-order system `y' = f(t, y)`.
///
/// Any closure `FnMut(t, y, dydt)` is an (infallible) system; wrap a closure returning
/// `Result<(), E>` in [`Fallible`] to report failures such as a singular mass matrix.
pub trait OdeSystem {
    /// Writes `f(t, y)` into `dydt` (same length as `y`). Must not assume `dydt` is zeroed.
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError>;
}

impl<F: FnMut(f64, &[f64], &mut [f64])> OdeSystem for F {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        self(t, y, dydt);
        Ok(())
    }
}

/// Adapts a closure `FnMut(t, y, dydt) -> Result<(), E>` into an [`OdeSystem`]; the error's
/// `Display` text becomes [`IntegratorError::Rhs`]'s message.
pub struct Fallible<F>(pub F);

impl<F, E> OdeSystem for Fallible<F>
where
    F: FnMut(f64, &[f64], &mut [f64]) -> Result<(), E>,
    E: Display,
{
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        (self.0)(t, y, dydt).map_err(|e| RhsError {
            message: e.to_string(),
        })
    }
}

/// A failure reported by a right-hand side.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[error("{message}")]
pub struct RhsError {
    /// What went wrong, for the user.
    pub message: String,
}

/// The time interval `[t0, t_end]` (s) of one integration, the argument every integrator's
/// `integrate` shares. Only forward intervals integrate (both ends finite, `t_end > t0`);
/// `integrate` checks that and fails with [`IntegratorError::InvalidInterval`] otherwise.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Span {
    /// Start time, s (the time of the initial state).
    pub t0: f64,
    /// End time, s.
    pub t_end: f64,
}

impl Span {
    /// The interval from `t0` to `t_end`, s (not checked here: see [`Span`]).
    pub const fn new(t0: f64, t_end: f64) -> Self {
        Self { t0, t_end }
    }

    /// `t_end − t0`, s.
    pub fn length(&self) -> f64 {
        self.t_end - self.t0
    }
}

/// Work counters of one integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct Stats {
    /// Accepted steps.
    pub accepted: usize,
    /// Rejected steps (error estimate above 1, or a non-finite trial), all of them (Hairer's
    /// code does not count rejections before the first accepted step; this does).
    pub rejected: usize,
    /// Right-hand-side evaluations, including the initial-step estimate.
    pub evaluations: usize,
}

impl std::ops::AddAssign for Stats {
    /// Adds the counters of a later integration (a delay system's next segment).
    fn add_assign(&mut self, o: Stats) {
        self.accepted += o.accepted;
        self.rejected += o.rejected;
        self.evaluations += o.evaluations;
    }
}

impl Stats {
    /// Accepted plus rejected steps.
    pub fn steps(&self) -> usize {
        self.accepted + self.rejected
    }
}

/// Error-norm tolerance: one value for all components, or one per component.
#[derive(Clone, Debug, PartialEq)]
pub enum Tolerance {
    /// The same tolerance for every component.
    Scalar(f64),
    /// One tolerance per state component (length must equal the state dimension).
    PerComponent(Vec<f64>),
}

impl Tolerance {
    /// The tolerance of component `i`.
    #[inline]
    pub fn get(&self, i: usize) -> f64 {
        match self {
            Tolerance::Scalar(v) => *v,
            Tolerance::PerComponent(v) => v[i],
        }
    }
    pub(crate) fn values(&self) -> &[f64] {
        match self {
            Tolerance::Scalar(v) => std::slice::from_ref(v),
            Tolerance::PerComponent(v) => v,
        }
    }
    pub(crate) fn len(&self) -> Option<usize> {
        match self {
            Tolerance::Scalar(_) => None,
            Tolerance::PerComponent(v) => Some(v.len()),
        }
    }
}

impl From<f64> for Tolerance {
    fn from(v: f64) -> Self {
        Tolerance::Scalar(v)
    }
}

/// Errors of the integrators. Every run-time variant carries the time at which it happened.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum IntegratorError {
    /// A setting is out of range.
    #[error("integrator setting `{field}` = {value}: {requirement}")]
    InvalidSetting {
        /// Settings field name.
        field: &'static str,
        /// The offending value (the first bad component for per-component tolerances).
        value: f64,
        /// What the value must satisfy.
        requirement: &'static str,
    },
    /// A buffer or tolerance vector has the wrong length.
    #[error("{what} has length {got}, but the integrator was built for state dimension {expected}")]
    DimensionMismatch {
        /// Which argument.
        what: &'static str,
        /// The state dimension.
        expected: usize,
        /// The length given.
        got: usize,
    },
    /// The time interval is empty, reversed or not finite.
    #[error(
        "time interval [{t0}, {t_end}] is invalid: t0 and t_end must be finite with t_end > t0 (only forward integration is supported)"
    )]
    InvalidInterval {
        /// Start time.
        t0: f64,
        /// End time.
        t_end: f64,
    },
    /// A state or derivative component is NaN or infinite.
    #[error(
        "non-finite {what} component {component} (= {value}) at t = {t}: the solution diverged or the right-hand side is undefined there"
    )]
    NonFinite {
        /// `"state"`, `"derivative"` or `"trial step"` (a step that could not be made finite
        /// by shrinking it to the underflow limit).
        what: &'static str,
        /// Time, s.
        t: f64,
        /// Component index.
        component: usize,
        /// The value found.
        value: f64,
    },
    /// The step size fell below the resolution of `t`.
    #[error(
        "step size underflow at t = {t}: h = {h:e} is below the floating-point resolution of t; the solution is probably singular (finite-time blow-up) or the problem is too stiff for an explicit method"
    )]
    StepSizeUnderflow {
        /// Time reached, s.
        t: f64,
        /// The step size that was too small.
        h: f64,
    },
    /// `max_steps` steps (accepted plus rejected) were taken before reaching `t_end`.
    #[error(
        "maximum number of steps ({max_steps}) reached at t = {t} before t_end = {t_end}: raise `max_steps`, loosen the tolerances, or check the problem for stiffness"
    )]
    MaxSteps {
        /// Time reached, s.
        t: f64,
        /// Requested end time, s.
        t_end: f64,
        /// The limit.
        max_steps: usize,
    },
    /// The right-hand side reported an error.
    #[error("right-hand side failed at t = {t}: {message}")]
    Rhs {
        /// Time of the failing evaluation, s.
        t: f64,
        /// The system's message.
        message: String,
    },
    /// An event function returned NaN or infinity.
    #[error("event {index}: event function returned {value} at t = {t}; it must be finite")]
    EventNonFinite {
        /// Event index in the slice given to `integrate`.
        index: usize,
        /// Time, s.
        t: f64,
        /// The value.
        value: f64,
    },
}

/// Index and value of the first non-finite component, if any.
#[inline]
pub(crate) fn first_non_finite(v: &[f64]) -> Option<(usize, f64)> {
    v.iter().position(|x| !x.is_finite()).map(|i| (i, v[i]))
}

/// `y` must have the integrator's state dimension `n`.
pub(crate) fn check_dimension(y: &[f64], n: usize) -> Result<(), IntegratorError> {
    if y.len() != n {
        return Err(IntegratorError::DimensionMismatch {
            what: "y",
            expected: n,
            got: y.len(),
        });
    }
    Ok(())
}

/// The interval must be finite and forward (`t_end > t0`).
pub(crate) fn check_interval(span: Span) -> Result<(), IntegratorError> {
    let Span { t0, t_end } = span;
    if !(t0.is_finite() && t_end.is_finite() && t_end > t0) {
        return Err(IntegratorError::InvalidInterval { t0, t_end });
    }
    Ok(())
}

/// The state `y` at time `t` must be finite.
pub(crate) fn check_state(y: &[f64], t: f64) -> Result<(), IntegratorError> {
    if let Some((component, value)) = first_non_finite(y) {
        return Err(IntegratorError::NonFinite {
            what: "state",
            t,
            component,
            value,
        });
    }
    Ok(())
}

/// The checks at the start of an integration from `(span.t0, y)` to `span.t_end`, in this
/// order: [`check_dimension`], [`check_interval`], [`check_state`].
pub(crate) fn check_start(y: &[f64], n: usize, span: Span) -> Result<(), IntegratorError> {
    check_dimension(y, n)?;
    check_interval(span)?;
    check_state(y, span.t0)
}

/// Calls the system and maps a failure to [`IntegratorError::Rhs`] at time `t`.
#[inline]
pub(crate) fn eval<S: OdeSystem + ?Sized>(
    sys: &mut S,
    t: f64,
    y: &[f64],
    dydt: &mut [f64],
    stats: &mut Stats,
) -> Result<(), IntegratorError> {
    stats.evaluations += 1;
    sys.rhs(t, y, dydt).map_err(|e| IntegratorError::Rhs {
        t,
        message: e.message,
    })
}

/// Dormand–Prince 5(4) coefficients (Hairer, Nørsett & Wanner 1993, Table II.5.2; dense output
/// coefficients `d` from their code `DOPRI5`, §II.6).
pub(crate) mod tableau {
    pub const C2: f64 = 1.0 / 5.0;
    pub const C3: f64 = 3.0 / 10.0;
    pub const C4: f64 = 4.0 / 5.0;
    pub const C5: f64 = 8.0 / 9.0;
    pub const A21: f64 = 1.0 / 5.0;
    pub const A31: f64 = 3.0 / 40.0;
    pub const A32: f64 = 9.0 / 40.0;
    pub const A41: f64 = 44.0 / 45.0;
    pub const A42: f64 = -56.0 / 15.0;
    pub const A43: f64 = 32.0 / 9.0;
    pub const A51: f64 = 19372.0 / 6561.0;
    pub const A52: f64 = -25360.0 / 2187.0;
    pub const A53: f64 = 64448.0 / 6561.0;
    pub const A54: f64 = -212.0 / 729.0;
    pub const A61: f64 = 9017.0 / 3168.0;
    pub const A62: f64 = -355.0 / 33.0;
    pub const A63: f64 = 46732.0 / 5247.0;
    pub const A64: f64 = 49.0 / 176.0;
    pub const A65: f64 = -5103.0 / 18656.0;
    // 5th-order weights (= a7j, FSAL).
    pub const A71: f64 = 35.0 / 384.0;
    pub const A73: f64 = 500.0 / 1113.0;
    pub const A74: f64 = 125.0 / 192.0;
    pub const A75: f64 = -2187.0 / 6784.0;
    pub const A76: f64 = 11.0 / 84.0;
    // Error coefficients b_j − b̂_j.
    pub const E1: f64 = 71.0 / 57600.0;
    pub const E3: f64 = -71.0 / 16695.0;
    pub const E4: f64 = 71.0 / 1920.0;
    pub const E5: f64 = -17253.0 / 339200.0;
    pub const E6: f64 = 22.0 / 525.0;
    pub const E7: f64 = -1.0 / 40.0;
    // Dense output (continuous extension of order 4).
    pub const D1: f64 = -12715105075.0 / 11282082432.0;
    pub const D3: f64 = 87487479700.0 / 32700410799.0;
    pub const D4: f64 = -10690763975.0 / 1880347072.0;
    pub const D5: f64 = 701980252875.0 / 199316789632.0;
    pub const D6: f64 = -1453857185.0 / 822651844.0;
    pub const D7: f64 = 69997945.0 / 29380423.0;
}
