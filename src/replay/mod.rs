//! Forward replay of inverse-dynamics results, and the numerical tools it needs.
//!
//! [`integrator`]: hand-written explicit Runge–Kutta integrators (adaptive Dormand–Prince 5(4)
//! with dense output, events and a step hook; fixed-step RK4 and DOPRI5).
//!
//! The replay checker (README, "Forward replay: why the seed's replay drifted"): [`Replay`] integrates the model's forward dynamics with
//! the free coordinates of [`ReplaySettings`] driven by a [`ForceSource`] (muscle tensions
//! along their paths at the replayed posture, actuators through their generalized-force
//! columns at the replayed posture, direct generalized forces, optional [`Feedback`]) and the
//! others prescribed from a [`Reference`]; it stops at a divergence bound (or a step limit)
//! and records the trajectory and [`ErrorMetrics`]. [`diagnosis`] measures the causes of drift
//! (between-sample equilibrium residuals, growth rate of the linearised replay, perturbation
//! test, counterfactual replays) and names the dominant one by a written rule ([`verdict`]).
//!
//! Typical use:
//!
//! 1. a [`Reference`]: [`SmoothKinematics`](crate::motion::SmoothKinematics) of the measured
//!    motion (or an [`AnalyticReference`]);
//! 2. forces: [`SampledForces`] from recruitment at [`uniform_times`] (kinematics there by
//!    [`sample_kinematics`] with spline or finite-difference [`Derivatives`]), or
//!    [`ContinuousForces`] re-solving the recruitment at any instant, or
//!    [`InverseDynamicsTorques`] (baseline);
//! 3. `Replay::new(&model, settings)?.run(&reference, &mut forces, t0, t1)?` → [`ReplayResult`]
//!    (status, trajectory, metrics, work counters, feedback share; [`ReplayResult::to_table`]);
//! 4. [`diagnose`] → [`Diagnosis`] (`to_json`, `to_markdown`) with the [`Verdict`];
//!    [`smallest_pd_scale`] for the closed-loop cure.

mod engine;
mod error;
mod forces;
pub mod integrator;
mod metrics;
pub mod muscle_driven;
mod names;
pub(crate) mod posture;
mod reference;
mod settings;
mod system;

pub mod diagnosis;

pub use diagnosis::{
    Cause, Diagnosis, DiagnosisOptions, GrowthRate, GrowthSettings, InterpolationResidual, PdScale,
    PdSearch, PerturbationTest, ReplaySummary, ResidualSeries, Verdict, VerdictInputs, diagnose,
    equilibrium_residual, growth_rate, interpolation_residuals, perturbation_test,
    sampled_inverse_dynamics, smallest_pd_scale, verdict,
};
pub use engine::{ErrorMetrics, FeedbackShare, ONE_DEGREE, Replay, ReplayResult, ReplayStatus};
pub use error::ReplayError;
pub use forces::{
    ContinuousForces, ForceBuffers, ForceError, ForceSource, Interpolation, InverseDynamicsTorques,
    ReferenceState, SampledForces,
};
pub use integrator::{
    Dopri5, Dopri5Settings, Event, FixedMethod, FixedStep, GridSampler, IntegratorError, OdeSystem,
    Outcome, Stats, StepControl, StopReason, Tolerance,
};
pub use reference::{
    AnalyticReference, Derivatives, Reference, SampledKinematics, finite_differences,
    sample_kinematics, uniform_times,
};
pub use settings::{Feedback, FreeCoordinates, ReplayIntegrator, ReplaySettings};
