//! Model-coordinate kinematics: q, u, u̇ from one smooth curve per coordinate.
//!
//! Processing of positions without given speeds ([`Processing`]):
//! * [`Processing::Filtered`] (the default): zero-lag Butterworth ([`crate::motion::filtfilt`],
//!   4th order total, 6 Hz, odd padding of half the signal), then the natural interpolating
//!   **quintic** spline of the filtered samples **including the padding**
//!   ([`QuinticSpline::natural`]; time extended by odd reflection, as OpenSim does), so that the
//!   spline's end conditions lie outside the data. q, u, u̇ are the spline and its first two
//!   derivatives: derivatives of one C⁴ curve. A quintic rather than a cubic: the
//!   natural cubic would force u̇ = 0 at both ends and its u̇ is only piecewise linear, while the
//!   natural quintic only sets the 3rd and 4th derivatives to zero at the ends.
//! * [`Processing::Unfiltered`]: the same spline through the raw samples (for data filtered
//!   elsewhere).
//! * [`Processing::OpenSim`]: exactly what OpenSim's inverse-dynamics tool does (see
//!   [`OpenSimSettings`]).
//!
//! Coordinates whose speeds and accelerations the file gives are used as they are (no filter,
//! no differentiation); their curve is the C² quintic Hermite interpolant of (q, u, u̇), exact at
//! the samples. Fixed coordinates are constants.

use nalgebra::DMatrix;
use rayon::prelude::*;

use super::coordinates::{ColumnMapping, CoordinateSeries, coordinates_from_table};
use super::error::MotionError;
use super::filter::{FilterSettings, Padding, filtfilt_padded, pad_signal, uniform_interval};
use super::quintic_fit::NaturalQuintic;
use super::spline::QuinticSpline;
use super::table::Table;
use crate::model::CoordinateKind;

/// Kinematics of the model's coordinates at a sequence of times (SI, radians).
#[derive(Clone, Debug, PartialEq)]
pub struct Kinematics {
    /// Time of each frame, s.
    pub time: Vec<f64>,
    /// Coordinate names, in model order.
    pub names: Vec<String>,
    /// Positions, frames × coordinates (rad or m).
    pub q: DMatrix<f64>,
    /// Speeds, frames × coordinates (rad/s or m/s).
    pub u: DMatrix<f64>,
    /// Accelerations, frames × coordinates (rad/s² or m/s²).
    pub udot: DMatrix<f64>,
}

impl Kinematics {
    /// Number of frames.
    pub fn frames(&self) -> usize {
        self.time.len()
    }
    /// The kinematics as a table with columns `<name>_q`, `<name>_u`, `<name>_udot` per
    /// coordinate (SI, `in_degrees = Some(false)`), for [`crate::motion::write_table`].
    pub fn to_table(&self, source: &str) -> Table {
        let mut names = Vec::new();
        let mut data = Vec::new();
        for (j, n) in self.names.iter().enumerate() {
            for (suffix, m) in [("_q", &self.q), ("_u", &self.u), ("_udot", &self.udot)] {
                names.push(format!("{n}{suffix}"));
                data.push(m.column(j).iter().copied().collect());
            }
        }
        Table {
            source: source.to_string(),
            names,
            time: self.time.clone(),
            data,
            in_degrees: Some(false),
            header: Vec::new(),
            lines: (1..=self.time.len()).collect(),
        }
    }
}

/// Settings reproducing OpenSim's inverse-dynamics tool (`InverseDynamicsTool::run`, OpenSim
/// 4.x): with a cut-off, the coordinate storage is padded by `n/2` rows at each end by odd
/// reflection of time and data (`Storage::pad` → `Signal::Pad`); if the padded time step is not
/// uniform (mean step − smallest step > machine ε) it is resampled at the smallest step from the
/// first padded time (`Storage::resample`: natural quintic interpolating spline, times by
/// repeated addition while ≤ the last time); then each column is filtered by
/// `Signal::LowpassIIR` (3rd-order Butterworth by the bilinear transform with prewarping, run
/// forward and backward, the first three samples of each pass copied as start-up); then a
/// `GCVSpline` of degree 5 with error variance 0 — the natural interpolating quintic spline — is
/// fitted to each column and q, u, u̇ are its value and derivatives at the storage times from the
/// last row at or before the start of the time range to the last row at or before its end
/// (`Storage::findIndex`).
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(default, deny_unknown_fields)]
pub struct OpenSimSettings {
    /// Low-pass cut-off, Hz; `None` means no filtering (OpenSim's `-1`). Default `Some(6.0)`.
    pub cutoff_hz: Option<f64>,
    /// Time range `[start, end]`, s; default `None`, the motion's first and last time.
    pub time_range: Option<(f64, f64)>,
}

