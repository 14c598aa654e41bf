//! The public time-series API: MTU length/speed + neural input → tendon force.

use super::activation::Branch;
use super::error::VirtualMuscleError;
use super::mtu::{EvaluationMemo, MAX_POOLS, MuscleOutputs, PoolLayout, Tendon, VirtualMuscle};
use crate::replay::integrator::{
    AdaptiveSettings, Dense, Dopri5, IntegratorError, OdeSystem, RhsError, Rodas4, RodasStepView,
    RosenbrockStats, Span, StepControl, StepView,
};

/// The inputs of one musculotendon unit, sampled at common times.
#[derive(Clone, Copy, Debug)]
pub struct MtuInput<'a> {
    /// Sample times, s, strictly increasing (at least 2).
    pub times: &'a [f64],
    /// MTU length at each time, m.
    pub length: &'a [f64],
    /// MTU lengthening speed at each time, m/s (positive lengthening). Used with `length` for
    /// a cubic Hermite interpolation between samples.
    pub speed: &'a [f64],
    /// Neural input `f_env ≥ 0` at each time, in f0.5 (the firing rate as a multiple of the
    /// rate giving half tetanic force at L0; unbounded), interpolated linearly. Every fibre
    /// pool receives the same input.
    pub neural: &'a [f64],
}

/// Which integrator [`MtuSimulator`] uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Method {
    /// RODAS4 (stiffly accurate Rosenbrock, [`Rodas4`]). The default: the tendon is stiff.
    #[default]
    Rodas4,
    /// Dormand–Prince 5(4) ([`Dopri5`]), for comparison.
    Dopri5,
}

/// Integration settings.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SimulationSettings {
    /// Relative tolerance (default 1e-6).
    pub rtol: f64,
    /// Absolute tolerance on the normalised states (L0, f0.5; default 1e-8).
    pub atol: f64,
    /// Largest step, s (default `None`).
    pub h_max: Option<f64>,
    /// Step limit, accepted plus rejected over the whole run (default 200 000).
    pub max_steps: usize,
    /// Integrator (default RODAS4).
    pub method: Method,
    /// How the integration steps over the input samples (default [`Stepping::Piecewise`]).
    pub stepping: Stepping,
}

/// How [`MtuSimulator`] integrates over the sampled inputs.
///
/// The neural input is interpolated linearly, so the right-hand side has a kink at every sample
/// time, and the time constant of eq. 4.18 jumps where `f_int − f_eff` changes sign (the
/// rise/fall switch). An integrator stepping across either sees a non-smooth right-hand side
/// and rejects steps until it has shrunk its step onto it.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Stepping {
    /// Restart the integration at every sample time (outputs are the states there) and at
    /// every rise/fall switch: each piece holds every pool's branch fixed, a switch is found
    /// on the dense output by bisection (to a few ulps of t) and the piece ends there; the next
    /// piece starts from the dense state with the branch flipped and the previous step size.
    /// The same solution as [`Stepping::Continuous`], without stepping across the kinks. The
    /// default.
    #[default]
    Piecewise,
    /// One integration over the whole span, the branch taken from the state at every
    /// evaluation and outputs from the dense output (what the simulator did first; the
    /// reference for [`Stepping::Piecewise`]).
    Continuous,
}

impl SimulationSettings {
    /// The integrator settings of either method: these tolerances and step limits, the
    /// method's defaults otherwise.
    fn adaptive<const P: u32>(&self) -> AdaptiveSettings<P>
    where
        AdaptiveSettings<P>: Default,
    {
        AdaptiveSettings {
            h_max: self.h_max,
            max_steps: self.max_steps,
            ..AdaptiveSettings::with_tolerances(self.rtol, self.atol)
        }
    }
}

impl Default for SimulationSettings {
    fn default() -> Self {
        Self {
            rtol: 1e-6,
            atol: 1e-8,
            h_max: None,
            max_steps: 200_000,
            method: Method::Rodas4,
            stepping: Stepping::Piecewise,
        }
    }
}

