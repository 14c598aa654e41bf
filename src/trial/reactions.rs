//! Joint reactions over a trial: Newton–Euler (RNEA) with given muscle tensions applied along
//! their paths, reported on the child or the parent body, expressed in the child, the parent
//! or the ground frame, with or without the generalized forces that act along the coordinates.
//!
//! The force a joint transmits is the RNEA joint force `f_i` of its child body i (Featherstone
//! 2008, Table 5.1): the spatial force the parent exerts on the child, in child coordinates.
//! OpenSim's JointReaction analysis reports Simbody's mobilizer reaction, which is that
//! transmitted force whole ([`ReactionSettings::include_actuators`] `= true`). recruit's
//! default takes out of it the mobility forces of the coordinate actuators and moving path
//! points (they act along the coordinates, not through the joint's structure), as a pure couple
//! about each rotational axis (a pure force along each translational one).
//!
//! The point is the joint centre on the chosen body: the origin of the child-side joint frame M
//! on the child, of the parent-side frame F on the parent (they differ when the joint
//! translates, e.g. the knee of Gait10dof18musc). The reaction on the parent is the negative of
//! that on the child, its moment taken about F.

use crate::dynamics::{ExternalLoad, Workspace, forward_kinematics, rnea_after_kinematics};
use crate::model::Model;
use crate::motion::Kinematics;
use crate::muscle::path::{PathWorkspace, moving_point_generalized_force, path_loads};
use crate::recruit::names::NameError;
use crate::spatial::{Force, Vec3};
use crate::trial::{FrameBuffer, actuator_columns};
use nalgebra::DMatrix;
use rayon::prelude::*;
use std::fmt;
use std::str::FromStr;

/// The body a reaction acts on (OpenSim's `apply_on_bodies`).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReactionBody {
    /// The joint's child body: the force the parent exerts on it (default).
    #[default]
    Child,
    /// The joint's parent body: the force the child exerts on it.
    Parent,
}

/// The frame a reaction is expressed in (OpenSim's `express_in_frame`, with the joint's own
/// bodies named by role).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum ReactionFrame {
    /// The child body's axes (default).
    #[default]
    Child,
    /// The parent body's axes.
    Parent,
    /// Ground.
    Ground,
}

/// How joint reactions are reported (`[reactions]` of a setup).
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct ReactionSettings {
    /// Body the reaction acts on. Default [`ReactionBody::Child`].
    pub on: ReactionBody,
    /// Frame the force, moment and point are expressed in. Default [`ReactionFrame::Child`].
    pub expressed_in: ReactionFrame,
    /// Keep the generalized forces of coordinate actuators (reserves, residuals) and of moving
    /// path points in the reaction, as OpenSim's JointReaction does. Default `false`: they act
    /// along the coordinates and are taken out (recruit's reaction is what the joint structure
    /// carries).
    pub include_actuators: bool,
}

impl ReactionSettings {
    /// The defaults (on child, in child, without the coordinate-level forces): the reactions
    /// `recruit solve` has always written.
    pub fn is_default(&self) -> bool {
        *self == Self::default()
    }

    /// One-line description for metadata and messages.
    pub fn describe(&self) -> String {
        let on = match self.on {
            ReactionBody::Child => {
                "force (N) and moment (N m) that the parent body exerts on the child through the joint, moment about the joint centre on the child (origin of the child-side joint frame)"
            }
            ReactionBody::Parent => {
                "force (N) and moment (N m) that the child body exerts on the parent through the joint, moment about the joint centre on the parent (origin of the parent-side joint frame)"
            }
        };
        let frame = match self.expressed_in {
            ReactionFrame::Child => "in the child body's axes",
            ReactionFrame::Parent => "in the parent body's axes",
            ReactionFrame::Ground => "in ground axes",
        };
        let along = if self.include_actuators {
            "actuator and moving-path-point generalized forces included (as OpenSim's JointReaction)"
        } else {
            "actuator and moving-path-point generalized forces excluded (they act along the coordinates)"
        };
        format!(
            "joint reactions: {on}, {frame}; recruited muscle tensions applied along their paths, {along}"
        )
    }
}

impl fmt::Display for ReactionBody {
    /// `child` or `parent`, as `[reactions] on`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ReactionBody::Child => "child",
            ReactionBody::Parent => "parent",
        })
    }
}

impl FromStr for ReactionBody {
    type Err = NameError;
    fn from_str(s: &str) -> Result<Self, NameError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "child" => Ok(ReactionBody::Child),
            "parent" => Ok(ReactionBody::Parent),
            _ => Err(NameError(format!(
                "reaction body '{s}' is not one of child, parent"
            ))),
        }
    }
}

