//! End-to-end analyses as the command line runs them: load a model, motion and loads, run the
//! algorithms over the trial, and write tables (CSV and OpenSim `.sto`) and plots. Each analysis
//! is a function of typed options, so scripts can call it without the CLI.

pub mod compare;
mod id;
mod inputs;
mod names;
mod output;
mod paths;
pub mod replay;
mod resolved;
mod solve;
mod solve_output;
mod solve_plots;
mod table_text;

pub use id::{
    IdOptions, IdResult, JointAgreement, WinterComparison, compare_with_winter,
    run_inverse_dynamics, write_id_outputs,
};
pub use inputs::{Loads, MotionData, MotionSource, load_model, load_motion, loads_per_frame};
pub use output::{
    RUN_MARKER, RunDir, create_dir, save_figure, save_figures, write_matrix_csv, write_matrix_sto,
    write_meta,
};
pub use paths::{PathsOptions, PathsResult, Sweep, run_paths, write_paths_outputs};
pub use resolved::{
    ResolvedSetup, balanced_coordinates, resolve_setup, sample_times, setup_model, strength_model,
};
pub use solve::{
    FrameInfo, SolveResult, run_solve, run_solve_with, solve_resolved, solve_with_overrides,
};
pub use solve_output::{
    Peak, ReactionsSummary, SolveWriteOptions, Summary, UnsolvedFrame, solve_figures,
    write_solve_outputs, write_solve_outputs_with,
};
pub use solve_plots::{
    MuscleQuantity, PANELS_PER_PAGE, PlotMuscles, muscle_figures, selected_muscles,
};

/// Errors of an analysis: the underlying module's error, or a problem combining inputs.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum PipelineError {
    /// Reading a model (boxed: the reader's error is large, and every analysis returns this).
    #[error(transparent)]
    Model(Box<crate::io::ModelFileError>),
    /// Reading OpenSim files (external loads, actuators).
    #[error(transparent)]
    Osim(#[from] crate::io::OsimError),
    /// Reading or processing motion.
    #[error(transparent)]
    Motion(#[from] crate::motion::MotionError),
    /// Reading a setup.
    #[error(transparent)]
    Setup(#[from] crate::setup::SetupError),
    /// Recruitment.
    #[error(transparent)]
    Recruit(#[from] crate::recruit::RecruitError),
    /// Building a model variant.
    #[error(transparent)]
    Build(#[from] crate::model::ModelError),
    /// Plotting.
    #[error(transparent)]
    Plot(#[from] crate::report::PlotError),
    /// Writing an output file.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// Inputs that do not fit together (message says which and how to fix it).
    #[error("{0}")]
    Input(String),
}

impl From<crate::io::ModelFileError> for PipelineError {
    fn from(e: crate::io::ModelFileError) -> Self {
        PipelineError::Model(Box::new(e))
    }
}
