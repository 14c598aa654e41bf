//! # recruit
//!
//! Musculoskeletal inverse dynamics of human gait: joint moments from measured motion and
//! ground reaction forces, muscle recruitment by AnyBody-style criteria solved as conic programs
//! (Clarabel), joint reaction forces, and forward replay of the recruited forces to check them.
//!
//! The library does the science and never prints or reads `argv`; the `recruit` binary is a
//! thin command-line front end. Internally everything is SI with angles in radians; degrees and
//! other conventions exist only at the file boundary ([`io`], [`motion`]).
//!
//! ## Where is what
//!
//! | I want to … | look at |
//! |---|---|
//! | read a setup file (TOML) | [`setup::read_setup`] → [`setup::Setup`] |
//! | resolve a setup once (model variant, motion, loads, window, balanced coordinates) | [`pipeline::resolve_setup`] → [`pipeline::ResolvedSetup`] |
//! | solve a setup as `recruit solve` does, and write its tables and plots | [`pipeline::run_solve`], [`pipeline::write_solve_outputs`] |
//! | inverse dynamics of a motion file (`recruit id`) | [`pipeline::run_inverse_dynamics`] |
//! | compare setups and criteria (`recruit compare`) | [`pipeline::compare`] |
//! | the forward-replay sweep and its diagnosis (`recruit replay`) | [`pipeline::replay`] |
//! | read a model (`.toml`, `.osim`) | [`io::read_model`]; build one in code with [`model::ModelBuilder`] |
//! | kinematics, RNEA, CRBA, forward dynamics of one state | [`dynamics`] (workspace [`dynamics::Workspace`]) |
//! | muscle paths, moment arms, strength | [`muscle`] |
//! | one recruitment frame (C, τ) from one instant of a trial | [`trial::recruitment_frame`] |
//! | joint reactions of a trial from given muscle and actuator forces (on child/parent, in child/parent/ground, as OpenSim's JointReaction) | [`trial::joint_reactions_trial`] |
//! | recruit muscles for given frames (criteria, Clarabel) | [`recruit`] ([`recruit::Recruiter`]) |
//! | motion tables, filters, splines, gait events | [`motion`] |
//! | integrators, forward replay, drift diagnosis | [`replay`] |
//! | 6-D spatial algebra | [`spatial`] |
//! | plots and report tables | [`report`] |
//!
//! `use recruit::prelude::*;` brings the names most scripts need; [`nalgebra`] is re-exported so
//! that matrices given to and returned by the library need no separate dependency.
//!
//! ## Read a setup, solve it, write the results
//!
//! ```
//! use recruit::prelude::*;
//!
//! # fn main() -> Result<(), Box<dyn std::error::Error>> {
//! let setup = read_setup(std::path::Path::new("problems/setup5.toml"))?;
//! let result = run_solve(&setup)?;
//! // Muscle forces (frames × muscles, N) balance the joint moments on every solved frame.
//! assert!(result.frames.iter().all(|f| f.error.is_none()));
//! assert!(result.newton_euler_residual < 1e-6 * result.tau.amax());
//! let out = std::env::temp_dir().join("recruit-doctest-setup5");
//! let files = write_solve_outputs(&result, &out, false, true)?;
//! assert!(!files.is_empty());
//! # Ok(())
//! # }
//! ```
//!
//! More in `examples/`: `solve_setup` (the above, with a summary), `rnea_seed` (inverse
//! dynamics of the seed model at one state) and `recruit_frame` (recruit one frame by hand).
#![warn(missing_docs)]

pub use nalgebra;

pub mod batch;
pub mod dynamics;
pub mod emg;
pub mod feedback;
pub mod io;
pub mod model;
pub mod motion;
pub mod muscle;
pub mod pipeline;
pub mod recruit;
pub mod replay;
pub mod report;
pub mod setup;
pub mod spatial;
pub mod trial;

/// The names most scripts need: `use recruit::prelude::*;`.
pub mod prelude {
    pub use crate::dynamics::{ExternalLoad, Workspace, forward_kinematics, rnea};
    pub use crate::io::read_model;
    pub use crate::model::{Model, ModelBuilder};
    pub use crate::pipeline::{
        PipelineError, ResolvedSetup, SolveResult, resolve_setup, run_solve, run_solve_with,
        solve_resolved, write_solve_outputs,
    };
    pub use crate::recruit::{
        Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, Unknown,
    };
    pub use crate::setup::{Setup, read_setup};
    pub use crate::trial::{FrameSpec, FrameWorkspace, recruitment_frame};
}
