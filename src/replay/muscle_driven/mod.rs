//! Muscle-driven forward replay: each muscle's neural input drives its Virtual Muscle
//! ([`crate::muscle::virtual_muscle`]), whose tendon force acts along its path on the
//! skeleton; skeleton, muscle states and afferent filters are integrated together, with
//! optional reflex loops ([`crate::feedback`]) whose delays are exact (the past from the
//! integrator's dense output, [`DenseHistory`](crate::replay::integrator::DenseHistory)).
//!
//! * [`MuscleDrive`]: the feedforward at any instant (neural inputs, and the actuator outputs
//!   and load forces applied as in the force-driven replay); the pipeline's drive inverts the
//!   activation stages along recruited forces.
//! * [`MuscleReplay`]: the validated set-up (model, muscles, feedback, settings) and its
//!   [`MuscleReplay::run`] → [`MuscleReplayResult`].
//!
//! The force-driven replay ([`crate::replay::Replay`]) with `pd` or `spindle` feedback stays the
//! baseline; this one differs in that forces come out of muscle dynamics.

mod dynamics;
mod run;

pub use run::{MuscleIntegrator, MuscleReplay, MuscleReplayResult, MuscleReplaySettings};

use crate::feedback::{AfferentBank, FeedbackSettings};
use crate::model::Model;
use crate::replay::forces::{ForceError, ReferenceState};

/// What a [`MuscleDrive`] gives at one instant. Sized by [`DriveBuffers::new`].
#[derive(Clone, Debug, PartialEq)]
pub struct DriveBuffers {
    /// Feedforward neural input per muscle, f0.5 (≥ 0).
    pub neural: Vec<f64>,
    /// The force the feedforward aims at per muscle (the recruited force), N; reported, and
    /// the Golgi tendon organ's reference signal.
    pub target_force: Vec<f64>,
    /// The activation `Af` the feedforward aims at per muscle.
    pub target_activation: Vec<f64>,
    /// The desired `f_int`, `f_eff` (f0.5) per muscle when the drive knows them (for a
    /// consistent initial state).
    pub f_int: Vec<Option<f64>>,
    /// See `f_int`.
    pub f_eff: Vec<Option<f64>>,
    /// Whether the muscle is overloaded at this instant: its inverse needed `Af ≥ 1`, `Af < 0`
    /// or a negative input (clipped), so the muscle cannot give the target force.
    pub overloaded: Vec<bool>,
    /// Actuator outputs (model order), N or N·m.
    pub actuators: Vec<f64>,
    /// Direct generalized forces (e.g. the measured loads), N·m or N.
    pub generalized: Vec<f64>,
}

impl DriveBuffers {
    /// Zeroed buffers for `model`.
    pub fn new(model: &Model) -> Self {
        let nm = model.muscles.len();
        Self {
            neural: vec![0.0; nm],
            target_force: vec![0.0; nm],
            target_activation: vec![0.0; nm],
            f_int: vec![None; nm],
            f_eff: vec![None; nm],
            overloaded: vec![false; nm],
            actuators: vec![0.0; model.actuators.len()],
            generalized: vec![0.0; model.nv()],
        }
    }
}

/// The feedforward of a muscle-driven replay: a function of time and the reference only
/// (feedback is added by the replay).
pub trait MuscleDrive {
    /// Writes the drive at `reference.t` into `out` (every field).
    fn drive(
        &mut self,
        reference: &ReferenceState<'_>,
        out: &mut DriveBuffers,
    ) -> Result<(), ForceError>;
    /// Largest integrator step that resolves the drive, s.
    fn max_step(&self) -> Option<f64> {
        None
    }
}

/// Reflex loops of a muscle-driven replay: validated settings and the afferent channels they
/// read.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleFeedback {
    /// Loops, gains, delays.
    pub settings: FeedbackSettings,
    /// Channels and filter layout.
    pub bank: AfferentBank,
}

impl MuscleFeedback {
    /// The bank of `settings`' loops.
    pub fn new(settings: FeedbackSettings) -> Result<Self, crate::feedback::FeedbackError> {
        let bank = AfferentBank::new(&settings)?;
        Ok(Self { settings, bank })
    }
}
