//! Recursive Newton–Euler inverse dynamics (Featherstone 2008, Table 5.1).

use super::Workspace;
use super::kinematics::{accelerations_with_base, kinematics_with_base};
use crate::model::Model;
use crate::spatial::{Force, Motion, Vec3};

/// An external load on a body, all in ground coordinates: `force` (N) acting at `point` (m)
/// plus a free `torque` (N·m), e.g. a ground reaction at the centre of pressure.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ExternalLoad {
    /// Body index the load acts on.
    pub body: usize,
    /// Force in ground, N.
    pub force: Vec3,
    /// Application point in ground, m.
    pub point: Vec3,
    /// Free torque in ground, N·m.
    pub torque: Vec3,
}

impl ExternalLoad {
    /// The load as a spatial force about the ground origin.
    pub fn spatial(&self) -> Force {
        Force::at_point(self.force, self.point, self.torque)
    }
}

/// Inverse dynamics `τ = M(q) q̈ + b(q, q̇) − Σ Jᵀ f_ext` with gravity, into `ws.tau` (N·m or N
/// per coordinate); also leaves the joint forces `ws.joint_force` (force from parent on child,
/// child coordinates) and all kinematics in `ws`.
pub fn rnea(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
    udot: &[f64],
    external: &[ExternalLoad],
) {
    let a0 = Motion::new(Vec3::zeros(), -model.gravity);
    kinematics_with_base(model, ws, q, u, udot, a0);
    force_pass(model, ws, external);
}

/// [`rnea`] when `ws` already holds the position and velocity stages of
/// [`crate::dynamics::forward_kinematics`] at the same `q` and `u` (with any accelerations):
/// the joints are not evaluated again, only the accelerations are recomputed (with gravity),
/// then the force pass. The same operations on the same values as [`rnea`], so the same bits;
/// the per-frame callers (recruitment frames, joint reactions) evaluate the joints once instead
/// of twice.
pub fn rnea_after_kinematics(
    model: &Model,
    ws: &mut Workspace,
    udot: &[f64],
    external: &[ExternalLoad],
) {
    let a0 = Motion::new(Vec3::zeros(), -model.gravity);
    accelerations_with_base(model, ws, udot, a0);
    force_pass(model, ws, external);
}

/// The force pass of [`rnea`] over the kinematics in `ws`.
fn force_pass(model: &Model, ws: &mut Workspace, external: &[ExternalLoad]) {
    let nb = model.bodies.len();
    ws.joint_force[0] = Force::zero();
    for i in 1..nb {
        let inertia = model.bodies[i].spatial_inertia();
        let v = ws.velocity[i];
        ws.joint_force[i] = inertia.apply(&ws.acceleration[i]) + v.cross_force(&inertia.apply(&v));
    }
    for load in external {
        let f = ws.x_ground[load.body].apply_force(&load.spatial());
        ws.joint_force[load.body] -= f;
    }
    for i in (1..nb).rev() {
        let joint = &model.joints[i - 1];
        let js = &ws.joint[i - 1];
        let f = ws.joint_force[i];
        for (j, c) in joint.coordinates.clone().enumerate() {
            ws.tau[c] = js.subspace[j].dot(&f);
        }
        let p = joint.parent;
        if p != 0 {
            let fp = ws.x_parent[i].inverse_apply_force(&f);
            ws.joint_force[p] += fp;
        }
    }
}

/// Bias forces `b(q, q̇) = rnea(q, q̇, 0)`: Coriolis, centrifugal and gravity terms (and
/// external loads, with their sign as in [`rnea`]), into `ws.tau`.
pub fn bias_forces(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    u: &[f64],
    external: &[ExternalLoad],
) {
    let zeros = std::mem::take(&mut ws.zeros);
    rnea(model, ws, q, u, &zeros, external);
    ws.zeros = zeros;
}
