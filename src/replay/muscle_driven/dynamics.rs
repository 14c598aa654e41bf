//! The right-hand side of the muscle-driven replay: skeleton, Virtual Muscles and afferent
//! filters integrated together, the reflex loops reading the past from the dense history.
//!
//! State `y = [q_f; u_f; muscle states (model order, each [`VirtualMuscle::layout`]);
//! afferent filter states along the replay; the same along the reference]`. At time `t`:
//! 1. the prescribed coordinates from the reference, the free ones from `y`; muscle geometry at
//!    the replayed posture;
//! 2. the drive at `t` (feedforward inputs, recruited actuator outputs and load forces);
//! 3. each loop's delayed afferent rate `r(t − Δ)` from the history (the state at `t − Δ` and
//!    the muscle outputs there) minus its offset (a constant, or the rate along the reference at
//!    `t − Δ`), summed into the inputs by the reflex law;
//! 4. each muscle's tendon force from its state and input, applied along its path;
//! 5. `M_ff q̈_f = τ_f − (b + M_fp q̈_p)_f` (as the force-driven replay).

use std::cell::RefCell;

use super::{DriveBuffers, MuscleDrive, MuscleFeedback};
use crate::dynamics::rnea;
use crate::feedback::{MuscleSignals, Offset, loop_term};
use crate::model::Model;
use crate::muscle::path::MuscleGeometry;
use crate::muscle::virtual_muscle::{MuscleOutputs, VirtualMuscle};
use crate::replay::integrator::{DenseHistory, OdeSystem, RhsError};
use crate::replay::posture::Posture;
use crate::replay::reference::Reference;
use crate::replay::system::{free_accelerations, free_mass_matrix};
use crate::trial::add_actuator_forces;
use nalgebra::DMatrix;

/// Where each part of the state sits.
#[derive(Clone, Debug)]
pub(crate) struct Layout {
    /// Start of each muscle's states.
    pub(crate) muscle: Vec<usize>,
    /// Start of the afferent filter states along the replay.
    pub(crate) bank: usize,
    /// Start of the afferent filter states along the reference.
    pub(crate) bank_ref: usize,
    /// State dimension.
    pub(crate) n: usize,
}

impl Layout {
    pub(crate) fn new(nf: usize, muscles: &[VirtualMuscle], bank_order: usize) -> Self {
        let mut muscle = Vec::with_capacity(muscles.len());
        let mut k = 2 * nf;
        for m in muscles {
            muscle.push(k);
            k += m.state_dimension();
        }
        Self {
            muscle,
            bank: k,
            bank_ref: k + bank_order,
            n: k + 2 * bank_order,
        }
    }
    pub(crate) fn muscle_states<'y>(
        &self,
        muscles: &[VirtualMuscle],
        m: usize,
        y: &'y [f64],
    ) -> &'y [f64] {
        &y[self.muscle[m]..self.muscle[m] + muscles[m].state_dimension()]
    }
}

/// Geometry and muscle outputs at one (possibly delayed) instant.
struct Snapshot {
    posture: Posture,
    signals: Vec<MuscleSignals>,
    signals_ref: Vec<MuscleSignals>,
    drive: DriveBuffers,
    drive_t: f64,
}

impl Snapshot {
    fn new(model: &Model, free: &[usize]) -> Self {
        let nm = model.muscles.len();
        Self {
            posture: Posture::new(model, free),
            signals: vec![MuscleSignals::default(); nm],
            signals_ref: vec![MuscleSignals::default(); nm],
            drive: DriveBuffers::new(model),
            drive_t: f64::NAN,
        }
    }
}

/// The signals an afferent reads from a muscle's outputs (fibre stretch beyond the rest length
/// L0, its rate, tendon force over F0, activation as the fusimotor-linked EMG).
fn signals_of(vm: &VirtualMuscle, out: &MuscleOutputs) -> MuscleSignals {
    let l0 = vm.mtu().optimal_fiber_length;
    MuscleSignals {
        stretch: (out.fibre_length - 1.0) * l0,
        velocity: out.fibre_velocity * l0,
        force: out.tendon_force,
        emg: out.activation,
    }
}

