//! `--compare`: EMG-driven muscle forces next to the recruitment's, per muscle, on the same
//! window (the comparison the seed could only make by eye, its fig. 5.6).
//!
//! Every muscle driven by a channel of `[emg.channels]` is simulated with the Virtual Muscle
//! (the run's [`ForceModel`]) from its EMG × factor on the calibration window's analysis time
//! base, and its tendon force is interpolated (linearly, between 1 kHz samples) at the frame
//! times of the recruitment setup `[compare] setup`, solved over the same window (its
//! `window.start`/`window.end` overridden by the EMG setup's `[window]`) once per criterion of
//! `[compare] criteria`.
//!
//! **Factors.** A muscle of a grid axis takes its group's factor: the calibration's (with its
//! strength, tendon-slack and neural parameters, when calibrated) when `--calibrate` runs,
//! else the grid argmin of `[compare] factors_cost` (default: the calibration measure's cost,
//! cost 3 for `nrmse`, whose argmin is the same). Only those factors are fitted to a target;
//! every other muscle takes `[compare.factors]`'s value for its channel (default 1.0) and is
//! marked `calibrated = false`: the EMG says *when* such a muscle is active, not how hard, so
//! for it the shape and timing measures (Pearson r, time of peak) are the comparison, not the
//! magnitudes.

use super::calibrate::CalibrationResult;
use super::cost::Cost;
use super::error::EmgError;
use super::model::{ForceModel, NeuralModel, SimulationBuffers, muscle_force};
use super::neural::NeuralActivation;
use super::pipeline::{EmgRun, Prepared};
use super::setup::EmgSetup;
use super::tables::MuscleDrive;
use crate::pipeline::run_solve_with;
use crate::recruit::Criterion;
use crate::setup::{Override, read_setup_with};
use rayon::prelude::*;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The `[compare]` settings of an EMG setup.
#[derive(Clone, Debug, PartialEq)]
pub struct CompareSettings {
    /// The recruitment setup (absolute; `[compare] setup`, relative to the EMG setup). No
    /// default: `--compare` needs it.
    pub setup: Option<PathBuf>,
    /// The recruitment criteria. Default `["minmax-strict", "quadratic"]`.
    pub criteria: Vec<Criterion>,
    /// Which grid argmin gives the factors without a calibration. Default: the calibration
    /// measure's cost (squared for `nrmse`).
    pub factors_cost: Cost,
    /// Factor per channel for muscles outside the grid axes (default 1.0).
    pub factors: BTreeMap<String, f64>,
}

impl Default for CompareSettings {
    fn default() -> Self {
        Self {
            setup: None,
            criteria: vec![
                Criterion::MinMaxStrict,
                Criterion::Quadratic { linear_weight: 0.0 },
            ],
            factors_cost: Cost::Squared,
            factors: BTreeMap::new(),
        }
    }
}

impl CompareSettings {
    /// The recruitment setup, checked to exist; `file` (the EMG setup) names errors. `--compare`
    /// calls it before the grid runs, so a wrong path fails at once.
    pub fn recruitment_setup(&self, file: &str) -> Result<&Path, EmgError> {
        let p = self.setup.as_deref().ok_or_else(|| {
            EmgError::setting(
                file,
                "compare.setup",
                "(missing)",
                "--compare needs the recruitment setup to compare with: add [compare] setup = \"rajagopal-walk.toml\" (relative to this file)",
            )
        })?;
        if !p.is_file() {
            return Err(EmgError::setting(
                file,
                "compare.setup",
                p.display(),
                "no such file (the path is relative to the EMG setup)",
            ));
        }
        Ok(p)
    }
}

/// Where a muscle's factor came from.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(rename_all = "kebab-case")]
pub enum FactorSource {
    /// The calibration (`--calibrate`).
    Calibration,
    /// The grid argmin of a cost.
    Grid(String),
    /// `[compare.factors]` (or its default 1.0): not fitted to any target.
    Uncalibrated,
}

/// The comparison measures of one muscle under one criterion, over the frames where both
/// forces are finite.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub struct CompareStats {
    /// Peak EMG-driven force, N, and its time, s.
    pub peak_emg: (f64, f64),
    /// Mean EMG-driven force, N.
    pub mean_emg: f64,
    /// Peak recruited force, N, and its time, s (NaN when the force is constant, e.g. held at
    /// its lower bound).
    pub peak_recruited: (f64, f64),
    /// Mean recruited force, N.
    pub mean_recruited: f64,
    /// RMS of (EMG-driven − recruited), N.
    pub rms_difference: f64,
    /// Pearson correlation of the two curves (`None` when one is constant).
    pub pearson_r: Option<f64>,
    /// Frames used.
    pub frames: usize,
}