impl Default for OpenSimSettings {
    fn default() -> Self {
        Self {
            cutoff_hz: Some(6.0),
            time_range: None,
        }
    }
}

/// How positions without given speeds become a smooth curve.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum Processing {
    /// Zero-lag Butterworth, then the natural interpolating quintic spline. The default, with
    /// [`FilterSettings::default`].
    Filtered(FilterSettings),
    /// Natural interpolating quintic spline of the raw samples (data already filtered).
    Unfiltered,
    /// OpenSim's inverse-dynamics tool, exactly.
    OpenSim(OpenSimSettings),
}

impl Default for Processing {
    fn default() -> Self {
        Processing::Filtered(FilterSettings::default())
    }
}

#[derive(Clone, Debug, PartialEq)]
enum Curve {
    Spline(QuinticSpline),
    Constant(f64),
}

impl Curve {
    #[inline]
    fn eval(&self, t: f64) -> (f64, f64, f64) {
        match self {
            Curve::Spline(s) => s.eval(t),
            Curve::Constant(v) => (*v, 0.0, 0.0),
        }
    }
}

/// One smooth curve per coordinate, from which q, u, u̇ are taken at any time.
#[derive(Clone, Debug, PartialEq)]
pub struct SmoothKinematics {
    /// File the motion came from.
    pub source: String,
    /// Coordinate names, in model order.
    pub names: Vec<String>,
    /// The frame times the processing produced (the motion's own times; for
    /// [`Processing::OpenSim`], OpenSim's output times).
    pub frame_times: Vec<f64>,
    /// Time span of the data, s: evaluation is allowed in `[span.0, span.1]`.
    pub span: (f64, f64),
    curves: Vec<Curve>,
}

/// Builds the smooth curves of `series` with `processing` (see the module docs).
pub fn smooth(
    series: &CoordinateSeries,
    processing: &Processing,
) -> Result<SmoothKinematics, MotionError> {
    let file = &series.source;
    let n = series.time.len();
    if n < 3 {
        return Err(MotionError::TooFewSamples {
            file: file.clone(),
            what: "smooth kinematics".into(),
            needed: 3,
            found: n,
            hint: "use a longer motion".into(),
        });
    }
    let t = &series.time;
    let span = (t[0], t[n - 1]);
    let mut curves = Vec::with_capacity(series.names.len());
    let mut frame_times = t.clone();
    // OpenSim: the whole storage is processed together (shared time column).
    let opensim = if let Processing::OpenSim(s) = processing {
        let raw: Vec<usize> = (0..series.names.len())
            .filter(|&i| !series.fixed[i] && series.derivatives[i].is_none())
            .collect();
        let cols: Vec<&[f64]> = raw.iter().map(|&i| series.q[i].as_slice()).collect();
        let (times, splines) = opensim_splines(file, t, &cols, s)?;
        frame_times = times;
        Some((raw, splines))
    } else {
        None
    };
    // The natural-spline system of the last knots used (columns usually share them).
    let mut knots: Option<NaturalQuintic> = None;
    let mut fit = |x: &[f64], y: &[f64]| -> Result<QuinticSpline, MotionError> {
        let same = |k: &NaturalQuintic| {
            k.knots().len() == x.len()
                && k.knots()
                    .iter()
                    .zip(x)
                    .all(|(a, b)| a.to_bits() == b.to_bits())
        };
        if !knots.as_ref().is_some_and(same) {
            knots = Some(NaturalQuintic::new(x));
        }
        knots.as_ref().expect("just set").fit(y)
    };
    let mut opensim_iter = opensim.map(|(r, s)| r.into_iter().zip(s));
    let mut next_opensim = opensim_iter.as_mut().and_then(|it| it.next());
    for i in 0..series.names.len() {
        if series.fixed[i] {
            curves.push(Curve::Constant(series.q[i][0]));
            continue;
        }
        if let Some((u, a)) = &series.derivatives[i] {
            curves.push(Curve::Spline(QuinticSpline::hermite(
                t,
                &series.q[i],
                u,
                a,
            )?));
            continue;
        }
        let spline = match processing {
            Processing::Filtered(f) => {
                let dt = uniform_interval(file, t, 1e-3)?;
                let (y, pad) =
                    filtfilt_padded(&series.q[i], dt, f).map_err(|e| with_file(e, file))?;
                // Spline over the padded span too (time extended by odd reflection), as OpenSim
                // does, so that the natural end conditions lie outside the data.
                let tp = pad_signal(t, pad, Padding::Odd);
                fit(&tp, &y)?
            }
            Processing::Unfiltered => fit(t, &series.q[i])?,
            Processing::OpenSim(_) => {
                let (j, s) = next_opensim
                    .take()
                    .expect("one OpenSim spline per raw coordinate");
                debug_assert_eq!(j, i);
                next_opensim = opensim_iter.as_mut().and_then(|it| it.next());
                s
            }
        };
        curves.push(Curve::Spline(spline));
    }
    // OpenSim's frames may start a fraction of a step before the data (padded region).
    let span = (
        span.0.min(frame_times[0]),
        span.1.max(frame_times[frame_times.len() - 1]),
    );
    Ok(SmoothKinematics {
        source: file.clone(),
        names: series.names.clone(),
        frame_times,
        span,
        curves,
    })
}