/// The response at each input time.
#[derive(Clone, Debug, Default, PartialEq)]
pub struct MtuResponse {
    /// Tendon force, N.
    pub tendon_force: Vec<f64>,
    /// Fibre length, m.
    pub fibre_length: Vec<f64>,
    /// Fibre lengthening velocity, m/s.
    pub fibre_velocity: Vec<f64>,
    /// PCSA-weighted activation `Σ w_p Af_p`.
    pub activation: Vec<f64>,
    /// Active fibre force `Σ w_p Af_p FL_p FV_p`, N (along the fibre).
    pub active_force: Vec<f64>,
    /// Passive fibre force PE1 + PE2, N (along the fibre).
    pub passive_force: Vec<f64>,
    /// cos α.
    pub cos_alpha: Vec<f64>,
    /// The state at each time (`state_dimension` values per time, row after row).
    pub states: Vec<f64>,
    /// Integrator work.
    pub stats: RosenbrockStats,
}

impl MtuResponse {
    fn resize(&mut self, n: usize, dim: usize) {
        for v in [
            &mut self.tendon_force,
            &mut self.fibre_length,
            &mut self.fibre_velocity,
            &mut self.activation,
            &mut self.active_force,
            &mut self.passive_force,
            &mut self.cos_alpha,
        ] {
            v.clear();
            v.resize(n, f64::NAN);
        }
        self.states.clear();
        self.states.resize(n * dim, f64::NAN);
    }
}

/// Tendon force of `muscle` over `input` (one call, allocating its integrator). For many
/// calls without allocation, keep an [`MtuSimulator`].
///
/// ```
/// use recruit::muscle::virtual_muscle::*;
/// let mtu = MtuParameters {
///     name: "demo".into(),
///     max_isometric_force: 1000.0,
///     optimal_fiber_length: 0.1,
///     pennation_angle: 0.0,
///     tendon_length_at_f0: 0.2,
///     l_max: 1.2,
/// };
/// let m = VirtualMuscle::new(mtu, Composition::default(), ActivationOptions::default(),
///     Tendon::Compliant).unwrap();
/// let times: Vec<f64> = (0..=50).map(|k| k as f64 * 0.01).collect();
/// let length = vec![0.3; times.len()];
/// let speed = vec![0.0; times.len()];
/// let neural = vec![1.0; times.len()];
/// let r = tendon_force(&m, &MtuInput { times: &times, length: &length, speed: &speed,
///     neural: &neural }, &SimulationSettings::default()).unwrap();
/// assert!(r.tendon_force.iter().all(|f| *f > 0.0 && *f < 1000.0));
/// ```
pub fn tendon_force(
    muscle: &VirtualMuscle,
    input: &MtuInput<'_>,
    settings: &SimulationSettings,
) -> Result<MtuResponse, VirtualMuscleError> {
    let mut sim = MtuSimulator::new(muscle, settings)?;
    let mut out = MtuResponse::default();
    sim.run(muscle, input, &mut out)?;
    Ok(out)
}

/// A reusable simulator for muscles of one state dimension: the integrator and buffers are
/// allocated once; [`MtuSimulator::run`] allocates only when `out` must grow.
pub struct MtuSimulator {
    settings: SimulationSettings,
    integrator: Integrator,
    y: Vec<f64>,
    scratch: Vec<f64>,
    dim: usize,
}

impl MtuSimulator {
    /// A simulator for `muscle`'s state dimension.
    pub fn new(
        muscle: &VirtualMuscle,
        settings: &SimulationSettings,
    ) -> Result<Self, VirtualMuscleError> {
        let n = muscle.state_dimension();
        let wrap = |source| VirtualMuscleError::Integrator {
            muscle: muscle.mtu().name.clone(),
            source,
        };
        let integrator = match settings.method {
            Method::Rodas4 => {
                Integrator::Rodas4(Rodas4::new(n, settings.adaptive()).map_err(wrap)?)
            }
            Method::Dopri5 => {
                Integrator::Dopri5(Dopri5::new(n, settings.adaptive()).map_err(wrap)?)
            }
        };
        Ok(Self {
            settings: *settings,
            integrator,
            y: vec![0.0; n],
            scratch: vec![0.0; n],
            dim: n,
        })
    }

