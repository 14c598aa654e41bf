//! Errors of the recruitment solver.

/// Everything that can go wrong setting up or solving a recruitment problem.
///
/// Each variant names the offending parameter, unknown, coordinate or frame and says how to fix
/// it. Nothing in [`crate::recruit`] panics on bad input; it returns one of these instead.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum RecruitError {
    /// A criterion or settings parameter is out of range or NaN.
    #[error("invalid parameter `{name}` = {value}: {reason}")]
    InvalidParameter {
        /// Parameter name as written in the API (`power`, `eps1`, `tolerance`, ...).
        name: &'static str,
        /// The rejected value.
        value: f64,
        /// What the value must satisfy.
        reason: &'static str,
    },
    /// An unknown (muscle or actuator) has a bad strength or bounds.
    #[error("unknown {index} '{name}': {reason}")]
    InvalidUnknown {
        /// Index of the unknown in the problem.
        index: usize,
        /// Its name.
        name: String,
        /// What is wrong and how to fix it.
        reason: String,
    },
    /// Array sizes disagree.
    #[error("{what}: expected {expected}, got {got}")]
    DimensionMismatch {
        /// Which array, and where (e.g. "frame 3: C rows").
        what: String,
        /// Expected size.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// A sparsity-pattern entry refers to a coordinate or unknown that does not exist.
    #[error(
        "pattern entry ({coordinate}, {unknown}) is out of range ({ncoord} coordinates, {nunknown} unknowns)"
    )]
    PatternOutOfRange {
        /// Coordinate index given.
        coordinate: usize,
        /// Unknown index given.
        unknown: usize,
        /// Number of coordinates.
        ncoord: usize,
        /// Number of unknowns.
        nunknown: usize,
    },
    /// A coordinate that no unknown can actuate and that the caller did not exclude.
    #[error(
        "coordinate {index} '{name}' is actuated by no muscle or actuator (all-zero row of C): \
         add an actuator for it (a setup's `[model] reserves`) or leave it out of equilibrium \
         (a setup's `[recruitment] exclude_coordinates`)"
    )]
    UnactuatedCoordinate {
        /// Coordinate index.
        index: usize,
        /// Coordinate name.
        name: String,
    },
    /// A frame holds a NaN or infinite value.
    #[error("frame {frame} (t = {time} s): non-finite {what}")]
    NonFinite {
        /// Frame index.
        frame: usize,
        /// Frame time.
        time: f64,
        /// Which value, by coordinate and muscle name, and what to check.
        what: String,
    },
    /// A frame has a nonzero C entry outside the structural pattern fixed for the trial.
    #[error(
        "frame {frame} (t = {time} s): C[{coordinate}, {unknown}] = {value} is outside the \
         sparsity pattern; build the problem with `RecruitProblem::from_frames` or add the entry"
    )]
    OutsidePattern {
        /// Frame index.
        frame: usize,
        /// Frame time.
        time: f64,
        /// Coordinate (row).
        coordinate: usize,
        /// Unknown (column).
        unknown: usize,
        /// The value found.
        value: f64,
    },
    /// The solver did not reach an optimal solution for a frame (infeasible, iteration limit,
    /// numerical trouble). With the upper bound on, an infeasible frame first falls back to
    /// min/max; this error means even that failed (e.g. a lower bound cannot be met).
    #[error(
        "frame {frame} (t = {time} s): recruitment failed ({}) in block {block}: {hint}",
        super::names::status_in_words(status)
    )]
    Infeasible {
        /// Frame index.
        frame: usize,
        /// Frame time.
        time: f64,
        /// Independent block index (0 when block splitting is off).
        block: usize,
        /// Solver status as text (Clarabel's status name or our own diagnosis).
        status: String,
        /// What to try.
        hint: &'static str,
    },
    /// Clarabel refused the problem set-up or a data update (a bug here, not the user's).
    #[error("solver set-up failed: {0}")]
    Solver(String),
}

/// Shorthand result type of this module.
pub type Result<T> = std::result::Result<T, RecruitError>;