/// One compared muscle.
#[derive(Clone, Debug, PartialEq)]
pub struct ComparedMuscle {
    /// Muscle, e.g. `soleus_r`.
    pub muscle: String,
    /// Its EMG channel, e.g. `SOL`.
    pub channel: String,
    /// The EMG factor it was driven with.
    pub factor: f64,
    /// Where the factor came from.
    pub source: FactorSource,
    /// EMG-driven tendon force at the frame times, N.
    pub emg_force: Vec<f64>,
    /// Recruited force at the frame times, per criterion, N.
    pub recruited: Vec<Vec<f64>>,
    /// Measures per criterion.
    pub stats: Vec<CompareStats>,
}

impl ComparedMuscle {
    /// Whether the factor was fitted to the target (grid or calibration).
    pub fn calibrated(&self) -> bool {
        self.source != FactorSource::Uncalibrated
    }
}

/// The comparison of a run.
#[derive(Clone, Debug, PartialEq)]
pub struct Comparison {
    /// The recruitment setup.
    pub recruitment_setup: PathBuf,
    /// Its criteria.
    pub criteria: Vec<Criterion>,
    /// Frame times of the recruitment, s.
    pub time: Vec<f64>,
    /// One per EMG-driven muscle, in `[emg.channels]` order.
    pub muscles: Vec<ComparedMuscle>,
    /// Frames the recruitment failed on, per criterion.
    pub failed_frames: Vec<usize>,
    /// Wall time of each recruitment solve, s.
    pub solve_wall_s: Vec<f64>,
    /// Wall time of the muscle simulations, s.
    pub simulation_wall_s: f64,
}

/// The calibrated parameters of one grid group, when calibrated.
fn calibrated_value(cal: &CalibrationResult, name: &str) -> Option<f64> {
    cal.names
        .iter()
        .position(|n| n == name)
        .map(|i| cal.values[i])
}

/// How one muscle is simulated: its factor, its (possibly calibrated) drive parameters and
/// neural model.
struct Plan {
    channel: String,
    factor: f64,
    source: FactorSource,
    neural: NeuralModel,
    drive: MuscleDrive,
}

fn plans(setup: &EmgSetup, prepared: &Prepared, run: &EmgRun) -> Result<Vec<Plan>, EmgError> {
    let times = &prepared.main.target.time;
    let cs = &setup.compare;
    let grid_factors = run.grid.best_factors(cs.factors_cost);
    let cal = run.calibration.as_ref().map(|c| &c.result);
    let mut out = Vec::new();
    for (ch, muscles) in &setup.channels.entries {
        let c = prepared
            .emg
            .channel(ch)
            .expect("every mapped channel is processed");
        let e = c.resample(
            &prepared.emg.file,
            "window",
            times,
            setup.processing.delay_s,
        )?;
        for m in muscles {
            let mut drive = prepared.tables.drive(m, times, e.clone(), false)?;
            let mut neural = setup.neural;
            let axis = setup.axes.iter().position(|a| a.muscles.contains(m));
            let (factor, source) = match (axis, cal) {
                (Some(a), Some(cal)) => {
                    let g = &setup.axes[a].name;
                    let v = |what: &str| calibrated_value(cal, &format!("{what}.{g}"));
                    drive.parameters.max_isometric_force *= v("strength").unwrap_or(1.0);
                    drive.parameters.tendon_slack_length *= v("tendon_slack").unwrap_or(1.0);
                    if let (NeuralModel::Ceinms(na), Some(c1), Some(c2), Some(shape)) = (
                        neural,
                        calibrated_value(cal, "neural.c1"),
                        calibrated_value(cal, "neural.c2"),
                        calibrated_value(cal, "neural.shape"),
                    ) {
                        neural = NeuralModel::Ceinms(NeuralActivation {
                            c1,
                            c2,
                            shape,
                            ..na
                        });
                    }
                    (cal.values[a], FactorSource::Calibration)
                }
                (Some(a), None) => (
                    grid_factors[a],
                    FactorSource::Grid(cs.factors_cost.name().to_string()),
                ),
                (None, _) => (
                    cs.factors.get(ch).copied().unwrap_or(1.0),
                    FactorSource::Uncalibrated,
                ),
            };
            out.push(Plan {
                channel: ch.clone(),
                factor,
                source,
                neural,
                drive,
            });
        }
    }
    Ok(out)
}

