//! The forward-replay sweep of a setup (`recruit replay`; README, "Forward replay: why the seed's replay drifted"): re-solve the setup's
//! recruitment at N samples, interpolate the forces, replay them with the setup's balanced
//! coordinates free and everything else prescribed from the measured motion, over every
//! combination of sample count × interpolation × integrator tolerance × feedback × derivative
//! source × criterion; then diagnose one representative run (growth rate, perturbation test,
//! between-sample residuals, counterfactuals, verdict) and find the smallest PD gain that holds
//! the replay within 1°.
//!
//! Forces of the replay: recruited muscle tensions (active + passive) applied along the muscle
//! paths at the replayed posture, recruited actuator outputs through their generalized-force
//! columns. `continuous` re-solves the recruitment at each instant the integrator asks for
//! (kinematics from the motion's spline, inverse dynamics and the setup's recruitment at `t`)
//! with the solve's own frame assembler, [`recruitment_frame`].
//!
//! Sign conventions as everywhere: errors are replayed minus measured angles; degrees only in
//! the output tables and plots.

use super::PipelineError;
use super::inputs::Loads;
use super::resolved::{ResolvedSetup, resolve_setup, sample_times};
use super::solve::solve_resolved;
use crate::dynamics::{forward_kinematics, rnea};
use crate::model::{CoordinateKind, Model};
use crate::motion::SmoothKinematics;
use crate::recruit::{Criterion, Frame, RecruitProblem, RecruitWorkspace, Recruiter, solve_trial};
use crate::replay::{
    Cause, Derivatives, Diagnosis, DiagnosisOptions, Feedback, ForceBuffers, ForceError,
    ForceSource, FreeCoordinates, Interpolation, PdSearch, ReferenceState, Replay,
    ReplayIntegrator, ReplayResult, ReplaySettings, ReplayStatus, ReplaySummary, SampledForces,
    diagnose, sample_kinematics, smallest_pd_scale, uniform_times,
};
use crate::report::{Figure, Panel, RefLine, Series};
use crate::setup::Setup;
use crate::trial::{FrameWorkspace, recruitment_frame};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::collections::HashMap;
use std::fmt::Write as _;
use std::path::{Path, PathBuf};
use std::time::Instant;

mod diagnose;
mod drive_table;
mod error;
mod feedback_figures;
mod feedback_study;
mod feedback_write;
mod figures;
mod muscle_drive;
mod muscle_run;
mod options;
mod recruitment;
mod report;
mod runs;
mod write;

use diagnose::*;
pub use diagnose::{PdCure, SweepDiagnosis};
pub use drive_table::{DRIVE_TABLE_STEP, DriveTable, TabulatedDrive};
pub use error::SweepError;
pub use feedback_study::{
    FeedbackStudy, FeedbackStudyOptions, ScaleAnswer, StudyRun, afferents_label, default_gain,
    default_table, parse_afferents, planned_runs, run_feedback_study, run_feedback_study_with,
};
pub use feedback_write::write_feedback_study;
pub use muscle_drive::{InvertedDrive, MAX_INPUT, OFF_ACTIVATION, STENCIL_STEP};
pub use muscle_run::{MuscleContext, MuscleDriveMode, MuscleRunOptions};
use options::*;
pub use options::{
    FeedbackMode, ForceMode, ReplayOptions, RunSpec, criterion_name, derivatives_name,
};
pub use recruitment::ContinuousRecruitment;
use recruitment::*;
use runs::*;
pub use write::write_replay_outputs;

/// The outcome of one run.
#[derive(Clone, Debug)]
pub struct RunOutcome {
    /// What was run.
    pub spec: RunSpec,
    /// The replay, or why it could not run (e.g. the recruitment failed).
    pub result: Result<ReplayResult, SweepError>,
    /// PD scale used (pd runs).
    pub pd_scale: Option<f64>,
    /// Wall time, s (including the PD search).
    pub wall_s: f64,
}

/// The sweep.
#[derive(Clone, Debug)]
pub struct SweepResult {
    /// Setup name.
    pub setup_name: String,
    /// Model name.
    pub model_name: String,
    /// Window, s.
    pub window: (f64, f64),
    /// Free coordinates.
    pub free_names: Vec<String>,
    /// Per free coordinate: rotational (errors reported in degrees) or translational (m).
    pub free_rotational: Vec<bool>,
    /// Runs, in sweep order.
    pub runs: Vec<RunOutcome>,
    /// The diagnosis (when asked for and a representative run exists), or why not.
    pub diagnosis: Option<Result<SweepDiagnosis, SweepError>>,
    /// Measured free-coordinate angles at 1 ms (times, then one column per free coordinate),
    /// for plots.
    pub measured: (Vec<f64>, Vec<Vec<f64>>),
    /// Messages (skipped runs, failed recruitments).
    pub messages: Vec<String>,
    /// Wall times, s: total, recruitment solves, replays, diagnosis.
    pub timing: [f64; 4],
}

