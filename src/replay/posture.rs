//! The posture buffers of one evaluation of a replay's right-hand side: the reference's
//! `q`, `u`, `u̇` at `t`, the full replayed posture (the reference with the free coordinates
//! taken from the state), and the kinematics and muscle geometry computed from them. Shared by
//! the force-driven ([`super::system`]) and the muscle-driven ([`super::muscle_driven`])
//! replays, which build one per evaluation instant and reuse it (nothing allocates per step).

use super::forces::ReferenceState;
use super::reference::Reference;
use crate::dynamics::Workspace;
use crate::model::Model;
use crate::muscle::path::{MuscleGeometry, PathWorkspace, posture_geometry};

/// Posture, reference and geometry buffers, all of the model's `nv` (or muscle count).
pub(crate) struct Posture {
    /// Kinematics workspace (forward kinematics, RNEA, CRBA at `q`).
    pub(crate) ws: Workspace,
    /// Path workspace of the muscle geometry.
    pub(crate) pw: PathWorkspace,
    /// Muscle geometry at the replayed posture `(q, u)`.
    pub(crate) geom: MuscleGeometry,
    /// Muscle geometry at the reference posture `(qref, uref)`.
    pub(crate) geom_ref: MuscleGeometry,
    /// Replayed positions, rad or m (nv).
    pub(crate) q: Vec<f64>,
    /// Replayed velocities (nv).
    pub(crate) u: Vec<f64>,
    /// Reference positions at `t` (nv).
    pub(crate) qref: Vec<f64>,
    /// Reference velocities at `t` (nv).
    pub(crate) uref: Vec<f64>,
    /// Reference accelerations at `t` (nv).
    pub(crate) aref: Vec<f64>,
    /// nv zeros (the accelerations of a geometry-only forward kinematics).
    pub(crate) zeros: Vec<f64>,
    /// Accelerations given to the bias RNEA (nv): the reference's for the prescribed
    /// coordinates, 0 for the free ones (their accelerations are the unknowns).
    pub(crate) a: Vec<f64>,
    /// Whether each coordinate is free (nv).
    is_free: Vec<bool>,
}

impl Posture {
    /// Buffers for `model` with the `free` coordinates (indices) replayed.
    pub(crate) fn new(model: &Model, free: &[usize]) -> Self {
        let nv = model.nv();
        let mut is_free = vec![false; nv];
        for &i in free {
            is_free[i] = true;
        }
        Self {
            ws: Workspace::new(model),
            pw: PathWorkspace::new(model),
            geom: MuscleGeometry::new(model),
            geom_ref: MuscleGeometry::new(model),
            q: vec![0.0; nv],
            u: vec![0.0; nv],
            qref: vec![0.0; nv],
            uref: vec![0.0; nv],
            aref: vec![0.0; nv],
            zeros: vec![0.0; nv],
            a: vec![0.0; nv],
            is_free,
        }
    }

    /// The reference alone at `t` (`qref`, `uref`, `aref`; the replayed posture untouched).
    pub(crate) fn set_reference(&mut self, reference: &dyn Reference, t: f64) {
        reference.eval(t, &mut self.qref, &mut self.uref, &mut self.aref);
    }

    /// The reference state at `t` as the force sources and drives read it (after
    /// [`Posture::set`] or [`Posture::set_reference`] at `t`).
    pub(crate) fn reference_state(&self, t: f64) -> ReferenceState<'_> {
        ReferenceState {
            t,
            q: &self.qref,
            u: &self.uref,
            udot: &self.aref,
        }
    }

    /// The reference at `t`, the replayed posture (the reference with the `free` coordinates
    /// taken from the state `y = [q_f; u_f]`) and the prescribed accelerations `a`.
    pub(crate) fn set(&mut self, reference: &dyn Reference, t: f64, free: &[usize], y: &[f64]) {
        let nf = free.len();
        self.set_reference(reference, t);
        self.q.copy_from_slice(&self.qref);
        self.u.copy_from_slice(&self.uref);
        for (i, a) in self.a.iter_mut().enumerate() {
            *a = if self.is_free[i] { 0.0 } else { self.aref[i] };
        }
        for (k, &j) in free.iter().enumerate() {
            self.q[j] = y[k];
            self.u[j] = y[nf + k];
        }
    }

    /// The muscle geometry at the replayed posture into `geom` (leaves its kinematics in `ws`).
    pub(crate) fn replayed_geometry(&mut self, model: &Model) {
        posture_geometry(
            model,
            &mut self.ws,
            &self.q,
            &self.u,
            &self.zeros,
            &mut self.pw,
            &mut self.geom,
        );
    }

    /// The muscle geometry at the reference posture into `geom_ref` (leaves its kinematics in
    /// `ws`).
    pub(crate) fn reference_geometry(&mut self, model: &Model) {
        posture_geometry(
            model,
            &mut self.ws,
            &self.qref,
            &self.uref,
            &self.zeros,
            &mut self.pw,
            &mut self.geom_ref,
        );
    }
}
