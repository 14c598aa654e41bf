//! Dual Newton shortcut and polish for the smooth separable criteria
//! `φ(a) = Σ |a_k|^p + w Σ |a_k|` (quadratic: `p = 2`; polynomial: `w = 0`).
//!
//! For a separable convex objective with box bounds and equilibrium `G a = τ` (`G = C N` of a
//! block), the KKT conditions are equivalent to one m-dimensional equation in the equilibrium
//! multipliers λ: with `y_k = g_kᵀ λ`, each activity is the minimiser of
//! `|a|^p + w|a| − y_k a` over `[lo_k, hi_k]`, which in closed form is the soft-threshold
//! `sign(y) ((|y| − w)/p)^{1/(p−1)}` clamped to the bounds, and λ must satisfy
//! `Σ_k g_k a_k(λ) = τ`. Stationarity, the sign of the bound multipliers and complementarity
//! hold by construction, so a λ that meets the equilibrium to rounding certifies the optimum.
//! The equation is the gradient of the concave dual function, solved here by damped
//! (semismooth) Newton, warm-started from the previous frame's λ (fast path) or from a least-
//! squares fit to Clarabel's answer (polish). If it does not converge the caller keeps
//! Clarabel's answer, which stays the solver of record.

#![allow(clippy::needless_range_loop)] // index loops mirror the equations

use super::blocks::{Block, BlockData};
use super::dense::{add_relative_ridge, cholesky_in_place, cholesky_solve, ridged_cholesky_solve};
use super::minty_newton::{MintyWork, minty_newton};
use super::problem::{Frame, RecruitProblem};

/// The smooth criterion `Σ |a|^p + w Σ |a|`.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(crate) struct Smooth {
    /// Power p > 1.
    pub p: f64,
    /// Weight of `|a|`.
    pub w: f64,
}

/// Buffers of the dual Newton: the iterate and its trial, the residuals, the step and the
/// Hessian (`m × m`), and the activities with their derivatives at the trial point.
#[derive(Debug, Default, Clone)]
struct DualWork {
    lambda: Vec<f64>,
    lambda_t: Vec<f64>,
    res: Vec<f64>,
    res_t: Vec<f64>,
    step: Vec<f64>,
    ga: Vec<f64>,
    h: Vec<f64>,
    a: Vec<f64>,
    da: Vec<f64>,
}

impl DualWork {
    fn size(&mut self, m: usize, n: usize) {
        for v in [
            &mut self.lambda,
            &mut self.lambda_t,
            &mut self.res,
            &mut self.res_t,
            &mut self.step,
            &mut self.ga,
        ] {
            v.resize(m, 0.0);
        }
        self.h.resize(m * m, 0.0);
        self.a.resize(n, 0.0);
        self.da.resize(n, 0.0);
    }
}

/// Reusable buffers and the warm start of one block. Every buffer is sized on the block's
/// first frame and reused after that: the per-frame solves allocate nothing.
#[derive(Debug, Default, Clone)]
pub(crate) struct Scratch {
    data: BlockData,
    /// Block activities of the last successful solve.
    pub a: Vec<f64>,
    /// Multipliers of the last successful solve (the warm start), valid when `warm`.
    lambda: Vec<f64>,
    warm: bool,
    /// The previous frame's activities (start of the Minty Newton), or the continuation's.
    prev: Vec<f64>,
    dual: DualWork,
    minty: MintyWork,
}

impl Scratch {
    /// Forgets the warm start (previous frame's λ and activities).
    pub fn reset(&mut self) {
        self.warm = false;
    }
}

impl Smooth {
    /// Minimiser over `[lo, hi]` of `|a|^p + w|a| − y a` and its derivative in y.
    #[inline]
    fn argmin(&self, y: f64, lo: f64, hi: f64) -> (f64, f64) {
        let ay = y.abs();
        let (a, da) = if ay <= self.w {
            (0.0, 0.0)
        } else if self.p == 2.0 {
            // The general branch with e = 1, without its two powf (exactly the same values).
            (y.signum() * ((ay - self.w) / 2.0), 0.5)
        } else {
            let e = 1.0 / (self.p - 1.0);
            let base = (ay - self.w) / self.p;
            let mag = base.powf(e);
            (y.signum() * mag, e * base.powf(e - 1.0) / self.p)
        };
        if a < lo {
            (lo, 0.0)
        } else if a > hi {
            (hi, 0.0)
        } else {
            (a, da)
        }
    }

