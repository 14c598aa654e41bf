//! RODAS4: a stiffly accurate, L-stable Rosenbrock method of order 4(3) with a 3rd-order
//! dense output, for stiff systems such as a musculotendon unit with a stiff tendon.
//!
//! Hairer & Wanner, *Solving Ordinary Differential Equations II* (2nd ed., 1996), §IV.7, the
//! method in the form (7.4'): with `E = I/(hγ) − J`, stage `i` solves
//! `E·u_i = f(t + α_i h, y + Σ_j a_ij u_j) + Σ_j (c_ij/h)·u_j + γ_i h ∂f/∂t`; the last two
//! stages sit at `t + h` (stiffly accurate), `ŷ = y + Σ a_5j u_j + u_5` is the 3rd-order
//! embedded solution and `y₁ = ŷ + u_6` the 4th-order one, so `u_6` is the error estimate.
//! The coefficients are those published for RODAS4 (Table 7.2 there); the dense output is
//! `y(t + s h) = y₀ + s·(y₁ − y₀ + (1 − s)·(r₂ + s·r₃))` with `r₂ = Σ d_2j u_j`,
//! `r₃ = Σ d_3j u_j` (§IV.7, "dense output").
//!
//! The Jacobian `J = ∂f/∂y` and `∂f/∂t` are formed by forward differences once per step
//! (`n + 1` extra evaluations; a retry after a rejected trial starts from the same state and
//! reuses them with `f`, as Hairer's `RODAS` does); `E` is factored by a dense LU with partial pivoting in buffers
//! allocated once, so a step does not allocate. This suits the small systems of one muscle
//! (a few states); large systems want a sparse or analytic Jacobian.

use super::adaptive::{Adaptive, Stages};
use super::control::StepSizeController;
use super::dense::{AcceptedStep, Dense};
use super::{
    AdaptiveSettings, IntegratorError, OdeSystem, Span, Stats, StepControl, check_start, eval,
    first_non_finite,
};

mod coef {
    pub const GAMMA: f64 = 0.25;
    pub const C2: f64 = 0.386;
    pub const C3: f64 = 0.21;
    pub const C4: f64 = 0.63;
    pub const D1: f64 = 0.25;
    pub const D2: f64 = -0.1043;
    pub const D3: f64 = 0.1035;
    pub const D4: f64 = -0.036_200_000_000_000_23;
    pub const A21: f64 = 1.544;
    pub const A31: f64 = 0.946_678_528_081_582_6;
    pub const A32: f64 = 0.255_701_169_898_328_4;
    pub const A41: f64 = 3.314_825_187_068_521;
    pub const A42: f64 = 2.896_124_015_972_201;
    pub const A43: f64 = 0.998_641_913_997_781_7;
    pub const A51: f64 = 1.221_224_509_226_641;
    pub const A52: f64 = 6.019_134_481_288_629;
    pub const A53: f64 = 12.537_083_329_320_87;
    pub const A54: f64 = -0.687_886_036_105_895;
    pub const C21: f64 = -5.6688;
    pub const C31: f64 = -2.430_093_356_833_875;
    pub const C32: f64 = -0.206_359_915_709_191_5;
    pub const C41: f64 = -0.107_352_905_815_137_5;
    pub const C42: f64 = -9.594_562_251_023_355;
    pub const C43: f64 = -20.470_286_148_096_16;
    pub const C51: f64 = 7.496_443_313_967_647;
    pub const C52: f64 = -10.246_804_314_643_52;
    pub const C53: f64 = -33.999_903_528_199_05;
    pub const C54: f64 = 11.708_908_932_061_6;
    pub const C61: f64 = 8.083_246_795_921_522;
    pub const C62: f64 = -7.981_132_988_064_893;
    pub const C63: f64 = -31.521_594_328_743_71;
    pub const C64: f64 = 16.319_305_431_231_36;
    pub const C65: f64 = -6.058_818_238_834_054;
    pub const D21: f64 = 10.126_235_083_445_86;
    pub const D22: f64 = -7.487_995_877_610_167;
    pub const D23: f64 = -34.800_918_615_557_47;
    pub const D24: f64 = -7.992_771_707_568_823;
    pub const D25: f64 = 1.025_137_723_295_662;
    pub const D31: f64 = -0.676_280_339_280_125_3;
    pub const D32: f64 = 6.087_714_651_680_015;
    pub const D33: f64 = 16.430_843_208_924_78;
    pub const D34: f64 = 24.767_225_114_183_86;
    pub const D35: f64 = -6.594_389_125_716_872;
}
use coef::*;