    /// Simulates `muscle` (same state dimension as at construction) over `input`, starting
    /// from its consistent initial state, and writes the response at every input time into
    /// `out`.
    pub fn run(
        &mut self,
        muscle: &VirtualMuscle,
        input: &MtuInput<'_>,
        out: &mut MtuResponse,
    ) -> Result<(), VirtualMuscleError> {
        let name = &muscle.mtu().name;
        validate_input(name, input)?;
        let n = muscle.state_dimension();
        if n != self.dim {
            return Err(VirtualMuscleError::InvalidInput {
                muscle: name.clone(),
                series: "times",
                problem: format!(
                    "cannot be simulated by a simulator built for {} states (the muscle has {n})",
                    self.dim
                ),
            });
        }
        let times = input.times;
        let t0 = times[0];
        let t_end = *times.last().expect("validated");
        muscle.initial_state(
            t0,
            input.length[0],
            input.speed[0],
            input.neural[0],
            &mut self.y,
        )?;
        out.resize(times.len(), n);
        let mut system = MtuSystem {
            muscle,
            input: *input,
            cursor: 0,
            v_guess: 0.0,
            branches: [Branch::Rise; MAX_POOLS],
            hold: self.settings.stepping == Stepping::Piecewise,
            memo: (self.settings.method == Method::Rodas4).then(EvaluationMemo::default),
            last_at: None,
        };
        let f0 = muscle.mtu().max_isometric_force;
        let l0 = muscle.mtu().optimal_fiber_length;
        let record = |out: &mut MtuResponse, k: usize, o: &MuscleOutputs, y: &[f64]| {
            out.tendon_force[k] = o.tendon_force * f0;
            out.fibre_length[k] = o.fibre_length * l0;
            out.fibre_velocity[k] = o.fibre_velocity * l0;
            out.activation[k] = o.activation;
            out.active_force[k] = o.active * f0;
            out.passive_force[k] = o.passive * f0;
            out.cos_alpha[k] = o.cos_alpha;
            out.states[k * y.len()..(k + 1) * y.len()].copy_from_slice(y);
        };
        let o = system.outputs(t0, &self.y);
        record(out, 0, &o, &self.y);
        let wrap = |source: IntegratorError| VirtualMuscleError::Integrator {
            muscle: name.clone(),
            source,
        };
        out.stats = RosenbrockStats::default();
        match self.settings.stepping {
            Stepping::Continuous => {
                self.run_continuous(&mut system, times, out, &record)
                    .map_err(wrap)?;
            }
            Stepping::Piecewise => {
                let max_steps = self.settings.max_steps;
                let mut t = t0;
                let mut h_next = None;
                for k in 1..times.len() {
                    let knot = times[k];
                    while t < knot {
                        for (b, lay) in system.branches.iter_mut().zip(muscle.layout()) {
                            *b = Branch::of(self.y[lay.f_int], self.y[lay.f_int + 1]);
                        }
                        let piece = self.piece(&mut system, t, knot, h_next).map_err(wrap)?;
                        out.stats += piece.stats;
                        h_next = Some(piece.h_next);
                        t = match piece.switch {
                            Some(t_switch) => {
                                self.y.copy_from_slice(&self.scratch);
                                t_switch
                            }
                            None => knot,
                        };
                        if out.stats.steps.steps() > max_steps {
                            return Err(wrap(IntegratorError::MaxSteps {
                                t,
                                t_end,
                                max_steps,
                            }));
                        }
                    }
                    let o = system.outputs(knot, &self.y);
                    record(out, k, &o, &self.y);
                }
            }
        }
        Ok(())
    }

