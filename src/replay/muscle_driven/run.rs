//! The muscle-driven replay's set-up, integration and record.

use std::cell::RefCell;

use super::dynamics::{Layout, MuscleDynamics, MuscleSystem};
use super::{DriveBuffers, MuscleDrive, MuscleFeedback};
use crate::model::Model;
use crate::muscle::virtual_muscle::VirtualMuscle;
use crate::replay::engine::status_from_error;
use crate::replay::error::ReplayError;
use crate::replay::integrator::{
    AcceptedStep, AdaptiveSettings, DelayIntegrator, DelayMethod, DelayRodas4, Delayed,
    DenseHistory, IntegratorError, Span, StepControl, uniform_grid,
};
use crate::replay::metrics::{crossings_from_records, error_metrics};
use crate::replay::reference::Reference;
use crate::replay::settings::{FreeCoordinates, ReplaySettings};
use crate::replay::{ReplayResult, ReplayStatus, Stats};
use nalgebra::DMatrix;

/// The step hook of [`DelayRun::integrate`]: the end of an accepted step and its dense output
/// `(t, y(t) into out)`.
type OnStep<'a> = dyn FnMut(f64, &dyn Fn(f64, &mut [f64])) -> StepControl + 'a;

/// The step limits, span and delay history of one muscle-driven integration, whichever its
/// method.
struct DelayRun<'r> {
    max_steps: usize,
    h_max: Option<f64>,
    span: Span,
    history: &'r RefCell<DenseHistory>,
}

impl DelayRun<'_> {
    /// The settings of either method: these tolerances and step limits, the method's
    /// defaults otherwise.
    fn settings<const P: u32>(&self, rtol: f64, atol: f64) -> AdaptiveSettings<P>
    where
        AdaptiveSettings<P>: Default,
    {
        AdaptiveSettings {
            max_steps: self.max_steps,
            h_max: self.h_max,
            ..AdaptiveSettings::with_tolerances(rtol, atol)
        }
    }

    /// Integrates `system` over the span from `y` with `integrator`, calling `on_step(t,
    /// dense output)` after each accepted step.
    fn integrate<const P: u32, const M: usize, W: DelayMethod<P, M>>(
        &self,
        integrator: &mut Delayed<P, W>,
        system: &mut MuscleSystem<'_, '_, '_>,
        y: &mut [f64],
        on_step: &mut OnStep<'_>,
    ) -> Result<W::Outcome, IntegratorError> {
        let mut hook = |v: &AcceptedStep<'_, M>| on_step(v.t, &|t, out| v.dense.eval(t, out));
        integrator.integrate(system, self.span, y, self.history, Some(&mut hook))
    }
}

/// The integrator of a muscle-driven replay.
#[derive(Clone, Copy, Debug, PartialEq, serde::Serialize)]
pub enum MuscleIntegrator {
    /// Dormand–Prince 5(4) with the delay history ([`DelayIntegrator`]): for rigid tendons,
    /// whose muscle states (activation, tens of ms) are not stiff.
    Dopri5 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
    /// RODAS4 with the delay history ([`DelayRodas4`]): for compliant (stiff) tendons.
    Rodas4 {
        /// Relative tolerance.
        rtol: f64,
        /// Absolute tolerance.
        atol: f64,
    },
}

impl Default for MuscleIntegrator {
    /// `Dopri5 { rtol: 1e-8, atol: 1e-10 }`, the force-driven replay's default.
    fn default() -> Self {
        MuscleIntegrator::Dopri5 {
            rtol: 1e-8,
            atol: 1e-10,
        }
    }
}

/// Settings of a muscle-driven replay (defaults as [`ReplaySettings`]'s).
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleReplaySettings {
    /// Free coordinates (default all unlocked).
    pub free: FreeCoordinates,
    /// Integrator (default Dopri5, rtol 1e-8, atol 1e-10).
    pub integrator: MuscleIntegrator,
    /// Divergence bound, rad (default 30°).
    pub divergence_bound: f64,
    /// Most integrator steps (default 200 000).
    pub max_steps: usize,
    /// Interval of the record, s (default 1 ms).
    pub output_interval: f64,
}

impl Default for MuscleReplaySettings {
    fn default() -> Self {
        let r = ReplaySettings::default();
        Self {
            free: r.free,
            integrator: MuscleIntegrator::default(),
            divergence_bound: r.divergence_bound,
            max_steps: r.max_steps,
            output_interval: r.output_interval,
        }
    }
}