/// Settings of [`Rodas4`]: the [`AdaptiveSettings`] of an error estimate of order 4 (the
/// embedded 3rd-order solution), with defaults from Hairer's `RODAS` (`max_factor` 6, the
/// classical controller β = 0) except the tolerances.
pub type Rodas4Settings = AdaptiveSettings<4>;

/// Work counters of a Rosenbrock integration.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub struct RosenbrockStats {
    /// Steps and right-hand-side evaluations (those of the finite-difference Jacobians
    /// included).
    pub steps: Stats,
    /// Jacobians formed (one per accepted step's start: a rejected trial's retry from the same
    /// state reuses it).
    pub jacobians: usize,
    /// LU factorisations of `I/(hγ) − J`.
    pub decompositions: usize,
}

impl std::ops::AddAssign for RosenbrockStats {
    /// Adds the counters of a later integration (a delay system's next segment).
    fn add_assign(&mut self, o: RosenbrockStats) {
        self.steps += o.steps;
        self.jacobians += o.jacobians;
        self.decompositions += o.decompositions;
    }
}

/// The dense output over the last accepted step `[t_prev, t_prev + h]` (3rd order): `y(t_prev +
/// s·h) = y0 + s·(y1 − y0 + (1 − s)·(r2 + s·r3))`, coefficients `[y0, y1 − y0, r2, r3]`.
pub type RodasDense<'a> = Dense<'a, 4>;

/// What the step hook of [`Rodas4::integrate`] sees after each accepted step.
pub type RodasStepView<'a> = AcceptedStep<'a, 4>;

/// The step hook of [`Rodas4::integrate`].
pub type RodasHook<'a> = dyn FnMut(&RodasStepView<'_>) -> StepControl + 'a;

/// Result of a successful [`Rodas4`] integration; the state is left in the caller's `y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct RodasOutcome {
    /// Final time, s.
    pub t: f64,
    /// Whether the hook stopped the integration before `t_end`.
    pub stopped_by_hook: bool,
    /// Work counters.
    pub stats: RosenbrockStats,
}

/// RODAS4 with its preallocated [`Rodas4Stages`]. Build once per state dimension
/// ([`Adaptive::new`]); [`Rodas4::integrate`] does not allocate.
pub type Rodas4 = Adaptive<4, Rodas4Stages>;

/// The buffers of [`Rodas4`]: stage vectors, Jacobian and LU of dimension `n`.
pub struct Rodas4Stages {
    k: [Vec<f64>; 6],
    f0: Vec<f64>,
    ft: Vec<f64>,
    ynew: Vec<f64>,
    ystage: Vec<f64>,
    rhs: Vec<f64>,
    jac: Vec<f64>,
    lu: Vec<f64>,
    piv: Vec<usize>,
    cont: [Vec<f64>; 4],
}

impl Stages for Rodas4Stages {
    fn new(n: usize) -> Self {
        let v = || vec![0.0; n];
        Self {
            k: std::array::from_fn(|_| v()),
            f0: v(),
            ft: v(),
            ynew: v(),
            ystage: v(),
            rhs: v(),
            jac: vec![0.0; n * n],
            lu: vec![0.0; n * n],
            piv: vec![0; n],
            cont: std::array::from_fn(|_| v()),
        }
    }
}