impl fmt::Display for ReactionFrame {
    /// `child`, `parent` or `ground`, as `[reactions] in`.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        f.write_str(match self {
            ReactionFrame::Child => "child",
            ReactionFrame::Parent => "parent",
            ReactionFrame::Ground => "ground",
        })
    }
}

impl FromStr for ReactionFrame {
    type Err = NameError;
    fn from_str(s: &str) -> Result<Self, NameError> {
        match s.trim().to_ascii_lowercase().as_str() {
            "child" => Ok(ReactionFrame::Child),
            "parent" => Ok(ReactionFrame::Parent),
            "ground" => Ok(ReactionFrame::Ground),
            _ => Err(NameError(format!(
                "reaction frame '{s}' is not one of child, parent, ground"
            ))),
        }
    }
}

/// Result of [`joint_reactions_trial`].
#[derive(Clone, Debug)]
pub struct JointReactions {
    /// Joints reported (model joint indices): every joint with coordinates or a parent other
    /// than ground.
    pub joints: Vec<usize>,
    /// Frames × (joints · 6): per joint `fx, fy, fz` (N) and `mx, my, mz` (N·m), as the
    /// settings ask. NaN rows where a muscle or actuator force is not finite.
    pub table: DMatrix<f64>,
    /// Frames × (joints · 3): the point the moment is taken about (the joint centre on the
    /// chosen body), in the chosen frame, m (OpenSim's `px, py, pz`).
    pub points: DMatrix<f64>,
    /// Largest |τ_RNEA − (mobility forces of actuators and moving path points)| over the
    /// `balanced` coordinates and the finite frames (N·m or N): the check that the applied
    /// forces reproduce R·f + A·u.
    pub newton_euler_residual: f64,
}

/// Column names of a reaction table for `joints`: `<joint>_<fx|fy|fz|mx|my|mz>` with the
/// default settings (the names `reactions.csv` has always had), else OpenSim's
/// `<joint>_on_<body>_in_<frame>_<fx|…|mz>` with the model's body names.
pub fn reaction_names(model: &Model, joints: &[usize], settings: &ReactionSettings) -> Vec<String> {
    joints
        .iter()
        .flat_map(|&j| {
            let joint = &model.joints[j];
            let root = if settings.is_default() {
                joint.name.clone()
            } else {
                let on = match settings.on {
                    ReactionBody::Child => joint.child,
                    ReactionBody::Parent => joint.parent,
                };
                let body = frame_body(model, j, settings.expressed_in);
                let name = |b: usize| model.bodies[b].name.clone();
                format!("{}_on_{}_in_{}", joint.name, name(on), name(body))
            };
            ["fx", "fy", "fz", "mx", "my", "mz"].map(|c| format!("{root}_{c}"))
        })
        .collect()
}

/// The body whose axes `frame` means for joint `j` (0 = ground).
fn frame_body(model: &Model, j: usize, frame: ReactionFrame) -> usize {
    match frame {
        ReactionFrame::Child => model.joints[j].child,
        ReactionFrame::Parent => model.joints[j].parent,
        ReactionFrame::Ground => 0,
    }
}

/// A spatial force in body `from` coordinates (about its origin) in body `to` coordinates.
fn force_in(ws: &Workspace, f: &Force, from: usize, to: usize) -> Force {
    if from == to {
        return *f;
    }
    let g = ws.x_ground[from].inverse_apply_force(f);
    if to == 0 {
        g
    } else {
        ws.x_ground[to].apply_force(&g)
    }
}

/// A point in body `from` coordinates in body `to` coordinates.
fn point_in(ws: &Workspace, x: &Vec3, from: usize, to: usize) -> Vec3 {
    if from == to {
        return *x;
    }
    let g = ws.x_ground[from].inverse_apply_point(x);
    if to == 0 {
        g
    } else {
        ws.x_ground[to].apply_point(&g)
    }
}

