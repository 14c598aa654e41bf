//! What the adaptive integrators share: their settings, Hairer's error norm and his step-size
//! controller (Hairer, Nørsett & Wanner 1993, §II.4 "Automatic step size control", and the
//! codes `DOPRI5` and `RODAS`).

use super::{IntegratorError, Span, Stats, Tolerance};

/// Settings of the adaptive integrators: [`Dopri5Settings`](super::Dopri5Settings) is
/// `AdaptiveSettings<5>`, [`Rodas4Settings`](super::Rodas4Settings) `AdaptiveSettings<4>`.
///
/// `P` is the power of `h` in the method's local error estimate (5 for Dormand–Prince 5(4), 4
/// for RODAS4, whose estimate is its embedded 3rd-order solution); the controller's exponent is
/// `1/P`. Defaults follow Hairer's codes `DOPRI5` and `RODAS` except the tolerances.
#[derive(Clone, Debug, PartialEq)]
pub struct AdaptiveSettings<const P: u32> {
    /// Relative tolerance (default `1e-6`). Must be at least `10·ε ≈ 2.2e-15`. The error of
    /// component `i` is measured against `atol_i + rtol_i·max(|y_i|, |y_new,i|)`.
    pub rtol: Tolerance,
    /// Absolute tolerance (default `1e-9`, in the units of each component). Must be ≥ 0.
    pub atol: Tolerance,
    /// First trial step, s (default `None`: the method's own; for DOPRI5 Hairer's estimate
    /// from `f(t0, y0)` and one explicit Euler step, §II.4 "Starting step size"; for RODAS4
    /// `1e-4·(t_end − t0)`, which the controller grows by up to `max_factor` per step). Always
    /// bounded by `h_max`.
    pub h_init: Option<f64>,
    /// Largest step, s (default `None`: `t_end − t0`). Set it to resolve features of `f` that
    /// the error estimate cannot see, e.g. short pulses in prescribed forces.
    pub h_max: Option<f64>,
    /// Maximum number of steps, accepted plus rejected (default 100 000).
    pub max_steps: usize,
    /// Safety factor on the optimal step (default 0.9), in (0, 1).
    pub safety: f64,
    /// Smallest step-size ratio `h_new/h` (default 0.2, Hairer's `1/FAC1`), in (0, 1].
    pub min_factor: f64,
    /// Largest step-size ratio `h_new/h` (default 10 for DOPRI5 and 6 for RODAS4, Hairer's
    /// `1/FAC2`), ≥ 1.
    pub max_factor: f64,
    /// Lund stabilisation exponent β of the PI controller (default 0.04 for DOPRI5, 0 for
    /// RODAS4; 0 gives the classical controller `h·(1/err)^{1/P}`), in [0, 0.2].
    pub beta: f64,
}

impl Default for AdaptiveSettings<5> {
    /// Hairer's `DOPRI5` controller: `max_factor` 10, β = 0.04.
    fn default() -> Self {
        Self::hairer(10.0, 0.04)
    }
}

impl Default for AdaptiveSettings<4> {
    /// Hairer's `RODAS` controller: `max_factor` 6, no Lund stabilisation.
    fn default() -> Self {
        Self::hairer(6.0, 0.0)
    }
}

impl<const P: u32> AdaptiveSettings<P> {
    /// The defaults common to the methods, with the method's `max_factor` and `beta`.
    fn hairer(max_factor: f64, beta: f64) -> Self {
        Self {
            rtol: Tolerance::Scalar(1e-6),
            atol: Tolerance::Scalar(1e-9),
            h_init: None,
            h_max: None,
            max_steps: 100_000,
            safety: 0.9,
            min_factor: 0.2,
            max_factor,
            beta,
        }
    }

    /// Settings with scalar tolerances and the other defaults.
    pub fn with_tolerances(rtol: f64, atol: f64) -> Self
    where
        Self: Default,
    {
        Self {
            rtol: Tolerance::Scalar(rtol),
            atol: Tolerance::Scalar(atol),
            ..Self::default()
        }
    }

