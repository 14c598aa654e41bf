//! Primal-dual Newton on the Minty parametrisation of the KKT conditions of the smooth
//! criteria, for high powers where the dual Newton of [`super::newton`] stalls. All buffers
//! live in [`MintyWork`] (sized once per block), so a solve allocates nothing.

#![allow(clippy::needless_range_loop)] // index loops mirror the equations

use super::blocks::BlockData;
use super::dense::{
    cholesky_in_place, cholesky_solve, lu_in_place, lu_solve, ridged_cholesky_solve,
};
use super::newton::Smooth;

/// One unknown's point on the graph of its optimality operator `M = Ψ + N_[l̂,ĥ]` (scaled
/// units), from the Minty parameter θ = â + κ w.
#[derive(Debug, Clone, Copy, Default)]
struct GraphPoint {
    /// Scaled activity â.
    a: f64,
    /// dâ/dθ ∈ [0, 1].
    da: f64,
    /// Scaled multiplier w = Ψ(â) (+ normal cone).
    w: f64,
    /// dw/dθ = (1 − dâ/dθ)/κ.
    dw: f64,
}

/// Relative weight `κ_k ε_k` of the tiny quadratic term `ε_k â²/2` added to unknown k's
/// objective in [`minty_newton`]: it keeps `Ψ' ≥ ε_k` so that activities whose multiplier is
/// below rounding (`w ∝ â^{p−1}` with large p) converge quadratically instead of linearly at
/// rate `1 − 1/(p−1)`; its effect on stationarity (`ε_k â ≤ 1e-14` of the unknown's multiplier
/// terms) is below the certificate's tolerance.
const MINTY_REG: f64 = 1e-14;

/// The resolvent of `κ M` at θ for Ψ(x) = sgn(x)(|x|^{p−1} + c) + ε x (κ ε = [`MINTY_REG`]),
/// clamped to `[lo, hi]`.
fn resolvent(p: f64, c: f64, kappa: f64, lo: f64, hi: f64, theta: f64) -> GraphPoint {
    let e = p - 1.0;
    let eps = MINTY_REG / kappa;
    let psi = |x: f64| x.signum() * (x.abs().powf(e) + c) + eps * x;
    // Unconstrained resolvent x: x + κΨ(x) = θ.
    let (x, dx) = if theta.abs() <= kappa * c {
        (0.0, 0.0)
    } else {
        let b = theta.abs() - kappa * c;
        let lin = 1.0 + MINTY_REG;
        // Root of (1 + κε) y + κ y^e = b in log space, u = ln y: g(u) = ln((1 + κε)e^u +
        // κ e^{eu}) is convex and increasing with slope in [1, e], so Newton from the upper
        // bound u0 = min(ln(b/(1+κε)), ln(b/κ)/e) decreases monotonically in a few steps.
        let (lb, lk) = (b.ln(), kappa.ln());
        let mut u = (lb - lin.ln()).min((lb - lk) / e);
        let mut y = u.exp();
        let mut pe = (lk + e * u).exp();
        for _ in 0..60 {
            let sum = lin * y + pe;
            let f = sum.ln() - lb;
            let du = f * sum / (lin * y + e * pe);
            if !du.is_finite() {
                break;
            }
            u -= du;
            y = u.exp();
            pe = (lk + e * u).exp();
            if du.abs() <= 1e-15 {
                break;
            }
        }
        let dpsi = if y > 0.0 {
            e * pe / (kappa * y)
        } else if p > 2.0 {
            0.0
        } else if p == 2.0 {
            1.0
        } else {
            f64::INFINITY
        };
        (theta.signum() * y, 1.0 / (lin + kappa * dpsi))
    };
    if x < lo {
        GraphPoint {
            a: lo,
            da: 0.0,
            w: (theta - lo) / kappa,
            dw: 1.0 / kappa,
        }
    } else if x > hi {
        GraphPoint {
            a: hi,
            da: 0.0,
            w: (theta - hi) / kappa,
            dw: 1.0 / kappa,
        }
    } else if x == 0.0 {
        GraphPoint {
            a: 0.0,
            da: dx,
            w: theta / kappa,
            dw: (1.0 - dx) / kappa,
        }
    } else {
        GraphPoint {
            a: x,
            da: dx,
            w: psi(x),
            dw: (1.0 - dx) / kappa,
        }
    }
}

