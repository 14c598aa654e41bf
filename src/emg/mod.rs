//! EMG-driven muscle forces: the seed's scaling-factor search (§5.1) and a calibration.
//!
//! Pipeline: [`read_emg`] → [`process_recording`] with [`EmgProcessing`] (high-pass,
//! rectification, envelope, clipping, normalisation; [`ChannelMap`] says which muscles each
//! channel drives) → [`ProcessedChannel::resample`] onto the analysis time base with the
//! electromechanical delay → [`MuscleTables::drive`] (MTU length, speed and moment arm from
//! tables) → a [`ForceModel`] (the Virtual Muscle) driven by factor × EMG, or by CEINMS's
//! [`NeuralActivation`] → predicted tendon force or moment → the six [`Cost`]s against a
//! [`Target`] (the ID moment or the force it implies) → [`run_grid`] over two factors, or
//! [`calibrate`] with a bounded [`nelder_mead`]; [`run_comparison`] sets every EMG-driven
//! muscle's force beside the recruitment's (`--compare`).

mod calibrate;
mod compare;
mod compare_output;
mod cost;
mod error;
mod filter;
mod grid;
mod heatmap;
mod model;
mod nelder_mead;
mod neural;
mod output;
mod pipeline;
mod processing;
mod recording;
mod setup;
mod tables;
mod vm;

pub use calibrate::{
    CalibrationResult, CalibrationSettings, FitMeasure, HeldOut, calibrate, evaluate_on,
    fit_measures,
};
pub use compare::{
    CompareSettings, CompareStats, ComparedMuscle, Comparison, FactorSource, compare_stats,
    pearson_r, run_comparison,
};
pub use cost::{Cost, CostSettings, CostTarget};
pub use error::EmgError;
pub use filter::{Pass, highpass, response, run as run_filter};
pub use grid::{FactorAxis, GridResult, Problem, run_grid};
pub use heatmap::{HeatMap, render_heatmap};
pub use model::{
    ForceModel, MuscleRun, NeuralInput, NeuralModel, SimulationBuffers, add_muscle_curve,
    muscle_force,
};
pub use nelder_mead::{NelderMeadResult, NelderMeadSettings, nelder_mead};
pub use neural::NeuralActivation;
pub use output::write_outputs;
pub use pipeline::{Calibrated, EmgRun, Prepared, WindowData, prepare, run_emg};
pub use processing::{EmgProcessing, Normalisation, ProcessedChannel, Stage};
pub use recording::{ChannelMap, EmgSet, process_recording, read_emg};
pub use setup::{EmgSetup, read_emg_setup};
pub use tables::{
    MuscleDrive, MuscleParameters, MuscleTables, Target, TargetKind, column,
    read_muscle_parameters, time_base,
};

#[cfg(test)]
mod tests;
pub use vm::{VirtualMuscleModel, virtual_muscle_model};
