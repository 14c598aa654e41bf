//! One EMG setup, end to end: read and process the EMG, build the muscles' inputs and the
//! target on each window, run the grid and (optionally) the calibration with its held-out check.

use super::calibrate::{CalibrationResult, HeldOut, calibrate, evaluate_on};
use super::compare::Comparison;
use super::error::EmgError;
use super::grid::{GridResult, Problem, run_grid};
use super::model::ForceModel;
use super::recording::{EmgSet, process_recording, read_emg};
use super::setup::EmgSetup;
use super::tables::{MuscleDrive, MuscleTables, Target, time_base};
use crate::motion::{Table, read_table};
use std::time::Instant;

/// The inputs of one window.
#[derive(Clone, Debug)]
pub struct WindowData {
    /// Start and end, s.
    pub window: (f64, f64),
    /// The EMG-driven muscles of the grid, in axis order.
    pub drives: Vec<MuscleDrive>,
    /// The target.
    pub target: Target,
}

/// Everything read for a setup.
#[derive(Clone, Debug)]
pub struct Prepared {
    /// Processed EMG.
    pub emg: EmgSet,
    /// The calibration (grid) window.
    pub main: WindowData,
    /// The held-out window, if the setup has one.
    pub holdout: Option<WindowData>,
    /// The muscle tables (for muscles outside the grid, e.g. `--compare`).
    pub tables: MuscleTables,
}

fn window_data(
    setup: &EmgSetup,
    emg: &EmgSet,
    tables: &MuscleTables,
    id: &Table,
    window: (f64, f64),
    setting: &str,
) -> Result<WindowData, EmgError> {
    let times = time_base(window.0, window.1, setup.costs.rate_hz);
    let target = Target::from_tables(
        setup.target_kind,
        id,
        &setup.coordinate,
        tables,
        &setup.reference_muscle,
        &times,
        &setup.costs,
    )?;
    let mut drives = Vec::new();
    for axis in &setup.axes {
        for m in &axis.muscles {
            let ch = setup
                .channels
                .channel_of(m)
                .expect("validated by the setup reader");
            let c = emg.channel(ch).expect("every mapped channel is processed");
            let e = c.resample(&emg.file, setting, &times, setup.processing.delay_s)?;
            drives.push(tables.drive(m, &times, e, true)?);
        }
    }
    Ok(WindowData {
        window,
        drives,
        target,
    })
}

/// Reads the setup's tables and EMG and builds both windows.
pub fn prepare(setup: &EmgSetup) -> Result<Prepared, EmgError> {
    let file = setup.path.display().to_string();
    let table = read_emg(&setup.emg_file)?;
    let tables = MuscleTables::read(
        &setup.lengths,
        &setup.moment_arms,
        &setup.parameters,
        setup.lengths_lowpass_hz,
    )?;
    setup.channels.validate(&file, &tables.muscle_names())?;
    let emg = process_recording(&file, &table, &setup.channels, &setup.processing)?;
    let id = read_table(&setup.generalized_forces)?;
    let main = window_data(setup, &emg, &tables, &id, setup.window, "window")?;
    let holdout = setup
        .holdout
        .map(|w| window_data(setup, &emg, &tables, &id, w, "holdout"))
        .transpose()?;
    Ok(Prepared {
        emg,
        main,
        holdout,
        tables,
    })
}

/// The results of a run.
#[derive(Clone, Debug)]
pub struct EmgRun {
    /// The grid.
    pub grid: GridResult,
    /// Wall time of the grid, s.
    pub grid_wall_s: f64,
    /// The calibration, when asked for.
    pub calibration: Option<Calibrated>,
    /// The comparison with the recruitment (`--compare`, [`super::run_comparison`]).
    pub comparison: Option<Comparison>,
}

/// A calibration and its held-out check.
#[derive(Clone, Debug)]
pub struct Calibrated {
    /// The result on the calibration window.
    pub result: CalibrationResult,
    /// Wall time, s.
    pub wall_s: f64,
    /// Curve and fit on the held-out window.
    pub holdout: Option<(Vec<f64>, HeldOut)>,
}

/// Runs the grid (and the calibration when `calibrate`) of `setup` with `model`.
pub fn run_emg(
    setup: &EmgSetup,
    prepared: &Prepared,
    model: &dyn ForceModel,
    calibrate_too: bool,
) -> Result<EmgRun, EmgError> {
    let dt = 1.0 / setup.costs.rate_hz;
    let problem = Problem {
        model,
        neural: setup.neural,
        drives: &prepared.main.drives,
        target: &prepared.main.target,
        dt,
    };
    let t0 = Instant::now();
    let grid = run_grid(&problem, &setup.axes)?;
    let grid_wall_s = t0.elapsed().as_secs_f64();
    let calibration = if calibrate_too {
        let t1 = Instant::now();
        let result = calibrate(&problem, &setup.axes, &setup.calibration)?;
        let holdout = match &prepared.holdout {
            Some(h) => {
                let hp = Problem {
                    model,
                    neural: setup.neural,
                    drives: &h.drives,
                    target: &h.target,
                    dt,
                };
                Some(evaluate_on(
                    &hp,
                    &setup.axes,
                    &setup.calibration,
                    &result.values,
                )?)
            }
            None => None,
        };
        Some(Calibrated {
            result,
            wall_s: t1.elapsed().as_secs_f64(),
            holdout,
        })
    } else {
        None
    };
    Ok(EmgRun {
        grid,
        grid_wall_s,
        calibration,
        comparison: None,
    })
}
