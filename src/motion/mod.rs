//! Motion tables: reading CSV and OpenSim `.mot`/`.sto`, unit and sign conversion, filtering,
//! smooth (spline) derivatives, resampling and gait events.
//!
//! Pipeline: [`read_table`] → [`Table`] (file units) → [`coordinates_from_table`] →
//! [`CoordinateSeries`] (SI, model order) → [`smooth`] with a [`Processing`] →
//! [`SmoothKinematics`] (one curve per coordinate) → [`Kinematics`] (q, u, u̇ at frame times,
//! or [`SmoothKinematics::resample`]d). [`kinematics_from_table`] does it in one call.
//! Ground reactions: [`GroundReactions::from_table`]; gait events: [`gait_events`] and
//! [`select_phase`].

mod coordinates;
mod error;
mod events;
mod file;
mod filter;
mod grf;
mod kinematics;
mod quintic_fit;
mod spline;
mod table;

pub use coordinates::{
    ColumnMap, ColumnMapping, CoordinateSeries, Quantity, Unit, classify, coordinates_from_table,
};
pub use error::MotionError;
pub use events::{
    DEFAULT_EVENT_THRESHOLD_N, EventKind, GaitEvent, Phase, PhaseKind, Side, gait_events,
    gait_events_from_table, select_phase,
};
pub(crate) use file::{check_shape as check_table_shape, push_f64};
pub use file::{
    parse_csv, parse_sto, read_csv, read_sto, read_table, write_csv, write_sto, write_table,
};
pub use filter::{
    Butterworth, FilterSettings, PadLength, Padding, Section, filtfilt, filtfilt_padded,
    pad_signal, uniform_interval,
};
pub use grf::{GroundReactions, SideLoads, SideSample, is_grf_column};
pub use kinematics::{
    Kinematics, OpenSimSettings, Processing, SmoothKinematics, kinematics_from_table,
    opensim_lowpass_iir, smooth,
};
pub use quintic_fit::NaturalQuintic;
pub use spline::{CubicEnds, CubicSpline, QuinticSpline};
pub use table::Table;