    /// The whole span in one integration, the branch of eq. 4.18 taken from the state at
    /// every evaluation, outputs from the dense output ([`Stepping::Continuous`]).
    fn run_continuous(
        &mut self,
        system: &mut MtuSystem<'_>,
        times: &[f64],
        out: &mut MtuResponse,
        record: &impl Fn(&mut MtuResponse, usize, &MuscleOutputs, &[f64]),
    ) -> Result<(), IntegratorError> {
        let (t0, t_end) = (times[0], *times.last().expect("validated"));
        let mut next = 1;
        let scratch = &mut self.scratch;
        let mut sys2 = system.clone_for_hook();
        let mut at_step_end = |t: f64, dense: &dyn DenseOutput| {
            while next < times.len() && times[next] <= t {
                dense.eval(times[next], scratch);
                let o = sys2.outputs(times[next], scratch);
                record(out, next, &o, scratch);
                next += 1;
            }
            StepControl::Continue
        };
        out.stats = self.integrator.integrate(
            system,
            Span::new(t0, t_end),
            &mut self.y,
            None,
            &mut |_, t, _, dense| at_step_end(t, dense),
        )?;
        Ok(())
    }

    /// One piece of [`Stepping::Piecewise`]: from `(t, self.y)` towards `t_end` with the
    /// branches in `system` held, stopping early at the first branch switch (its time in
    /// [`Piece::switch`], the state there in `self.scratch`).
    fn piece(
        &mut self,
        system: &mut MtuSystem<'_>,
        t: f64,
        t_end: f64,
        h_init: Option<f64>,
    ) -> Result<Piece, IntegratorError> {
        // The previous step, shortened so that a whole number of steps fills the piece (no
        // remainder step at its end).
        let h_init = h_init.map(|h| {
            let span = t_end - t;
            span / (span / h).ceil().max(1.0)
        });
        let mut watch = SwitchWatch {
            branches: system.branches,
            layout: system.muscle.layout(),
            at: &mut self.scratch,
            switch: None,
            h: [0.0; 2],
        };
        let stats = self.integrator.integrate(
            system,
            Span::new(t, t_end),
            &mut self.y,
            h_init,
            &mut |t_prev, t, y, dense| watch.step(t_prev, t, y, dense),
        )?;
        Ok(Piece {
            stats,
            switch: watch.switch,
            h_next: watch.h[0].max(watch.h[1]),
        })
    }
}

/// What one piece of a piecewise integration did.
struct Piece {
    stats: RosenbrockStats,
    /// The time of the first branch switch, if the piece stopped there.
    switch: Option<f64>,
    /// The first trial step for the next piece: the larger of the last two accepted steps.
    h_next: f64,
}

/// The dense output of either integrator.
trait DenseOutput {
    fn eval(&self, t: f64, out: &mut [f64]);
    fn eval_component(&self, t: f64, i: usize) -> f64;
}

impl<const M: usize> DenseOutput for Dense<'_, M> {
    fn eval(&self, t: f64, out: &mut [f64]) {
        Dense::eval(self, t, out);
    }
    fn eval_component(&self, t: f64, i: usize) -> f64 {
        Dense::eval_component(self, t, i)
    }
}

/// A step hook of [`Integrator::integrate`]: `(t_prev, t, y(t), dense output over the step)`.
type EndOfStep<'a> = dyn FnMut(f64, f64, &[f64], &dyn DenseOutput) -> StepControl + 'a;

/// The integrator of [`SimulationSettings::method`], built once for the state dimension.
enum Integrator {
    Rodas4(Rodas4),
    Dopri5(Dopri5),
}

impl Integrator {
    /// Integrates over `span` from `y` (the final state out), `h_init` the first trial step
    /// (`None`: the method's default), calling `hook` after each accepted step. The counters of
    /// DOPRI5 are RODAS4's without Jacobians or decompositions.
    fn integrate(
        &mut self,
        system: &mut MtuSystem<'_>,
        span: Span,
        y: &mut [f64],
        h_init: Option<f64>,
        hook: &mut EndOfStep<'_>,
    ) -> Result<RosenbrockStats, IntegratorError> {
        match self {
            Integrator::Rodas4(rodas) => {
                rodas.set_h_init(h_init)?;
                let mut step = |v: &RodasStepView<'_>| hook(v.t_prev, v.t, v.y, &v.dense);
                Ok(rodas.integrate(system, span, y, Some(&mut step))?.stats)
            }
            Integrator::Dopri5(dopri) => {
                dopri.set_h_init(h_init)?;
                let mut step = |v: &StepView<'_>| hook(v.t_prev, v.t, v.y, &v.dense);
                let steps = dopri
                    .integrate(system, span, y, &mut [], Some(&mut step))?
                    .stats;
                Ok(RosenbrockStats {
                    steps,
                    ..RosenbrockStats::default()
                })
            }
        }
    }
}

