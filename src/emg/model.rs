//! The muscle model seen by the EMG workflow: "predict one muscle's tendon force curve from its
//! neural input", and the mapping from EMG to that input.
//!
//! [`ForceModel`] is the extension point; its concrete default is the Virtual Muscle
//! (`crate::muscle::virtual_muscle`, wired in [`super::vm`]). The neural input is either the
//! seed's firing frequency, `f(t) = factor × e(t)` in units of f0.5 (the muscle's own activation
//! stages then run), or CEINMS's activation (`a = activation(filter(factor × e))`, see
//! [`super::neural`]), which replaces those stages and multiplies FL·FV directly.

use super::error::EmgError;
use super::neural::NeuralActivation;
use super::tables::{MuscleDrive, Target};

/// The input a muscle model is driven by.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum NeuralInput<'a> {
    /// Firing frequency, in units of f0.5, at every analysis sample (the seed's input).
    Frequency(&'a [f64]),
    /// Activation (0 … 1) at every analysis sample: the model skips its own activation stages.
    Activation(&'a [f64]),
}

/// A muscle model: tendon force from MTU kinematics and a neural input.
pub trait ForceModel: Sync {
    /// A short description for summaries, e.g. `virtual-muscle (seed parameters)`.
    fn describe(&self) -> String;

    /// Writes the tendon force (N) of `run.drive` at every analysis sample into `force` (same
    /// length as the drive's curves). The simulation starts at the first sample.
    fn tendon_force(&self, run: &MuscleRun<'_>, force: &mut [f64]) -> Result<(), EmgError>;
}

/// One muscle simulation's inputs: the muscle, its neural input and the analysis interval.
#[derive(Clone, Copy, Debug)]
pub struct MuscleRun<'a> {
    /// The muscle's parameters and kinematics on the analysis time base.
    pub drive: &'a MuscleDrive,
    /// Analysis interval, s.
    pub dt: f64,
    /// The neural input at every analysis sample.
    pub input: NeuralInput<'a>,
}

/// How EMG becomes a neural input.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum NeuralModel {
    /// The seed's linear mapping: frequency = factor × e. The default.
    #[default]
    Linear,
    /// CEINMS's neural filter and nonlinear activation on factor × e (at the analysis rate).
    Ceinms(NeuralActivation),
}

/// A scratch buffer pair for one muscle simulation.
#[derive(Clone, Debug, Default)]
pub struct SimulationBuffers {
    input: Vec<f64>,
    activation: Vec<f64>,
    force: Vec<f64>,
}

/// Simulates `drive` with `factor` (EMG × factor through `neural`) and returns its tendon
/// force (N) at every analysis sample, held in `buffers`.
pub fn muscle_force<'b>(
    model: &dyn ForceModel,
    neural: &NeuralModel,
    drive: &MuscleDrive,
    dt: f64,
    factor: f64,
    buffers: &'b mut SimulationBuffers,
) -> Result<&'b [f64], EmgError> {
    let n = drive.excitation.len();
    buffers.input.clear();
    buffers
        .input
        .extend(drive.excitation.iter().map(|e| factor * e));
    buffers.force.resize(n, 0.0);
    let input = match neural {
        NeuralModel::Linear => NeuralInput::Frequency(&buffers.input),
        NeuralModel::Ceinms(na) => {
            buffers.activation.resize(n, 0.0);
            na.run(&buffers.input, &mut buffers.activation);
            NeuralInput::Activation(&buffers.activation)
        }
    };
    model.tendon_force(&MuscleRun { drive, dt, input }, &mut buffers.force)?;
    Ok(&buffers.force)
}

/// Simulates `drive` with `factor` and adds its weighted force (1 for a force target, r_m(t)
/// for a moment target) into `curve`.
#[allow(clippy::too_many_arguments)]
pub fn add_muscle_curve(
    model: &dyn ForceModel,
    neural: &NeuralModel,
    drive: &MuscleDrive,
    target: &Target,
    dt: f64,
    factor: f64,
    buffers: &mut SimulationBuffers,
    curve: &mut [f64],
) -> Result<(), EmgError> {
    let force = muscle_force(model, neural, drive, dt, factor, buffers)?;
    for (k, (c, f)) in curve.iter_mut().zip(force).enumerate() {
        *c += target.weight(drive, k) * f;
    }
    Ok(())
}