/// Joint reactions of a trial with given muscle tensions and actuator outputs.
///
/// `kin`: the trial's q, u, u̇ (frames × coordinates); `external[f]`: frame f's external loads;
/// `forces`: frames × muscles, tension along each path, N; `actuators`: frames × actuators
/// (N or N·m); `balanced`: the coordinates on which [`JointReactions::newton_euler_residual`]
/// is measured. The accelerations are the kinematic ones (`kin.udot`), as inverse dynamics
/// uses them; forces that do not balance them show in the residual, not in the reactions'
/// accelerations. Frames in parallel, one workspace per thread.
pub fn joint_reactions_trial(
    model: &Model,
    kin: &Kinematics,
    external: &[Vec<ExternalLoad>],
    forces: &DMatrix<f64>,
    actuators: &DMatrix<f64>,
    balanced: &[usize],
    settings: &ReactionSettings,
) -> JointReactions {
    let nf = kin.frames();
    let nv = model.nv();
    let joints: Vec<usize> = (0..model.joints.len())
        .filter(|&j| model.joints[j].dof() > 0 || model.joints[j].parent != 0)
        .collect();
    let rows: Vec<(Vec<f64>, Vec<f64>, f64)> = (0..nf)
        .into_par_iter()
        .map_init(
            || {
                (
                    Workspace::new(model),
                    PathWorkspace::new(model),
                    DMatrix::zeros(nv, model.actuators.len()),
                    FrameBuffer::new(nv),
                    Vec::<ExternalLoad>::new(),
                    vec![0.0; nv],
                )
            },
            |(ws, pw, acols, fb, loads, mobility), f| {
                if forces.row(f).iter().any(|v| !v.is_finite())
                    || actuators.row(f).iter().any(|v| !v.is_finite())
                {
                    return (
                        vec![f64::NAN; joints.len() * 6],
                        vec![f64::NAN; joints.len() * 3],
                        f64::NAN,
                    );
                }
                fb.load(&kin.q, &kin.u, Some(&kin.udot), f);
                let (q, u, a) = (&fb.q, &fb.u, &fb.udot);
                forward_kinematics(model, ws, q, u, a);
                loads.clear();
                loads.extend_from_slice(external.get(f).map_or(&[][..], |v| v.as_slice()));
                mobility.iter_mut().for_each(|m| *m = 0.0);
                for (m, muscle) in model.muscles.iter().enumerate() {
                    if forces[(f, m)] == 0.0 {
                        // No tension, no load (and no wrapped path to compute).
                        continue;
                    }
                    path_loads(model, ws, muscle, q, forces[(f, m)], pw, loads);
                    moving_point_generalized_force(
                        model,
                        ws,
                        muscle,
                        q,
                        forces[(f, m)],
                        pw,
                        mobility,
                    );
                }
                actuator_columns(model, ws, acols);
                for c in 0..nv {
                    for k in 0..model.actuators.len() {
                        mobility[c] += acols[(c, k)] * actuators[(f, k)];
                    }
                }
                // The joints were evaluated at (q, u) above; the path loads only read `ws`.
                rnea_after_kinematics(model, ws, a, loads);
                // Newton–Euler check: what remains on each balanced coordinate after the
                // applied muscle forces must be exactly the mobility forces.
                let residual = balanced
                    .iter()
                    .map(|&c| (ws.tau[c] - mobility[c]).abs())
                    .fold(0.0, f64::max);
                let mut row = Vec::with_capacity(joints.len() * 6);
                let mut points = Vec::with_capacity(joints.len() * 3);
                for &j in &joints {
                    let joint = &model.joints[j];
                    let js = &ws.joint[j];
                    // Parent on child, child coordinates, about the child origin.
                    let mut f_child = ws.joint_force[joint.child];
                    if !settings.include_actuators {
                        for (k, c) in joint.coordinates.clone().enumerate() {
                            let s = js.subspace[k];
                            let w2 = s.angular.norm_squared();
                            let mob = if w2 > 1e-12 {
                                Force::new(s.angular * (mobility[c] / w2), Vec3::zeros())
                            } else {
                                let v2 = s.linear.norm_squared().max(1e-300);
                                Force::new(Vec3::zeros(), s.linear * (mobility[c] / v2))
                            };
                            f_child -= mob;
                        }
                    }
                    let to = frame_body(model, j, settings.expressed_in);
                    let (force, centre) = match settings.on {
                        // About M's origin on the child.
                        ReactionBody::Child => (
                            force_in(ws, &f_child, joint.child, to),
                            point_in(ws, &joint.child_offset.translation, joint.child, to),
                        ),
                        // Child on parent, about F's origin on the parent.
                        ReactionBody::Parent => (
                            -force_in(ws, &f_child, joint.child, to),
                            point_in(ws, &joint.parent_offset.translation, joint.parent, to),
                        ),
                    };
                    let moment = force.moment_about(&centre);
                    row.extend([
                        force.linear.x,
                        force.linear.y,
                        force.linear.z,
                        moment.x,
                        moment.y,
                        moment.z,
                    ]);
                    points.extend([centre.x, centre.y, centre.z]);
                }
                (row, points, residual)
            },
        )
        .collect();
    JointReactions {
        table: DMatrix::from_fn(nf, joints.len() * 6, |f, k| rows[f].0[k]),
        points: DMatrix::from_fn(nf, joints.len() * 3, |f, k| rows[f].1[k]),
        newton_euler_residual: rows
            .iter()
            .map(|r| r.2)
            .filter(|r| !r.is_nan())
            .fold(0.0, f64::max),
        joints,
    }
}