impl Rodas4 {
    /// Integrates `y' = f(t, y)` over `span` from `(t0, y)`, calling `hook` after every
    /// accepted step (with the dense output over it). `y` holds the final state on success.
    ///
    /// Errors carry the time reached: non-finite initial state, step-size underflow (also when
    /// trial steps stay non-finite or `I/(hγ) − J` stays singular down to the underflow
    /// limit), `max_steps`, or a failing right-hand side.
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        mut hook: Option<&mut RodasHook<'_>>,
    ) -> Result<RodasOutcome, IntegratorError> {
        let n = self.n;
        check_start(y, n, span)?;
        let mut control = StepSizeController::new(&self.settings, span);
        control.start(self.settings.h_init.unwrap_or(1e-4 * span.length()));
        let mut stats = RosenbrockStats::default();
        let mut t = span.t0;
        let mut derivatives_at_y = false;
        loop {
            let trial = control.next_trial(t, &stats.steps)?;
            let (h, t_new, last) = (trial.h, trial.t_new, trial.last);
            // After a rejected trial `(t, y)` is unchanged, and so are f, ∂f/∂t and J there
            // (Hairer's RODAS reuses them too): only `E` is refactored for the shorter step.
            let fresh = !derivatives_at_y;
            derivatives_at_y = true;
            let Some(err) = self.attempt(system, t, y, h, fresh, &mut stats)? else {
                // Singular matrix or non-finite trial: shrink hard.
                control.retry_smaller(None, &mut stats.steps);
                continue;
            };
            if control.judge(err, &mut stats.steps) {
                // Dense output on [t, t_new] (y0 and the increment; r2, r3 were written by
                // `attempt`).
                {
                    let [c0, c1, _, _] = &mut self.work.cont;
                    for i in 0..n {
                        c0[i] = y[i];
                        c1[i] = self.work.ynew[i] - y[i];
                    }
                }
                y.copy_from_slice(&self.work.ynew);
                derivatives_at_y = false;
                let t_prev = t;
                t = t_new;
                if let Some(hook) = hook.as_deref_mut() {
                    let view = RodasStepView {
                        t_prev,
                        t,
                        y,
                        dense: RodasDense::new(t_prev, h, &self.work.cont),
                        stats: stats.steps,
                    };
                    if hook(&view) == StepControl::Stop {
                        return Ok(RodasOutcome {
                            t,
                            stopped_by_hook: true,
                            stats,
                        });
                    }
                }
                if last {
                    return Ok(RodasOutcome {
                        t,
                        stopped_by_hook: false,
                        stats,
                    });
                }
            }
        }
    }

    /// f, ∂f/∂t and J at `(t, y)` by forward differences, into `self.work.f0`, `ft`, `jac`.
    fn derivatives<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        stats: &mut RosenbrockStats,
    ) -> Result<(), IntegratorError> {
        let n = self.n;
        // f, ∂f/∂t and J by forward differences.
        eval(system, t, y, &mut self.work.f0, &mut stats.steps)?;
        if first_non_finite(&self.work.f0).is_some() {
            return Err(IntegratorError::NonFinite {
                what: "derivative",
                t,
                component: first_non_finite(&self.work.f0).map_or(0, |c| c.0),
                value: first_non_finite(&self.work.f0).map_or(f64::NAN, |c| c.1),
            });
        }
        let dt = (f64::EPSILON * t.abs().max(1e-5)).sqrt();
        eval(system, t + dt, y, &mut self.work.ft, &mut stats.steps)?;
        for i in 0..n {
            self.work.ft[i] = (self.work.ft[i] - self.work.f0[i]) / dt;
        }
        self.work.ystage.copy_from_slice(y);
        for j in 0..n {
            let delta = (f64::EPSILON * y[j].abs().max(1e-5)).sqrt();
            self.work.ystage[j] = y[j] + delta;
            eval(
                system,
                t,
                &self.work.ystage,
                &mut self.work.rhs,
                &mut stats.steps,
            )?;
            self.work.ystage[j] = y[j];
            for i in 0..n {
                self.work.jac[i * n + j] = (self.work.rhs[i] - self.work.f0[i]) / delta;
            }
        }
        stats.jacobians += 1;
        Ok(())
    }

    /// One trial step of length `h` from `(t, y)`: writes the 4th-order solution into
    /// `self.work.ynew` and the dense-output coefficients `r2, r3`, and returns the scaled RMS error
    /// (`None` when the matrix is singular or the trial is not finite). `fresh`: form f, ∂f/∂t
    /// and J at `(t, y)`; otherwise they are those of the previous (rejected) trial from the
    /// same `(t, y)`.
    fn attempt<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &[f64],
        h: f64,
        fresh: bool,
        stats: &mut RosenbrockStats,
    ) -> Result<Option<f64>, IntegratorError> {
        let n = self.n;
        if fresh {
            self.derivatives(system, t, y, stats)?;
        }
        // E = I/(hγ) − J, factored.
        let fac = 1.0 / (h * GAMMA);
        for i in 0..n {
            for j in 0..n {
                self.work.lu[i * n + j] = -self.work.jac[i * n + j];
            }
            self.work.lu[i * n + i] += fac;
        }
        stats.decompositions += 1;
        if !lu_factor(&mut self.work.lu, &mut self.work.piv, n) {
            return Ok(None);
        }
        let [k1, k2, k3, k4, k5, k6] = &mut self.work.k;
        let (lu, piv, ys, rhs, ft) = (
            &self.work.lu,
            &self.work.piv,
            &mut self.work.ystage,
            &mut self.work.rhs,
            &self.work.ft,
        );
        // Stage 1.
        for i in 0..n {
            k1[i] = self.work.f0[i] + h * D1 * ft[i];
        }
        lu_solve(lu, piv, n, k1);
        // Stage 2.
        for i in 0..n {
            ys[i] = y[i] + A21 * k1[i];
        }
        eval(system, t + C2 * h, ys, rhs, &mut stats.steps)?;
        for i in 0..n {
            k2[i] = rhs[i] + (C21 * k1[i]) / h + h * D2 * ft[i];
        }
        lu_solve(lu, piv, n, k2);
        // Stage 3.
        for i in 0..n {
            ys[i] = y[i] + A31 * k1[i] + A32 * k2[i];
        }
        eval(system, t + C3 * h, ys, rhs, &mut stats.steps)?;
        for i in 0..n {
            k3[i] = rhs[i] + (C31 * k1[i] + C32 * k2[i]) / h + h * D3 * ft[i];
        }
        lu_solve(lu, piv, n, k3);
        // Stage 4.
        for i in 0..n {
            ys[i] = y[i] + A41 * k1[i] + A42 * k2[i] + A43 * k3[i];
        }
        eval(system, t + C4 * h, ys, rhs, &mut stats.steps)?;
        for i in 0..n {
            k4[i] = rhs[i] + (C41 * k1[i] + C42 * k2[i] + C43 * k3[i]) / h + h * D4 * ft[i];
        }
        lu_solve(lu, piv, n, k4);
        // Stage 5 (at t + h).
        for i in 0..n {
            ys[i] = y[i] + A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i];
        }
        eval(system, t + h, ys, rhs, &mut stats.steps)?;
        for i in 0..n {
            k5[i] = rhs[i] + (C51 * k1[i] + C52 * k2[i] + C53 * k3[i] + C54 * k4[i]) / h;
        }
        lu_solve(lu, piv, n, k5);
        // Stage 6: the embedded solution ŷ = ys + k5, then y₁ = ŷ + k6.
        for i in 0..n {
            ys[i] += k5[i];
        }
        if first_non_finite(ys).is_some() {
            return Ok(None);
        }
        eval(system, t + h, ys, rhs, &mut stats.steps)?;
        for i in 0..n {
            k6[i] =
                rhs[i] + (C61 * k1[i] + C62 * k2[i] + C63 * k3[i] + C64 * k4[i] + C65 * k5[i]) / h;
        }
        lu_solve(lu, piv, n, k6);
        for i in 0..n {
            self.work.ynew[i] = ys[i] + k6[i];
        }
        let err = self.settings.error_norm(y, &self.work.ynew, k6);
        if !err.is_finite() || first_non_finite(&self.work.ynew).is_some() {
            return Ok(None);
        }
        let [_, _, r2, r3] = &mut self.work.cont;
        for i in 0..n {
            r2[i] = D21 * k1[i] + D22 * k2[i] + D23 * k3[i] + D24 * k4[i] + D25 * k5[i];
            r3[i] = D31 * k1[i] + D32 * k2[i] + D33 * k3[i] + D34 * k4[i] + D35 * k5[i];
        }
        Ok(Some(err))
    }
}