/// Watches the accepted steps of a piece for a switch of any pool's branch of eq. 4.18 (the
/// sign of `f_int − f_eff`) away from the held one, and locates the first on the dense output.
struct SwitchWatch<'a> {
    branches: [Branch; MAX_POOLS],
    layout: &'a [PoolLayout],
    /// The state at the switch (from the dense output).
    at: &'a mut [f64],
    switch: Option<f64>,
    /// The last two accepted steps.
    h: [f64; 2],
}

impl SwitchWatch<'_> {
    fn step(&mut self, t_prev: f64, t: f64, y: &[f64], dense: &dyn DenseOutput) -> StepControl {
        self.h = [self.h[1], t - t_prev];
        let mut first: Option<f64> = None;
        for (k, lay) in self.layout.iter().enumerate() {
            let held = self.branches[k];
            if Branch::of(y[lay.f_int], y[lay.f_int + 1]) == held {
                continue;
            }
            // Bisection for the first time in (t_prev, t] where the branch differs from the
            // held one; `hi` is always on the new side.
            let g = |s: f64| {
                let (fi, fe) = (
                    dense.eval_component(s, lay.f_int),
                    dense.eval_component(s, lay.f_int + 1),
                );
                Branch::of(fi, fe) != held
            };
            let (mut lo, mut hi) = (t_prev, first.map_or(t, |f| f.min(t)));
            if !g(hi) {
                continue;
            }
            while hi - lo > 4.0 * f64::EPSILON * hi.abs().max(1.0) {
                let mid = 0.5 * (lo + hi);
                if mid <= lo || mid >= hi {
                    break;
                }
                if g(mid) {
                    hi = mid;
                } else {
                    lo = mid;
                }
            }
            first = Some(hi);
        }
        match first {
            Some(ts) => {
                dense.eval(ts, self.at);
                self.switch = Some(ts);
                StepControl::Stop
            }
            None => StepControl::Continue,
        }
    }
}

fn validate_input(name: &str, input: &MtuInput<'_>) -> Result<(), VirtualMuscleError> {
    let err = |series, problem: String| {
        Err(VirtualMuscleError::InvalidInput {
            muscle: name.to_string(),
            series,
            problem,
        })
    };
    let n = input.times.len();
    if n < 2 {
        return err("times", format!("has {n} samples; at least 2 are needed"));
    }
    for (series, v) in [
        ("length", input.length),
        ("speed", input.speed),
        ("neural", input.neural),
    ] {
        if v.len() != n {
            return err(
                series,
                format!("has {} samples but `times` has {n}", v.len()),
            );
        }
        if let Some(k) = v.iter().position(|x| !x.is_finite()) {
            return err(series, format!("sample {k} is {} (not finite)", v[k]));
        }
    }
    if let Some(k) = input.neural.iter().position(|&x| x < 0.0) {
        return err(
            "neural",
            format!(
                "sample {k} (t = {} s) is {}: the neural input is a firing frequency and must be ≥ 0",
                input.times[k], input.neural[k]
            ),
        );
    }
    if let Some(k) = input.length.iter().position(|&x| x <= 0.0) {
        return err(
            "length",
            format!("sample {k} is {} m: must be > 0", input.length[k]),
        );
    }
    if let Some(k) = (1..n).find(|&k| {
        input.times[k] <= input.times[k - 1]
            || !input.times[k].is_finite()
            || !input.times[k - 1].is_finite()
    }) {
        return err(
            "times",
            format!(
                "sample {k} ({}) is not after the previous one",
                input.times[k]
            ),
        );
    }
    Ok(())
}

