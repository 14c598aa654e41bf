//! The replay's equations of motion with prescribed coordinates.
//!
//! State `y = [q_f; u_f]` (free coordinates in settings order). At time `t` the prescribed
//! coordinates take q, u, u̇ from the reference; the free accelerations solve
//!
//! `M_ff(q) q̈_f = τ_f − (b(q, u) + M_fp(q) q̈_p)_f`,
//!
//! where the bracket is `rnea(q, u, [0 for free, q̈_p for prescribed])` restricted to the free
//! rows, `M_ff` is the free block of `crba(q)`, factorised by Cholesky in a preallocated buffer,
//! and `τ = R(q) f_muscles + A(q) f_actuators + τ_direct + τ_feedback` with the moment arms `R`
//! and actuator columns `A` at the *replayed* posture.

use super::forces::{ForceBuffers, ForceSource};
use super::integrator::{OdeSystem, RhsError};
use super::posture::Posture;
use super::reference::Reference;
use super::settings::Feedback;
use crate::dynamics::{Workspace, crba, rnea};
use crate::model::Model;
use crate::muscle::path::muscle_geometry;
use crate::trial::add_actuator_forces;
use nalgebra::DMatrix;
use std::cell::RefCell;

/// Delayed muscle length/speed errors for spindle feedback: samples `(t, ΔL, ΔL̇)` from the
/// accepted steps, interpolated by cubic Lagrange polynomials through four neighbours.
#[derive(Clone, Debug, Default)]
pub(crate) struct SpindleHistory {
    times: Vec<f64>,
    /// Per time, `2·nm` values: ΔL (m) then ΔL̇ (m/s).
    values: Vec<f64>,
    width: usize,
}

impl SpindleHistory {
    pub(crate) fn new(nm: usize) -> Self {
        Self {
            times: Vec::with_capacity(4096),
            values: Vec::with_capacity(4096 * 2 * nm),
            width: 2 * nm,
        }
    }
    pub(crate) fn push(&mut self, t: f64, v: &[f64]) {
        if let Some(&last) = self.times.last()
            && t <= last
        {
            return;
        }
        self.times.push(t);
        self.values.extend_from_slice(v);
    }
    /// Values at `t` (clamped to the recorded span) into `out`.
    fn eval(&self, t: f64, out: &mut [f64]) {
        let n = self.times.len();
        let w = self.width;
        if n == 0 {
            out.fill(0.0);
            return;
        }
        if n == 1 || t <= self.times[0] {
            out.copy_from_slice(&self.values[..w]);
            return;
        }
        if t >= self.times[n - 1] {
            out.copy_from_slice(&self.values[(n - 1) * w..n * w]);
            return;
        }
        let k = self.times.partition_point(|&x| x <= t) - 1;
        let i0 = k.saturating_sub(1).min(n.saturating_sub(4));
        let m = 4.min(n);
        out.fill(0.0);
        for a in 0..m {
            let mut l = 1.0;
            for b in 0..m {
                if a != b {
                    l *= (t - self.times[i0 + b]) / (self.times[i0 + a] - self.times[i0 + b]);
                }
            }
            let row = &self.values[(i0 + a) * w..(i0 + a + 1) * w];
            for (o, v) in out.iter_mut().zip(row) {
                *o += l * v;
            }
        }
    }
}

/// Everything one evaluation of the replay's right-hand side needs, preallocated.
pub(crate) struct ReplayDynamics<'m> {
    pub(crate) model: &'m Model,
    pub(crate) free: Vec<usize>,
    pub(crate) feedback: Feedback,
    posture: Posture,
    act: DMatrix<f64>,
    pub(crate) buffers: ForceBuffers,
    bias: Vec<f64>,
    /// Open-loop generalized forces of the last evaluation (nv).
    pub(crate) tau_open: Vec<f64>,
    /// Feedback generalized forces of the last evaluation (nv).
    pub(crate) tau_fb: Vec<f64>,
    /// Feedback change of each muscle tension of the last evaluation (N).
    pub(crate) muscle_fb: Vec<f64>,
    spindle_err: Vec<f64>,
    mff: Vec<f64>,
    rhs: Vec<f64>,
    qdd: Vec<f64>,
}