fn with_file(e: MotionError, file: &str) -> MotionError {
    match e {
        MotionError::Settings { name, value, hint } => MotionError::Settings {
            name,
            value: format!("{value} (motion {file})"),
            hint,
        },
        MotionError::TooFewSamples {
            what,
            needed,
            found,
            hint,
            ..
        } => MotionError::TooFewSamples {
            file: file.to_string(),
            what,
            needed,
            found,
            hint,
        },
        e => e,
    }
}

impl SmoothKinematics {
    /// q, u, u̇ of coordinate `j` at time `t` (no range check).
    #[inline]
    pub fn eval(&self, j: usize, t: f64) -> (f64, f64, f64) {
        self.curves[j].eval(t)
    }

    /// Writes q, u, u̇ of all coordinates at time `t` into the slices (length = number of
    /// coordinates); no allocation, no range check.
    pub fn eval_into(&self, t: f64, q: &mut [f64], u: &mut [f64], udot: &mut [f64]) {
        for (j, c) in self.curves.iter().enumerate() {
            let (a, b, d) = c.eval(t);
            q[j] = a;
            u[j] = b;
            udot[j] = d;
        }
    }

    /// Kinematics at the given times (each inside [`SmoothKinematics::span`], up to 1e-9 s).
    pub fn sample(&self, times: &[f64]) -> Result<Kinematics, MotionError> {
        let tol = 1e-9 * (1.0 + self.span.1.abs().max(self.span.0.abs()));
        if let (Some(&a), Some(&b)) = (times.first(), times.last()) {
            let lo = times.iter().copied().fold(a, f64::min);
            let hi = times.iter().copied().fold(b, f64::max);
            if lo < self.span.0 - tol
                || hi > self.span.1 + tol
                || !lo.is_finite()
                || !hi.is_finite()
            {
                return Err(MotionError::Window {
                    file: self.source.clone(),
                    t0: lo,
                    t1: hi,
                    data_t0: self.span.0,
                    data_t1: self.span.1,
                });
            }
        }
        let (nf, nc) = (times.len(), self.curves.len());
        let mut k = Kinematics {
            time: times.to_vec(),
            names: self.names.clone(),
            q: DMatrix::zeros(nf, nc),
            u: DMatrix::zeros(nf, nc),
            udot: DMatrix::zeros(nf, nc),
        };
        for (f, &t) in times.iter().enumerate() {
            for (j, c) in self.curves.iter().enumerate() {
                let (a, b, d) = c.eval(t);
                k.q[(f, j)] = a;
                k.u[(f, j)] = b;
                k.udot[(f, j)] = d;
            }
        }
        Ok(k)
    }