    #[inline]
    fn phi(&self, a: f64) -> f64 {
        let m = a.abs();
        let pow = if self.p == 2.0 { m * m } else { m.powf(self.p) };
        pow + self.w * m
    }

    fn dphi(&self, a: f64) -> f64 {
        let pow = if self.p == 2.0 {
            2.0 * a.abs()
        } else {
            self.p * a.abs().powf(self.p - 1.0)
        };
        pow * a.signum() + self.w * a.signum()
    }
}

/// Loads the block data into the scratch (resizing only on the block's first frame).
fn load(problem: &RecruitProblem, block: &Block, frame: &Frame, ub: bool, sc: &mut Scratch) {
    sc.data.load(problem, block, frame, ub);
    let (m, n) = (sc.data.m, sc.data.n);
    sc.a.resize(n, 0.0);
    sc.prev.resize(n, 0.0);
    sc.lambda.resize(m, 0.0);
    sc.dual.size(m, n);
    // Also the Minty Newton's, which a later frame may be the first to need.
    sc.minty.size(m, n);
}

#[cfg(test)]
thread_local! {
    static WHY: std::cell::RefCell<Vec<&'static str>> = const { std::cell::RefCell::new(Vec::new()) };
}

/// Records why a Newton solve stopped (unit tests only).
#[cfg(test)]
pub(super) fn note(r: &'static str) {
    WHY.with(|w| w.borrow_mut().push(r));
}

/// Dual Newton from the λ in `sc.dual.lambda`. On success the activities are in `sc.a` and λ
/// in `sc.lambda` (the next warm start).
fn newton(crit: Smooth, sc: &mut Scratch) -> bool {
    let r = newton_why(crit, &sc.data, &mut sc.dual, &mut sc.a, &mut sc.lambda);
    #[cfg(test)]
    note(r);
    let ok = r == "ok";
    sc.warm |= ok;
    ok
}

fn amax(v: &[f64]) -> f64 {
    v.iter().fold(0.0_f64, |m, x| m.max(x.abs()))
}

/// Dual function `D(λ) = Σ (φ(a_k) − y_k a_k) + λᵀτ` (concave) with `y = Gᵀλ`, the activities
/// `a(y)` and `da/dy` into `a`, `da`, and the residual `τ − G a` into `res`.
fn dual_eval(
    crit: Smooth,
    d: &BlockData,
    lambda: &[f64],
    a: &mut [f64],
    da: &mut [f64],
    ga: &mut [f64],
    res: &mut [f64],
) -> f64 {
    let mut dual: f64 = lambda.iter().zip(&d.tau).map(|(l, t)| l * t).sum();
    ga.fill(0.0);
    for k in 0..d.n {
        let gk = d.col(k);
        let y: f64 = gk.iter().zip(lambda).map(|(g, l)| g * l).sum();
        let (ak, dk) = crit.argmin(y, d.lo[k], d.hi[k]);
        a[k] = ak;
        da[k] = dk;
        dual += crit.phi(ak) - y * ak;
        for (s, g) in ga.iter_mut().zip(gk) {
            *s += g * ak;
        }
    }
    for ((r, t), s) in res.iter_mut().zip(&d.tau).zip(ga.iter()) {
        *r = t - s;
    }
    dual
}

