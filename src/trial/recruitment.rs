//! One recruitment frame from one instant of a trial: geometry → strength → `C`, `τ − passive`.
//! The only place where a frame is assembled; `recruit solve` (at the samples), the replay
//! (continuous-time recruitment at the integrator's instants, finite-difference samples) and
//! scripts all call [`recruitment_frame`].

use crate::dynamics::{ExternalLoad, Workspace, forward_kinematics, rnea_after_kinematics};
use crate::model::Model;
use crate::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry};
use crate::muscle::strength::{MuscleParameters, StrengthModel, strength};
use crate::recruit::{Frame, Unknown};
use nalgebra::{DMatrix, DVector};

/// What a frame is assembled from (borrowed, immutable for a trial).
#[derive(Clone, Copy, Debug)]
pub struct FrameSpec<'a> {
    /// The model (muscles, actuators).
    pub model: &'a Model,
    /// Strength model (constant, rigid-tendon force–length–velocity).
    pub strength: &'a StrengthModel,
    /// Per-muscle parameters of the strength model, one per model muscle.
    pub params: &'a [MuscleParameters],
    /// Model coordinates whose equilibrium is enforced (the rows of `C` and `τ`).
    pub balanced: &'a [usize],
}

impl FrameSpec<'_> {
    /// A frame of the right shape (balanced × (muscles + actuators)), zero.
    pub fn empty_frame(&self) -> Frame {
        let n = self.model.muscles.len() + self.model.actuators.len();
        Frame {
            time: 0.0,
            c: DMatrix::zeros(self.balanced.len(), n),
            tau: DVector::zeros(self.balanced.len()),
        }
    }

    /// The unknowns of the recruitment in activity units (strength 1; the frame's columns carry
    /// the strength): one per muscle, bounded by `[min_control, max_control]` (no upper bound
    /// when `upper_bound` is false), then one per actuator with its control limits.
    pub fn unknowns(&self, upper_bound: bool) -> Vec<Unknown> {
        let mut out = Vec::with_capacity(self.model.muscles.len() + self.model.actuators.len());
        for m in &self.model.muscles {
            let hi = if upper_bound {
                m.max_control
            } else {
                f64::INFINITY
            };
            out.push(Unknown::muscle(m.name.clone(), 1.0).with_bounds(m.min_control, hi));
        }
        for a in &self.model.actuators {
            out.push(
                Unknown::actuator(a.name.clone(), 1.0).with_bounds(a.min_control, a.max_control),
            );
        }
        out
    }

    /// Names of the balanced coordinates (the rows of the frame).
    pub fn row_names(&self) -> Vec<String> {
        self.balanced
            .iter()
            .map(|&c| self.model.coordinates[c].name.clone())
            .collect()
    }
}

/// Per-thread buffers of [`recruitment_frame`]; after a call they hold that instant's
/// kinematics, inverse dynamics, geometry and strengths.
#[derive(Clone, Debug)]
pub struct FrameWorkspace {
    /// Dynamics workspace: after the call, `tau` (nv) holds the inverse-dynamics generalized
    /// forces with the external loads, N·m or N.
    pub dynamics: Workspace,
    paths: PathWorkspace,
    /// Muscle lengths, speeds and moment arms (nv × muscles, m) at the instant.
    pub geometry: MuscleGeometry,
    /// Actuator generalized-force columns (nv × actuators) at the instant.
    pub actuator_columns: DMatrix<f64>,
    /// The external loads used at the instant.
    pub loads: Vec<ExternalLoad>,
    zeros: Vec<f64>,
    /// Muscle strengths at the instant, N.
    pub strength: Vec<f64>,
    /// Passive muscle forces at the instant (known forces, moved to the right-hand side), N.
    pub passive: Vec<f64>,
}

