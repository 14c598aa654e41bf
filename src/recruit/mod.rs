//! Muscle recruitment: distributing the inverse-dynamics generalized forces over muscles and
//! recruited actuators by an AnyBody-style criterion, solved as conic programs with Clarabel.
//!
//! Per frame: unknowns `x_i` with strengths `N_i > 0` and activities `a_i = x_i / N_i`,
//! bounds `lo_i ≤ a_i ≤ hi_i`, equilibrium `C x = τ` (`C` is `ncoord × nunknown`: moment arms
//! for muscles, generalized-force columns for actuators). The solver works in activities
//! (columns of `C` scaled by `N`) for conditioning.
//!
//! * [`Criterion`] — the objective; [`RecruitSettings`] — everything else, with defaults.
//! * [`RecruitProblem`] — unknowns, coordinates, structural pattern of `C`; [`Frame`] — one
//!   frame's `C`, `τ`, time.
//! * [`Recruiter`] — per-trial solver; [`RecruitWorkspace`] — per-thread Clarabel state;
//!   [`solve_trial`] — all frames in parallel, identical for any thread count.
//! * [`blocks`] — independent subsystems, solved separately for separable criteria.
//!
//! Upper bound and overload follow AnyBody: with [`RecruitSettings::upper_bound`] on, an
//! independent block that is infeasible with `a ≤ hi` is solved by min/max strict without
//! upper bounds and the frame is marked [`FrameSolution::overloaded`]. By default only that
//! block falls back ([`OverloadFallback::PerBlock`], which keeps separability);
//! [`OverloadFallback::PerFrame`] re-solves the whole frame, as AnyBody does.
//!
//! Shortcuts, each certified from the data before it is accepted (else Clarabel, the solver of
//! record, is used): the dual / Minty Newton for the smooth criteria (also polishing every
//! Clarabel answer of theirs), and a revised simplex (with a dense tableau as its fallback)
//! for the whole min/max strict sequence.
//! [`FrameSolution::certified`] says whether a frame's answer passed such a check.
//!
//! Files by method: `newton.rs` (dual Newton of the smooth criteria, certified by their KKT
//! residual; warm and cold starts, polish, continuation in p), `minty_newton.rs` (the
//! primal-dual Newton for high powers), `dense.rs` (their small factorizations),
//! `minmax_revised.rs` (the min/max strict sequence by a revised simplex on the equilibrium
//! rows), `minmax_simplex.rs` (the same by one dense tableau, its fallback),
//! `minmax_certificate.rs` (their level data and LP-duality certificates), `minmax_lp.rs`
//! (the same sequence as Clarabel LPs, the solver of record),
//! `program.rs` (the Clarabel conic programs), `solver.rs` (per-frame dispatch over the
//! blocks), `trial.rs` (all frames in parallel).

pub mod blocks;
mod criterion;
mod dense;
mod error;
mod minmax_certificate;
mod minmax_lp;
mod minmax_revised;
mod minmax_simplex;
mod minty_newton;
pub mod names;
mod newton;
mod problem;
mod program;
mod settings;
mod short_vectors;
mod solver;
pub mod synthetic;
mod trial;

pub use blocks::{Block, BlockSplit};
pub use criterion::Criterion;
pub use error::{RecruitError, Result};
pub use problem::{Frame, RecruitProblem, Unknown, UnknownKind};
pub use settings::{DeterminedTest, OverloadFallback, RecruitSettings};
pub use solver::{FrameSolution, RecruitWorkspace, Recruiter, SolveStatus};
pub use trial::{TrialSolution, solve_trial};
