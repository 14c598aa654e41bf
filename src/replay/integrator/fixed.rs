//! Fixed-step explicit Runge–Kutta: classical RK4 and the 5th-order Dormand–Prince formula.

use super::tableau::*;
use super::{
    IntegratorError, OdeSystem, Span, Stats, check_dimension, check_interval, check_state, eval,
};

/// The formula a [`FixedStep`] integrator uses.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum FixedMethod {
    /// Classical 4-stage Runge–Kutta, order 4 (Hairer et al. 1993, Table II.1.2, left).
    Rk4,
    /// The 5th-order solution of Dormand–Prince 5(4) without error control: 6 evaluations per
    /// step (the 7th stage of the adaptive method only serves its error estimate).
    Dopri5,
}

impl FixedMethod {
    /// Classical order of the formula.
    pub fn order(self) -> u32 {
        match self {
            FixedMethod::Rk4 => 4,
            FixedMethod::Dopri5 => 5,
        }
    }
}

/// A fixed-step integrator with preallocated stage buffers for one state dimension.
pub struct FixedStep {
    method: FixedMethod,
    n: usize,
    k: [Vec<f64>; 6],
    ystage: Vec<f64>,
    stats: Stats,
}

impl FixedStep {
    /// An integrator for states of dimension `n`.
    pub fn new(method: FixedMethod, n: usize) -> Self {
        Self {
            method,
            n,
            k: std::array::from_fn(|_| vec![0.0; n]),
            ystage: vec![0.0; n],
            stats: Stats::default(),
        }
    }

    /// The formula.
    pub fn method(&self) -> FixedMethod {
        self.method
    }

    /// Counters accumulated since construction or the last [`FixedStep::reset_stats`]
    /// (every step counts as accepted).
    pub fn stats(&self) -> Stats {
        self.stats
    }

    /// Zeroes the counters.
    pub fn reset_stats(&mut self) {
        self.stats = Stats::default();
    }

    /// One step of size `h` from `(t, y)`; `y` is overwritten with the state at `t + h`.
    /// Fails if `y` has the wrong length, `h` is not finite and positive, the right-hand side
    /// fails, or the new state is not finite (the error names the step's start time).
    pub fn step<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        t: f64,
        y: &mut [f64],
        h: f64,
    ) -> Result<(), IntegratorError> {
        let n = self.n;
        check_dimension(y, n)?;
        if !(h.is_finite() && h > 0.0) {
            return Err(IntegratorError::InvalidSetting {
                field: "h",
                value: h,
                requirement: "the fixed step must be finite and > 0",
            });
        }
        let st = &mut self.stats;
        let ys = &mut self.ystage;
        let [k1, k2, k3, k4, k5, k6] = &mut self.k;
        match self.method {
            FixedMethod::Rk4 => {
                eval(system, t, y, k1, st)?;
                for i in 0..n {
                    ys[i] = y[i] + 0.5 * h * k1[i];
                }
                eval(system, t + 0.5 * h, ys, k2, st)?;
                for i in 0..n {
                    ys[i] = y[i] + 0.5 * h * k2[i];
                }
                eval(system, t + 0.5 * h, ys, k3, st)?;
                for i in 0..n {
                    ys[i] = y[i] + h * k3[i];
                }
                eval(system, t + h, ys, k4, st)?;
                for i in 0..n {
                    y[i] += h / 6.0 * (k1[i] + 2.0 * k2[i] + 2.0 * k3[i] + k4[i]);
                }
            }
            FixedMethod::Dopri5 => {
                eval(system, t, y, k1, st)?;
                for i in 0..n {
                    ys[i] = y[i] + h * A21 * k1[i];
                }
                eval(system, t + C2 * h, ys, k2, st)?;
                for i in 0..n {
                    ys[i] = y[i] + h * (A31 * k1[i] + A32 * k2[i]);
                }
                eval(system, t + C3 * h, ys, k3, st)?;
                for i in 0..n {
                    ys[i] = y[i] + h * (A41 * k1[i] + A42 * k2[i] + A43 * k3[i]);
                }
                eval(system, t + C4 * h, ys, k4, st)?;
                for i in 0..n {
                    ys[i] = y[i] + h * (A51 * k1[i] + A52 * k2[i] + A53 * k3[i] + A54 * k4[i]);
                }
                eval(system, t + C5 * h, ys, k5, st)?;
                for i in 0..n {
                    ys[i] = y[i]
                        + h * (A61 * k1[i] + A62 * k2[i] + A63 * k3[i] + A64 * k4[i] + A65 * k5[i]);
                }
                eval(system, t + h, ys, k6, st)?;
                for i in 0..n {
                    y[i] +=
                        h * (A71 * k1[i] + A73 * k3[i] + A74 * k4[i] + A75 * k5[i] + A76 * k6[i]);
                }
            }
        }
        st.accepted += 1;
        check_state(y, t)?;
        Ok(())
    }

    /// `steps` equal steps over `span` from `(t0, y)`; `y` holds the final state. The last step
    /// lands on `t_end` exactly (times are `t0 + k·(t_end − t0)/steps`).
    pub fn integrate<S: OdeSystem + ?Sized>(
        &mut self,
        system: &mut S,
        span: Span,
        y: &mut [f64],
        steps: usize,
    ) -> Result<Stats, IntegratorError> {
        check_interval(span)?;
        let Span { t0, t_end } = span;
        if steps == 0 {
            return Err(IntegratorError::InvalidSetting {
                field: "steps",
                value: 0.0,
                requirement: "must be at least 1",
            });
        }
        check_state(y, t0)?;
        let before = self.stats;
        let length = span.length();
        for k in 0..steps {
            let ta = t0 + length * (k as f64 / steps as f64);
            let tb = if k + 1 == steps {
                t_end
            } else {
                t0 + length * ((k + 1) as f64 / steps as f64)
            };
            self.step(system, ta, y, tb - ta)?;
        }
        Ok(Stats {
            accepted: self.stats.accepted - before.accepted,
            rejected: 0,
            evaluations: self.stats.evaluations - before.evaluations,
        })
    }
}