/// `y` (sampled at `t0 + k·dt`) at `t`, linearly interpolated; `None` outside the samples.
fn interpolate(y: &[f64], t0: f64, dt: f64, t: f64) -> Option<f64> {
    let x = (t - t0) / dt;
    let last = (y.len() - 1) as f64;
    if !(-1e-6..=last + 1e-6).contains(&x) {
        return None;
    }
    let x = x.clamp(0.0, last);
    let k = (x.floor() as usize).min(y.len().saturating_sub(2));
    let w = x - k as f64;
    Some(if y.len() == 1 {
        y[0]
    } else {
        y[k] * (1.0 - w) + y[k + 1] * w
    })
}

/// Whether `y` is constant to within 1e-9 of its largest magnitude (a recruited force held at
/// its lower bound all window long), where a correlation would only measure round-off.
fn is_constant(y: &[f64]) -> bool {
    let (lo, hi) = y
        .iter()
        .fold((f64::INFINITY, f64::NEG_INFINITY), |(l, h), &v| {
            (l.min(v), h.max(v))
        });
    hi - lo <= 1e-9 * lo.abs().max(hi.abs())
}

/// Pearson's correlation coefficient (`None` when either series is constant).
pub fn pearson_r(a: &[f64], b: &[f64]) -> Option<f64> {
    if a.is_empty() || is_constant(a) || is_constant(b) {
        return None;
    }
    let n = a.len() as f64;
    let (ma, mb) = (a.iter().sum::<f64>() / n, b.iter().sum::<f64>() / n);
    let (mut sab, mut saa, mut sbb) = (0.0, 0.0, 0.0);
    for (x, y) in a.iter().zip(b) {
        sab += (x - ma) * (y - mb);
        saa += (x - ma).powi(2);
        sbb += (y - mb).powi(2);
    }
    let d = (saa * sbb).sqrt();
    (d > 0.0 && d.is_finite()).then(|| sab / d)
}

/// The peak of `y` and its time (NaN for a constant `y`, which has no time of peak).
fn peak(time: &[f64], y: &[f64]) -> (f64, f64) {
    let k = (0..y.len()).max_by(|&i, &j| y[i].total_cmp(&y[j])).unwrap();
    (y[k], if is_constant(y) { f64::NAN } else { time[k] })
}

/// The measures of `emg` against `recruited` at `time`, over the frames where both are finite.
pub fn compare_stats(time: &[f64], emg: &[f64], recruited: &[f64]) -> CompareStats {
    let keep: Vec<usize> = (0..time.len())
        .filter(|&k| emg[k].is_finite() && recruited[k].is_finite())
        .collect();
    let pick = |y: &[f64]| keep.iter().map(|&k| y[k]).collect::<Vec<f64>>();
    let (t, e, r) = (pick(time), pick(emg), pick(recruited));
    let n = t.len();
    if n == 0 {
        let nan = (f64::NAN, f64::NAN);
        return CompareStats {
            peak_emg: nan,
            mean_emg: f64::NAN,
            peak_recruited: nan,
            mean_recruited: f64::NAN,
            rms_difference: f64::NAN,
            pearson_r: None,
            frames: 0,
        };
    }
    let mean = |y: &[f64]| y.iter().sum::<f64>() / n as f64;
    let rms = (e.iter().zip(&r).map(|(a, b)| (a - b).powi(2)).sum::<f64>() / n as f64).sqrt();
    CompareStats {
        peak_emg: peak(&t, &e),
        mean_emg: mean(&e),
        peak_recruited: peak(&t, &r),
        mean_recruited: mean(&r),
        rms_difference: rms,
        pearson_r: pearson_r(&e, &r),
        frames: n,
    }
}