/// Everything one evaluation needs, preallocated.
pub(crate) struct MuscleDynamics<'m> {
    pub(crate) model: &'m Model,
    pub(crate) muscles: &'m [VirtualMuscle],
    pub(crate) feedback: Option<&'m MuscleFeedback>,
    pub(crate) free: Vec<usize>,
    pub(crate) layout: Layout,
    pub(crate) t0: f64,
    now: Snapshot,
    past: Snapshot,
    act: DMatrix<f64>,
    bias: Vec<f64>,
    tau: Vec<f64>,
    mff: Vec<f64>,
    rhs: Vec<f64>,
    y_past: Vec<f64>,
    /// Muscle outputs of the last evaluation (normalised).
    pub(crate) outputs: Vec<MuscleOutputs>,
    /// Muscle tensions of the last evaluation, N.
    pub(crate) forces: Vec<f64>,
    /// Feedback part of each muscle's input of the last evaluation, f0.5.
    pub(crate) input_fb: Vec<f64>,
    /// Total input (clamped at 0) of the last evaluation, f0.5.
    pub(crate) input: Vec<f64>,
    /// Afferent rates along the replay at `t` of the last evaluation, per channel, imp/s.
    pub(crate) rates: Vec<f64>,
    /// Per distinct loop delay: the delayed rates (channel-indexed) along the replay and the
    /// reference.
    delayed: Vec<(f64, Vec<f64>, Vec<f64>)>,
    loop_delay: Vec<usize>,
}

impl<'m> MuscleDynamics<'m> {
    pub(crate) fn new(
        model: &'m Model,
        muscles: &'m [VirtualMuscle],
        feedback: Option<&'m MuscleFeedback>,
        free: Vec<usize>,
        t0: f64,
    ) -> Self {
        let nv = model.nv();
        let nm = model.muscles.len();
        let nf = free.len();
        let order = feedback.map_or(0, |f| f.bank.order());
        let layout = Layout::new(nf, muscles, order);
        let nch = feedback.map_or(0, |f| f.bank.channels.len());
        let mut delayed: Vec<(f64, Vec<f64>, Vec<f64>)> = Vec::new();
        let mut loop_delay = Vec::new();
        if let Some(f) = feedback {
            for l in &f.settings.loops {
                let k = match delayed.iter().position(|d| d.0 == l.delay) {
                    Some(k) => k,
                    None => {
                        delayed.push((l.delay, vec![0.0; nch], vec![0.0; nch]));
                        delayed.len() - 1
                    }
                };
                loop_delay.push(k);
            }
        }
        Self {
            model,
            muscles,
            feedback,
            now: Snapshot::new(model, &free),
            past: Snapshot::new(model, &free),
            free,
            t0,
            act: DMatrix::zeros(nv, model.actuators.len()),
            bias: vec![0.0; nv],
            tau: vec![0.0; nv],
            mff: vec![0.0; nf * nf],
            rhs: vec![0.0; nf],
            y_past: vec![0.0; layout.n],
            layout,
            outputs: vec![MuscleOutputs::default(); nm],
            forces: vec![0.0; nm],
            input_fb: vec![0.0; nm],
            input: vec![0.0; nm],
            rates: vec![0.0; nch],
            delayed,
            loop_delay,
        }
    }

    /// The drive buffers of the last evaluation.
    pub(crate) fn drive(&self) -> &DriveBuffers {
        &self.now.drive
    }

    /// Posture, reference, drive, geometry (replayed and reference) and muscle signals at
    /// `(t, y)` into `snap`. The muscle outputs go to `outputs` when given.
    #[allow(clippy::too_many_arguments)]
    fn snapshot(
        model: &Model,
        muscles: &[VirtualMuscle],
        free: &[usize],
        layout: &Layout,
        snap: &mut Snapshot,
        t: f64,
        y: &[f64],
        reference: &dyn Reference,
        drive: &RefCell<&mut dyn MuscleDrive>,
        mut outputs: Option<&mut [MuscleOutputs]>,
        reference_signals: bool,
    ) -> Result<(), String> {
        snap.posture.set(reference, t, free, y);
        if snap.drive_t.to_bits() != t.to_bits() {
            drive
                .borrow_mut()
                .drive(&snap.posture.reference_state(t), &mut snap.drive)
                .map_err(|e| e.to_string())?;
            snap.drive_t = t;
        }
        snap.posture.replayed_geometry(model);
        // Muscle m's outputs at the geometry `geom` with its states in `y`.
        let evaluate = |m: usize, vm: &VirtualMuscle, geom: &MuscleGeometry| {
            let ym = layout.muscle_states(muscles, m, y);
            vm.evaluate(geom.lengths[m], geom.speeds[m], 0.0, ym, None, 0.0)
        };
        for (m, vm) in muscles.iter().enumerate() {
            let out = evaluate(m, vm, &snap.posture.geom);
            snap.signals[m] = signals_of(vm, &out);
            if let Some(o) = outputs.as_deref_mut() {
                o[m] = out;
            }
        }
        if reference_signals {
            snap.posture.reference_geometry(model);
            for (m, vm) in muscles.iter().enumerate() {
                let out = evaluate(m, vm, &snap.posture.geom_ref);
                let mut s = signals_of(vm, &out);
                s.force = snap.drive.target_force[m] / vm.mtu().max_isometric_force;
                s.emg = snap.drive.target_activation[m];
                snap.signals_ref[m] = s;
            }
        }
        Ok(())
    }