impl FrameWorkspace {
    /// Buffers for `model`.
    pub fn new(model: &Model) -> Self {
        Self {
            dynamics: Workspace::new(model),
            paths: PathWorkspace::new(model),
            geometry: MuscleGeometry::new(model),
            actuator_columns: DMatrix::zeros(model.nv(), model.actuators.len()),
            loads: Vec::new(),
            zeros: vec![0.0; model.nv()],
            strength: vec![0.0; model.muscles.len()],
            passive: vec![0.0; model.muscles.len()],
        }
    }

    /// Buffers for `model` that compute moment arms about the `balanced` coordinates only
    /// (what [`recruitment_frame`] uses; see [`PathWorkspace::for_coordinates`]): a wrapping
    /// muscle's moment arms about the others are NaN in [`FrameWorkspace::geometry`].
    pub fn for_balanced(model: &Model, balanced: &[usize]) -> Self {
        Self {
            paths: PathWorkspace::for_coordinates(model, balanced),
            ..Self::new(model)
        }
    }

    /// Muscle tension `a·F + F_passive` of muscle `m` for activity `a` at the last instant, N.
    pub fn muscle_force(&self, m: usize, activity: f64) -> f64 {
        activity * self.strength[m] + self.passive[m]
    }
}

/// Assembles the recruitment frame at time `t` with positions `q`, speeds `u` and
/// accelerations `udot` (SI, length nv): forward kinematics, muscle geometry, strengths and
/// passive forces ([`strength`]), actuator columns, external loads (`loads` fills the vector
/// given; the workspace holds forward kinematics at `q` when it is called), inverse dynamics
/// ([`crate::dynamics::rnea`], projected onto the independent coordinates when the model has couplers), then on
/// the balanced rows `C[i, m] = r[i, m]·F_m`, `C[i, nm + k] = A[i, k]·F0_k`
/// and `τ_i − Σ_m r[i, m]·F_passive,m` into `frame` (which must have
/// [`FrameSpec::empty_frame`]'s shape). Allocation-free once the workspace holds the loads.
#[allow(clippy::too_many_arguments)]
pub fn recruitment_frame<E>(
    spec: &FrameSpec<'_>,
    ws: &mut FrameWorkspace,
    t: f64,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    loads: impl FnOnce(&Workspace, &mut Vec<ExternalLoad>) -> Result<(), E>,
    frame: &mut Frame,
) -> Result<(), E> {
    let model = spec.model;
    let nm = model.muscles.len();
    forward_kinematics(model, &mut ws.dynamics, q, u, &ws.zeros);
    muscle_geometry(model, &ws.dynamics, q, u, &mut ws.paths, &mut ws.geometry);
    crate::trial::actuator_columns(model, &ws.dynamics, &mut ws.actuator_columns);
    for mut col in ws.actuator_columns.column_iter_mut() {
        model.project_onto_independent(q, col.as_mut_slice());
    }
    for m in 0..nm {
        let s = strength(
            spec.strength,
            &spec.params[m],
            ws.geometry.lengths[m],
            ws.geometry.speeds[m],
        );
        ws.strength[m] = s.strength;
        ws.passive[m] = s.passive;
    }
    loads(&ws.dynamics, &mut ws.loads)?;
    // The joints were evaluated at (q, u) above; nothing since changed the workspace.
    rnea_after_kinematics(model, &mut ws.dynamics, udot, &ws.loads);
    // With couplers, balance the independent coordinates: the patella's generalized force
    // joins the knee's (the moment arms are already about the independent coordinates).
    model.project_onto_independent(q, ws.dynamics.tau.as_mut_slice());
    frame.time = t;
    let r = &ws.geometry.moment_arms;
    for (i, &row) in spec.balanced.iter().enumerate() {
        for j in 0..nm {
            frame.c[(i, j)] = r[(row, j)] * ws.strength[j];
        }
        for k in 0..model.actuators.len() {
            frame.c[(i, nm + k)] = ws.actuator_columns[(row, k)] * model.actuators[k].optimal_force;
        }
        let passive: f64 = (0..nm).map(|m| r[(row, m)] * ws.passive[m]).sum();
        frame.tau[i] = ws.dynamics.tau[row] - passive;
    }
    Ok(())
}