    /// Kinematics at the processing's own frame times ([`SmoothKinematics::frame_times`]).
    pub fn frames(&self) -> Kinematics {
        let (nf, nc) = (self.frame_times.len(), self.curves.len());
        let mut k = Kinematics {
            time: self.frame_times.clone(),
            names: self.names.clone(),
            q: DMatrix::zeros(nf, nc),
            u: DMatrix::zeros(nf, nc),
            udot: DMatrix::zeros(nf, nc),
        };
        for (f, &t) in self.frame_times.iter().enumerate() {
            for (j, c) in self.curves.iter().enumerate() {
                let (a, b, d) = c.eval(t);
                k.q[(f, j)] = a;
                k.u[(f, j)] = b;
                k.udot[(f, j)] = d;
            }
        }
        k
    }

    /// Kinematics at `n ≥ 2` uniformly spaced times from `t0` to `t1` (both included); the
    /// window must lie inside the data.
    pub fn resample(&self, t0: f64, t1: f64, n: usize) -> Result<Kinematics, MotionError> {
        if n < 2 {
            return Err(MotionError::Settings {
                name: "resample samples",
                value: n.to_string(),
                hint: format!(
                    "resampling {} needs at least 2 samples (both window ends)",
                    self.source
                ),
            });
        }
        let tol = 1e-9 * (1.0 + self.span.1.abs().max(self.span.0.abs()));
        if !(t0.is_finite()
            && t1.is_finite()
            && t0 < t1
            && t0 >= self.span.0 - tol
            && t1 <= self.span.1 + tol)
        {
            return Err(MotionError::Window {
                file: self.source.clone(),
                t0,
                t1,
                data_t0: self.span.0,
                data_t1: self.span.1,
            });
        }
        let times: Vec<f64> = (0..n)
            .map(|i| {
                if i + 1 == n {
                    t1
                } else {
                    t0 + (t1 - t0) * i as f64 / (n - 1) as f64
                }
            })
            .collect();
        self.sample(&times)
    }
}

/// Table → coordinates → smooth curves → kinematics at the processing's frame times, in one call
/// (see [`coordinates_from_table`] and [`smooth`]). Returns the kinematics, the smooth curves
/// (for resampling) and the warnings.
pub fn kinematics_from_table<S: AsRef<str>, F: AsRef<str>>(
    table: &Table,
    coordinates: &[(S, CoordinateKind)],
    mapping: &ColumnMapping,
    fixed: &[(F, f64)],
    processing: &Processing,
) -> Result<(Kinematics, SmoothKinematics, Vec<String>), MotionError> {
    let (series, warnings) = coordinates_from_table(table, coordinates, mapping, fixed)?;
    let smooth = smooth(&series, processing)?;
    Ok((smooth.frames(), smooth, warnings))
}

/// OpenSim's `Signal::LowpassIIR`: 3rd-order Butterworth (bilinear transform with prewarping)
/// run forward and backward; each pass copies its first three input samples and starts the
/// recursion at the fourth. A cut-off at or above half the sampling rate is lowered to 0.49 of
/// the sampling rate, as OpenSim does. Needs at least 4 samples.
pub fn opensim_lowpass_iir(dt: f64, cutoff_hz: f64, x: &[f64]) -> Vec<f64> {
    let n = x.len();
    if n < 4 {
        return x.to_vec();
    }
    let fs = 1.0 / dt;
    let fc = if cutoff_hz >= 0.5 * fs {
        0.49 * fs
    } else {
        cutoff_hz
    };
    let wa = (2.0 * std::f64::consts::PI * fc * dt / 2.0).tan();
    let (wa2, wa3) = (wa * wa, wa * wa * wa);
    let denom = (wa + 1.0) * (wa * wa + wa + 1.0);
    let a = [
        wa3 / denom,
        3.0 * wa3 / denom,
        3.0 * wa3 / denom,
        wa3 / denom,
    ];
    let b = [
        1.0,
        (3.0 * wa3 + 2.0 * wa2 - 2.0 * wa - 3.0) / denom,
        (3.0 * wa3 - 2.0 * wa2 - 2.0 * wa + 3.0) / denom,
        (wa - 1.0) * (wa2 - wa + 1.0) / denom,
    ];
    let pass = |s: &[f64]| -> Vec<f64> {
        let mut f = vec![0.0; n];
        f[..3].copy_from_slice(&s[..3]);
        for i in 3..n {
            f[i] = a[0] * s[i] + a[1] * s[i - 1] + a[2] * s[i - 2] + a[3] * s[i - 3]
                - b[1] * f[i - 1]
                - b[2] * f[i - 2]
                - b[3] * f[i - 3];
        }
        f
    };
    let mut r = pass(x);
    r.reverse();
    let mut f = pass(&r);
    f.reverse();
    f
}