/// The setup resolved for replays, with the free coordinates.
struct Context {
    resolved: ResolvedSetup,
    free_names: Vec<String>,
}

impl Context {
    fn model(&self) -> &Model {
        &self.resolved.model
    }
    fn reference(&self) -> &SmoothKinematics {
        &self.resolved.motion.smooth
    }
    fn window(&self) -> (f64, f64) {
        self.resolved.window
    }
    /// Whether each free coordinate is rotational (errors in degrees) or translational (m).
    fn rotational(&self) -> Vec<bool> {
        let m = self.model();
        self.free_names
            .iter()
            .map(|n| {
                m.coordinate_index(n)
                    .is_some_and(|i| m.coordinates[i].kind == CoordinateKind::Rotational)
            })
            .collect()
    }
}

fn context(setup: &Setup, free: Option<&[String]>) -> Result<Context, PipelineError> {
    let resolved = resolve_setup(setup)?;
    let model = &resolved.model;
    let free_names: Vec<String> = match free {
        Some(f) => f.to_vec(),
        None => resolved
            .balanced
            .iter()
            .map(|&c| model.coordinates[c].name.clone())
            .collect(),
    };
    if free_names.is_empty() {
        return Err(input(format!(
            "{}: no free coordinates for the replay (give --free or [recruitment] coordinates)",
            setup.path.display()
        )));
    }
    for n in &free_names {
        let Some(i) = model.coordinate_index(n) else {
            return Err(input(format!(
                "replay: free coordinate '{n}' is not a coordinate of model '{}' (its coordinates: {}); fix --free or the setup's [recruitment] coordinates",
                model.name,
                model.coordinate_names().join(", ")
            )));
        };
        if let Some(v) = setup.fixed.get(n) {
            return Err(input(format!(
                "replay: free coordinate '{n}' is not in the motion {}: the setup fixes it at {v} ([motion] fixed), so there is no measured angle to replay against; free only measured coordinates",
                setup.motion_file.display()
            )));
        }
        if model.coordinates[i].locked {
            return Err(input(format!(
                "replay: free coordinate '{n}' is locked in model '{}'; free only unlocked coordinates",
                model.name
            )));
        }
    }
    Ok(Context {
        resolved,
        free_names,
    })
}

