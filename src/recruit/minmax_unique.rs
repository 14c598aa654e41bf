//! Levels that the equilibrium alone decides (`minmax_revised.rs`): when the free activities'
//! columns `G_F` (`m × f`, `f ≤ m`) have full column rank, `G_F a_F = τ − Σ_fixed g_k a_k` has at
//! most one solution, so the feasible set of every remaining level LP is that single point and
//! the lexicographic optimum of the free activities is that point: all of them are determined
//! at once, instead of one level LP per distinct `|a_k|` (each with its simplex run and
//! certificate). On Rajagopal the pelvis's 6 residuals (6 rows, a square `G`) are decided this
//! way on every frame, and a leg's last levels (one to seven free activities left) on most.
//!
//! The rank is proved from the data, not taken from a factorization's pivots: Gaussian
//! elimination with partial pivoting picks `f` rows `R`, the `f × f` block `A = G_{R,F}` is
//! inverted to `X` and `‖X A − I‖∞ ≤ 1/2` is checked by recomputing `X A` (a null vector `d` of
//! `G_F` would be one of `A`, and `(X A − I) d = −d`). The point itself is checked by the
//! equilibrium residual and the bounds ([`balanced`]; bounds exactly on a block's first level,
//! where the point is new), as every level optimum is.

use super::super::minmax_certificate::balanced;
use super::super::short_vectors::add_scaled;
use super::RevisedScratch;
use super::basis::invert;

/// Buffers of the rank proof.
#[derive(Debug, Default, Clone)]
pub(super) struct UniqueScratch {
    /// `G_F` row-major (`m × f`), eliminated in place to choose the rows.
    elim: Vec<f64>,
    /// Row order of the elimination; its first `f` entries are `R`.
    rows: Vec<usize>,
    /// `A = G_{R,F}` row-major (destroyed by the inversion) and its inverse `X`.
    a: Vec<f64>,
    x: Vec<f64>,
}

impl UniqueScratch {
    /// Reserves the buffers for `m` rows, so that no later frame allocates.
    pub(super) fn size(&mut self, m: usize) {
        for v in [&mut self.elim, &mut self.a, &mut self.x] {
            v.clear();
            v.reserve(m * m);
        }
        self.rows.clear();
        self.rows.reserve(m);
    }
}

/// True when the free activities' columns have full column rank, proved as the module says;
/// `X` then in `sc.unique.x` (row `j`: free activity `free[j]`) for the rows `sc.unique.rows[..f]`.
pub(super) fn full_rank(sc: &mut RevisedScratch) -> bool {
    let (m, f) = (sc.data.b.m, sc.free.len());
    if f == 0 || f > m {
        return false;
    }
    let u = &mut sc.unique;
    let g = &sc.data.b;
    u.elim.clear();
    u.elim.resize(m * f, 0.0);
    for (j, &k) in sc.free.iter().enumerate() {
        for (e, &v) in g.col(k).iter().enumerate() {
            u.elim[e * f + j] = v;
        }
    }
    u.rows.clear();
    u.rows.extend(0..m);
    for c in 0..f {
        let mut p = c;
        for r in c + 1..m {
            if u.elim[r * f + c].abs() > u.elim[p * f + c].abs() {
                p = r;
            }
        }
        let piv = u.elim[p * f + c];
        if !(piv != 0.0 && piv.is_finite()) {
            return false;
        }
        if p != c {
            for j in 0..f {
                u.elim.swap(c * f + j, p * f + j);
            }
            u.rows.swap(c, p);
        }
        for r in c + 1..m {
            let t = u.elim[r * f + c] / piv;
            if t != 0.0 {
                for j in c..f {
                    u.elim[r * f + j] -= t * u.elim[c * f + j];
                }
            }
        }
    }
    // A = G_{R,F} from the data, its inverse, and the check of X A against the identity.
    u.a.clear();
    u.a.resize(f * f, 0.0);
    u.x.clear();
    u.x.resize(f * f, 0.0);
    for i in 0..f {
        for (j, &k) in sc.free.iter().enumerate() {
            u.a[i * f + j] = g.g[k * m + u.rows[i]];
        }
    }
    if !invert(f, &mut u.a, &mut u.x) {
        return false;
    }
    let mut worst = 0.0_f64;
    for i in 0..f {
        let mut sum = 0.0;
        for j in 0..f {
            let mut v = if i == j { -1.0 } else { 0.0 };
            for l in 0..f {
                v += u.x[i * f + l] * g.g[sc.free[j] * m + u.rows[l]];
            }
            sum += v.abs();
        }
        worst = worst.max(sum);
    }
    worst <= 0.5
}

/// A block whose free activities are decided by the equilibrium from the start (freshly
/// `prepare`d, fixed activities at their value): `a_F = X (τ − Σ_fixed g_k a_k)_R`, kept when it is
/// within the bounds exactly and balances every row ([`balanced`]). Then `sc.x` holds the
/// block's lexicographic optimum and every activity is fixed.
pub(super) fn solve_unique(sc: &mut RevisedScratch) -> bool {
    if !full_rank(sc) {
        return false;
    }
    let (m, n, f) = (sc.data.b.m, sc.data.b.n, sc.free.len());
    sc.rhs.copy_from_slice(&sc.data.b.tau);
    for k in 0..n {
        if sc.fixed[k] && sc.x[k] != 0.0 {
            add_scaled(&mut sc.rhs, -sc.x[k], sc.data.b.col(k));
        }
    }
    for j in 0..f {
        let k = sc.free[j];
        let mut v = 0.0;
        for l in 0..f {
            v += sc.unique.x[j * f + l] * sc.rhs[sc.unique.rows[l]];
        }
        if !(v >= sc.data.b.lo[k] && v <= sc.data.b.hi[k]) {
            return false;
        }
        sc.x[k] = v;
    }
    debug_assert_eq!(sc.rhs.len(), m);
    if !balanced(&sc.data, &sc.x[..n]) {
        return false;
    }
    fix_free(sc);
    true
}

/// Fixes every free activity at its value (untied), as a level fixes its determined ones.
pub(super) fn fix_free(sc: &mut RevisedScratch) {
    for &k in &sc.free {
        sc.fixed[k] = true;
        sc.tied[k] = 0.0;
        sc.lb[k] = sc.x[k];
        sc.ub[k] = sc.x[k];
    }
    sc.free.clear();
    sc.free_g.clear();
}
