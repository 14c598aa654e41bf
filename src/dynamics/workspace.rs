//! Preallocated per-evaluation data. One [`Workspace`] per thread; no algorithm allocates.

use crate::model::{JointState, Model};
use crate::spatial::{Force, Mat3, Motion, Transform, Vec3};
use nalgebra::{DMatrix, DVector, Matrix6};

/// Scratch and results of the dynamics algorithms, grouped by stage. Every field is written by
/// the function named in its comment and is valid until the next call of that function.
#[derive(Clone, Debug)]
pub struct Workspace {
    // --- position stage: forward_kinematics ---
    /// Per joint (index = child body − 1): relative transform, subspace, bias.
    pub joint: Vec<JointState>,
    /// Per body: `ⁱX_parent`.
    pub x_parent: Vec<Transform>,
    /// Per body: `ⁱX_0` (ground to body).
    pub x_ground: Vec<Transform>,
    /// Per body: body-to-ground rotation (columns = body axes in ground).
    pub rotation: Vec<Mat3>,
    /// Per body: body origin in ground, m.
    pub origin: Vec<Vec3>,
    /// Per coordinate: the motion subspace column in ground coordinates (Plücker, at the ground
    /// origin); the Jacobian column of every body supported by that coordinate.
    pub column: Vec<Motion>,
    // --- velocity stage: forward_kinematics ---
    /// Per body: spatial velocity in body coordinates.
    pub velocity: Vec<Motion>,
    // --- acceleration stage: forward_kinematics / rnea ---
    /// Per body: spatial acceleration in body coordinates (rnea: including `-g`).
    pub acceleration: Vec<Motion>,
    /// Per body: force transmitted across its joint from the parent, body coordinates (rnea).
    pub joint_force: Vec<Force>,
    /// Generalized forces (rnea output), N·m or N.
    pub tau: DVector<f64>,
    // --- crba ---
    /// Per body: composite inertia (crba scratch).
    pub composite: Vec<Matrix6<f64>>,
    /// Joint-space mass matrix, full symmetric (crba output).
    pub mass_matrix: DMatrix<f64>,
    // --- forward_dynamics ---
    /// Cholesky factor of the mass matrix (lower triangle).
    pub cholesky: DMatrix<f64>,
    /// Generalized accelerations (forward_dynamics output).
    pub qdd: DVector<f64>,
    /// Scratch of length nv.
    pub scratch: DVector<f64>,
    /// Zero speeds/accelerations of length nv.
    pub zeros: Vec<f64>,
}

impl Workspace {
    /// Copies the poses (`x_parent`, `x_ground`, `rotation`, `origin`) of `bodies` from `from`,
    /// a workspace of the same model: what [`crate::dynamics::body_poses`] starts from and
    /// restores.
    pub fn copy_poses(&mut self, from: &Workspace, bodies: impl IntoIterator<Item = usize>) {
        for b in bodies {
            self.x_parent[b] = from.x_parent[b];
            self.x_ground[b] = from.x_ground[b];
            self.rotation[b] = from.rotation[b];
            self.origin[b] = from.origin[b];
        }
    }

    /// Allocates a workspace sized for `model`.
    pub fn new(model: &Model) -> Self {
        let nb = model.bodies.len();
        let nv = model.nv();
        Self {
            joint: vec![JointState::default(); nb.saturating_sub(1)],
            x_parent: vec![Transform::identity(); nb],
            x_ground: vec![Transform::identity(); nb],
            rotation: vec![Mat3::identity(); nb],
            origin: vec![Vec3::zeros(); nb],
            column: vec![Motion::zero(); nv],
            velocity: vec![Motion::zero(); nb],
            acceleration: vec![Motion::zero(); nb],
            joint_force: vec![Force::zero(); nb],
            tau: DVector::zeros(nv),
            composite: vec![Matrix6::zeros(); nb],
            mass_matrix: DMatrix::zeros(nv, nv),
            cholesky: DMatrix::zeros(nv, nv),
            qdd: DVector::zeros(nv),
            scratch: DVector::zeros(nv),
            zeros: vec![0.0; nv],
        }
    }
}