/// The ODE of one muscle driven by sampled inputs.
struct MtuSystem<'a> {
    muscle: &'a VirtualMuscle,
    input: MtuInput<'a>,
    cursor: usize,
    v_guess: f64,
    /// The branch of eq. 4.18 of each pool, used when `hold` ([`Stepping::Piecewise`]);
    /// otherwise each evaluation takes it from the state.
    branches: [Branch; MAX_POOLS],
    hold: bool,
    /// The parts of the last evaluation ([`VirtualMuscle::evaluate_memo`]), for RODAS4 (whose
    /// finite-difference Jacobian perturbs one state at a time).
    memo: Option<EvaluationMemo>,
    /// The last [`MtuSystem::at`]: the bits of `t` and its inputs.
    last_at: Option<(u64, (f64, f64, f64))>,
}

impl<'a> MtuSystem<'a> {
    fn clone_for_hook(&self) -> Self {
        Self {
            muscle: self.muscle,
            input: self.input,
            cursor: 0,
            v_guess: 0.0,
            branches: [Branch::Rise; MAX_POOLS],
            hold: false,
            memo: None,
            last_at: None,
        }
    }

    /// `(L_MT, V_MT, f_env)` at time `t`: cubic Hermite for the length, its derivative for the
    /// speed (0 for a compliant tendon, whose evaluation does not read it), linear for the
    /// neural input (held constant outside the sampled span).
    fn at(&mut self, t: f64) -> (f64, f64, f64) {
        if let Some((key, v)) = self.last_at
            && key == t.to_bits()
        {
            return v;
        }
        let v = self.interpolate(t);
        self.last_at = Some((t.to_bits(), v));
        v
    }

    /// [`MtuSystem::at`] without its memo.
    fn interpolate(&mut self, t: f64) -> (f64, f64, f64) {
        let ts = self.input.times;
        let n = ts.len();
        let mut k = self.cursor.min(n - 2);
        while k > 0 && t < ts[k] {
            k -= 1;
        }
        while k + 2 < n && t >= ts[k + 1] {
            k += 1;
        }
        self.cursor = k;
        let (ta, tb) = (ts[k], ts[k + 1]);
        let h = tb - ta;
        let s = ((t - ta) / h).clamp(0.0, 1.0);
        let (ya, yb) = (self.input.length[k], self.input.length[k + 1]);
        let (ma, mb) = (self.input.speed[k] * h, self.input.speed[k + 1] * h);
        let s2 = s * s;
        let s3 = s2 * s;
        let l = (2.0 * s3 - 3.0 * s2 + 1.0) * ya
            + (s3 - 2.0 * s2 + s) * ma
            + (-2.0 * s3 + 3.0 * s2) * yb
            + (s3 - s2) * mb;
        // The MTU speed only moves a rigid tendon's fibre (a compliant tendon's fibre velocity
        // comes from the force balance).
        let dl = if self.muscle.tendon() == Tendon::Rigid {
            ((6.0 * s2 - 6.0 * s) * ya
                + (3.0 * s2 - 4.0 * s + 1.0) * ma
                + (-6.0 * s2 + 6.0 * s) * yb
                + (3.0 * s2 - 2.0 * s) * mb)
                / h
        } else {
            0.0
        };
        let u = self.input.neural[k] + s * (self.input.neural[k + 1] - self.input.neural[k]);
        (l, dl, u)
    }

    fn outputs(&mut self, t: f64, y: &[f64]) -> MuscleOutputs {
        let (l, v, u) = self.at(t);
        let o = self.muscle.evaluate(l, v, u, y, None, self.v_guess);
        self.v_guess = o.fibre_velocity;
        o
    }
}

impl OdeSystem for MtuSystem<'_> {
    fn rhs(&mut self, t: f64, y: &[f64], dydt: &mut [f64]) -> Result<(), RhsError> {
        let (l, v, u) = self.at(t);
        let branches = self.hold.then_some(&self.branches);
        let o = self.muscle.evaluate_memo(
            (l, v, u),
            y,
            Some(dydt),
            self.v_guess,
            branches,
            self.memo.as_mut(),
        );
        if self.muscle.tendon() == Tendon::Compliant && o.fibre_velocity.is_finite() {
            self.v_guess = o.fibre_velocity;
        }
        Ok(())
    }
}