impl<'m> ReplayDynamics<'m> {
    pub(crate) fn new(model: &'m Model, free: Vec<usize>, feedback: Feedback) -> Self {
        let nv = model.nv();
        let nm = model.muscles.len();
        let nf = free.len();
        let posture = Posture::new(model, &free);
        Self {
            model,
            free,
            feedback,
            posture,
            act: DMatrix::zeros(nv, model.actuators.len()),
            buffers: ForceBuffers::new(model),
            bias: vec![0.0; nv],
            tau_open: vec![0.0; nv],
            tau_fb: vec![0.0; nv],
            muscle_fb: vec![0.0; nm],
            spindle_err: vec![0.0; 2 * nm],
            mff: vec![0.0; nf * nf],
            rhs: vec![0.0; nf],
            qdd: vec![0.0; nf],
        }
    }

    pub(crate) fn nf(&self) -> usize {
        self.free.len()
    }

    /// Muscle length and speed errors `L(q) − L(q_ref)`, `L̇ − L̇_ref` into `out` (2·nm),
    /// with `self.posture.q/u/qref/uref` set. Uses the position stage of `ws` (overwritten).
    fn length_errors(&mut self, out: &mut [f64]) {
        let model = self.model;
        let nm = model.muscles.len();
        self.posture.reference_geometry(model);
        self.posture.replayed_geometry(model);
        for m in 0..nm {
            out[m] = self.posture.geom.lengths[m] - self.posture.geom_ref.lengths[m];
            out[nm + m] = self.posture.geom.speeds[m] - self.posture.geom_ref.speeds[m];
        }
    }

    /// Fills the full `q`, `u` from the reference at `t` and the free state `y`.
    fn set_state(&mut self, reference: &dyn Reference, t: f64, y: &[f64]) {
        self.posture.set(reference, t, &self.free, y);
    }

    /// Muscle length/speed errors at (t, y) for the spindle history (2·nm values).
    pub(crate) fn spindle_sample(
        &mut self,
        reference: &dyn Reference,
        t: f64,
        y: &[f64],
        out: &mut [f64],
    ) {
        self.set_state(reference, t, y);
        self.length_errors(out);
    }

    /// `dydt = f(t, y)`; also leaves `tau_open`, `tau_fb`, `muscle_fb`.
    pub(crate) fn eval(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &mut [f64],
        reference: &dyn Reference,
        source: &mut dyn ForceSource,
        history: Option<&SpindleHistory>,
    ) -> Result<(), String> {
        let model = self.model;
        let nf = self.free.len();
        let nm = model.muscles.len();
        self.set_state(reference, t, y);
        self.buffers.clear();
        source
            .forces(&self.posture.reference_state(t), &mut self.buffers)
            .map_err(|e| e.to_string())?;
        // Spindle: muscle length errors, current or delayed.
        self.muscle_fb.fill(0.0);
        let mut err = std::mem::take(&mut self.spindle_err);
        if let Feedback::Spindle {
            length_gain,
            velocity_gain,
            delay_s,
        } = self.feedback
            && nm > 0
        {
            match history {
                Some(h) if delay_s > 0.0 => h.eval(t - delay_s, &mut err),
                _ => self.length_errors(&mut err),
            }
            for (m, muscle) in model.muscles.iter().enumerate() {
                let k = muscle.max_isometric_force / muscle.optimal_fiber_length;
                let df = k * (length_gain * err[m] + velocity_gain * err[nm + m]);
                let f = self.buffers.muscles[m];
                self.muscle_fb[m] = (f + df).max(0.0) - f;
            }
        }
        self.spindle_err = err;
        // Bias with prescribed accelerations; leaves the position stage at q.
        rnea(
            model,
            &mut self.posture.ws,
            &self.posture.q,
            &self.posture.u,
            &self.posture.a,
            &[],
        );
        self.bias.copy_from_slice(self.posture.ws.tau.as_slice());
        self.tau_open.copy_from_slice(&self.buffers.generalized);
        self.tau_fb.fill(0.0);
        if nm > 0 {
            muscle_geometry(
                model,
                &self.posture.ws,
                &self.posture.q,
                &self.posture.u,
                &mut self.posture.pw,
                &mut self.posture.geom,
            );
            let r = &self.posture.geom.moment_arms;
            for m in 0..nm {
                let f = self.buffers.muscles[m];
                let df = self.muscle_fb[m];
                if f == 0.0 && df == 0.0 {
                    continue;
                }
                for c in 0..model.nv() {
                    let rc = r[(c, m)];
                    self.tau_open[c] += rc * f;
                    self.tau_fb[c] += rc * df;
                }
            }
        }
        add_actuator_forces(
            model,
            &self.posture.ws,
            &self.buffers.actuators,
            &mut self.act,
            &mut self.tau_open,
        );
        free_mass_matrix(
            model,
            &mut self.posture.ws,
            &self.posture.q,
            &self.free,
            &mut self.mff,
        );
        if let Feedback::Pd { kp, kv, scale } = self.feedback {
            // τ_fb = M_ff · scale · (kp e + kv ė) on the free rows.
            for (k, &j) in self.free.iter().enumerate() {
                self.qdd[k] = scale
                    * (kp * (self.posture.qref[j] - self.posture.q[j])
                        + kv * (self.posture.uref[j] - self.posture.u[j]));
            }
            for (a, &i) in self.free.iter().enumerate() {
                let mut s = 0.0;
                for b in 0..nf {
                    s += self.mff[a * nf + b] * self.qdd[b];
                }
                self.tau_fb[i] = s;
            }
        }
        for (k, &j) in self.free.iter().enumerate() {
            self.rhs[k] = self.tau_open[j] + self.tau_fb[j] - self.bias[j];
        }
        free_accelerations(
            model,
            &self.free,
            t,
            ": check the bodies they move have mass and inertia",
            &mut self.mff,
            &mut self.rhs,
            y,
            dydt,
        )?;
        Ok(())
    }
}

