//! Solving a setup: inverse dynamics over the setup's window, muscle recruitment at every
//! sample, and joint reaction forces from Newton–Euler with the recruited forces applied.

use super::PipelineError;
use super::inputs::loads_per_frame;
use super::resolved::{ResolvedSetup, resolve_setup};
use crate::dynamics::{ExternalLoad, Workspace};
use crate::model::{CoordinateKind, Model};
use crate::motion::Kinematics;
use crate::recruit::{Criterion, Frame, RecruitProblem, Recruiter, SolveStatus, solve_trial};
use crate::setup::Setup;
use crate::spatial::Vec3;
use crate::trial::{
    FrameBuffer, FrameWorkspace, joint_reactions_trial, reaction_names, recruitment_frame,
};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::time::Instant;

/// Per-frame solver diagnostics.
#[derive(Clone, Debug, PartialEq)]
pub struct FrameInfo {
    /// Largest muscle activity.
    pub max_activity: f64,
    /// Solved without the upper bound (activities may exceed 1).
    pub overloaded: bool,
    /// Objective value.
    pub objective: f64,
    /// How it was solved; `None` when the frame failed.
    pub status: Option<SolveStatus>,
    /// Interior-point iterations.
    pub iterations: u32,
    /// ‖C x − τ‖∞ over the balanced coordinates (N·m or N).
    pub residual: f64,
    /// Solve time, s.
    pub solve_time: f64,
    /// Failure message, if any.
    pub error: Option<String>,
}

/// Result of [`run_solve`].
#[derive(Clone, Debug)]
pub struct SolveResult {
    /// The setup solved.
    pub setup: Setup,
    /// The model as the setup modified it (muscle subset, alternative paths, actuators).
    pub model: Model,
    /// Kinematics at the samples.
    pub kinematics: Kinematics,
    /// Generalized forces at the samples, frames × coordinates.
    pub tau: DMatrix<f64>,
    /// Indices of the coordinates whose equilibrium was enforced.
    pub balanced: Vec<usize>,
    /// Muscle forces, frames × muscles, N.
    pub muscle_forces: DMatrix<f64>,
    /// Muscle activities, frames × muscles.
    pub activities: DMatrix<f64>,
    /// Muscle strengths used, frames × muscles, N.
    pub strengths: DMatrix<f64>,
    /// Passive muscle forces (known forces), frames × muscles, N.
    pub passive: DMatrix<f64>,
    /// Actuator outputs, frames × actuators (N or N·m).
    pub actuators: DMatrix<f64>,
    /// Moment arms per frame: frames of nv × muscles (a wrapping muscle's are NaN about the
    /// coordinates that are not balanced: see [`FrameWorkspace::for_balanced`]).
    pub moment_arms: Vec<DMatrix<f64>>,
    /// Per frame diagnostics.
    pub frames: Vec<FrameInfo>,
    /// Joint reactions, frames × (joints · 6): per joint `fx, fy, fz, mx, my, mz`, on the body
    /// and in the frame the setup's `[reactions]` asks ([`Setup::reactions`]; default: the
    /// force the parent exerts on the child, in the child body's axes, moment about the joint
    /// centre, actuator and moving-path-point generalized forces excluded).
    pub reactions: DMatrix<f64>,
    /// Frames × (joints · 3): the joint centre the moments are taken about, in the frame the
    /// reactions are expressed in, m (OpenSim's `px, py, pz`).
    pub reaction_points: DMatrix<f64>,
    /// Joints reported in `reactions` (model joint indices).
    pub reaction_joints: Vec<usize>,
    /// Largest |τ_ID − (applied muscle and actuator generalized forces)| on the balanced
    /// coordinates when the recruited forces are applied through Newton–Euler (N·m or N): the
    /// independent check that the applied forces reproduce R·f + A·u.
    pub newton_euler_residual: f64,
    /// Wall times, s: total, inverse dynamics + geometry, recruitment, reactions.
    pub timing: [f64; 4],
    /// Reader and setup warnings.
    pub warnings: Vec<String>,
    /// The criterion used (the setup's, or the one a comparison asked for).
    pub criterion_used: Criterion,
}

fn input(msg: String) -> PipelineError {
    PipelineError::Input(msg)
}

/// Solves a setup with its own criterion.
pub fn run_solve(setup: &Setup) -> Result<SolveResult, PipelineError> {
    run_solve_with(setup, setup.criterion)
}

/// Reads the setup file `setup_path` with `overrides` applied on top of it and its bases
/// ([`crate::setup::read_setup_with`]), and solves it with its criterion. Override errors name
/// the override's origin, key and value.
pub fn solve_with_overrides(
    setup_path: &std::path::Path,
    overrides: &[crate::setup::Override],
) -> Result<SolveResult, PipelineError> {
    run_solve(&crate::setup::read_setup_with(setup_path, overrides)?)
}

/// Solves a setup with another criterion (for comparisons).
pub fn run_solve_with(setup: &Setup, criterion: Criterion) -> Result<SolveResult, PipelineError> {
    let start = Instant::now();
    let resolved = resolve_setup(setup)?;
    solve_from(&resolved, &resolved.times, criterion, start)
}