/// OpenSim's processing of coordinate columns (see [`OpenSimSettings`]): returns the output
/// frame times and one natural quintic spline per column.
fn opensim_splines(
    file: &str,
    time: &[f64],
    cols: &[&[f64]],
    s: &OpenSimSettings,
) -> Result<(Vec<f64>, Vec<QuinticSpline>), MotionError> {
    let n = time.len();
    let (mut t, mut data): (Vec<f64>, Vec<Vec<f64>>) =
        (time.to_vec(), cols.iter().map(|c| c.to_vec()).collect());
    let mut lowpass = None;
    if let Some(fc) = s.cutoff_hz {
        if !(fc > 0.0 && fc.is_finite()) {
            return Err(MotionError::Settings {
                name: "low-pass cut-off (--lowpass; [motion] lowpass_hz)",
                value: fc.to_string(),
                hint: "a positive cut-off in Hz, or none for no filtering".into(),
            });
        }
        if n < 6 {
            return Err(MotionError::TooFewSamples {
                file: file.into(),
                what: "OpenSim's filter (pad, resample, 3rd-order IIR)".into(),
                needed: 6,
                found: n,
                hint: "use a longer motion".into(),
            });
        }
        // Storage::pad(size/2).
        let pad = n / 2;
        t = pad_signal(&t, pad, Padding::Odd);
        for d in data.iter_mut() {
            *d = pad_signal(d, pad, Padding::Odd);
        }
        // Storage::lowpassIIR: resample when not uniform.
        let m = t.len();
        let mut dtmin = f64::INFINITY;
        for w in t.windows(2) {
            dtmin = dtmin.min(w[1] - w[0]);
        }
        let avg = (t[m - 1] - t[0]) / (m - 1) as f64;
        if avg - dtmin > f64::EPSILON {
            const MAX_RESAMPLE_SIZE: f64 = 100000.0;
            if (t[m - 1] - t[0]) / dtmin > MAX_RESAMPLE_SIZE {
                dtmin = (t[m - 1] - t[0]) / MAX_RESAMPLE_SIZE;
            }
            let mut nt = Vec::new();
            let (first, last) = (t[0], t[m - 1]);
            let mut x = first;
            while x <= last {
                nt.push(x);
                if x < last {
                    x += dtmin;
                } else {
                    break;
                }
            }
            // One factorization for every column (they share the time column); the columns
            // in parallel, the first error in column order reported.
            let knots = NaturalQuintic::new(&t);
            let resampled: Vec<Result<Vec<f64>, MotionError>> = data
                .par_iter()
                .map(|d| {
                    let sp = knots.fit(d)?;
                    Ok(nt.iter().map(|&x| sp.value(x)).collect())
                })
                .collect();
            for (d, r) in data.iter_mut().zip(resampled) {
                *d = r?;
            }
            t = nt;
        }
        lowpass = Some((dtmin, fc));
    }
    // The filter runs with the fit, in the same parallel pass.
    let opensim_lowpass = |d: &[f64]| match lowpass {
        Some((dt, fc)) => opensim_lowpass_iir(dt, fc, d),
        None => d.to_vec(),
    };
    let knots = NaturalQuintic::new(&t);
    let splines: Vec<Result<QuinticSpline, MotionError>> = data
        .par_iter()
        .map(|d| knots.fit(&opensim_lowpass(d)))
        .collect();
    let splines = splines.into_iter().collect::<Result<Vec<_>, _>>()?;
    // Output frames: findIndex(start) ..= findIndex(end).
    let (r0, r1) = s.time_range.unwrap_or((time[0], time[n - 1]));
    let start = r0.max(t[0]);
    let end = r1.min(t[t.len() - 1]);
    if start.is_nan() || end.is_nan() || start > end {
        return Err(MotionError::Window {
            file: file.into(),
            t0: r0,
            t1: r1,
            data_t0: time[0],
            data_t1: time[n - 1],
        });
    }
    let find = |x: f64| {
        t.iter()
            .position(|&ti| x < ti)
            .unwrap_or(t.len())
            .saturating_sub(1)
    };
    let (i0, i1) = (find(start), find(end));
    Ok((t[i0..=i1].to_vec(), splines))
}
