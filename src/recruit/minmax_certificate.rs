//! The data of one block's min/max strict sequence and the certificates that both of its
//! simplex shortcuts (the dense tableau, `minmax_simplex.rs`, and the revised simplex on the
//! equilibrium rows, `minmax_revised.rs`) must pass, recomputed from `G`, `τ` and the bounds
//! (never from the solver's own factorization).
//!
//! Level LP (free set F, the other activities fixed): minimise β subject to `G a = τ`,
//! `lo_i ≤ a_i ≤ hi_i`, `a_i ≤ β` (when `hi_i > 0`) and `−a_i ≤ β` (when `lo_i < 0`) for
//! `i ∈ F`. [`certify_level`] checks a level optimum from its multipliers `λ` (equilibrium) and
//! `z_r` (min/max rows): primal feasibility (equilibrium residual, bounds, `|a_i| ≤ β`), dual
//! feasibility (`z ≥ 0`, `Σ z = 1` unless β = 0, bound multipliers `u_i = −g_iᵀλ + Σ ±z_r` with
//! the sign the active bound allows and zero for activities strictly inside their bounds) and
//! complementarity (`z_r > 0` only on tight rows), to tolerances relative to the data, and marks
//! the *determined* activities (equal in every optimal solution): those with a tight row whose
//! multiplier exceeds [`DETERMINED`], and every free one when β is held at 0 by its own bound.
//! [`farkas`] checks phase-1 multipliers as a proof that no feasible point exists.

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

use super::blocks::{Block, BlockData};
use super::problem::{Frame, RecruitProblem};
use super::short_vectors::{dot, max_abs};

/// Multiplier above which an activity counts as determined (multipliers are normalised by
/// `Σ z = 1`).
pub(crate) const DETERMINED: f64 = 1e-7;
/// Rows that [`balanced`] keeps in fixed arrays at a time.
const SHORT: usize = 8;
/// Relative tolerance of the certificate's primal and dual checks.
const CERT_TOL: f64 = 1e-9;

/// One block's level data: its [`BlockData`] and the min/max rows.
#[derive(Debug, Default, Clone)]
pub(crate) struct LexData {
    /// `G`, `τ` and the bounds in activity units.
    pub b: BlockData,
    /// Min/max rows: (activity, sign): `sign · a ≤ β` (when `hi > 0`, resp. `lo < 0`).
    pub pm: Vec<(usize, f64)>,
    /// Activity `k`'s rows are `pm[first[k]..first[k + 1]]` (`n + 1` entries), so that the
    /// certificate finds them without scanning every row per activity.
    pub first: Vec<usize>,
    /// Largest column sum `Σ_e |g_ek|` of `G` (a scale of the dual check).
    pub gmax: f64,
}

impl LexData {
    /// Loads `block` of `frame` (upper bounds enforced when `ub`), reusing the buffers.
    pub(crate) fn load(
        &mut self,
        problem: &RecruitProblem,
        block: &Block,
        frame: &Frame,
        ub: bool,
    ) {
        self.b.load(problem, block, frame, ub);
        self.pm.clear();
        self.first.clear();
        for k in 0..self.b.n {
            self.first.push(self.pm.len());
            if self.b.hi[k] > 0.0 {
                self.pm.push((k, 1.0));
            }
            if self.b.lo[k] < 0.0 {
                self.pm.push((k, -1.0));
            }
        }
        self.first.push(self.pm.len());
        self.gmax = (0..self.b.n)
            .map(|k| self.b.col(k).iter().map(|v| v.abs()).sum::<f64>())
            .fold(0.0_f64, f64::max);
    }
}