/// Solves a resolved setup at `times` (inside its window) with `criterion`: inverse dynamics,
/// one recruitment frame per time ([`recruitment_frame`]), recruitment and joint reactions.
pub fn solve_resolved(
    resolved: &ResolvedSetup,
    times: &[f64],
    criterion: Criterion,
) -> Result<SolveResult, PipelineError> {
    solve_from(resolved, times, criterion, Instant::now())
}

fn solve_from(
    resolved: &ResolvedSetup,
    times: &[f64],
    criterion: Criterion,
    start: Instant,
) -> Result<SolveResult, PipelineError> {
    let model = &resolved.model;
    let setup = &resolved.setup;
    let mut warnings = resolved.warnings.clone();
    let kin = resolved.motion.smooth.sample(times)?;
    let ext = loads_per_frame(model, &kin, &resolved.loads)?;
    let nv = model.nv();
    let nm = model.muscles.len();
    let na = model.actuators.len();
    let nf = times.len();
    let spec = resolved.frame_spec();
    let balanced = resolved.balanced.clone();
    // Inverse dynamics, geometry, strength and the recruitment frame per sample (parallel; one
    // workspace per thread).
    struct Geo {
        frame: Frame,
        tau: Vec<f64>,
        r: DMatrix<f64>,
        strength: Vec<f64>,
        passive: Vec<f64>,
    }
    let geos: Vec<Geo> = (0..nf)
        .into_par_iter()
        .map_init(
            || {
                (
                    FrameWorkspace::for_balanced(model, &balanced),
                    FrameBuffer::new(nv),
                )
            },
            |(ws, fb), f| {
                fb.load(&kin.q, &kin.u, Some(&kin.udot), f);
                let mut frame = spec.empty_frame();
                let loads = |_: &Workspace, out: &mut Vec<ExternalLoad>| {
                    out.clear();
                    out.extend_from_slice(ext.get(f).map_or(&[][..], |v| v.as_slice()));
                    Ok::<(), std::convert::Infallible>(())
                };
                recruitment_frame(
                    &spec, ws, times[f], &fb.q, &fb.u, &fb.udot, loads, &mut frame,
                )
                .unwrap_or_else(|e| match e {});
                Geo {
                    frame,
                    tau: ws.dynamics.tau.iter().copied().collect(),
                    r: ws.geometry.moment_arms.clone(),
                    strength: ws.strength.clone(),
                    passive: ws.passive.clone(),
                }
            },
        )
        .collect();
    let tau = DMatrix::from_fn(nf, nv, |f, c| geos[f].tau[c]);
    let t_geometry = start.elapsed().as_secs_f64();
    let unknowns = spec.unknowns(setup.upper_bound);
    if unknowns.is_empty() {
        return Err(input(format!(
            "{}: the setup has no muscles or actuators to recruit",
            setup.path.display()
        )));
    }
    let rframes: Vec<Frame> = geos.iter().map(|g| g.frame.clone()).collect();
    let problem = RecruitProblem::from_frames(spec.row_names(), unknowns, &rframes)?;
    let recruiter = Recruiter::new(problem, resolved.recruit_settings(criterion), &rframes[0])?;
    let t0 = Instant::now();
    let solution = solve_trial(&recruiter, &rframes);
    let t_recruit = t0.elapsed().as_secs_f64();
    let mut muscle_forces = DMatrix::from_element(nf, nm, f64::NAN);
    let mut activities = DMatrix::from_element(nf, nm, f64::NAN);
    let mut actuators = DMatrix::from_element(nf, na, f64::NAN);
    let mut frames = Vec::with_capacity(nf);
    for (f, r) in solution.frames.iter().enumerate() {
        match r {
            Ok(s) => {
                for m in 0..nm {
                    activities[(f, m)] = s.activities[m];
                    muscle_forces[(f, m)] =
                        s.activities[m] * geos[f].strength[m] + geos[f].passive[m];
                }
                for k in 0..na {
                    actuators[(f, k)] = s.activities[nm + k] * model.actuators[k].optimal_force;
                }
                frames.push(FrameInfo {
                    max_activity: s.max_activity,
                    overloaded: s.overloaded,
                    objective: s.objective,
                    status: Some(s.status),
                    iterations: s.iterations,
                    residual: s.residual,
                    solve_time: s.solve_time,
                    error: None,
                });
            }
            Err(e) => {
                frames.push(FrameInfo {
                    max_activity: f64::NAN,
                    overloaded: false,
                    objective: f64::NAN,
                    status: None,
                    iterations: 0,
                    residual: f64::NAN,
                    solve_time: 0.0,
                    error: Some(e.to_string()),
                });
            }
        }
    }
    if let Some(w) = unsolved_summary(times, &frames) {
        warnings.push(w);
    }
    let t1 = Instant::now();
    let jr = joint_reactions_trial(
        model,
        &kin,
        &ext,
        &muscle_forces,
        &actuators,
        &balanced,
        &setup.reactions,
    );
    let t_reactions = t1.elapsed().as_secs_f64();
    Ok(SolveResult {
        setup: setup.clone(),
        strengths: DMatrix::from_fn(nf, nm, |f, m| geos[f].strength[m]),
        passive: DMatrix::from_fn(nf, nm, |f, m| geos[f].passive[m]),
        moment_arms: geos.into_iter().map(|g| g.r).collect(),
        model: model.clone(),
        kinematics: kin,
        tau,
        balanced,
        muscle_forces,
        activities,
        actuators,
        frames,
        reactions: jr.table,
        reaction_points: jr.points,
        reaction_joints: jr.joints,
        newton_euler_residual: jr.newton_euler_residual,
        timing: [
            start.elapsed().as_secs_f64(),
            t_geometry,
            t_recruit,
            t_reactions,
        ],
        warnings,
        criterion_used: criterion,
    })
}