/// In-place LU with partial pivoting of the row-major `n × n` matrix `a`; `false` when a pivot
/// is zero or not finite.
fn lu_factor(a: &mut [f64], piv: &mut [usize], n: usize) -> bool {
    for k in 0..n {
        let mut p = k;
        let mut best = a[k * n + k].abs();
        for i in k + 1..n {
            let v = a[i * n + k].abs();
            if v > best {
                best = v;
                p = i;
            }
        }
        if !(best > 0.0 && best.is_finite()) {
            return false;
        }
        piv[k] = p;
        if p != k {
            for j in 0..n {
                a.swap(k * n + j, p * n + j);
            }
        }
        let d = a[k * n + k];
        for i in k + 1..n {
            let m = a[i * n + k] / d;
            a[i * n + k] = m;
            if m != 0.0 {
                for j in k + 1..n {
                    a[i * n + j] -= m * a[k * n + j];
                }
            }
        }
    }
    true
}

/// Solves `A x = b` in place with the factors of [`lu_factor`].
fn lu_solve(a: &[f64], piv: &[usize], n: usize, b: &mut [f64]) {
    for k in 0..n {
        b.swap(k, piv[k]);
    }
    for i in 0..n {
        let mut s = b[i];
        for j in 0..i {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s;
    }
    for i in (0..n).rev() {
        let mut s = b[i];
        for j in i + 1..n {
            s -= a[i * n + j] * b[j];
        }
        b[i] = s / a[i * n + i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn lu_solves_a_pivoting_system() {
        let mut a = vec![0.0, 2.0, 1.0, 1.0, 1.0, 0.0, 3.0, 0.0, 1.0];
        let orig = a.clone();
        let mut piv = vec![0; 3];
        assert!(lu_factor(&mut a, &mut piv, 3));
        let x = [1.0, -2.0, 0.5];
        let mut b: Vec<f64> = (0..3)
            .map(|i| (0..3).map(|j| orig[i * 3 + j] * x[j]).sum())
            .collect();
        lu_solve(&a, &piv, 3, &mut b);
        for i in 0..3 {
            assert!((b[i] - x[i]).abs() < 1e-14);
        }
    }
}