/// Compares the EMG-driven forces of every mapped muscle of `setup` (factors from `run`)
/// with the recruitment of `[compare] setup` over the same window, per criterion.
pub fn run_comparison(
    setup: &EmgSetup,
    prepared: &Prepared,
    run: &EmgRun,
    model: &dyn ForceModel,
) -> Result<Comparison, EmgError> {
    let file = setup.path.display().to_string();
    let cs = &setup.compare;
    let rec_path = cs.recruitment_setup(&file)?.to_path_buf();
    // The recruitment over the EMG window, once per criterion.
    let origin = format!("{file} [window]");
    let overrides = [
        Override::new("window.start", setup.window.0.to_string(), &origin),
        Override::new("window.end", setup.window.1.to_string(), &origin),
    ];
    let rec_error = |e: &dyn std::fmt::Display| {
        EmgError::setting(&file, "compare.setup", rec_path.display(), e.to_string())
    };
    let rec_setup = read_setup_with(&rec_path, &overrides).map_err(|e| rec_error(&e))?;
    let mut solves = Vec::new();
    let mut solve_wall_s = Vec::new();
    for &c in &cs.criteria {
        let t0 = Instant::now();
        solves.push(run_solve_with(&rec_setup, c).map_err(|e| rec_error(&e))?);
        solve_wall_s.push(t0.elapsed().as_secs_f64());
    }
    let time = solves[0].kinematics.time.clone();
    let failed_frames = solves
        .iter()
        .map(|s| s.frames.iter().filter(|f| f.error.is_some()).count())
        .collect();

    // The EMG-driven muscles.
    let plans = plans(setup, prepared, run)?;
    let base = &prepared.main.target.time;
    let dt = 1.0 / setup.costs.rate_hz;
    let t0 = Instant::now();
    let forces: Vec<Vec<f64>> = plans
        .par_iter()
        .map_init(SimulationBuffers::default, |buf, p| {
            let f = muscle_force(model, &p.neural, &p.drive, dt, p.factor, buf)?;
            time.iter()
                .map(|&t| {
                    interpolate(f, base[0], dt, t).ok_or_else(|| {
                        EmgError::setting(
                            &file,
                            "compare.setup",
                            rec_path.display(),
                            format!(
                                "the recruitment has a frame at {t} s, outside the EMG window {}–{} s",
                                setup.window.0, setup.window.1
                            ),
                        )
                    })
                })
                .collect()
        })
        .collect::<Result<_, EmgError>>()?;
    let simulation_wall_s = t0.elapsed().as_secs_f64();

    let mut muscles = Vec::new();
    for (p, emg_force) in plans.into_iter().zip(forces) {
        let name = &p.drive.parameters.name;
        let mut recruited = Vec::new();
        for s in &solves {
            let j = s
                .model
                .muscle_names()
                .iter()
                .position(|m| m == name)
                .ok_or_else(|| {
                    rec_error(&format!(
                        "the recruitment model has no muscle '{name}' (driven by EMG channel {}); map the channel to the model's muscle names",
                        p.channel
                    ))
                })?;
            recruited.push(
                s.muscle_forces
                    .column(j)
                    .iter()
                    .copied()
                    .collect::<Vec<f64>>(),
            );
        }
        let stats = recruited
            .iter()
            .map(|r| compare_stats(&time, &emg_force, r))
            .collect();
        muscles.push(ComparedMuscle {
            muscle: name.clone(),
            channel: p.channel,
            factor: p.factor,
            source: p.source,
            emg_force,
            recruited,
            stats,
        });
    }
    Ok(Comparison {
        recruitment_setup: rec_path,
        criteria: cs.criteria.clone(),
        time,
        muscles,
        failed_frames,
        solve_wall_s,
        simulation_wall_s,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn interpolation_is_exact_on_samples_and_linear_between() {
        let y = [0.0, 10.0, 30.0];
        assert_eq!(interpolate(&y, 1.0, 0.5, 1.0), Some(0.0));
        assert_eq!(interpolate(&y, 1.0, 0.5, 2.0), Some(30.0));
        assert_eq!(interpolate(&y, 1.0, 0.5, 1.75), Some(20.0));
        assert_eq!(interpolate(&y, 1.0, 0.5, 2.1), None);
        assert_eq!(interpolate(&y, 1.0, 0.5, 0.9), None);
    }

    #[test]
    fn measures_of_a_scaled_and_shifted_copy() {
        let t: Vec<f64> = (0..5).map(|k| k as f64 * 0.1).collect();
        let e = vec![0.0, 1.0, 4.0, 1.0, 0.0];
        let r: Vec<f64> = e.iter().map(|v| 2.0 * v + 1.0).collect();
        let s = compare_stats(&t, &e, &r);
        assert!((s.pearson_r.unwrap() - 1.0).abs() < 1e-12);
        assert_eq!(s.peak_emg, (4.0, 0.2));
        assert_eq!(s.peak_recruited, (9.0, 0.2));
        assert!((s.mean_emg - 1.2).abs() < 1e-12 && (s.mean_recruited - 3.4).abs() < 1e-12);
        // e − r = −(e + 1): squares 1, 4, 25, 4, 1.
        assert!((s.rms_difference - 7.0f64.sqrt()).abs() < 1e-12);
        let flat = compare_stats(&t, &e, &[0.0; 5]);
        assert_eq!(flat.pearson_r, None);
        // A force at a bound whose mean carries round-off is still constant.
        let floor = compare_stats(&t, &e, &[5.912950819672139; 5]);
        assert_eq!(floor.pearson_r, None);
        assert!(floor.peak_recruited.0 == 5.912950819672139 && floor.peak_recruited.1.is_nan());
        let mut gap = r.clone();
        gap[4] = f64::NAN;
        assert_eq!(compare_stats(&t, &e, &gap).frames, 4);
        let anti: Vec<f64> = e.iter().map(|v| -v).collect();
        assert!((pearson_r(&e, &anti).unwrap() + 1.0).abs() < 1e-12);
    }
}