fn newton_why(
    crit: Smooth,
    d: &BlockData,
    w: &mut DualWork,
    out_a: &mut [f64],
    out_lambda: &mut [f64],
) -> &'static str {
    let m = d.m;
    let tol = 1e-11 * amax(&d.tau).max(1.0);
    let mut dual = dual_eval(
        crit, d, &w.lambda, &mut w.a, &mut w.da, &mut w.ga, &mut w.res,
    );
    for _ in 0..60 {
        if !dual.is_finite() {
            return "nonfinite";
        }
        let rmax = amax(&w.res);
        if rmax <= tol {
            out_a.copy_from_slice(&w.a);
            out_lambda.copy_from_slice(&w.lambda);
            return "ok";
        }
        // H = Σ da_k g_k g_kᵀ (column-major, both triangles) + a tiny ridge.
        w.h.fill(0.0);
        for k in 0..d.n {
            if w.da[k] > 0.0 {
                let gk = d.col(k);
                for j in 0..m {
                    let s = w.da[k] * gk[j];
                    for i in 0..m {
                        w.h[i + j * m] += s * gk[i];
                    }
                }
            }
        }
        if !ridged_cholesky_solve(&mut w.h, m, 1e-14, &w.res, &mut w.step) {
            return "cholesky";
        }
        let slope: f64 = w.res.iter().zip(&w.step).map(|(r, s)| r * s).sum();
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..40 {
            for e in 0..m {
                w.lambda_t[e] = w.lambda[e] + w.step[e] * t;
            }
            let dt = dual_eval(
                crit,
                d,
                &w.lambda_t,
                &mut w.a,
                &mut w.da,
                &mut w.ga,
                &mut w.res_t,
            );
            // Armijo on the concave dual, or a plain residual decrease near the solution.
            if dt.is_finite() && (dt >= dual + 1e-4 * t * slope || amax(&w.res_t) < 0.5 * rmax) {
                std::mem::swap(&mut w.lambda, &mut w.lambda_t);
                std::mem::swap(&mut w.res, &mut w.res_t);
                dual = dt;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if !accepted {
            return "linesearch";
        }
    }
    "maxiter"
}

/// Minty Newton from the activities `a0`, or from `sc.prev` (the caller fills it) when `None`;
/// on success the activities are in `sc.a` and λ in `sc.lambda`.
fn minty_from(crit: Smooth, sc: &mut Scratch, a0: Option<&[f64]>) -> bool {
    let start = a0.unwrap_or(sc.prev.as_slice());
    let r = minty_newton(
        crit,
        &sc.data,
        &mut sc.minty,
        start,
        &mut sc.a,
        &mut sc.lambda,
    );
    #[cfg(test)]
    note(r);
    let ok = r == "m-ok";
    sc.warm |= ok;
    ok
}

/// Above this power the dual Newton is skipped (it mostly stalls, slowly, on the flat map
/// `a(y) ∝ y^{1/(p−1)}`) and the Minty Newton is used directly.
const DUAL_NEWTON_MAX_POWER: f64 = 4.0;

/// Fast path of one frame: with a warm start (the previous frame of this chunk solved), the
/// dual Newton from that frame's λ of this block (or the Minty Newton from its activities);
/// without one (the first frame of a chunk), the cold start of [`cold_start`]. The caller
/// falls back to Clarabel when it returns false.
pub(crate) fn try_fast(
    crit: Smooth,
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    sc: &mut Scratch,
) -> bool {
    let warm = sc.warm;
    if warm {
        if sc.lambda.len() != block.coordinates.len() || sc.a.len() != block.unknowns.len() {
            return false;
        }
        sc.prev.clear();
        sc.prev.extend_from_slice(&sc.a);
    } else if crit.p > DUAL_NEWTON_MAX_POWER {
        return false;
    }
    load(problem, block, frame, ub, sc);
    sc.warm = false;
    if warm {
        sc.dual.lambda.copy_from_slice(&sc.lambda);
        (crit.p <= DUAL_NEWTON_MAX_POWER && newton(crit, sc)) || minty_from(crit, sc, None)
    } else {
        cold_start(crit, sc)
    }
}

/// The cold start (a chunk's first frame, block loaded): dual Newton from the multipliers of
/// the same problem without bounds and with `p = 2`, `λ = 2 (G Gᵀ)⁻¹ τ` (the exact answer when
/// no bound is active in a Σa² block). Only for `p ≤ 4` (the dual Newton's range).
fn cold_start(crit: Smooth, sc: &mut Scratch) -> bool {
    let d = &sc.data;
    let w = &mut sc.dual;
    let m = d.m;
    w.h.fill(0.0);
    for k in 0..d.n {
        let gk = d.col(k);
        for j in 0..m {
            for i in 0..m {
                w.h[i + j * m] += gk[j] * gk[i];
            }
        }
    }
    add_relative_ridge(&mut w.h, m, 1e-12);
    if !cholesky_in_place(&mut w.h, m) {
        return false;
    }
    for e in 0..m {
        w.lambda[e] = 2.0 * d.tau[e];
    }
    cholesky_solve(&w.h, m, &mut w.lambda);
    if w.lambda.iter().any(|v| !v.is_finite()) {
        return false;
    }
    newton(crit, sc)
}

/// Polish: dual Newton started from the λ that best explains Clarabel's activities `a0`
/// (least squares of `φ'(a_k) = g_kᵀ λ` over the activities strictly inside their bounds).
pub(crate) fn polish(
    crit: Smooth,
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    a0: &[f64],
    sc: &mut Scratch,
) -> bool {
    load(problem, block, frame, ub, sc);
    sc.warm = false;
    (crit.p <= DUAL_NEWTON_MAX_POWER && fit_lambda(crit, sc, a0) && newton(crit, sc))
        || minty_from(crit, sc, Some(a0))
        || (crit.p > 4.0 && continuation(crit, sc, a0))
}

/// Least-squares multipliers of `φ'(a_k) = g_kᵀ λ` over the activities strictly inside their
/// bounds, into `sc.dual.lambda` (zeros when the fit fails, as a start it is still valid).
fn fit_lambda(crit: Smooth, sc: &mut Scratch, a0: &[f64]) -> bool {
    let d = &sc.data;
    let w = &mut sc.dual;
    let (m, n) = (d.m, d.n);
    w.h.fill(0.0);
    w.lambda.fill(0.0);
    for k in 0..n {
        let v = a0[k];
        let margin = 1e-6 * v.abs().max(1e-3);
        if v - d.lo[k] > margin && d.hi[k] - v > margin && v.abs() > margin {
            let gk = d.col(k);
            for j in 0..m {
                let s = gk[j];
                for i in 0..m {
                    w.h[i + j * m] += s * gk[i];
                }
            }
            let dp = crit.dphi(v);
            for i in 0..m {
                w.lambda[i] += dp * gk[i];
            }
        }
    }
    let dmax = (0..m).fold(0.0_f64, |x, i| x.max(w.h[i + i * m].abs()));
    let reg = 1e-12 * dmax.max(1e-300);
    for i in 0..m {
        w.h[i + i * m] += reg;
    }
    if cholesky_in_place(&mut w.h, m) {
        cholesky_solve(&w.h, m, &mut w.lambda);
    } else {
        w.lambda.fill(0.0);
    }
    true
}

/// Continuation in the power: solve at p = 4 from `a0`, then raise p by factors of up to 2,
/// each solve started from the previous power's certified activities; a failed stage is
/// retried with a smaller factor (down to 1.05).
fn continuation(crit: Smooth, sc: &mut Scratch, a0: &[f64]) -> bool {
    let mut p = 4.0_f64.min(crit.p);
    let c = Smooth { p, w: crit.w };
    fit_lambda(c, sc, a0);
    if !(newton(c, sc) || minty_from(c, sc, Some(a0))) {
        return false;
    }
    // Above p = 4 only the Minty Newton (the dual Newton mostly stalls there).
    let mut factor = 1.5_f64;
    let mut stages = 0;
    while p < crit.p {
        stages += 1;
        if stages > 60 {
            return false;
        }
        sc.prev.clear();
        sc.prev.extend_from_slice(&sc.a);
        let next = (p * factor).min(crit.p);
        let c = Smooth { p: next, w: crit.w };
        if minty_from(c, sc, None) {
            p = next;
            factor = (factor * factor).min(2.0);
        } else {
            factor = factor.sqrt();
            if factor < 1.05 {
                return false;
            }
            sc.a.copy_from_slice(&sc.prev);
        }
    }
    true
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recruit::blocks::split_blocks;
    use crate::recruit::synthetic::{GaitOptions, Rng, gait_like, random_coupled};
    use crate::recruit::{Criterion, RecruitSettings, Recruiter};

    #[test]
    fn high_power_polish_converges_from_perturbed_starts() {
        let mut rng = Rng::new(5);
        let mut cases = Vec::new();
        for _ in 0..20 {
            cases.push(random_coupled(&mut rng, 3, 8));
        }
        let (gp, gf) = gait_like(&GaitOptions {
            frames: 20,
            ..Default::default()
        });
        for f in gf {
            cases.push((gp.clone(), f));
        }
        for p in [3.0, 5.0, 10.0, 20.0, 50.0] {
            let mut ok = 0;
            let mut total = 0;
            for (prob, f) in &cases {
                let s = RecruitSettings {
                    fast_path: false,
                    ..RecruitSettings::with_criterion(Criterion::Polynomial { power: p })
                };
                let rec = Recruiter::new(prob.clone(), s, f).unwrap();
                let mut ws = rec.workspace().unwrap();
                let sol = rec.solve_frame(&mut ws, 0, f).unwrap();
                let split = split_blocks(prob);
                for b in &split.blocks {
                    if b.unknowns.len() < 2 {
                        continue;
                    }
                    let a0: Vec<f64> = b
                        .unknowns
                        .iter()
                        .map(|&j| sol.activities[j] * (1.0 + rng.uniform(-0.01, 0.01)))
                        .collect();
                    let mut sc = Scratch::default();
                    total += 1;
                    if polish(Smooth { p, w: 0.0 }, prob, b, f, true, &a0, &mut sc) {
                        ok += 1;
                    }
                }
            }
            let why = WHY.with(|w| std::mem::take(&mut *w.borrow_mut()));
            let mut counts = std::collections::BTreeMap::new();
            for r in why {
                *counts.entry(r).or_insert(0) += 1;
            }
            println!("p = {p}: polish from 1% perturbed converged {ok} / {total}: {counts:?}");
            // All of them up to p = 10; at p = 20 and 50 one case of 60 each did not converge
            // when this was written (Clarabel's answer is kept there, flagged uncertified).
            let need = if p <= 10.0 { total } else { total - 3 };
            assert!(ok >= need, "p = {p}: {ok} of {total}");
        }
    }

    #[test]
    fn gait_p50_polish_from_clarabel() {
        use crate::recruit::program::{Form, Program};
        let (gp, gf) = gait_like(&GaitOptions {
            frames: 40,
            ..Default::default()
        });
        let settings = RecruitSettings::with_criterion(Criterion::Polynomial { power: 50.0 });
        let split = split_blocks(&gp);
        let (mut failed, mut total) = (0, 0);
        for (fi, f) in gf.iter().enumerate() {
            for b in &split.blocks {
                if b.unknowns.len() < 2 {
                    continue;
                }
                let mut prog =
                    Program::build(&gp, b, Form::Power(50.0), true, &gf[0], &settings).unwrap();
                prog.load(f);
                let out = prog.solve().unwrap();
                let nb = b.unknowns.len();
                let a0: Vec<f64> = prog.x()[..nb].to_vec();
                let mut sc = Scratch::default();
                total += 1;
                if !polish(Smooth { p: 50.0, w: 0.0 }, &gp, b, f, true, &a0, &mut sc) {
                    failed += 1;
                    println!(
                        "frame {fi} block {:?}: {out:?}, polish failed",
                        b.coordinates
                    );
                }
            }
        }
        // 5 of 80 failed when written (the continuation gets stuck below p = 50 there).
        assert!(failed * 10 <= total, "{failed} of {total} failed");
    }
}

#[cfg(test)]
mod timing {
    use crate::recruit::synthetic::{GaitOptions, gait_like};
    use crate::recruit::{Criterion, RecruitSettings, Recruiter, SolveStatus, solve_trial};

    #[test]
    #[ignore = "diagnostic: cargo test --release --lib timing -- --ignored --nocapture"]
    fn high_power_trial_statuses() {
        let (p, frames) = gait_like(&GaitOptions::default());
        for pw in [3.0, 10.0, 50.0] {
            let rec = Recruiter::new(
                p.clone(),
                RecruitSettings::with_criterion(Criterion::Polynomial { power: pw }),
                &frames[0],
            )
            .unwrap();
            let t = std::time::Instant::now();
            super::WHY.with(|w| w.borrow_mut().clear());
            let out = solve_trial(&rec, &frames).into_result().unwrap();
            let el = t.elapsed().as_secs_f64() / frames.len() as f64;
            let why = super::WHY.with(|w| std::mem::take(&mut *w.borrow_mut()));
            let mut counts = std::collections::BTreeMap::new();
            for r in why {
                *counts.entry(r).or_insert(0) += 1;
            }
            let fast = out
                .iter()
                .filter(|f| f.status == SolveStatus::FastPath)
                .count();
            let cert = out.iter().filter(|f| f.certified).count();
            let tf: f64 = out
                .iter()
                .filter(|f| f.status == SolveStatus::FastPath)
                .map(|f| f.solve_time)
                .sum();
            let ts: f64 = out
                .iter()
                .filter(|f| f.status != SolveStatus::FastPath)
                .map(|f| f.solve_time)
                .sum();
            let worst = out.iter().map(|f| f.solve_time).fold(0.0, f64::max);
            println!(
                "p {pw}: {:.0} µs/frame, fast {fast} ({:.0} µs each), others {:.0} µs each, worst {:.0} µs, certified {cert}, {counts:?}",
                el * 1e6,
                tf / fast as f64 * 1e6,
                ts / (out.len() - fast) as f64 * 1e6,
                worst * 1e6
            );
        }
    }
}
