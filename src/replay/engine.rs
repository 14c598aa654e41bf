//! Running one replay: validation, integration with a divergence bound, recorded trajectory,
//! error metrics and the feedback's share.

use super::error::ReplayError;
use super::forces::ForceSource;
use super::integrator::{
    Direction, Dopri5, Dopri5Settings, Event, FixedMethod, FixedStep, GridSampler, IntegratorError,
    Span, Stats, StepControl, StepView, StopReason, uniform_grid,
};
use super::metrics::error_metrics;
use super::reference::Reference;
use super::settings::{Feedback, ReplayIntegrator, ReplaySettings};
use super::system::{ReplayDynamics, ReplaySystem, SpindleHistory};
use crate::model::Model;
use nalgebra::DMatrix;
use std::cell::RefCell;

/// 1° in radians.
pub const ONE_DEGREE: f64 = std::f64::consts::PI / 180.0;

/// How a replay ended.
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
#[serde(tag = "status", rename_all = "snake_case")]
pub enum ReplayStatus {
    /// The whole window was replayed.
    Completed,
    /// The replay left the divergence bound (or its state became non-finite, or the step size
    /// underflowed) at time `t`.
    Diverged {
        /// Time, s.
        t: f64,
        /// The free coordinate furthest from the reference, if known.
        coordinate: Option<String>,
        /// What happened.
        message: String,
    },
    /// `max_steps` was reached at time `t`.
    StepLimit {
        /// Time reached, s.
        t: f64,
    },
    /// The force source or the dynamics failed at time `t`.
    Failed {
        /// Time, s.
        t: f64,
        /// The message.
        message: String,
    },
}

impl ReplayStatus {
    /// The same status with its time measured from `origin` (e.g. the window start), s.
    pub fn from_origin(&self, origin: f64) -> Self {
        let mut s = self.clone();
        match &mut s {
            ReplayStatus::Completed => {}
            ReplayStatus::Diverged { t, .. }
            | ReplayStatus::StepLimit { t }
            | ReplayStatus::Failed { t, .. } => *t -= origin,
        }
        s
    }

    /// Whether the whole window was replayed.
    pub fn completed(&self) -> bool {
        matches!(self, ReplayStatus::Completed)
    }
    /// Time at which it stopped early, if it did.
    pub fn stop_time(&self) -> Option<f64> {
        match self {
            ReplayStatus::Completed => None,
            ReplayStatus::Diverged { t, .. }
            | ReplayStatus::StepLimit { t }
            | ReplayStatus::Failed { t, .. } => Some(*t),
        }
    }
    /// One line for reports.
    pub fn describe(&self) -> String {
        match self {
            ReplayStatus::Completed => "completed".into(),
            ReplayStatus::Diverged {
                t,
                coordinate,
                message,
            } => match coordinate {
                Some(c) => format!("diverged at t = {t:.4} s ({c}): {message}"),
                None => format!("diverged at t = {t:.4} s: {message}"),
            },
            ReplayStatus::StepLimit { t } => format!("step limit reached at t = {t:.4} s"),
            ReplayStatus::Failed { t, message } => format!("failed at t = {t:.4} s: {message}"),
        }
    }
}

/// Joint-angle error of a replay against the reference (free coordinates, rad).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct ErrorMetrics {
    /// RMS over recorded times and free coordinates, rad.
    pub rms: f64,
    /// Largest absolute error, rad.
    pub max: f64,
    /// RMS per free coordinate, rad.
    pub rms_per_coordinate: Vec<f64>,
    /// Largest absolute error per free coordinate, rad.
    pub max_per_coordinate: Vec<f64>,
    /// First time any free coordinate is more than 1° off, s (`None`: never).
    pub time_to_1deg: Option<f64>,
    /// First time any free coordinate is more than 5° off, s (`None`: never).
    pub time_to_5deg: Option<f64>,
}

/// How much of the applied joint moment came from feedback (free coordinates, over the
/// recorded times).
#[derive(Clone, Debug, PartialEq, serde::Serialize)]
pub struct FeedbackShare {
    /// `Σ|τ_fb| / (Σ|τ_open| + Σ|τ_fb|)`, summed over recorded times and free coordinates.
    pub joint_share: f64,
    /// RMS feedback generalized force per free coordinate, N·m or N.
    pub rms_feedback: Vec<f64>,
    /// RMS open-loop generalized force per free coordinate, N·m or N.
    pub rms_open: Vec<f64>,
    /// Spindle only: `Σ|Δf| / (Σ f_open + Σ|Δf|)` over muscles and times.
    pub muscle_share: Option<f64>,
}

