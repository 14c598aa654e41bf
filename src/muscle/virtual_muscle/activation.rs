//! Activation dynamics of one fibre pool (seed eqs. 4.16–4.21, 4.23–4.25, with the misprints
//! corrected as in `shared/docs/virtual-muscle.md`), and their inverse.
//!
//! Input: the firing frequency `f_env ≥ 0` in f0.5 (unbounded). States: `f_int`, `f_eff`
//! (f0.5), optionally the effective length `L_eff` (L0), sag `S` and yield `Y`. Output: the
//! activation–frequency factor `Af ∈ [0, 1)`.

use super::fibre::FibreParameters;

/// Floor on `1 − Af` in the effective-length equation 4.16 (Af rounds to 1 at high frequency,
/// which would make `L̇_eff` infinite).
pub const ONE_MINUS_AF_FLOOR: f64 = 1e-6;

/// Smallest exponent `n_f` used in Af: eq. 4.17 gives `n_f ≤ 0` for `L_eff ≥ 1.73` L0 with
/// `n_f1 = 5`, far outside the physiological range; we floor it here.
pub const NF_FLOOR: f64 = 0.1;

/// Which optional activation states are integrated.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct ActivationOptions {
    /// Effective length `L_eff` (eq. 4.16), default `true` (the seed ran it; VM 4.0 removed
    /// it). Off: `L_eff = L`.
    pub effective_length: bool,
    /// Sag `S` (eq. 4.23) for fibre types that have it, default `false` (the seed left it out).
    pub sag: bool,
    /// Yield `Y` (eq. 4.24) for fibre types that have it, default `false`.
    pub yield_: bool,
}

impl Default for ActivationOptions {
    fn default() -> Self {
        Self {
            effective_length: true,
            sag: false,
            yield_: false,
        }
    }
}

/// Eq. 4.17: `n_f = n_f0 + n_f1·(1/L_eff − 1)`, floored at [`NF_FLOOR`].
#[inline]
pub fn nf(p: &FibreParameters, l_eff: f64) -> f64 {
    (p.nf0 + p.nf1 * (1.0 / l_eff - 1.0)).max(NF_FLOOR)
}

/// Eq. 4.25 (4.21 with `y = s = 1`): `Af = 1 − exp(−((Y·S·f_eff)/(a_f·n_f))^n_f)`;
/// `f_eff ≤ 0` gives 0.
#[inline]
pub fn af(p: &FibreParameters, f_eff: f64, l_eff: f64, y: f64, s: f64) -> f64 {
    let f = y * s * f_eff;
    if f <= 0.0 {
        return 0.0;
    }
    let n = nf(p, l_eff);
    -(-(f / (p.af * n)).powf(n)).exp_m1()
}

/// The branch of eq. 4.18: rise while `ḟ_eff ≥ 0`, fall while `ḟ_eff < 0`. Since
/// `ḟ_eff = (f_int − f_eff)/T_f` with `T_f > 0`, the branch is the sign of `f_int − f_eff`
/// ([`Branch::of`]).
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Branch {
    /// `T_f = T_f1·L² + T_f2·f_env`.
    #[default]
    Rise,
    /// `T_f = (T_f3 + T_f4·Af)/L`.
    Fall,
}

impl Branch {
    /// The branch at `(f_int, f_eff)`: rise when `f_int ≥ f_eff`, fall otherwise.
    #[inline]
    pub fn of(f_int: f64, f_eff: f64) -> Self {
        if f_int >= f_eff {
            Branch::Rise
        } else {
            Branch::Fall
        }
    }

    /// The time constant of eq. 4.18 (s) on this branch: rise `T_f1·L² + T_f2·f_env`, fall
    /// `(T_f3 + T_f4·Af)/L`. `l` is the fibre length (L0).
    #[inline]
    pub fn time_constant(self, p: &FibreParameters, f_env: f64, l: f64, af: f64) -> f64 {
        match self {
            Branch::Rise => p.tf1 * l * l + p.tf2 * f_env,
            Branch::Fall => (p.tf3 + p.tf4 * af) / l,
        }
    }
}

/// Eqs. 4.18–4.20: `(ḟ_int, ḟ_eff) = ((f_env − f_int)/T_f, (f_int − f_eff)/T_f)` with `T_f`
/// on `branch` (`None`: the branch of the state, [`Branch::of`]). An integrator that holds the
/// branch fixed over a step and stops where `f_int − f_eff` changes sign gives the same
/// solution without stepping across the jump of `T_f`.
#[inline]
pub fn frequency_rates(
    p: &FibreParameters,
    branch: Option<Branch>,
    (f_env, f_int, f_eff): (f64, f64, f64),
    l: f64,
    af: f64,
) -> (f64, f64) {
    let branch = branch.unwrap_or_else(|| Branch::of(f_int, f_eff));
    let t = branch.time_constant(p, f_env, l, af);
    ((f_env - f_int) / t, (f_int - f_eff) / t)
}