/// Runs the sweep on `setup` (see the module docs).
pub fn run_replay_sweep(setup: &Setup, opts: &ReplayOptions) -> Result<SweepResult, PipelineError> {
    let start = Instant::now();
    opts.validate()?;
    let ctx = context(setup, opts.free.as_deref())?;
    let criteria: Vec<(String, Criterion)> = if opts.criteria.is_empty() {
        vec![(criterion_name(&setup.criterion), setup.criterion)]
    } else {
        opts.criteria.clone()
    };
    let mut messages = Vec::new();
    // Recruitment at the sample counts.
    let t_solve = Instant::now();
    let sampled_modes = opts.forces.iter().any(|f| *f != ForceMode::Continuous);
    let mut keys: Vec<SolveKey> = Vec::new();
    if sampled_modes {
        for &n in &opts.samples {
            for &d in &opts.derivatives {
                for c in 0..criteria.len() {
                    keys.push((n, fd(d), c));
                }
            }
        }
    }
    let solved: Vec<(SolveKey, Result<SampledForces, SweepError>)> = keys
        .par_iter()
        .map(|&(n, d, c)| {
            let dv = if d {
                Derivatives::FiniteDifference
            } else {
                Derivatives::Spline
            };
            let r = recruit_sampled(&ctx, n, dv, criteria[c].1).and_then(|r| r.forces(ctx.model()));
            ((n, d, c), r)
        })
        .collect();
    for ((n, d, c), r) in &solved {
        if let Err(e) = r {
            messages.push(format!(
                "N = {n}, {} derivatives, {}: {e}; its replays are skipped",
                if *d { "fd" } else { "spline" },
                criteria[*c].0
            ));
        }
    }
    let sampled: HashMap<SolveKey, Result<SampledForces, SweepError>> =
        solved.into_iter().collect();
    let continuous: Vec<Result<Recruiter, SweepError>> = criteria
        .iter()
        .map(|(label, c)| {
            if opts.forces.contains(&ForceMode::Continuous) || opts.diagnose {
                continuous_recruiter(&ctx, *c).map_err(|e| SweepError::ContinuousSetup {
                    criterion: label.clone(),
                    source: Box::new(e),
                })
            } else {
                Err(SweepError::NotRequested)
            }
        })
        .collect();
    for r in &continuous {
        if let Err(e) = r
            && opts.forces.contains(&ForceMode::Continuous)
        {
            messages.push(format!("{e}; continuous replays are skipped"));
        }
    }
    let t_solve = t_solve.elapsed().as_secs_f64();
    // The runs.
    let mut specs = Vec::new();
    for (ci, (clabel, _)) in criteria.iter().enumerate() {
        for &fm in &opts.forces {
            for &rtol in &opts.rtols {
                for &fb in &opts.feedback {
                    match fm {
                        ForceMode::Continuous => specs.push(RunSpec {
                            samples: None,
                            forces: fm,
                            rtol,
                            feedback: fb,
                            derivatives: Derivatives::Spline,
                            criterion: clabel.clone(),
                            criterion_index: ci,
                        }),
                        ForceMode::Sampled(_) => {
                            for &n in &opts.samples {
                                for &d in &opts.derivatives {
                                    specs.push(RunSpec {
                                        samples: Some(n),
                                        forces: fm,
                                        rtol,
                                        feedback: fb,
                                        derivatives: d,
                                        criterion: clabel.clone(),
                                        criterion_index: ci,
                                    });
                                }
                            }
                        }
                    }
                }
            }
        }
    }
    if let Some(label) = &opts.diagnose_run
        && !specs.iter().any(|s| &s.label() == label)
    {
        return Err(input(format!(
            "replay: the run '{label}' to diagnose (--diagnose-run) is not in the sweep; its runs: {}",
            specs
                .iter()
                .map(RunSpec::label)
                .collect::<Vec<_>>()
                .join(", ")
        )));
    }
    // Slowest first (continuous, pd searches), so the parallel tail is short.
    let cost = |s: &RunSpec| {
        let mut c = if s.forces == ForceMode::Continuous {
            20.0
        } else {
            1.0
        };
        if s.feedback == FeedbackMode::Pd {
            c *= 15.0;
        }
        c * s.rtol.log10().abs().max(1.0)
    };
    let mut order: Vec<usize> = (0..specs.len()).collect();
    order.sort_by(|&a, &b| cost(&specs[b]).total_cmp(&cost(&specs[a])));
    let t_replay = Instant::now();
    let bar = if opts.progress {
        let b = indicatif::ProgressBar::new(specs.len() as u64);
        if let Ok(style) = indicatif::ProgressStyle::with_template(
            "replays {bar:40} {pos}/{len} [{elapsed_precise} < {eta_precise}] {msg}",
        ) {
            b.set_style(style);
        }
        b
    } else {
        indicatif::ProgressBar::hidden()
    };
    let mut outcomes: Vec<(usize, RunOutcome)> = {
        use indicatif::ParallelProgressIterator;
        order
            .par_iter()
            .progress_with(bar.clone())
            .map(|&i| (i, run_one(&ctx, &specs[i], &sampled, &continuous, opts)))
            .collect()
    };
    bar.finish_and_clear();
    outcomes.sort_by_key(|(i, _)| *i);
    let runs: Vec<RunOutcome> = outcomes.into_iter().map(|(_, o)| o).collect();
    let t_replay = t_replay.elapsed().as_secs_f64();
    // Diagnosis.
    let t_diag = Instant::now();
    let diagnosis = if opts.diagnose {
        Some(diagnose_representative(
            &ctx,
            opts,
            &criteria,
            &sampled,
            &continuous,
            &runs,
        ))
    } else {
        None
    };
    if let Some(Err(e)) = &diagnosis {
        messages.push(format!("no diagnosis: {e}"));
    }
    let t_diag = t_diag.elapsed().as_secs_f64();
    // Measured angles at 1 ms.
    let (t0, t1) = ctx.window();
    let steps = ((t1 - t0) / 1e-3).ceil() as usize;
    let mt: Vec<f64> = (0..=steps)
        .map(|k| (t0 + k as f64 * 1e-3).min(t1))
        .collect();
    let n = ctx.model().nq();
    let (mut q, mut u, mut a) = (vec![0.0; n], vec![0.0; n], vec![0.0; n]);
    let idx: Vec<usize> = ctx
        .free_names
        .iter()
        .filter_map(|c| ctx.model().coordinate_index(c))
        .collect();
    let mut cols = vec![Vec::with_capacity(mt.len()); idx.len()];
    for &t in &mt {
        ctx.reference().eval_into(t, &mut q, &mut u, &mut a);
        for (k, &j) in idx.iter().enumerate() {
            cols[k].push(q[j]);
        }
    }
    Ok(SweepResult {
        setup_name: setup.name.clone(),
        model_name: ctx.model().name.clone(),
        window: ctx.window(),
        free_names: ctx.free_names.clone(),
        free_rotational: ctx.rotational(),
        runs,
        diagnosis,
        measured: (mt, cols),
        messages,
        timing: [start.elapsed().as_secs_f64(), t_solve, t_replay, t_diag],
    })
}