/// The recorded replay.
#[derive(Clone, Debug, serde::Serialize)]
pub struct ReplayResult {
    /// How it ended.
    pub status: ReplayStatus,
    /// Requested window, s.
    pub window: (f64, f64),
    /// Free coordinate names, in state order.
    pub free_names: Vec<String>,
    /// Recorded times, s (Dopri5: the output grid up to the stop; RK4: every step).
    pub times: Vec<f64>,
    /// Replayed free positions, times × free (rad or m).
    #[serde(skip)]
    pub q: DMatrix<f64>,
    /// Replayed free speeds.
    #[serde(skip)]
    pub u: DMatrix<f64>,
    /// Reference free positions at the same times.
    #[serde(skip)]
    pub q_ref: DMatrix<f64>,
    /// Error metrics.
    pub metrics: ErrorMetrics,
    /// Integrator work.
    #[serde(serialize_with = "ser_stats")]
    pub stats: Stats,
    /// Feedback's share (when feedback is on).
    pub feedback: Option<FeedbackShare>,
}

fn ser_stats<S: serde::Serializer>(s: &Stats, ser: S) -> Result<S::Ok, S::Error> {
    use serde::ser::SerializeStruct;
    let mut st = ser.serialize_struct("Stats", 3)?;
    st.serialize_field("accepted", &s.accepted)?;
    st.serialize_field("rejected", &s.rejected)?;
    st.serialize_field("evaluations", &s.evaluations)?;
    st.end()
}

impl ReplayResult {
    /// The recorded trajectory as a table (SI, radians, `in_degrees = Some(false)`) with
    /// columns `<coordinate>_q`, `<coordinate>_u`, `<coordinate>_q_ref` and
    /// `<coordinate>_error` (= q − q_ref) per free coordinate, for
    /// [`crate::motion::write_table`].
    pub fn to_table(&self, source: &str) -> crate::motion::Table {
        let mut names = Vec::new();
        let mut data = Vec::new();
        for (k, n) in self.free_names.iter().enumerate() {
            names.push(format!("{n}_q"));
            data.push(self.q.column(k).iter().copied().collect());
            names.push(format!("{n}_u"));
            data.push(self.u.column(k).iter().copied().collect());
            names.push(format!("{n}_q_ref"));
            data.push(self.q_ref.column(k).iter().copied().collect());
            names.push(format!("{n}_error"));
            data.push(
                self.q
                    .column(k)
                    .iter()
                    .zip(self.q_ref.column(k).iter())
                    .map(|(a, b)| a - b)
                    .collect(),
            );
        }
        crate::motion::Table {
            source: source.to_string(),
            names,
            time: self.times.clone(),
            data,
            in_degrees: Some(false),
            header: Vec::new(),
            lines: (1..=self.times.len()).collect(),
        }
    }

    /// Time reached, s.
    pub fn t_reached(&self) -> f64 {
        self.times.last().copied().unwrap_or(self.window.0)
    }
    /// The largest error, saturated at the divergence bound when the replay stopped early
    /// (so that replays can be compared; `bound` is the settings' divergence bound).
    pub fn max_error_or(&self, bound: f64) -> f64 {
        if self.status.completed() {
            self.metrics.max
        } else {
            self.metrics.max.max(bound)
        }
    }
}

/// A validated replay set-up for one model: free coordinates, integrator, feedback, bound.
#[derive(Clone, Debug)]
pub struct Replay<'m> {
    model: &'m Model,
    settings: ReplaySettings,
    free: Vec<usize>,
}

impl<'m> Replay<'m> {
    /// Validates `settings` against `model`.
    pub fn new(model: &'m Model, settings: ReplaySettings) -> Result<Self, ReplayError> {
        settings.validate()?;
        let free = settings.free_indices(model)?;
        if let (ReplayIntegrator::Rk4 { h }, Feedback::Spindle { delay_s, .. }) =
            (settings.integrator, settings.feedback)
            && delay_s > 0.0
            && h > delay_s
        {
            return Err(ReplayError::InvalidSetting {
                field: "integrator.h",
                value: h,
                requirement: "with delayed spindle feedback the RK4 step must not exceed feedback.delay_s",
            });
        }
        Ok(Self {
            model,
            settings,
            free,
        })
    }