/// Eq. 4.16 (T_L in s): `L̇_eff = (L − L_eff)³/(T_L·max(1 − Af, 1e-6))`.
#[inline]
pub fn effective_length_rate(p: &FibreParameters, l: f64, l_eff: f64, af: f64) -> f64 {
    let d = l - l_eff;
    d * d * d / (p.t_l * (1.0 - af).max(ONE_MINUS_AF_FLOOR))
}

/// Eq. 4.23 with the 0.1 f0.5 threshold: `Ṡ = (a_S − S)/T_S`; 0 for a type without sag.
#[inline]
pub fn sag_rate(p: &FibreParameters, f_eff: f64, s: f64) -> f64 {
    match p.sag {
        Some(g) => {
            let a = if f_eff < g.threshold { g.a_s1 } else { g.a_s2 };
            (a - s) / g.t_s
        }
        None => 0.0,
    }
}

/// Eq. 4.24: `Ẏ = (1 − c_Y·(1 − exp(−|V|/V_Y)) − Y)/T_Y`; 0 for a type without yield.
#[inline]
pub fn yield_rate(p: &FibreParameters, v: f64, y: f64) -> f64 {
    match p.yield_ {
        Some(g) => (yield_target(p, v) - y) / g.t_y,
        None => 0.0,
    }
}

/// The steady state of eq. 4.24 at fibre speed `v`: `1 − c_Y·(1 − exp(−|V|/V_Y))`.
#[inline]
pub fn yield_target(p: &FibreParameters, v: f64) -> f64 {
    match p.yield_ {
        Some(g) => 1.0 - g.c_y * (-(-v.abs() / g.v_y).exp_m1()),
        None => 1.0,
    }
}

/// The steady state of eq. 4.23 at `f_eff`.
#[inline]
pub fn sag_target(p: &FibreParameters, f_eff: f64) -> f64 {
    match p.sag {
        Some(g) if f_eff < g.threshold => g.a_s1,
        Some(g) => g.a_s2,
        None => 1.0,
    }
}

/// The inverse of Af (eq. 4.21) at fixed `L_eff`, `Y = S = 1`: the `f_eff` with
/// `Af(f_eff) = a`, for `0 ≤ a < 1` (`a ≤ 0` gives 0); and `df_eff/da`.
pub fn inverse_af(p: &FibreParameters, a: f64, l_eff: f64) -> (f64, f64) {
    if a <= 0.0 {
        return (0.0, 0.0);
    }
    let a = a.min(1.0 - 1e-15);
    let n = nf(p, l_eff);
    let g = -(-a).ln_1p(); // −ln(1 − a) > 0
    let f = p.af * n * g.powf(1.0 / n);
    // df/da = a_f n (1/n) g^{1/n − 1} · 1/(1 − a)
    let df = p.af * g.powf(1.0 / n - 1.0) / (1.0 - a);
    (f, df)
}