/// A muscle-driven replay: the skeleton part as [`ReplayResult`], plus the muscles' record
/// (times × muscles) at the same times.
#[derive(Clone, Debug)]
pub struct MuscleReplayResult {
    /// Status, trajectory, joint-angle metrics, integrator steps.
    pub replay: ReplayResult,
    /// Muscle tensions, N.
    pub force: DMatrix<f64>,
    /// The drive's target (recruited) forces, N.
    pub target_force: DMatrix<f64>,
    /// Activation `Σ w·Af`.
    pub activation: DMatrix<f64>,
    /// Total neural input (feedforward plus feedback, clamped at 0), f0.5.
    pub input: DMatrix<f64>,
    /// Feedforward input, f0.5.
    pub feedforward: DMatrix<f64>,
    /// Afferent rates along the replay, times × channels, imp/s.
    pub rates: DMatrix<f64>,
    /// Channel names `<muscle>:<afferent>`.
    pub channel_names: Vec<String>,
    /// Per recorded time, whether some muscle was overloaded (inverse outside its range).
    pub overloaded: Vec<bool>,
    /// Per recorded time and muscle, whether it was overloaded.
    pub overloaded_muscle: DMatrix<bool>,
    /// `Σ|u_fb| / (Σ u_ff + Σ|u_fb|)` over muscles and recorded times (0 without feedback).
    pub feedback_share: f64,
}

impl MuscleReplayResult {
    /// Number of recorded frames with an overloaded muscle.
    pub fn overloaded_frames(&self) -> usize {
        self.overloaded.iter().filter(|&&o| o).count()
    }
}

/// A validated muscle-driven replay set-up.
pub struct MuscleReplay<'m> {
    model: &'m Model,
    muscles: Vec<VirtualMuscle>,
    feedback: Option<MuscleFeedback>,
    settings: MuscleReplaySettings,
    free: Vec<usize>,
}

impl<'m> MuscleReplay<'m> {
    /// Validates: one Virtual Muscle per model muscle (model order, same names), settings in
    /// range, free coordinates known.
    pub fn new(
        model: &'m Model,
        muscles: Vec<VirtualMuscle>,
        feedback: Option<MuscleFeedback>,
        settings: MuscleReplaySettings,
    ) -> Result<Self, ReplayError> {
        let base = ReplaySettings {
            free: settings.free.clone(),
            divergence_bound: settings.divergence_bound,
            max_steps: settings.max_steps,
            output_interval: settings.output_interval,
            ..ReplaySettings::default()
        };
        base.validate()?;
        let free = base.free_indices(model)?;
        if muscles.len() != model.muscles.len() {
            return Err(ReplayError::Shape {
                what: "Virtual Muscles (one per model muscle, model order)".into(),
                expected: model.muscles.len(),
                got: muscles.len(),
            });
        }
        for (vm, m) in muscles.iter().zip(&model.muscles) {
            if vm.mtu().name != m.name {
                return Err(ReplayError::MuscleModel {
                    muscle: m.name.clone(),
                    message: format!(
                        "its Virtual Muscle is named '{}': give them in model order",
                        vm.mtu().name
                    ),
                });
            }
        }
        let (rtol, atol) = match settings.integrator {
            MuscleIntegrator::Dopri5 { rtol, atol } | MuscleIntegrator::Rodas4 { rtol, atol } => {
                (rtol, atol)
            }
        };
        if !(rtol.is_finite() && rtol >= 10.0 * f64::EPSILON && atol.is_finite() && atol >= 0.0) {
            return Err(ReplayError::InvalidSetting {
                field: "integrator.rtol/atol",
                value: rtol,
                requirement: "rtol must be finite and ≥ 2.2e-15, atol finite and ≥ 0",
            });
        }
        Ok(Self {
            model,
            muscles,
            feedback,
            settings,
            free,
        })
    }

    /// The Virtual Muscles, model order.
    pub fn muscles(&self) -> &[VirtualMuscle] {
        &self.muscles
    }

    /// The feedback, if any.
    pub fn feedback(&self) -> Option<&MuscleFeedback> {
        self.feedback.as_ref()
    }

    /// Free coordinate names, state order.
    pub fn free_names(&self) -> Vec<String> {
        self.free
            .iter()
            .map(|&i| self.model.coordinates[i].name.clone())
            .collect()
    }