    /// `dydt = f(t, y)`; leaves the muscle outputs, forces, inputs and rates of `(t, y)`.
    pub(crate) fn eval(
        &mut self,
        t: f64,
        y: &[f64],
        dydt: &mut [f64],
        reference: &dyn Reference,
        drive: &RefCell<&mut dyn MuscleDrive>,
        history: Option<&DenseHistory>,
    ) -> Result<(), String> {
        let model = self.model;
        let muscles = self.muscles;
        let with_fb = self.feedback.is_some_and(|f| !f.settings.loops.is_empty());
        Self::snapshot(
            model,
            muscles,
            &self.free,
            &self.layout,
            &mut self.now,
            t,
            y,
            reference,
            drive,
            Some(&mut self.outputs),
            self.feedback.is_some(),
        )?;
        // Rates now, and each loop delay's rates in the past.
        self.input_fb.fill(0.0);
        if let Some(fb) = self.feedback {
            let bank = &fb.bank;
            let lay = &self.layout;
            for c in 0..bank.channels.len() {
                self.rates[c] = bank.rate(c, &self.now.signals, &y[lay.bank..lay.bank_ref]);
            }
            if with_fb {
                for d in 0..self.delayed.len() {
                    let delay = self.delayed[d].0;
                    let s = (t - delay).max(self.t0);
                    let snap_is_now = delay == 0.0 || s == t;
                    if !snap_is_now {
                        match history {
                            Some(h) => h.eval(s, &mut self.y_past),
                            None => self.y_past.copy_from_slice(y),
                        }
                        Self::snapshot(
                            model,
                            muscles,
                            &self.free,
                            lay,
                            &mut self.past,
                            s,
                            &self.y_past,
                            reference,
                            drive,
                            None,
                            true,
                        )?;
                    }
                    let (snap, yy) = if snap_is_now {
                        (&self.now, y)
                    } else {
                        (&self.past, &self.y_past[..])
                    };
                    let (_, r, r_ref) = &mut self.delayed[d];
                    for c in 0..bank.channels.len() {
                        r[c] = bank.rate(c, &snap.signals, &yy[lay.bank..lay.bank_ref]);
                        r_ref[c] = bank.rate(c, &snap.signals_ref, &yy[lay.bank_ref..lay.n]);
                    }
                }
                for (l, lp) in fb.settings.loops.iter().enumerate() {
                    let c = bank.loop_channel[l];
                    let (_, r, r_ref) = &self.delayed[self.loop_delay[l]];
                    let offset = match lp.offset {
                        Offset::Rate(v) => v,
                        Offset::Reference => r_ref[c],
                    };
                    self.input_fb[lp.target] += loop_term(lp.gain, r[c], offset);
                }
            }
            // Afferent filters along the replay and along the reference.
            let (head, tail) = dydt.split_at_mut(lay.bank_ref);
            bank.derivative(
                &self.now.signals,
                &y[lay.bank..lay.bank_ref],
                &mut head[lay.bank..],
            );
            bank.derivative(&self.now.signals_ref, &y[lay.bank_ref..lay.n], tail);
        }
        // Muscles: states and tendon forces.
        for (m, vm) in muscles.iter().enumerate() {
            let u = (self.now.drive.neural[m] + self.input_fb[m]).max(0.0);
            self.input[m] = u;
            let k = self.layout.muscle[m];
            let nm = vm.state_dimension();
            let out = vm.evaluate(
                self.now.posture.geom.lengths[m],
                self.now.posture.geom.speeds[m],
                u,
                &y[k..k + nm],
                Some(&mut dydt[k..k + nm]),
                0.0,
            );
            self.outputs[m] = out;
            self.forces[m] = out.tendon_force * vm.mtu().max_isometric_force;
        }
        // Skeleton.
        let q = &self.now.posture.q;
        let u = &self.now.posture.u;
        rnea(
            model,
            &mut self.now.posture.ws,
            q,
            u,
            &self.now.posture.a,
            &[],
        );
        self.bias
            .copy_from_slice(self.now.posture.ws.tau.as_slice());
        self.tau.copy_from_slice(&self.now.drive.generalized);
        let r = &self.now.posture.geom.moment_arms;
        for (m, &f) in self.forces.iter().enumerate() {
            if f == 0.0 {
                continue;
            }
            for c in 0..model.nv() {
                self.tau[c] += r[(c, m)] * f;
            }
        }
        add_actuator_forces(
            model,
            &self.now.posture.ws,
            &self.now.drive.actuators,
            &mut self.act,
            &mut self.tau,
        );
        free_mass_matrix(
            model,
            &mut self.now.posture.ws,
            q,
            &self.free,
            &mut self.mff,
        );
        for (k, &j) in self.free.iter().enumerate() {
            self.rhs[k] = self.tau[j] - self.bias[j];
        }
        free_accelerations(
            model,
            &self.free,
            t,
            "",
            &mut self.mff,
            &mut self.rhs,
            y,
            dydt,
        )?;
        Ok(())
    }