/// Primal-dual Newton on the Minty parametrisation of the KKT conditions, for high powers
/// where the dual Newton's map `a(y) = (y/p)^{1/(p−1)}` is too flat for large and too steep for
/// near-zero activities.
///
/// In scaled units (`â = a / a_ref`, `Ψ(â) = sgn(â)(|â|^{p−1} + c̃)` so that `φ'(a) = s Ψ(â)`
/// with `s = p a_ref^{p−1}`), every unknown is a point `(â_k, w_k)` on the graph of the
/// monotone operator `Ψ + N_[lo,hi]`, parametrised by `θ_k = â_k + κ_k w_k` through the
/// resolvent (derivatives `dâ/dθ ∈ [0, 1]`, never both `dâ` and `dw` small). The unknowns
/// `(θ, μ)` solve `G â a_ref = τ` and `w = Gᵀ μ`; `κ_k = 1/|w_k|` at the start balances each
/// unknown so that tiny multipliers (near-zero activities, `w ∝ a^{p−1}`) keep their relative
/// precision. Damped Newton on the scaled residual; converged when every equilibrium row and
/// every stationarity row holds to 1e-12 relative to its own terms. Bounds and stationarity
/// hold by construction, so that residual test certifies the KKT point.
/// Buffers of [`minty_newton`] (scaled bounds and activities, the Newton unknowns `(θ, μ)`
/// and their trial values, the residual, the Jacobian and its factors).
#[derive(Debug, Default, Clone)]
pub(crate) struct MintyWork {
    lo: Vec<f64>,
    hi: Vec<f64>,
    ah: Vec<f64>,
    kappa: Vec<f64>,
    theta: Vec<f64>,
    theta_t: Vec<f64>,
    mu: Vec<f64>,
    mu_t: Vec<f64>,
    y0: Vec<f64>,
    s1: Vec<f64>,
    gh: Vec<f64>,
    pts: Vec<GraphPoint>,
    f: Vec<f64>,
    f_t: Vec<f64>,
    jac: Vec<f64>,
    fac: Vec<f64>,
    piv: Vec<usize>,
    step: Vec<f64>,
    ata: Vec<f64>,
    atb: Vec<f64>,
}

impl MintyWork {
    /// Sizes the buffers for a block of `m` coordinates and `n` unknowns.
    pub(crate) fn size(&mut self, m: usize, n: usize) {
        for v in [
            &mut self.lo,
            &mut self.hi,
            &mut self.ah,
            &mut self.kappa,
            &mut self.theta,
            &mut self.theta_t,
            &mut self.y0,
        ] {
            v.resize(n, 0.0);
        }
        for v in [&mut self.mu, &mut self.mu_t, &mut self.s1, &mut self.atb] {
            v.resize(m, 0.0);
        }
        self.gh.resize(m * n, 0.0);
        self.pts.resize(n, GraphPoint::default());
        let k = m + n;
        for v in [&mut self.f, &mut self.f_t, &mut self.step] {
            v.resize(k, 0.0);
        }
        self.jac.resize(k * k, 0.0);
        self.fac.resize(k * k, 0.0);
        self.piv.resize(k, 0);
        self.ata.resize(m * m, 0.0);
    }
}

/// Residual of the scaled KKT system at `(θ, μ)` into `f` (and the graph points into `pts`);
/// returns whether it certifies the KKT point.
#[allow(clippy::too_many_arguments)]
fn eval(
    p: f64,
    c: f64,
    d: &BlockData,
    w: &MintyParts,
    theta: &[f64],
    mu: &[f64],
    pts: &mut [GraphPoint],
    f: &mut [f64],
) -> bool {
    let (m, n) = (d.m, d.n);
    for k in 0..n {
        pts[k] = resolvent(p, c, w.kappa[k], w.lo[k], w.hi[k], theta[k]);
    }
    let mut converged = true;
    for e in 0..m {
        let mut r = -d.tau[e];
        let mut mag = d.tau[e].abs();
        for k in 0..n {
            let v = w.gh[e + k * m] * pts[k].a;
            r += v;
            mag += v.abs();
        }
        converged &= r.abs() <= 1e-12 * mag.max(1e-300);
        f[e] = r / w.s1[e];
    }
    for k in 0..n {
        let gk = d.col(k);
        let mut y = 0.0;
        let mut mag = pts[k].w.abs();
        for e in 0..m {
            let v = gk[e] * mu[e];
            y += v;
            mag += v.abs();
        }
        let r = pts[k].w - y;
        // Certificate on the unregularised stationarity Ψ(â) − g_kᵀμ, relative to the
        // unknown's own terms or (backward error at the level of rounding) to the size
        // of its multiplier terms at the start (1/κ_k).
        let r0 = (r - MINTY_REG / w.kappa[k] * pts[k].a).abs();
        converged &= r0 <= 1e-12 * mag.max(1e-300) || r0 <= 2e-14 / w.kappa[k];
        f[m + k] = w.kappa[k] * r;
    }
    converged
}