/// The neural input that makes the activation stages of one pool follow a prescribed
/// activation, the inverse issues 12 and 15 need.
///
/// Given samples `activation[k] = Af(t_k) ∈ [0, 1)` and their time derivatives
/// `activation_rate[k]` at strictly increasing `times`, and the fibre length `fibre_length[k]`
/// (L0) there, returns `f_env(t_k)` (f0.5). Assumptions: `L_eff = L` (the effective-length
/// state at its isometric steady state), `Y = S = 1`.
///
/// Method: `f_eff = Af⁻¹(a, L)` and `ḟ_eff = (∂f_eff/∂a)·ȧ + (∂f_eff/∂L)·L̇` pointwise
/// (`L̇` and the second derivative `f̈_eff` by second-order finite differences of the data
/// series). Both stages share one `T_f` (eq. 4.18), so `f_int = f_eff + T_f·ḟ_eff` and
/// `f_env = f_int + T_f·ḟ_int` with `ḟ_int = ḟ_eff·(1 + Ṫ_f) + T_f·f̈_eff`. On the fall branch
/// (`ḟ_eff < 0`) `T_f = (T_f3 + T_f4·Af)/L` depends on the data only and this is exact. On the
/// rise branch `T_f = T_f1·L² + T_f2·f_env` depends on the answer: it is solved pointwise by
/// fixed-point iteration, with `Ṫ_f = 2·T_f1·L·L̇ + T_f2·ḟ_env`, where `ḟ_env` (which would
/// make the inverse a differential equation in `f_env`) is taken by differences of the previous
/// sweep's answer (three sweeps, the first without it). A trajectory that
/// falls faster than the fall dynamics allow asks for `f_env < 0`; those samples are clipped to
/// 0 and counted in the result.
pub fn neural_input(
    p: &FibreParameters,
    times: &[f64],
    activation: &[f64],
    activation_rate: &[f64],
    fibre_length: &[f64],
) -> NeuralInput {
    let n = times.len();
    assert!(
        activation.len() == n && activation_rate.len() == n && fibre_length.len() == n,
        "neural_input: all series must have the length of `times`"
    );
    let mut f_eff = vec![0.0; n];
    let mut f_eff_dot = vec![0.0; n];
    let mut a_c = vec![0.0; n];
    for k in 0..n {
        let a = activation[k].clamp(0.0, 1.0 - 1e-12);
        a_c[k] = a;
        let l = fibre_length[k];
        let (f, df) = inverse_af(p, a, l);
        f_eff[k] = f;
        // At a = 0 the inverse is not differentiable (df/da → ∞); the rate is taken as 0.
        if a > 0.0 {
            let h = 1e-6 * l;
            let dfdl = (inverse_af(p, a, l + h).0 - inverse_af(p, a, l - h).0) / (2.0 * h);
            f_eff_dot[k] = df * activation_rate[k] + dfdl * derivative(times, fibre_length, k);
        }
    }
    // Three sweeps: the first neglects T_f2·ḟ_env in Ṫ_f on the rise branch, the next two
    // take ḟ_env from the previous sweep's series (its weight T_f·T_f2·ḟ_eff is a few ms, so
    // each sweep shrinks the remaining error of a smooth input by that times its frequency).
    let mut f_env = vec![0.0; n];
    let mut u_dot = vec![0.0; n];
    let mut clipped = 0;
    let mut unconverged = 0;
    for sweep in 0..3 {
        if sweep > 0 {
            for k in 0..n {
                u_dot[k] = derivative(times, &f_env, k);
            }
        }
        clipped = 0;
        unconverged = 0;
        for k in 0..n {
            let l = fibre_length[k];
            let l_dot = derivative(times, fibre_length, k);
            let f2 = derivative(times, &f_eff_dot, k);
            let (f, f1) = (f_eff[k], f_eff_dot[k]);
            let u = if f1 < 0.0 {
                let t = (p.tf3 + p.tf4 * a_c[k]) / l;
                let t_dot = p.tf4 * activation_rate[k] / l - t * l_dot / l;
                let fi = f + t * f1;
                fi + t * (f1 * (1.0 + t_dot) + t * f2)
            } else {
                let t_dot = 2.0 * p.tf1 * l * l_dot + p.tf2 * u_dot[k];
                let step = |u: f64| {
                    let t = p.tf1 * l * l + p.tf2 * u.max(0.0);
                    f + t * f1 + t * (f1 * (1.0 + t_dot) + t * f2)
                };
                let mut u = f;
                let mut converged = false;
                for _ in 0..100 {
                    let next = step(u);
                    converged = (next - u).abs() <= 1e-13 * (1.0 + next.abs());
                    u = next;
                    if converged || !u.is_finite() {
                        break;
                    }
                }
                if !(converged && u.is_finite()) {
                    // A rise too steep for any input (the fixed point does not exist): take
                    // T_f at f_env = f_eff, once, and count the sample.
                    unconverged += 1;
                    u = step(f);
                }
                u
            };
            f_env[k] = if u.is_nan() || u < 0.0 {
                clipped += 1;
                0.0
            } else {
                u
            };
        }
    }
    NeuralInput {
        f_env,
        clipped,
        unconverged,
    }
}

/// The result of [`neural_input`].
#[derive(Clone, Debug, PartialEq)]
pub struct NeuralInput {
    /// The neural input at each sample, f0.5 (≥ 0).
    pub f_env: Vec<f64>,
    /// How many samples asked for a negative input and were clipped to 0.
    pub clipped: usize,
    /// How many rise samples had no consistent input (a rise steeper than any input can
    /// drive: the fixed point for `T_f(f_env)` does not exist); they use `T_f` at
    /// `f_env = f_eff`.
    pub unconverged: usize,
}

/// Second-order finite-difference derivative of samples `y` at index `k` (non-uniform grid;
/// one-sided three-point formulas at the ends).
fn derivative(t: &[f64], y: &[f64], k: usize) -> f64 {
    let n = t.len();
    if n < 2 {
        return 0.0;
    }
    if n == 2 {
        return (y[1] - y[0]) / (t[1] - t[0]);
    }
    let (i0, i1, i2) = if k == 0 {
        (0, 1, 2)
    } else if k == n - 1 {
        (n - 3, n - 2, n - 1)
    } else {
        (k - 1, k, k + 1)
    };
    let (t0, t1, t2) = (t[i0], t[i1], t[i2]);
    let x = t[k];
    // Derivative of the Lagrange interpolant through three points, at x.
    let l0 = (2.0 * x - t1 - t2) / ((t0 - t1) * (t0 - t2));
    let l1 = (2.0 * x - t0 - t2) / ((t1 - t0) * (t1 - t2));
    let l2 = (2.0 * x - t0 - t1) / ((t2 - t0) * (t2 - t1));
    y[i0] * l0 + y[i1] * l1 + y[i2] * l2
}