    /// Checks every field; `n` is the state dimension (for per-component tolerances).
    pub fn validate(&self, n: usize) -> Result<(), IntegratorError> {
        let bad = |field, value, requirement| {
            Err(IntegratorError::InvalidSetting {
                field,
                value,
                requirement,
            })
        };
        for (what, tol) in [("rtol", &self.rtol), ("atol", &self.atol)] {
            if let Some(len) = tol.len()
                && len != n
            {
                return Err(IntegratorError::DimensionMismatch {
                    what,
                    expected: n,
                    got: len,
                });
            }
        }
        for &v in self.rtol.values() {
            if !(v.is_finite() && v >= 10.0 * f64::EPSILON) {
                return bad(
                    "rtol",
                    v,
                    "must be finite and at least 10·ε ≈ 2.2e-15 (typical: 1e-3 … 1e-10)",
                );
            }
        }
        for &v in self.atol.values() {
            if !(v.is_finite() && v >= 0.0) {
                return bad("atol", v, "must be finite and ≥ 0 (typical: 1e-6 … 1e-12)");
            }
        }
        if let Some(h) = self.h_init {
            checked_h_init(Some(h))?;
        }
        if let Some(h) = self.h_max
            && (h.is_nan() || h <= 0.0)
        {
            return bad("h_max", h, "must be > 0, or None for t_end − t0");
        }
        if self.max_steps == 0 {
            return bad("max_steps", 0.0, "must be at least 1");
        }
        if !(self.safety > 0.0 && self.safety < 1.0) {
            return bad("safety", self.safety, "must lie in (0, 1); Hairer uses 0.9");
        }
        if !(self.min_factor > 0.0 && self.min_factor <= 1.0) {
            return bad(
                "min_factor",
                self.min_factor,
                "must lie in (0, 1]; Hairer uses 0.2",
            );
        }
        if !(self.max_factor >= 1.0 && self.max_factor.is_finite()) {
            return bad(
                "max_factor",
                self.max_factor,
                "must be finite and ≥ 1; Hairer uses 10 in DOPRI5 and 6 in RODAS",
            );
        }
        if !(self.beta >= 0.0 && self.beta <= 0.2) {
            return bad("beta", self.beta, "must lie in [0, 0.2]; Hairer uses 0.04");
        }
        Ok(())
    }

    /// Sets [`AdaptiveSettings::h_init`]; refused (settings unchanged) unless `None` or
    /// finite and > 0.
    pub fn set_h_init(&mut self, h_init: Option<f64>) -> Result<(), IntegratorError> {
        self.h_init = checked_h_init(h_init)?;
        Ok(())
    }

    /// Hairer's error norm of a trial step from `y0` to `y1` with error estimate `err`: the
    /// RMS over components of `err_i / (atol_i + rtol_i·max(|y0_i|, |y1_i|))`.
    pub(crate) fn error_norm(&self, y0: &[f64], y1: &[f64], err: &[f64]) -> f64 {
        let n = y0.len();
        let mut sum = 0.0;
        for i in 0..n {
            let sk = self.atol.get(i) + self.rtol.get(i) * y0[i].abs().max(y1[i].abs());
            let r = err[i] / sk;
            sum += r * r;
        }
        (sum / n.max(1) as f64).sqrt()
    }
}

/// `h_init`: `None`, or finite and > 0.
fn checked_h_init(h_init: Option<f64>) -> Result<Option<f64>, IntegratorError> {
    match h_init {
        Some(h) if !(h.is_finite() && h > 0.0) => Err(IntegratorError::InvalidSetting {
            field: "h_init",
            value: h,
            requirement: "must be finite and > 0, or None for the method's own first step",
        }),
        h => Ok(h),
    }
}

/// One trial step proposed by the [`StepSizeController`].
#[derive(Clone, Copy, Debug)]
pub(crate) struct Trial {
    /// Its length, s.
    pub h: f64,
    /// Its end, s (`t_end` exactly on the last step).
    pub t_new: f64,
    /// Whether it ends the integration.
    pub last: bool,
}