    /// Replays `drive` over `[t0, t_end]` from the reference state at `t0`, the muscles in the
    /// states the drive asks for there.
    pub fn run(
        &self,
        reference: &dyn Reference,
        drive: &mut dyn MuscleDrive,
        t0: f64,
        t_end: f64,
    ) -> Result<MuscleReplayResult, ReplayError> {
        let (lo, hi) = reference.span();
        if !(t0.is_finite() && t_end > t0 && t0 >= lo - 1e-9 && t_end <= hi + 1e-9) {
            return Err(ReplayError::Window {
                t0,
                t_end,
                what: "the reference motion",
                lo,
                hi,
            });
        }
        let s = &self.settings;
        let model = self.model;
        let nm = model.muscles.len();
        let nf = self.free.len();
        let fb = self.feedback.as_ref();
        let max_step = drive.max_step();
        let drive = RefCell::new(drive);
        let mut dynamics = MuscleDynamics::new(model, &self.muscles, fb, self.free.clone(), t0);
        let mut recorder = MuscleDynamics::new(model, &self.muscles, fb, self.free.clone(), t0);
        let lay: Layout = dynamics.layout.clone();
        let n = lay.n;
        // Initial state.
        let mut y = vec![0.0; n];
        {
            let nq = reference.dimension();
            let (mut q, mut u, mut a) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
            reference.eval(t0, &mut q, &mut u, &mut a);
            for (k, &j) in self.free.iter().enumerate() {
                y[k] = q[j];
                y[nf + k] = u[j];
            }
        }
        dynamics
            .initial_state(t0, &mut y, reference, &drive)
            .map_err(|message| ReplayError::InitialState {
                message,
                expected: n,
            })?;
        let delays: Vec<f64> = fb
            .map(|f| {
                f.settings
                    .loops
                    .iter()
                    .map(|l| l.delay)
                    .filter(|&d| d > 0.0)
                    .collect()
            })
            .unwrap_or_default();
        let horizon = 2.0 * delays.iter().copied().fold(0.0, f64::max) + 1e-3;
        let history = RefCell::new(DenseHistory::new(t0, &y, horizon));
        // Output grid.
        let grid = uniform_grid(t0, t_end, s.output_interval);
        let nch = fb.map_or(0, |f| f.bank.channels.len());
        let width = 2 * nf + 7 * nm + nch;
        let mut rows: Vec<f64> = Vec::with_capacity(grid.len() * width);
        let mut times: Vec<f64> = Vec::with_capacity(grid.len());
        let nq = reference.dimension();
        let mut bufs = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let mut yk = vec![0.0; n];
        let mut dk = vec![0.0; n];
        let mut next = 0usize;
        let mut diverged: Option<(f64, String)> = None;
        let mut record_error: Option<String> = None;
        let free = &self.free;
        // Records the grid times up to `t` from the dense output `eval`; false to stop.
        let mut record = |t: f64,
                          eval: &dyn Fn(f64, &mut [f64]),
                          recorder: &mut MuscleDynamics<'_>,
                          hist: &DenseHistory|
         -> bool {
            while next < grid.len() && grid[next] <= t + 1e-12 {
                let tk = grid[next];
                eval(tk, &mut yk);
                if let Err(e) = recorder.eval(tk, &yk, &mut dk, reference, &drive, Some(hist)) {
                    record_error = Some(e);
                    return false;
                }
                times.push(tk);
                rows.extend_from_slice(&yk[..2 * nf]);
                let d: &DriveBuffers = recorder.drive();
                rows.extend_from_slice(&recorder.forces);
                rows.extend_from_slice(&d.target_force);
                rows.extend(recorder.outputs.iter().map(|o| o.activation));
                rows.extend_from_slice(&recorder.input);
                rows.extend_from_slice(&d.neural);
                rows.extend_from_slice(&recorder.input_fb);
                rows.extend(d.overloaded.iter().map(|&o| if o { 1.0 } else { 0.0 }));
                rows.extend_from_slice(&recorder.rates);
                next += 1;
                reference.eval(tk, &mut bufs.0, &mut bufs.1, &mut bufs.2);
                let mut worst: Option<(usize, f64)> = None;
                for (k, &j) in free.iter().enumerate() {
                    let e = (yk[k] - bufs.0[j]).abs();
                    let e = if e.is_nan() { f64::INFINITY } else { e };
                    if worst.is_none_or(|(_, w)| e > w) {
                        worst = Some((j, e));
                    }
                }
                if let Some((j, e)) = worst
                    && e > s.divergence_bound
                {
                    diverged = Some((tk, model.coordinates[j].name.clone()));
                    return false;
                }
            }
            true
        };
        // The step hook of either method: record the grid times the step covers, from its
        // dense output.
        let mut on_step = |t: f64, eval: &dyn Fn(f64, &mut [f64])| {
            if record(t, eval, &mut recorder, &history.borrow()) {
                StepControl::Continue
            } else {
                StepControl::Stop
            }
        };
        let mut system = MuscleSystem {
            dynamics: &mut dynamics,
            reference,
            drive: &drive,
            history: &history,
        };
        let run = DelayRun {
            max_steps: s.max_steps,
            h_max: max_step,
            span: Span::new(t0, t_end),
            history: &history,
        };
        let result: Result<Stats, IntegratorError> = match s.integrator {
            MuscleIntegrator::Dopri5 { rtol, atol } => {
                let mut integrator = DelayIntegrator::new(n, run.settings(rtol, atol), &delays)?;
                run.integrate(&mut integrator, &mut system, &mut y, &mut on_step)
                    .map(|o| o.stats)
            }
            MuscleIntegrator::Rodas4 { rtol, atol } => {
                let mut integrator = DelayRodas4::new(n, run.settings(rtol, atol), &delays)?;
                run.integrate(&mut integrator, &mut system, &mut y, &mut on_step)
                    .map(|o| o.stats.steps)
            }
        };
        let (status, stats) = match (result, diverged, record_error) {
            (_, Some((t, c)), _) => (
                ReplayStatus::Diverged {
                    t,
                    coordinate: Some(c),
                    message: format!(
                        "left the divergence bound of {:.1}°",
                        s.divergence_bound.to_degrees()
                    ),
                },
                Stats::default(),
            ),
            (_, None, Some(message)) => (
                ReplayStatus::Failed {
                    t: times.last().copied().unwrap_or(t0),
                    message,
                },
                Stats::default(),
            ),
            (Ok(stats), None, None) => (ReplayStatus::Completed, stats),
            (Err(e), None, None) => (status_from_error(e), Stats::default()),
        };
        // Assemble.
        let nr = times.len();
        let col = |r: usize, c: usize| rows[r * width + c];
        let q = DMatrix::from_fn(nr, nf, &col);
        let u = DMatrix::from_fn(nr, nf, |r, k| col(r, nf + k));
        let block = |b: usize| DMatrix::from_fn(nr, nm, |r, m| col(r, 2 * nf + b * nm + m));
        let force = block(0);
        let target_force = block(1);
        let activation = block(2);
        let input = block(3);
        let feedforward = block(4);
        let input_fb = block(5);
        let overloaded_muscle = block(6).map(|v| v > 0.5);
        let rates = DMatrix::from_fn(nr, nch, |r, c| col(r, 2 * nf + 7 * nm + c));
        let overloaded = (0..nr)
            .map(|r| overloaded_muscle.row(r).iter().any(|&o| o))
            .collect();
        let (mut qr, mut ur, mut ar) = (vec![0.0; nq], vec![0.0; nq], vec![0.0; nq]);
        let mut q_ref = DMatrix::zeros(nr, nf);
        for (r, &t) in times.iter().enumerate() {
            reference.eval(t, &mut qr, &mut ur, &mut ar);
            for (k, &j) in self.free.iter().enumerate() {
                q_ref[(r, k)] = qr[j];
            }
        }
        let mut crossings = crossings_from_records(&times, &q, &q_ref);
        let metrics = error_metrics(&q, &q_ref, &mut crossings);
        let sum_fb: f64 = input_fb.iter().map(|v| v.abs()).sum();
        let sum_ff: f64 = feedforward.iter().map(|v| v.abs()).sum();
        let feedback_share = if sum_fb + sum_ff > 0.0 {
            sum_fb / (sum_fb + sum_ff)
        } else {
            0.0
        };
        let channel_names = fb
            .map(|f| {
                f.bank
                    .channels
                    .iter()
                    .map(|c| format!("{}:{}", model.muscles[c.muscle].name, c.kind.name()))
                    .collect()
            })
            .unwrap_or_default();
        Ok(MuscleReplayResult {
            replay: ReplayResult {
                status,
                window: (t0, t_end),
                free_names: self.free_names(),
                times,
                q,
                u,
                q_ref,
                metrics,
                stats,
                feedback: None,
            },
            force,
            target_force,
            activation,
            input,
            feedforward,
            rates,
            channel_names,
            overloaded,
            overloaded_muscle,
            feedback_share,
        })
    }
}