/// The free block `M_ff` (row-major `nf × nf`, `nf = free.len()`) of the mass matrix
/// `crba(q)` into `mff`; leaves the whole mass matrix in `ws`.
pub(crate) fn free_mass_matrix(
    model: &Model,
    ws: &mut Workspace,
    q: &[f64],
    free: &[usize],
    mff: &mut [f64],
) {
    let nf = free.len();
    crba(model, ws, q);
    for (a, &i) in free.iter().enumerate() {
        for (b, &j) in free.iter().enumerate() {
            mff[a * nf + b] = ws.mass_matrix[(i, j)];
        }
    }
}

/// Solves `M_ff q̈_f = rhs` in place (factorising `mff`, see [`cholesky_solve`]) and writes
/// `dydt = [u_f; q̈_f]` for the state `y = [q_f; u_f]`. A failing pivot is reported by its
/// coordinate and `t`, followed by `hint`.
#[allow(clippy::too_many_arguments)]
pub(crate) fn free_accelerations(
    model: &Model,
    free: &[usize],
    t: f64,
    hint: &str,
    mff: &mut [f64],
    rhs: &mut [f64],
    y: &[f64],
    dydt: &mut [f64],
) -> Result<(), String> {
    let nf = free.len();
    cholesky_solve(mff, nf, rhs).map_err(|k| {
        format!(
            "mass matrix of the free coordinates is not positive definite at '{}' (t = {t} s){hint}",
            model.coordinates[free[k]].name
        )
    })?;
    dydt[..nf].copy_from_slice(&y[nf..2 * nf]);
    dydt[nf..2 * nf].copy_from_slice(rhs);
    Ok(())
}

/// In-place Cholesky of the row-major `n × n` SPD matrix `a` (lower triangle) and solve of
/// `a x = b` into `b`. Returns the failing pivot index.
pub(crate) fn cholesky_solve(a: &mut [f64], n: usize, b: &mut [f64]) -> Result<(), usize> {
    for j in 0..n {
        let mut d = a[j * n + j];
        for k in 0..j {
            d -= a[j * n + k] * a[j * n + k];
        }
        if d.is_nan() || d <= 0.0 || !d.is_finite() {
            return Err(j);
        }
        let d = d.sqrt();
        a[j * n + j] = d;
        for i in j + 1..n {
            let mut s = a[i * n + j];
            for k in 0..j {
                s -= a[i * n + k] * a[j * n + k];
            }
            a[i * n + j] = s / d;
        }
    }
    for i in 0..n {
        let mut s = b[i];
        for k in 0..i {
            s -= a[i * n + k] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= a[k * n + i] * b[k];
        }
        b[i] = s / a[i * n + i];
    }
    Ok(())
}

/// The replay as an [`OdeSystem`].
pub(crate) struct ReplaySystem<'a, 'm> {
    pub(crate) dynamics: &'a mut ReplayDynamics<'m>,
    pub(crate) reference: &'a dyn Reference,
    pub(crate) source: &'a mut dyn ForceSource,
    pub(crate) history: Option<&'a RefCell<SpindleHistory>>,
}

impl OdeSystem for ReplaySystem<'_, '_> {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        let h = self.history.map(|h| h.borrow());
        self.dynamics
            .eval(t, y, dydt, self.reference, self.source, h.as_deref())
            .map_err(|message| RhsError { message })
    }
}