    /// [`Self::snapshot`] of the start `(t0, y)` into `now`, reference signals included.
    fn start_snapshot(
        &mut self,
        t0: f64,
        y: &[f64],
        reference: &dyn Reference,
        drive: &RefCell<&mut dyn MuscleDrive>,
    ) -> Result<(), String> {
        Self::snapshot(
            self.model,
            self.muscles,
            &self.free,
            &self.layout,
            &mut self.now,
            t0,
            y,
            reference,
            drive,
            None,
            true,
        )
    }

    /// Muscle states at `t0` consistent with the drive (the desired activation states when the
    /// drive gives them, else the steady state of its input) and afferent filters at their
    /// steady state, into `y` (whose `[q_f; u_f]` part is set).
    pub(crate) fn initial_state(
        &mut self,
        t0: f64,
        y: &mut [f64],
        reference: &dyn Reference,
        drive: &RefCell<&mut dyn MuscleDrive>,
    ) -> Result<(), String> {
        self.start_snapshot(t0, y, reference, drive)?;
        for (m, vm) in self.muscles.iter().enumerate() {
            let k = self.layout.muscle[m];
            let nm = vm.state_dimension();
            let d = &self.now.drive;
            vm.initial_state(
                t0,
                self.now.posture.geom.lengths[m],
                self.now.posture.geom.speeds[m],
                d.neural[m],
                &mut y[k..k + nm],
            )
            .map_err(|e| e.to_string())?;
            if let (Some(fi), Some(fe)) = (d.f_int[m], d.f_eff[m]) {
                let lay = vm.layout()[0];
                y[k + lay.f_int] = fi;
                y[k + lay.f_int + 1] = fe;
            }
        }
        // Signals with the muscle states just set.
        self.start_snapshot(t0, y, reference, drive)?;
        if let Some(fb) = self.feedback {
            let lay = &self.layout;
            let (head, tail) = y.split_at_mut(lay.bank_ref);
            fb.bank
                .steady_state(&self.now.signals, &mut head[lay.bank..]);
            fb.bank.steady_state(&self.now.signals_ref, tail);
        }
        Ok(())
    }
}

/// The muscle-driven replay as an [`OdeSystem`].
pub(crate) struct MuscleSystem<'a, 'm, 'd> {
    pub(crate) dynamics: &'a mut MuscleDynamics<'m>,
    pub(crate) reference: &'a dyn Reference,
    pub(crate) drive: &'a RefCell<&'d mut dyn MuscleDrive>,
    pub(crate) history: &'a RefCell<DenseHistory>,
}

impl OdeSystem for MuscleSystem<'_, '_, '_> {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        let h = self.history.borrow();
        self.dynamics
            .eval(t, y, dydt, self.reference, self.drive, Some(&h))
            .map_err(|message| RhsError { message })
    }
}