/// Checks a level optimum `(a, β)` with multipliers `λ` (one per equilibrium row) and `z` (one
/// per min/max row) from the data, and marks the determined activities in `det`. Returns false
/// when a check fails or nothing is determined.
pub(crate) fn certify_level(
    d: &LexData,
    a: &[f64],
    beta: f64,
    fixed: &[bool],
    lambda: &[f64],
    z: &[f64],
    det: &mut [bool],
) -> bool {
    let n = d.b.n;
    let lmax = max_abs(0.0, lambda);
    let amax = max_abs(beta.abs(), &a[..n]);
    let gmax = d.gmax;
    let ep = CERT_TOL * amax.max(1.0);
    let ed = CERT_TOL * (gmax * lmax).max(1.0);
    if !balanced(d, a) {
        return false;
    }
    // Primal: bounds and min/max rows; dual: z ≥ 0 and complementarity.
    for k in 0..n {
        if a[k] < d.b.lo[k] - ep || a[k] > d.b.hi[k] + ep {
            return false;
        }
    }
    let mut zsum = 0.0;
    for (r, &(k, s)) in d.pm.iter().enumerate() {
        if fixed[k] {
            if z[r].abs() > ed {
                return false;
            }
            continue;
        }
        let slack = beta - s * a[k];
        if slack < -ep || z[r] < -ed || (z[r] > ed && slack > ep) {
            return false;
        }
        zsum += z[r];
    }
    // β: d_β = 1 − Σ z (recomputed), zero unless β sits at its bound 0.
    let dbeta = 1.0 - zsum;
    if beta > ep {
        if dbeta.abs() > ed {
            return false;
        }
    } else if dbeta < -ed {
        return false;
    }
    // Dual: bound multipliers u_k = −g_kᵀλ + Σ_r s_r z_r, recomputed from G.
    det.iter_mut().for_each(|v| *v = false);
    let mut any = false;
    for (k, g) in d.b.g.chunks_exact(d.b.m.max(1)).enumerate() {
        if fixed[k] {
            continue;
        }
        // −gₖᵀλ: the same bits as subtracting term by term from 0 (up to the sign of a zero).
        let mut u = -dot(g, lambda);
        let at_lo = a[k] - d.b.lo[k] <= ep;
        let at_hi = d.b.hi[k] - a[k] <= ep;
        let mut is_det = false;
        for r in d.first[k]..d.first[k + 1] {
            u += d.pm[r].1 * z[r];
            if z[r] > DETERMINED {
                is_det = true;
            }
        }
        if (u > ed && !at_lo) || (u < -ed && !at_hi) {
            return false;
        }
        let udet = DETERMINED.max(100.0 * ed);
        if (u > udet && at_lo) || (u < -udet && at_hi) {
            is_det = true;
        }
        if dbeta > DETERMINED && beta <= ep {
            is_det = true;
        }
        det[k] = is_det;
        any |= is_det;
    }
    any
}

/// Primal check of the equilibrium `G a = τ`, recomputed from the data: every row's residual
/// within `1e-10` of the row's largest term (or of `max |τ|`, or 1).
pub(crate) fn balanced(d: &LexData, a: &[f64]) -> bool {
    let m = d.b.m;
    let tmax = d.b.tau_max();
    // Column by column (`G` is stored by columns) over groups of up to SHORT rows held in
    // fixed arrays, each row's terms still summed in `k` order.
    (0..m).step_by(SHORT).all(|e0| {
        let rows = SHORT.min(m - e0);
        let (mut r, mut mag) = ([0.0; SHORT], [0.0_f64; SHORT]);
        for e in 0..rows {
            r[e] = -d.b.tau[e0 + e];
            mag[e] = d.b.tau[e0 + e].abs();
        }
        for (g, &ak) in d.b.g.chunks_exact(m).zip(a) {
            for ((re, me), ge) in r.iter_mut().zip(mag.iter_mut()).zip(&g[e0..e0 + rows]) {
                let v = ge * ak;
                *re += v;
                // `me.max(|v|)` by a comparison (the same value, one instruction).
                if v.abs() > *me {
                    *me = v.abs();
                }
            }
        }
        (0..rows).all(|e| r[e].abs() <= 1e-10 * mag[e].max(tmax).max(1.0))
    })
}

/// Checks phase-1 multipliers `y` (one per equilibrium row) as a Farkas certificate that
/// `G a = τ, lo ≤ a ≤ hi` has no solution (β is unbounded above, so the min/max rows never cause
/// infeasibility): `V = yᵀτ − Σ_k max(s_k lo_k, s_k hi_k) > 0` with `s_k = g_kᵀy`, where an
/// infinite bound in the direction of `s_k` is allowed only for `|s_k|` at rounding level.
pub(crate) fn farkas(d: &LexData, y: &[f64]) -> bool {
    let ymax = max_abs(0.0, y);
    if !(ymax > 0.0 && ymax.is_finite()) {
        return false;
    }
    let mut v = 0.0;
    let mut mag = 0.0;
    for (ye, te) in y.iter().zip(&d.b.tau) {
        v += ye * te;
        mag += (ye * te).abs();
    }
    for k in 0..d.b.n {
        let mut s = 0.0;
        let mut sm = 0.0;
        for (ge, ye) in d.b.col(k).iter().zip(y) {
            s += ge * ye;
            sm += (ge * ye).abs();
        }
        if s.abs() <= 1e-13 * sm {
            continue;
        }
        let bound = if s > 0.0 { d.b.hi[k] } else { d.b.lo[k] };
        if !bound.is_finite() {
            return false;
        }
        v -= s * bound;
        mag += (s * bound).abs();
    }
    v > 1e-9 * mag.max(1e-300)
}