/// One line for the frames that could not be solved: how many, the first and last times, and
/// the first frame's reason (each frame's own reason is in [`FrameInfo::error`]).
fn unsolved_summary(times: &[f64], frames: &[FrameInfo]) -> Option<String> {
    let failed: Vec<usize> = (0..frames.len())
        .filter(|&f| frames[f].error.is_some())
        .collect();
    let (&first, &last) = (failed.first()?, failed.last()?);
    let reason = frames[first].error.as_deref().unwrap_or_default();
    // The reason without its own "frame k (t = ... s): " prefix.
    let reason = reason
        .split_once("): ")
        .filter(|(head, _)| head.starts_with("frame "))
        .map_or(reason, |(_, rest)| rest);
    Some(format!(
        "{} of {} frames could not be solved ({:.3}–{:.3} s): {reason} (frames {}, their rows are NaN; each frame's reason is in summary.json, frames_unsolved)",
        failed.len(),
        frames.len(),
        times[first],
        times[last],
        frame_ranges(&failed)
    ))
}

impl SolveResult {
    /// Names of the reaction columns: `<joint>_<fx|fy|fz|mx|my|mz>` with the default
    /// `[reactions]`, else OpenSim's `<joint>_on_<body>_in_<frame>_<fx|…|mz>`
    /// ([`crate::trial::reaction_names`]).
    pub fn reaction_names(&self) -> Vec<String> {
        reaction_names(&self.model, &self.reaction_joints, &self.setup.reactions)
    }

    /// With `[reactions]` other than the defaults: the reaction table as OpenSim's JointReaction
    /// lays it out, per joint `<root>_fx, …, _mz` then the point `<root>_px, _py, _pz` (m, in the
    /// chosen frame), with its column names. `None` with the defaults (the table is
    /// [`Self::reactions`] as it is).
    pub fn reaction_table_with_points(&self) -> Option<(Vec<String>, DMatrix<f64>)> {
        if self.setup.reactions.is_default() {
            return None;
        }
        let six = self.reaction_names();
        let nj = self.reaction_joints.len();
        let mut names = Vec::with_capacity(nj * 9);
        for j in 0..nj {
            names.extend_from_slice(&six[6 * j..6 * j + 6]);
            let root = six[6 * j].trim_end_matches("_fx");
            names.extend(["px", "py", "pz"].map(|c| format!("{root}_{c}")));
        }
        let m = DMatrix::from_fn(self.reactions.nrows(), nj * 9, |f, k| {
            let (j, c) = (k / 9, k % 9);
            if c < 6 {
                self.reactions[(f, 6 * j + c)]
            } else {
                self.reaction_points[(f, 3 * j + c - 6)]
            }
        });
        Some((names, m))
    }

    /// Resultant reaction force magnitude per reported joint, frames × joints, N.
    pub fn reaction_magnitudes(&self) -> DMatrix<f64> {
        DMatrix::from_fn(
            self.reactions.nrows(),
            self.reaction_joints.len(),
            |f, j| {
                Vec3::new(
                    self.reactions[(f, 6 * j)],
                    self.reactions[(f, 6 * j + 1)],
                    self.reactions[(f, 6 * j + 2)],
                )
                .norm()
            },
        )
    }

    /// Coordinates of the model that are rotational.
    pub fn is_rotational(&self, c: usize) -> bool {
        self.model.coordinates[c].kind == CoordinateKind::Rotational
    }
}

/// `0-3, 7, 9-12` for sorted frame indices, at most 20 ranges (then `and N more`).
pub(crate) fn frame_ranges(frames: &[usize]) -> String {
    let mut ranges: Vec<(usize, usize)> = Vec::new();
    for &f in frames {
        match ranges.last_mut() {
            Some((_, e)) if *e + 1 == f => *e = f,
            _ => ranges.push((f, f)),
        }
    }
    let shown: Vec<String> = ranges
        .iter()
        .take(20)
        .map(|&(a, b)| {
            if a == b {
                a.to_string()
            } else {
                format!("{a}-{b}")
            }
        })
        .collect();
    let more = ranges.len().saturating_sub(20);
    if more > 0 {
        format!("{} and {more} more ranges", shown.join(", "))
    } else {
        shown.join(", ")
    }
}