/// Hairer's step-size control over one integration to `t_end`: the step budget, the underflow
/// limit, landing on `t_end`, and the PI controller with Lund stabilisation (`DOPRI5`, §IV.2
/// of Hairer & Wanner 1996), which with β = 0 is the classical `h·(1/err)^{1/P}` of `RODAS`.
pub(crate) struct StepSizeController {
    /// The next trial step, s.
    h: f64,
    h_max: f64,
    t_end: f64,
    max_steps: usize,
    safety: f64,
    beta: f64,
    /// `1/P − 0.75·β`.
    expo1: f64,
    min_factor: f64,
    /// `1/min_factor` and `1/max_factor`: bounds of `h/h_new`.
    facc1: f64,
    facc2: f64,
    /// The error of the previous accepted step (at least 1e-4).
    facold: f64,
    /// Whether the previous trial was rejected (then the next step may not grow).
    reject: bool,
    /// The non-finite value of the previous trial, if it had one.
    last_non_finite: Option<(usize, f64)>,
}

impl StepSizeController {
    /// The controller of an integration over `span`; [`StepSizeController::start`] gives the
    /// first step.
    pub(crate) fn new<const P: u32>(s: &AdaptiveSettings<P>, span: Span) -> Self {
        Self {
            h: f64::NAN,
            h_max: s.h_max.unwrap_or(f64::INFINITY).min(span.length()),
            t_end: span.t_end,
            max_steps: s.max_steps,
            safety: s.safety,
            beta: s.beta,
            expo1: 1.0 / P as f64 - s.beta * 0.75,
            min_factor: s.min_factor,
            facc1: 1.0 / s.min_factor,
            facc2: 1.0 / s.max_factor,
            facold: 1e-4,
            reject: false,
            last_non_finite: None,
        }
    }

    /// The largest step, s: `h_max`, at most `t_end − t0`.
    pub(crate) fn h_max(&self) -> f64 {
        self.h_max
    }

    /// Sets the first trial step (bounded by `h_max`).
    pub(crate) fn start(&mut self, h: f64) {
        self.h = h.min(self.h_max);
    }

    /// The next trial step from `t`, shortened to land on `t_end` when within 1 % of it; fails
    /// when the step budget is spent or the step fell below the resolution of `t` (naming the
    /// non-finite value of the previous trial, if that is why it shrank).
    pub(crate) fn next_trial(&mut self, t: f64, stats: &Stats) -> Result<Trial, IntegratorError> {
        if stats.steps() >= self.max_steps {
            return Err(IntegratorError::MaxSteps {
                t,
                t_end: self.t_end,
                max_steps: self.max_steps,
            });
        }
        let h = self.h;
        if 0.1 * h.abs() <= t.abs() * f64::EPSILON || h < f64::MIN_POSITIVE {
            if let Some((component, value)) = self.last_non_finite {
                return Err(IntegratorError::NonFinite {
                    what: "trial step",
                    t,
                    component,
                    value,
                });
            }
            return Err(IntegratorError::StepSizeUnderflow { t, h });
        }
        let last = t + 1.01 * h >= self.t_end;
        if last {
            self.h = self.t_end - t;
        }
        Ok(Trial {
            h: self.h,
            t_new: if last { self.t_end } else { t + self.h },
            last,
        })
    }

    /// A trial that could not be judged (it left the domain of `f`, or the method's linear
    /// system was singular): counted as rejected, and the step shrinks by `min_factor`.
    /// `cause` is the non-finite value found, reported if the step underflows.
    pub(crate) fn retry_smaller(&mut self, cause: Option<(usize, f64)>, stats: &mut Stats) {
        self.last_non_finite = cause;
        stats.rejected += 1;
        self.reject = true;
        self.h *= self.min_factor;
    }

    /// Judges a trial of scaled error `err` (finite): accepted when `err ≤ 1`. Sets the next
    /// step: grown or shrunk by the controller within the factors, at most `h_max`, and not
    /// grown right after a rejection; a rejection only shrinks.
    pub(crate) fn judge(&mut self, err: f64, stats: &mut Stats) -> bool {
        self.last_non_finite = None;
        let fac11 = if err > 0.0 { err.powf(self.expo1) } else { 0.0 };
        if err <= 1.0 {
            let fac =
                (fac11 / self.facold.powf(self.beta) / self.safety).clamp(self.facc2, self.facc1);
            let mut h_new = (self.h / fac).min(self.h_max);
            if self.reject {
                h_new = h_new.min(self.h);
            }
            self.facold = err.max(1e-4);
            self.reject = false;
            self.h = h_new;
            stats.accepted += 1;
            true
        } else {
            self.h /= self.facc1.min(fac11 / self.safety);
            self.reject = true;
            stats.rejected += 1;
            false
        }
    }
}
