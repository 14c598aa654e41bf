//! Solver settings with documented defaults.

use super::criterion::Criterion;
use super::error::{RecruitError, Result};

/// How [`Criterion::MinMaxStrict`] decides which activities are fixed after each LP step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum DeterminedTest {
    /// From the step LP's interior-point solution, which lies in the relative interior of the
    /// optimal face (strictly complementary): an unknown is determined when its min/max row's
    /// dual `z_i` (the `z` sum to 1) exceeds its slack `s_i` relative to `max(β, 1e-3)`. One LP
    /// per step. If no row qualifies, the row with the largest dual is taken.
    Duals,
    /// Robust: after each step LP, for every candidate within `delta` of β solve one more LP
    /// "minimise |a_i| with all free activities ≤ β and the fixed ones held"; the candidate is
    /// determined when it cannot go below `β − delta`. Many more LPs; used to cross-check
    /// [`DeterminedTest::Duals`].
    LinearPrograms {
        /// Activity margin δ > 0 (e.g. 1e-6).
        delta: f64,
    },
}

/// What a frame that is infeasible with the upper bounds is re-solved with. Either way the
/// fallback is min/max strict without upper bounds and the frame is marked
/// [`FrameSolution::overloaded`](super::FrameSolution::overloaded).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum OverloadFallback {
    /// Only the infeasible independent blocks fall back; the other blocks keep the criterion's
    /// bounded solution. Keeps separability: a block's answer does not depend on which other
    /// blocks share the model (an overloaded left leg does not change the right leg's forces).
    /// The default.
    #[default]
    PerBlock,
    /// AnyBody's behaviour: the whole frame (every block) is re-solved by min/max strict
    /// without upper bounds as soon as one block is infeasible.
    PerFrame,
}

/// Settings of the recruitment solver. `Default` gives the values documented on each field.
#[derive(Debug, Clone, PartialEq)]
pub struct RecruitSettings {
    /// Objective. Default [`Criterion::Polynomial`] with `power = 3` (AnyBody's default).
    pub criterion: Criterion,
    /// Enforce every finite upper activity bound (muscles: `a ≤ 1`). Default `true`, as in
    /// AnyBody. A block that is infeasible with the bound is re-solved with
    /// [`Criterion::MinMaxStrict`] without upper bounds and the frame is marked `overloaded`;
    /// its activities may then exceed 1. See [`RecruitSettings::overload`] for the scope.
    pub upper_bound: bool,
    /// Scope of the overload fallback. Default [`OverloadFallback::PerBlock`].
    pub overload: OverloadFallback,
    /// Clarabel's `tol_gap_abs`, `tol_gap_rel` and `tol_feas`. Default `1e-8` (Clarabel's
    /// default). Must be in `(0, 1e-2]`.
    pub tolerance: f64,
    /// Clarabel's `max_iter` per conic solve. Default 200; never set it tight (at 20, a fifth
    /// of QP frames end `AlmostSolved` or `MaxIterations`).
    pub max_iterations: u32,
    /// Solve the independent blocks of coordinates separately (exact for separable criteria;
    /// [`Criterion::MinMaxAux`] and [`Criterion::MinMax`] are always solved whole). Default
    /// `true`: a gait model splits into two legs and the pelvis residuals.
    pub block_splitting: bool,
    /// Try the certified shortcuts before Clarabel. Smooth criteria (quadratic, polynomial):
    /// the dual Newton (p ≤ 4) or the Minty primal-dual Newton, warm-started from the previous
    /// frame of the same chunk, accepted only when the KKT conditions hold to rounding.
    /// Min/max strict: one dense simplex for the whole sequence of LPs, every level certified
    /// by LP duality from the data (also for the overload fallback). Default `true`.
    /// Independently of this flag, every Clarabel answer of a smooth criterion is polished by
    /// the same certified Newton solves (to ~1e-12 instead of Clarabel's ~1e-5).
    pub fast_path: bool,
    /// Frames per chunk for the fast path's warm start. Chunks are fixed by frame
    /// index, so results do not depend on the thread count. Default 64: each chunk's first
    /// frame starts cold, which costs about 2.5 warm frames for min/max strict on Rajagopal's
    /// legs (1.1 M against 0.45 M instructions), while 64 still gives a 2.5 s walk at 60 Hz
    /// three chunks for two cores (16 before: 9 cold starts in 136 frames, 8 % of the work).
    pub chunk_frames: usize,
    /// How min/max strict picks the determined activities. Default [`DeterminedTest::Duals`].
    pub determined_test: DeterminedTest,
}

impl Default for RecruitSettings {
    fn default() -> Self {
        RecruitSettings {
            criterion: Criterion::default(),
            upper_bound: true,
            overload: OverloadFallback::PerBlock,
            tolerance: 1e-8,
            max_iterations: 200,
            block_splitting: true,
            fast_path: true,
            chunk_frames: 64,
            determined_test: DeterminedTest::Duals,
        }
    }
}

impl RecruitSettings {
    /// Default settings with another criterion.
    pub fn with_criterion(criterion: Criterion) -> Self {
        RecruitSettings {
            criterion,
            ..Default::default()
        }
    }

    /// Checks every field; the error names the offending one.
    pub fn validate(&self) -> Result<()> {
        self.criterion.validate()?;
        if !(self.tolerance > 0.0 && self.tolerance <= 1e-2) {
            return Err(RecruitError::InvalidParameter {
                name: "tolerance",
                value: self.tolerance,
                reason: "must be in (0, 1e-2]",
            });
        }
        if self.max_iterations < 10 {
            return Err(RecruitError::InvalidParameter {
                name: "max_iterations",
                value: self.max_iterations as f64,
                reason: "must be at least 10 (50-200 recommended)",
            });
        }
        if self.chunk_frames == 0 {
            return Err(RecruitError::InvalidParameter {
                name: "chunk_frames",
                value: 0.0,
                reason: "must be at least 1",
            });
        }
        if let DeterminedTest::LinearPrograms { delta } = self.determined_test
            && !(delta > 0.0 && delta.is_finite())
        {
            return Err(RecruitError::InvalidParameter {
                name: "delta",
                value: delta,
                reason: "must be finite and > 0",
            });
        }
        Ok(())
    }
}
