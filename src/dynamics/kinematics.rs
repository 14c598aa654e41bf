//! Forward kinematics: poses, velocities, accelerations and Jacobian columns of every body.

use super::Workspace;
use crate::model::Model;
use crate::spatial::{Motion, Transform, Vec3};

/// Forward kinematics (Featherstone §3.3 without the force pass): fills the position stage
/// (`joint`, `x_parent`, `x_ground`, `rotation`, `origin`, `column`), `velocity` and, with
/// `udot`, `acceleration` (without gravity).
///
/// `q`, `u`, `udot`: length `nq`, `nv`, `nv` (rad or m, per second, per second²).
pub fn forward_kinematics(model: &Model, ws: &mut Workspace, q: &[f64], u: &[f64], udot: &[f64]) {
    kinematics_with_base(model, ws, q, u, udot, Motion::zero());
}

/// As [`forward_kinematics`], with the ground's spatial acceleration set to `a0` (rnea passes
/// `-g` here so that gravity enters as a fictitious acceleration).
pub(crate) fn kinematics_with_base(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    a0: Motion,
) {
    ws.velocity[0] = Motion::zero();
    for (k, joint) in model.joints.iter().enumerate() {
        let i = k + 1;
        let p = joint.parent;
        joint.evaluate(q, u, &mut ws.joint[k]);
        place_body(ws, i, p, ws.joint[k].child_from_parent);
        let js = &ws.joint[k];
        let xg = &ws.x_ground[i];
        for (j, c) in joint.coordinates.clone().enumerate() {
            ws.column[c] = xg.inverse_apply_motion(&js.subspace[j]);
        }
        ws.velocity[i] = js.child_from_parent.apply_motion(&ws.velocity[p]) + js.velocity;
    }
    accelerations_with_base(model, ws, udot, a0);
}

/// Body `i`'s pose from its joint's `ᶜʰⁱˡᵈX_parent` = `x` and its parent `p`'s pose.
fn place_body(ws: &mut Workspace, i: usize, p: usize, x: Transform) {
    ws.x_parent[i] = x;
    ws.x_ground[i] = x.compose(&ws.x_ground[p]);
    ws.rotation[i] = ws.x_ground[i].rotation.transpose();
    ws.origin[i] = ws.x_ground[i].translation;
}

/// The acceleration stage of [`kinematics_with_base`] alone, over the joint states and
/// velocities already in `ws` (from it, at the same `q` and `u`): the same operations, so the
/// same bits as the full pass with `udot` and `a0`.
pub(crate) fn accelerations_with_base(model: &Model, ws: &mut Workspace, udot: &[f64], a0: Motion) {
    ws.acceleration[0] = a0;
    for (k, joint) in model.joints.iter().enumerate() {
        let i = k + 1;
        let p = joint.parent;
        let js = &ws.joint[k];
        let v = ws.velocity[i];
        let mut a = js.child_from_parent.apply_motion(&ws.acceleration[p])
            + js.bias
            + v.cross_motion(&js.velocity);
        for (j, c) in joint.coordinates.clone().enumerate() {
            a += js.subspace[j].scale(udot[c]);
        }
        ws.acceleration[i] = a;
    }
}

/// The poses alone (`x_parent`, `x_ground`, `rotation`, `origin`) of `bodies` at positions `q`,
/// every other body's left as it is: after one coordinate of a posture changes, `bodies` are
/// those it supports (ascending, so parents come first) and the result equals the position
/// stage of [`forward_kinematics`] at `q` bit for bit. Leaves `joint` and `column` stale.
pub fn body_poses(model: &Model, ws: &mut Workspace, q: &[f64], bodies: &[usize]) {
    for &i in bodies {
        let joint = &model.joints[i - 1];
        place_body(ws, i, joint.parent, joint.pose(q));
    }
}

/// `∂x/∂q` for a point fixed on `body` at ground position `x` (needs the position stage): one
/// column per coordinate, written into `out` (length `nv`); columns outside the body's support
/// are zero.
pub fn point_jacobian(model: &Model, ws: &Workspace, body: usize, x: &Vec3, out: &mut [Vec3]) {
    out.iter_mut().for_each(|c| *c = Vec3::zeros());
    for &c in model.support(body) {
        out[c] = ws.column[c].point_velocity(x);
    }
}

/// Ground velocity of the body point at ground position `x` (needs the velocity stage).
pub fn point_velocity(ws: &Workspace, body: usize, x: &Vec3) -> Vec3 {
    let v0 = ws.x_ground[body].inverse_apply_motion(&ws.velocity[body]);
    v0.point_velocity(x)
}

/// Moves positions `q` along speeds `du` for unit time: `q ⊕ du`. With scalar coordinates this is
/// `q + du`; finite-difference code calls this so that other joint types can follow.
pub fn integrate(_model: &Model, q: &[f64], du: &[f64], out: &mut [f64]) {
    for ((o, a), b) in out.iter_mut().zip(q).zip(du) {
        *o = a + b;
    }
}
