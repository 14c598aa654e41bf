//! The dense output of an accepted step and what a step hook sees, shared by the adaptive
//! integrators: both continuous extensions have the nested form `y(t_prev + s·h) = c₀ + s·(c₁ +
//! (1−s)·(c₂ + s·(c₃ + (1−s)·c₄)))`, five coefficients for DOPRI5's quartic (Hairer et al.
//! 1993, §II.6), four for RODAS4's cubic (Hairer & Wanner 1996, §IV.7).

use super::Stats;

/// The continuous extension over one accepted step `[t_prev, t_prev + h]`, with `M` nested
/// coefficients per component ([`DenseStep`](super::DenseStep): `M = 5`,
/// [`RodasDense`](super::RodasDense): `M = 4`).
#[derive(Clone, Copy)]
pub struct Dense<'a, const M: usize> {
    t_prev: f64,
    h: f64,
    coef: &'a [Vec<f64>; M],
}

impl<'a, const M: usize> Dense<'a, M> {
    /// The extension over `[t_prev, t_prev + h]` with coefficients `coef` (each of length n).
    pub(crate) fn new(t_prev: f64, h: f64, coef: &'a [Vec<f64>; M]) -> Self {
        Self { t_prev, h, coef }
    }
    /// Start of the step, s.
    pub fn t_prev(&self) -> f64 {
        self.t_prev
    }
    /// Length of the step, s.
    pub fn h(&self) -> f64 {
        self.h
    }
    /// Writes `y(t)` into `out` (length n). Valid for `t` in the step; outside it this
    /// extrapolates a polynomial and is not accurate.
    pub fn eval(&self, t: f64, out: &mut [f64]) {
        let s = (t - self.t_prev) / self.h;
        for (i, o) in out.iter_mut().enumerate() {
            *o = self.nested(s, i);
        }
    }
    /// The coefficients `c₀…c_{M−1}` (each of length n) of `y(t_prev + s·h) = c₀ + s·(c₁ +
    /// (1−s)·(c₂ + s·(c₃ + …)))`, for keeping past steps (delay history).
    pub fn coefficients(&self) -> &'a [Vec<f64>; M] {
        self.coef
    }
    /// Component `i` of `y(t)`.
    pub fn eval_component(&self, t: f64, i: usize) -> f64 {
        self.nested((t - self.t_prev) / self.h, i)
    }
    /// Component `i` at `s = (t − t_prev)/h`, inside out: the factor in front of the bracket
    /// after `c_j` is `s` for even `j`, `1 − s` for odd `j`.
    #[inline]
    fn nested(&self, s: f64, i: usize) -> f64 {
        let s1 = 1.0 - s;
        let mut acc = self.coef[M - 1][i];
        for j in (0..M - 1).rev() {
            let w = if j % 2 == 0 { s } else { s1 };
            acc = self.coef[j][i] + w * acc;
        }
        acc
    }
}

/// What the step hook sees after each accepted step (after event truncation), with the dense
/// output of `M` coefficients ([`StepView`](super::StepView), [`RodasStepView`](super::RodasStepView)).
pub struct AcceptedStep<'a, const M: usize> {
    /// Start of the step, s.
    pub t_prev: f64,
    /// End of the step, s.
    pub t: f64,
    /// State at `t`.
    pub y: &'a [f64],
    /// Dense output over `[t_prev, t]`.
    pub dense: Dense<'a, M>,
    /// Counters so far.
    pub stats: Stats,
}
