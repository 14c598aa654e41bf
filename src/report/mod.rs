//! Reports: plots (PNG/SVG), agreement statistics and reference gait data to compare results
//! with.
//!
//! [`plot`]: a small declarative figure API ([`Figure`] → [`Panel`] → [`Series`]/[`Band`])
//! rendered with plotters and the embedded DejaVu Sans font.

pub mod cocontraction;
pub mod emg;
pub mod plot;
pub mod stats;
mod table_error;
pub mod winter;

pub use plot::{
    Band, Figure, MAX_SIDE_PX, Panel, PlotError, RefLine, Series, SeriesStyle, render_png,
    render_svg,
};
pub use table_error::TableError;
