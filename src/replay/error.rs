//! Errors of the forward-replay checker.

use super::integrator::IntegratorError;

/// Everything that can go wrong setting up a replay. Run-time divergence is *not* an error: a
/// replay that blows up ends with [`ReplayStatus::Diverged`](super::ReplayStatus) (or
/// `StepLimit`/`Failed`) at the time it happened, so that the checker can report it.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum ReplayError {
    /// A setting is out of range.
    #[error("replay setting `{field}` = {value}: {requirement}")]
    InvalidSetting {
        /// Field name as written in [`ReplaySettings`](super::ReplaySettings) (dotted for
        /// nested fields, e.g. `integrator.rtol`).
        field: &'static str,
        /// The offending value.
        value: f64,
        /// What the value must satisfy and how to fix it.
        requirement: &'static str,
    },
    /// A free coordinate named in the settings is not in the model.
    #[error(
        "free coordinate '{name}' is not a coordinate of model '{model}' (known: {known}); fix the name in the replay's free-coordinate list"
    )]
    UnknownCoordinate {
        /// The name given.
        name: String,
        /// Model name.
        model: String,
        /// The model's coordinate names.
        known: String,
    },
    /// A free coordinate is listed twice.
    #[error("free coordinate '{name}' is listed twice; list each free coordinate once")]
    DuplicateCoordinate {
        /// The repeated name.
        name: String,
    },
    /// The free-coordinate list is empty.
    #[error(
        "no free coordinates: a replay needs at least one coordinate integrated by forward dynamics (use FreeCoordinates::All or name some)"
    )]
    NoFreeCoordinates,
    /// A free coordinate is locked in the model.
    #[error(
        "free coordinate '{name}' is locked in the model; unlock it or prescribe it from the motion"
    )]
    LockedCoordinate {
        /// Coordinate name.
        name: String,
    },
    /// Too few force samples.
    #[error(
        "{what}: {found} sample(s) given, at least {needed} needed (interpolation needs both ends of every interval); sample the forces more finely"
    )]
    TooFewSamples {
        /// Which data.
        what: &'static str,
        /// Samples given.
        found: usize,
        /// Samples needed.
        needed: usize,
    },
    /// Sample times are not finite and strictly increasing.
    #[error(
        "sample time {index} (= {value} s) is not finite or not after the previous one ({previous} s): sample times must increase strictly"
    )]
    SampleTimes {
        /// Index of the offending time.
        index: usize,
        /// Its value.
        value: f64,
        /// The previous time (NaN for the first).
        previous: f64,
    },
    /// An array has the wrong shape.
    #[error("{what}: expected {expected}, got {got}")]
    Shape {
        /// Which array (e.g. "muscle forces columns (muscles of the model)").
        what: String,
        /// Expected size.
        expected: usize,
        /// Size given.
        got: usize,
    },
    /// A sample value is NaN or infinite.
    #[error(
        "{what}: value at frame {frame}, column {column} is {value}; every sample must be finite"
    )]
    NonFiniteSample {
        /// Which array.
        what: &'static str,
        /// Frame (row).
        frame: usize,
        /// Column.
        column: usize,
        /// The value.
        value: f64,
    },
    /// The replay window is empty or leaves the reference or the force samples.
    #[error(
        "replay window [{t0}, {t_end}] s is not inside {what} [{lo}, {hi}] s (or is empty); choose a window inside the data"
    )]
    Window {
        /// Start.
        t0: f64,
        /// End.
        t_end: f64,
        /// What it must lie in.
        what: &'static str,
        /// Its start.
        lo: f64,
        /// Its end.
        hi: f64,
    },
    /// The initial state has the wrong length or is not finite.
    #[error(
        "initial state: {message} (the state is [q_free; u_free], {expected} values in free-coordinate order)"
    )]
    InitialState {
        /// What is wrong.
        message: String,
        /// Expected length.
        expected: usize,
    },
    /// A muscle model cannot be driven as the muscle-driven replay needs.
    #[error("muscle '{muscle}': {message}")]
    MuscleModel {
        /// The muscle.
        muscle: String,
        /// What is wrong, and what to do.
        message: String,
    },
    /// The integrator rejected its settings.
    #[error("integrator: {0}")]
    Integrator(#[from] IntegratorError),
    /// A diagnosis step failed before any replay ran (e.g. the growth rate at the first time).
    #[error("diagnosis: {0}")]
    Diagnosis(String),
}