    /// The model.
    pub fn model(&self) -> &'m Model {
        self.model
    }
    /// The settings.
    pub fn settings(&self) -> &ReplaySettings {
        &self.settings
    }
    /// Model indices of the free coordinates (state order).
    pub fn free(&self) -> &[usize] {
        &self.free
    }
    /// Names of the free coordinates.
    pub fn free_names(&self) -> Vec<String> {
        self.free
            .iter()
            .map(|&i| self.model.coordinates[i].name.clone())
            .collect()
    }
    /// The same set-up with other settings (validated again).
    pub fn with_settings(&self, settings: ReplaySettings) -> Result<Self, ReplayError> {
        Replay::new(self.model, settings)
    }

    /// State `[q_f; u_f]` of the reference at `t`. Fails if the reference does not have the
    /// model's coordinates.
    pub fn reference_state(
        &self,
        reference: &dyn Reference,
        t: f64,
    ) -> Result<Vec<f64>, ReplayError> {
        let n = reference.dimension();
        if n != self.model.nq() {
            return Err(ReplayError::Shape {
                what: "reference motion coordinates (the model's coordinates, model order)".into(),
                expected: self.model.nq(),
                got: n,
            });
        }
        let (mut q, mut u, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.eval(t, &mut q, &mut u, &mut a);
        let nf = self.free.len();
        let mut y = vec![0.0; 2 * nf];
        for (k, &j) in self.free.iter().enumerate() {
            y[k] = q[j];
            y[nf + k] = u[j];
        }
        Ok(y)
    }

    /// State `[q_f; u_f]` of frame `frame` of sampled kinematics, e.g. the seed's initial state
    /// with a finite-difference velocity (pass it to [`Replay::run_from`]).
    pub fn sampled_state(
        &self,
        kin: &super::reference::SampledKinematics,
        frame: usize,
    ) -> Result<Vec<f64>, ReplayError> {
        if kin.q.ncols() != self.model.nq() || kin.u.ncols() != self.model.nq() {
            return Err(ReplayError::Shape {
                what: "sampled kinematics coordinates (the model's coordinates, model order)"
                    .into(),
                expected: self.model.nq(),
                got: kin.q.ncols(),
            });
        }
        if frame >= kin.q.nrows() {
            return Err(ReplayError::Shape {
                what: format!("sampled kinematics frame {frame}: frames available"),
                expected: frame + 1,
                got: kin.q.nrows(),
            });
        }
        let nf = self.free.len();
        let mut y = vec![0.0; 2 * nf];
        for (k, &j) in self.free.iter().enumerate() {
            y[k] = kin.q[(frame, j)];
            y[nf + k] = kin.u[(frame, j)];
        }
        Ok(y)
    }

    pub(crate) fn check_inputs(
        &self,
        reference: &dyn Reference,
        source: &dyn ForceSource,
        t0: f64,
        t_end: f64,
    ) -> Result<(), ReplayError> {
        if reference.dimension() != self.model.nq() {
            return Err(ReplayError::Shape {
                what: "reference motion coordinates (the model's coordinates, model order)".into(),
                expected: self.model.nq(),
                got: reference.dimension(),
            });
        }
        let inside = |what, (lo, hi): (f64, f64)| {
            let tol = 1e-9 * (1.0 + lo.abs().max(hi.abs()));
            if !(t0.is_finite() && t_end.is_finite() && t_end > t0)
                || t0 < lo - tol
                || t_end > hi + tol
            {
                Err(ReplayError::Window {
                    t0,
                    t_end,
                    what,
                    lo,
                    hi,
                })
            } else {
                Ok(())
            }
        };
        inside("the reference motion", reference.span())?;
        if let Some(s) = source.span() {
            inside("the force samples", s)?;
        }
        Ok(())
    }

    /// Replays `source` over `[t0, t_end]` from the reference state at `t0`.
    pub fn run(
        &self,
        reference: &dyn Reference,
        source: &mut dyn ForceSource,
        t0: f64,
        t_end: f64,
    ) -> Result<ReplayResult, ReplayError> {
        self.check_inputs(reference, source, t0, t_end)?;
        let y0 = self.reference_state(reference, t0)?;
        self.run_from(reference, source, t0, t_end, &y0)
    }

    /// Replays `source` over `[t0, t_end]` from the state `y0 = [q_f; u_f]`.
    pub fn run_from(
        &self,
        reference: &dyn Reference,
        source: &mut dyn ForceSource,
        t0: f64,
        t_end: f64,
        y0: &[f64],
    ) -> Result<ReplayResult, ReplayError> {
        self.check_inputs(reference, source, t0, t_end)?;
        let nf = self.free.len();
        if y0.len() != 2 * nf {
            return Err(ReplayError::InitialState {
                message: format!("{} values given", y0.len()),
                expected: 2 * nf,
            });
        }
        if let Some(i) = y0.iter().position(|v| !v.is_finite()) {
            return Err(ReplayError::InitialState {
                message: format!("component {i} is {}", y0[i]),
                expected: 2 * nf,
            });
        }
        let s = &self.settings;
        let mut dynamics = ReplayDynamics::new(self.model, self.free.clone(), s.feedback);
        let delay = match s.feedback {
            Feedback::Spindle { delay_s, .. }
                if delay_s > 0.0 && !self.model.muscles.is_empty() =>
            {
                Some(delay_s)
            }
            _ => None,
        };
        let history = delay.map(|_| RefCell::new(SpindleHistory::new(self.model.muscles.len())));
        let mut recorder = delay.map(|_| {
            (
                ReplayDynamics::new(self.model, self.free.clone(), s.feedback),
                vec![0.0; 2 * self.model.muscles.len()],
                vec![0.0; 2 * nf],
            )
        });
        if let (Some(h), Some((rec, buf, _))) = (&history, recorder.as_mut()) {
            rec.spindle_sample(reference, t0, y0, buf);
            h.borrow_mut().push(t0, buf);
        }
        let mut rows_t: Vec<f64> = Vec::new();
        let mut rows_y: Vec<f64> = Vec::new();
        let mut y = y0.to_vec();
        let (status, stats, mut crossings) = match s.integrator {
            ReplayIntegrator::Dopri5 { rtol, atol } => {
                let mut ds = Dopri5Settings::with_tolerances(rtol, atol);
                ds.max_steps = s.max_steps;
                let mut h_max = source.max_step();
                if let Some(d) = delay {
                    h_max = Some(h_max.map_or(d, |h: f64| h.min(d)));
                }
                ds.h_max = h_max;
                let mut integ = Dopri5::new(2 * nf, ds)?;
                // Output grid.
                let mut grid = uniform_grid(t0, t_end, s.output_interval);
                grid.retain(|&t| t <= t_end);
                let mut out = vec![f64::NAN; grid.len() * 2 * nf];
                let free = &self.free;
                let make_event = |level: f64| {
                    let n = reference.dimension();
                    let mut bufs = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
                    Event::new(move |t: f64, y: &[f64]| {
                        reference.eval(t, &mut bufs.0, &mut bufs.1, &mut bufs.2);
                        let mut e = 0.0f64;
                        for (k, &j) in free.iter().enumerate() {
                            e = e.max((y[k] - bufs.0[j]).abs());
                        }
                        e - level
                    })
                    .direction(Direction::Rising)
                };
                let mut events = [
                    make_event(s.divergence_bound).terminal(),
                    make_event(ONE_DEGREE),
                    make_event(5.0 * ONE_DEGREE),
                ];
                let result = {
                    let mut sampler =
                        GridSampler::new(&grid, 2 * nf, &mut out).expect("sorted output grid");
                    let mut hook = |view: &StepView<'_>| {
                        sampler.on_step(view);
                        if let (Some(h), Some((rec, buf, ys))) = (&history, recorder.as_mut()) {
                            let mut h = h.borrow_mut();
                            for frac in [1.0 / 3.0, 2.0 / 3.0] {
                                let t = view.t_prev + frac * (view.t - view.t_prev);
                                view.dense.eval(t, ys);
                                rec.spindle_sample(reference, t, ys, buf);
                                h.push(t, buf);
                            }
                            rec.spindle_sample(reference, view.t, view.y, buf);
                            h.push(view.t, buf);
                        }
                        StepControl::Continue
                    };
                    let mut system = ReplaySystem {
                        dynamics: &mut dynamics,
                        reference,
                        source: &mut *source,
                        history: history.as_ref(),
                    };
                    integ.integrate(
                        &mut system,
                        Span::new(t0, t_end),
                        &mut y,
                        &mut events,
                        Some(&mut hook),
                    )
                };
                for (k, &t) in grid.iter().enumerate() {
                    let row = &out[k * 2 * nf..(k + 1) * 2 * nf];
                    if row[0].is_nan() {
                        break;
                    }
                    rows_t.push(t);
                    rows_y.extend_from_slice(row);
                }
                let mut crossings = [None, None];
                let e0 = self.max_error(reference, t0, y0);
                for (c, level) in [ONE_DEGREE, 5.0 * ONE_DEGREE].into_iter().enumerate() {
                    if e0 > level {
                        crossings[c] = Some(t0);
                    }
                }
                let (status, stats) = match result {
                    Ok(outcome) => {
                        for e in &outcome.events {
                            if (e.index == 1 || e.index == 2) && crossings[e.index - 1].is_none() {
                                crossings[e.index - 1] = Some(e.t);
                            }
                        }
                        let status = match outcome.stop {
                            StopReason::TerminalEvent { .. } => {
                                if rows_t.last().is_none_or(|&l| outcome.t > l) {
                                    rows_t.push(outcome.t);
                                    rows_y.extend_from_slice(&y);
                                }
                                let coordinate = self.worst_coordinate(reference, outcome.t, &y);
                                ReplayStatus::Diverged {
                                    t: outcome.t,
                                    coordinate,
                                    message: format!(
                                        "left the divergence bound of {:.1}°",
                                        s.divergence_bound.to_degrees()
                                    ),
                                }
                            }
                            _ => ReplayStatus::Completed,
                        };
                        (status, outcome.stats)
                    }
                    Err(e) => (status_from_error(e), Stats::default()),
                };
                (status, stats, crossings)
            }
            ReplayIntegrator::Rk4 { h } => {
                let mut integ = FixedStep::new(FixedMethod::Rk4, 2 * nf);
                let mut system = ReplaySystem {
                    dynamics: &mut dynamics,
                    reference,
                    source: &mut *source,
                    history: history.as_ref(),
                };
                let nsteps = ((t_end - t0) / h).ceil().max(1.0) as usize;
                let mut t = t0;
                rows_t.push(t0);
                rows_y.extend_from_slice(&y);
                let mut status = ReplayStatus::Completed;
                let mut crossings = [None, None];
                let mut prev_err = self.max_error(reference, t0, &y);
                for (c, level) in [ONE_DEGREE, 5.0 * ONE_DEGREE].into_iter().enumerate() {
                    if prev_err > level {
                        crossings[c] = Some(t0);
                    }
                }
                for k in 0..nsteps {
                    if k >= s.max_steps {
                        status = ReplayStatus::StepLimit { t };
                        break;
                    }
                    let t_next = if k + 1 == nsteps {
                        t_end
                    } else {
                        t0 + (k + 1) as f64 * h
                    };
                    if let Err(e) = integ.step(&mut system, t, &mut y, t_next - t) {
                        status = status_from_error(e);
                        break;
                    }
                    let err = self.max_error(reference, t_next, &y);
                    for (c, level) in [ONE_DEGREE, 5.0 * ONE_DEGREE].into_iter().enumerate() {
                        if crossings[c].is_none() && err > level {
                            let w = (level - prev_err) / (err - prev_err);
                            crossings[c] = Some(t + w.clamp(0.0, 1.0) * (t_next - t));
                        }
                    }
                    prev_err = err;
                    t = t_next;
                    rows_t.push(t);
                    rows_y.extend_from_slice(&y);
                    if let (Some(hist), Some((rec, buf, _))) = (&history, recorder.as_mut()) {
                        rec.spindle_sample(reference, t, &y, buf);
                        hist.borrow_mut().push(t, buf);
                    }
                    if err > s.divergence_bound {
                        status = ReplayStatus::Diverged {
                            t,
                            coordinate: self.worst_coordinate(reference, t, &y),
                            message: format!(
                                "left the divergence bound of {:.1}°",
                                s.divergence_bound.to_degrees()
                            ),
                        };
                        break;
                    }
                }
                (status, integ.stats(), crossings)
            }
        };
        // Recorded trajectory and metrics.
        let nr = rows_t.len();
        let q = DMatrix::from_fn(nr, nf, |r, k| rows_y[r * 2 * nf + k]);
        let u = DMatrix::from_fn(nr, nf, |r, k| rows_y[r * 2 * nf + nf + k]);
        let n = reference.dimension();
        let (mut qr, mut ur, mut ar) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        let mut q_ref = DMatrix::zeros(nr, nf);
        for (r, &t) in rows_t.iter().enumerate() {
            reference.eval(t, &mut qr, &mut ur, &mut ar);
            for (k, &j) in self.free.iter().enumerate() {
                q_ref[(r, k)] = qr[j];
            }
        }
        let metrics = error_metrics(&q, &q_ref, &mut crossings);
        // Feedback share, from the dynamics at the recorded states.
        let feedback = if s.feedback == Feedback::None || nr == 0 {
            None
        } else {
            let mut d = vec![0.0; 2 * nf];
            let (mut sum_fb, mut sum_open) = (0.0, 0.0);
            let (mut m_fb, mut m_open) = (0.0, 0.0);
            let mut rms_fb = vec![0.0; nf];
            let mut rms_open = vec![0.0; nf];
            let h = history.as_ref().map(|h| h.borrow());
            let mut used = 0usize;
            for r in 0..nr {
                let yr = &rows_y[r * 2 * nf..(r + 1) * 2 * nf];
                if dynamics
                    .eval(rows_t[r], yr, &mut d, reference, source, h.as_deref())
                    .is_err()
                {
                    continue;
                }
                used += 1;
                for (k, &j) in self.free.iter().enumerate() {
                    let (o, f) = (dynamics.tau_open[j], dynamics.tau_fb[j]);
                    sum_fb += f.abs();
                    sum_open += o.abs();
                    rms_fb[k] += f * f;
                    rms_open[k] += o * o;
                }
                for (m, &df) in dynamics.muscle_fb.iter().enumerate() {
                    m_fb += df.abs();
                    m_open += dynamics.buffers.muscles[m].abs();
                }
            }
            let used = used.max(1) as f64;
            rms_fb.iter_mut().for_each(|v| *v = (*v / used).sqrt());
            rms_open.iter_mut().for_each(|v| *v = (*v / used).sqrt());
            let share = |a: f64, b: f64| if a + b > 0.0 { a / (a + b) } else { 0.0 };
            Some(FeedbackShare {
                joint_share: share(sum_fb, sum_open),
                rms_feedback: rms_fb,
                rms_open,
                muscle_share: matches!(s.feedback, Feedback::Spindle { .. })
                    .then(|| share(m_fb, m_open)),
            })
        };
        Ok(ReplayResult {
            status,
            window: (t0, t_end),
            free_names: self.free_names(),
            times: rows_t,
            q,
            u,
            q_ref,
            metrics,
            stats,
            feedback,
        })
    }

    fn max_error(&self, reference: &dyn Reference, t: f64, y: &[f64]) -> f64 {
        let n = reference.dimension();
        let (mut q, mut u, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.eval(t, &mut q, &mut u, &mut a);
        let mut e = 0.0f64;
        for (k, &j) in self.free.iter().enumerate() {
            let d = (y[k] - q[j]).abs();
            e = if d.is_nan() { f64::INFINITY } else { e.max(d) };
        }
        e
    }

    fn worst_coordinate(&self, reference: &dyn Reference, t: f64, y: &[f64]) -> Option<String> {
        let n = reference.dimension();
        let (mut q, mut u, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
        reference.eval(t, &mut q, &mut u, &mut a);
        let mut best: Option<(usize, f64)> = None;
        for (k, &j) in self.free.iter().enumerate() {
            let d = (y[k] - q[j]).abs();
            if best.is_none_or(|(_, b)| d > b) {
                best = Some((j, d));
            }
        }
        best.map(|(j, _)| self.model.coordinates[j].name.clone())
    }
}

/// How an integrator error ends a replay (shared by the force- and muscle-driven replays).
pub(crate) fn status_from_error(e: IntegratorError) -> ReplayStatus {
    match e {
        IntegratorError::MaxSteps { t, .. } => ReplayStatus::StepLimit { t },
        IntegratorError::Rhs { t, message } => ReplayStatus::Failed { t, message },
        IntegratorError::NonFinite { t, .. } | IntegratorError::StepSizeUnderflow { t, .. } => {
            ReplayStatus::Diverged {
                t,
                coordinate: None,
                message: e.to_string(),
            }
        }
        other => ReplayStatus::Failed {
            t: f64::NAN,
            message: other.to_string(),
        },
    }
}