/// The read-only parts of [`MintyWork`] during the iteration (split from the iterates so both
/// can be borrowed at once).
struct MintyParts<'a> {
    lo: &'a [f64],
    hi: &'a [f64],
    kappa: &'a [f64],
    gh: &'a [f64],
    s1: &'a [f64],
}

fn norm_squared(v: &[f64]) -> f64 {
    v.iter().map(|x| x * x).sum()
}

/// Minty Newton from the activities `a0`. On success (`"m-ok"`) writes the activities to
/// `out_a` and the multipliers in the units of the dual Newton to `out_lambda`; otherwise
/// returns why it stopped.
pub(crate) fn minty_newton(
    crit: Smooth,
    d: &BlockData,
    w: &mut MintyWork,
    a0: &[f64],
    out_a: &mut [f64],
    out_lambda: &mut [f64],
) -> &'static str {
    let (m, n) = (d.m, d.n);
    w.size(m, n);
    let p = crit.p;
    let a_ref = a0.iter().fold(0.0_f64, |x, v| x.max(v.abs())).max(1e-9);
    // s = p a_ref^{p−1}; c̃ = w / s (computed in logs against underflow).
    let ln_s = p.ln() + (p - 1.0) * a_ref.ln();
    let c = if crit.w > 0.0 {
        (crit.w.ln() - ln_s).exp()
    } else {
        0.0
    };
    for k in 0..n {
        w.lo[k] = d.lo[k] / a_ref;
        w.hi[k] = d.hi[k] / a_ref;
        w.ah[k] = a0[k] / a_ref;
    }
    let psi = |x: f64| x.signum() * (x.abs().powf(p - 1.0) + c);
    // μ0 by least squares of Ψ(â0_k) = g_kᵀ μ over the interior unknowns.
    w.ata.fill(0.0);
    w.atb.fill(0.0);
    for k in 0..n {
        let v = w.ah[k];
        let margin = 1e-6 * v.abs().max(1e-3);
        if v - w.lo[k] > margin && w.hi[k] - v > margin && (c == 0.0 || v.abs() > margin) {
            let gk = d.col(k);
            for j in 0..m {
                let s = gk[j];
                for i in 0..m {
                    w.ata[i + j * m] += s * gk[i];
                }
            }
            let pv = psi(v);
            for i in 0..m {
                w.atb[i] += pv * gk[i];
            }
        }
    }
    if !ridged_cholesky_solve(&mut w.ata, m, 1e-13, &w.atb, &mut w.mu) {
        return "m-chol";
    }
    if w.mu.iter().any(|v| !v.is_finite()) {
        return "m-mu";
    }
    for k in 0..n {
        let gk = d.col(k);
        let mut y = 0.0;
        let mut t = 0.0;
        for e in 0..m {
            y += gk[e] * w.mu[e];
            t += (gk[e] * w.mu[e]).abs();
        }
        w.y0[k] = y;
        // κ_k = 1 / (the size of g_kᵀμ's terms): the scale of unknown k's multiplier without
        // the cancellation that makes its value tiny (so near-zero activities, whose
        // w ∝ a^{p−1} is below rounding, are governed by the equilibrium, as they should be).
        w.kappa[k] = 1.0 / t.max(y.abs()).max(1e-300);
        let interior = w.ah[k] > w.lo[k] && w.ah[k] < w.hi[k];
        let wk = if interior { psi(w.ah[k]) } else { y };
        w.theta[k] = w.ah[k] + w.kappa[k] * wk;
    }
    for (gh, g) in w.gh.iter_mut().zip(&d.g) {
        *gh = g * a_ref;
    }
    for e in 0..m {
        let t = (0..n)
            .map(|k| (w.gh[e + k * m] * w.ah[k]).abs())
            .sum::<f64>();
        w.s1[e] = t.max(d.tau[e].abs()).max(1e-300);
    }
    let MintyWork {
        lo,
        hi,
        kappa,
        theta,
        theta_t,
        mu,
        mu_t,
        s1,
        gh,
        pts,
        f,
        f_t,
        jac,
        fac,
        piv,
        step,
        ..
    } = w;
    let parts = MintyParts {
        lo,
        hi,
        kappa,
        gh,
        s1,
    };
    let nk = m + n;
    let mut conv = eval(p, c, d, &parts, theta, mu, pts, f);
    let mut stalled = false;
    let mut lm_boost = 1.0;
    for _ in 0..100 {
        if f.iter().any(|v| !v.is_finite()) {
            return "m-nonfinite";
        }
        if conv {
            for k in 0..n {
                out_a[k] = a_ref * pts[k].a;
            }
            // λ in the unscaled units of the dual Newton (warm start of the next frame);
            // zeros if it over/underflowed (it also marks `out_a` as a valid warm start).
            let s = ln_s.exp();
            let finite = mu.iter().all(|v| (v * s).is_finite());
            for e in 0..m {
                out_lambda[e] = if finite { mu[e] * s } else { 0.0 };
            }
            return "m-ok";
        }
        // Jacobian: rows F1 (scaled by 1/s1), F2 (scaled by κ); columns θ (n), μ (m).
        jac.fill(0.0);
        for e in 0..m {
            for k in 0..n {
                jac[e + k * nk] = parts.gh[e + k * m] * pts[k].da / parts.s1[e];
            }
        }
        for k in 0..n {
            let gk = d.col(k);
            jac[(m + k) + k * nk] = parts.kappa[k] * pts[k].dw;
            for e in 0..m {
                jac[(m + k) + (n + e) * nk] = -parts.kappa[k] * gk[e];
            }
        }
        fac.copy_from_slice(jac);
        let mut newton_ok = !stalled && lu_in_place(fac, nk, piv);
        if newton_ok {
            for i in 0..nk {
                step[i] = -f[i];
            }
            lu_solve(fac, nk, piv, step);
            newton_ok = step.iter().all(|v| v.is_finite());
        }
        if !newton_ok {
            // Levenberg–Marquardt: (JᵀJ + νI) Δ = −Jᵀf, a descent direction of ‖f‖².
            let mut dmax = 0.0_f64;
            for j in 0..nk {
                let cj = &jac[j * nk..(j + 1) * nk];
                for i in 0..nk {
                    let ci = &jac[i * nk..(i + 1) * nk];
                    fac[i + j * nk] = ci.iter().zip(cj).map(|(a, b)| a * b).sum();
                }
                dmax = dmax.max(fac[j + j * nk].abs());
                step[j] = -cj.iter().zip(f.iter()).map(|(a, b)| a * b).sum::<f64>();
            }
            let nu = 1e-10 * dmax.max(1e-300) * lm_boost;
            for i in 0..nk {
                fac[i + i * nk] += nu;
            }
            if !cholesky_in_place(fac, nk) {
                return "m-lu";
            }
            cholesky_solve(fac, nk, step);
        }
        if step.iter().any(|v| !v.is_finite()) {
            return "m-step";
        }
        let merit = norm_squared(f);
        let mut t = 1.0;
        let mut accepted = false;
        for _ in 0..50 {
            for k in 0..n {
                theta_t[k] = theta[k] + t * step[k];
            }
            for e in 0..m {
                mu_t[e] = mu[e] + step[n + e] * t;
            }
            let ct = eval(p, c, d, &parts, theta_t, mu_t, pts, f_t);
            if ct || norm_squared(f_t) <= (1.0 - 1e-4 * t) * merit {
                std::mem::swap(theta, theta_t);
                std::mem::swap(mu, mu_t);
                std::mem::swap(f, f_t);
                conv = ct;
                accepted = true;
                break;
            }
            t *= 0.5;
        }
        if accepted {
            stalled = false;
            lm_boost = 1.0;
        } else if stalled && lm_boost > 1e12 {
            return "m-linesearch";
        } else {
            if stalled {
                lm_boost *= 1e3;
            }
            stalled = true;
        }
    }
    "m-maxiter"
}

#[cfg(test)]
mod resolvent_timing {
    #[test]
    #[ignore = "diagnostic"]
    fn resolvent_cost() {
        let t = std::time::Instant::now();
        let mut acc = 0.0;
        let mut count = 0;
        for i in 0..100000 {
            let theta = -1.0 + 3.0 * (i as f64) / 100000.0;
            let g = super::resolvent(10.0, 0.0, 1.0 + (i % 7) as f64, 0.0, 1.0, theta);
            acc += g.a;
            count += 1;
        }
        println!(
            "{:.1} ns per resolvent ({acc})",
            t.elapsed().as_secs_f64() / count as f64 * 1e9
        );
    }
}
