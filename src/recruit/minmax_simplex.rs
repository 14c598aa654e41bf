//! Certified shortcut for min/max strict: the whole lexicographic sequence of LPs solved by one
//! dense bounded-variable primal simplex, each level's optimum certified by LP duality from the
//! original data before its determined activities are fixed.
//!
//! Level LP (free set F, the other activities fixed): minimise β subject to
//! `G a = τ`, `lo_i ≤ a_i ≤ hi_i`, `a_i ≤ β` (when `hi_i > 0`) and `−a_i ≤ β` (when `lo_i < 0`)
//! for `i ∈ F`. Standard form: one slack `s_r ≥ 0` per min/max row (`±a_i − β + s_r = 0`) and
//! one artificial per equilibrium row (phase 1). After each optimum an activity is *determined*
//! (equal in every optimal solution) when one of its tight rows has a multiplier above
//! [`DETERMINED`]: a min/max row (`|a_i| = β`), a bound row (`a_i` at `lo_i` or `hi_i`), or, when
//! β is held at 0 by its own bound, every free activity. Fixing it means clamping its bounds to
//! its value and freeing its slacks; the current basis stays primal feasible, so the next level
//! continues from it (one tableau for the whole sequence, no re-solve from scratch).
//!
//! Certificate of a level, recomputed from `G`, `τ` and the bounds (not from the tableau):
//! multipliers `λ` (equilibrium) and `z_r` (min/max rows) are read off the reduced costs; then
//! primal feasibility (equilibrium residual, bounds, `|a_i| ≤ β`), dual feasibility (`z ≥ 0`,
//! `Σ z = 1` unless β = 0, bound multipliers `u_i = −g_iᵀλ + Σ ±z_r` with the sign the active bound
//! allows and zero for activities strictly inside their bounds) and complementarity
//! (`z_r > 0` only on tight rows) are checked to tolerances relative to the data. The
//! determined set is taken from the recomputed multipliers. Any failed check, a pivot limit or
//! an infeasible phase 1 returns [`LexOutcome::Failed`] / [`LexOutcome::Infeasible`] and the
//! caller uses Clarabel's LP sequence, the solver of record.
//!
//! Simplex details: Dantzig pricing, Harris two-pass ratio test (largest pivot among near-ties),
//! bound flips, Bland's rule after a run of degenerate pivots. All buffers live in [`SimplexScratch`]
//! and are allocated once per block.

#![allow(clippy::needless_range_loop)] // index loops mirror the tableau layout

use super::blocks::Block;
use super::problem::{Frame, RecruitProblem};

/// Multiplier above which an activity counts as determined (multipliers are normalised by
/// `Σ z = 1`).
pub(crate) const DETERMINED: f64 = 1e-7;
/// Relative tolerance of the certificate's primal and dual checks.
const CERT_TOL: f64 = 1e-9;
/// Reduced-cost tolerance of the pricing.
const PRICE_TOL: f64 = 1e-11;
/// Harris ratio-test tolerance (activity units).
const HARRIS_TOL: f64 = 1e-11;

/// What the shortcut returned.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum LexOutcome {
    /// Every level certified; activities in `SimplexScratch::a`.
    Certified {
        /// Number of levels (LP optima) passed.
        levels: usize,
        /// Simplex pivots (and bound flips) in total.
        pivots: usize,
    },
    /// Phase 1 found no feasible point, and its multipliers are a Farkas certificate checked
    /// from the data: `yᵀτ > max over lo ≤ a ≤ hi of yᵀ G a`.
    InfeasibleCertified,
    /// Phase 1 found no feasible point (not certified: confirm with Clarabel).
    Infeasible,
    /// A certificate check failed, or the pivot limit was hit.
    Failed,
}

/// Reusable buffers of one block.
#[derive(Debug, Default, Clone)]
pub(crate) struct SimplexScratch {
    m: usize,
    n: usize,
    /// `G` column-major, `m × n`.
    g: Vec<f64>,
    tau: Vec<f64>,
    lo: Vec<f64>,
    hi: Vec<f64>,
    /// Min/max rows: (unknown, sign).
    pm: Vec<(usize, f64)>,
    /// Tableau, row-major, `rows × cols`.
    t: Vec<f64>,
    x: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
    head: Vec<usize>,
    row_of: Vec<usize>,
    sigma: Vec<f64>,
    fixed: Vec<bool>,
    lambda: Vec<f64>,
    z: Vec<f64>,
    det: Vec<bool>,
    /// Result: the block's activities.
    pub a: Vec<f64>,
}

impl SimplexScratch {
    fn rows(&self) -> usize {
        self.m + self.pm.len()
    }
    fn cols(&self) -> usize {
        self.n + 1 + self.pm.len() + self.m
    }
    fn beta(&self) -> usize {
        self.n
    }
    fn slack(&self, r: usize) -> usize {
        self.n + 1 + r
    }
    fn art(&self, e: usize) -> usize {
        self.n + 1 + self.pm.len() + e
    }
}

/// Loads the block data (activity units) and sizes the buffers.
fn load(problem: &RecruitProblem, block: &Block, frame: &Frame, ub: bool, sc: &mut SimplexScratch) {
    let unknowns = problem.unknowns();
    let (m, n) = (block.coordinates.len(), block.unknowns.len());
    sc.m = m;
    sc.n = n;
    sc.g.clear();
    for &j in &block.unknowns {
        for &c in &block.coordinates {
            sc.g.push(frame.c[(c, j)] * unknowns[j].strength);
        }
    }
    sc.tau.clear();
    sc.tau
        .extend(block.coordinates.iter().map(|&c| frame.tau[c]));
    sc.lo.clear();
    sc.hi.clear();
    sc.pm.clear();
    for (k, &j) in block.unknowns.iter().enumerate() {
        let u = &unknowns[j];
        let hi = if ub { u.upper } else { f64::INFINITY };
        sc.lo.push(u.lower);
        sc.hi.push(hi);
        if hi > 0.0 {
            sc.pm.push((k, 1.0));
        }
        if u.lower < 0.0 {
            sc.pm.push((k, -1.0));
        }
    }
    let (rows, cols) = (sc.rows(), sc.cols());
    sc.t.clear();
    sc.t.resize(rows * cols, 0.0);
    for v in [&mut sc.x, &mut sc.lb, &mut sc.ub, &mut sc.c, &mut sc.d] {
        v.clear();
        v.resize(cols, 0.0);
    }
    sc.head.clear();
    sc.head.resize(rows, 0);
    sc.row_of.clear();
    sc.row_of.resize(cols, usize::MAX);
    sc.sigma.clear();
    sc.sigma.resize(m, 1.0);
    sc.fixed.clear();
    sc.fixed.resize(n, false);
    sc.det.clear();
    sc.det.resize(n, false);
    sc.lambda.clear();
    sc.lambda.resize(m, 0.0);
    sc.z.clear();
    sc.z.resize(sc.pm.len(), 0.0);
    sc.a.clear();
    sc.a.resize(n, 0.0);
}

/// Sets up phase 1: nonbasic activities at the bound-clamped zero, β at the largest of their
/// magnitudes, slacks and artificials basic.
fn init(sc: &mut SimplexScratch) {
    let (m, n, cols) = (sc.m, sc.n, sc.cols());
    let mut beta0 = 0.0_f64;
    for k in 0..n {
        let v = 0.0_f64.clamp(sc.lo[k], sc.hi[k]);
        sc.x[k] = v;
        sc.lb[k] = sc.lo[k];
        sc.ub[k] = sc.hi[k];
        if sc.lo[k] == sc.hi[k] {
            sc.fixed[k] = true;
        }
    }
    for &(k, s) in &sc.pm {
        if !sc.fixed[k] {
            beta0 = beta0.max(s * sc.x[k]);
        }
    }
    let b = sc.beta();
    sc.x[b] = beta0;
    sc.lb[b] = 0.0;
    sc.ub[b] = f64::INFINITY;
    // Min/max rows: ±a_k − β + s_r = 0.
    for (r, &(k, s)) in sc.pm.iter().enumerate() {
        let row = m + r;
        let sl = n + 1 + r;
        sc.t[row * cols + k] = s;
        sc.t[row * cols + b] = -1.0;
        sc.t[row * cols + sl] = 1.0;
        if sc.fixed[k] {
            sc.lb[sl] = f64::NEG_INFINITY;
        } else {
            sc.lb[sl] = 0.0;
        }
        sc.ub[sl] = f64::INFINITY;
        sc.x[sl] = beta0 - s * sc.x[k];
        sc.head[row] = sl;
        sc.row_of[sl] = row;
    }
    // Equilibrium rows with artificials: σ_e (G a − τ)_e + art_e... written as
    // σ_e (G a)_e + art_e = σ_e τ_e with art_e = σ_e (τ − G a)_e ≥ 0.
    for e in 0..m {
        let mut res = sc.tau[e];
        for k in 0..n {
            res -= sc.g[k * m + e] * sc.x[k];
        }
        let s = if res < 0.0 { -1.0 } else { 1.0 };
        sc.sigma[e] = s;
        for k in 0..n {
            sc.t[e * cols + k] = s * sc.g[k * m + e];
        }
        let ar = n + 1 + sc.pm.len() + e;
        sc.t[e * cols + ar] = 1.0;
        sc.x[ar] = s * res;
        sc.lb[ar] = 0.0;
        sc.ub[ar] = f64::INFINITY;
        sc.head[e] = ar;
        sc.row_of[ar] = e;
    }
    // Phase 1 cost: Σ art.
    sc.c.iter_mut().for_each(|v| *v = 0.0);
    for e in 0..m {
        let ar = sc.art(e);
        sc.c[ar] = 1.0;
    }
    reduced_costs(sc);
}

/// d = c − c_Bᵀ T.
fn reduced_costs(sc: &mut SimplexScratch) {
    let cols = sc.cols();
    sc.d.copy_from_slice(&sc.c);
    for i in 0..sc.rows() {
        let cb = sc.c[sc.head[i]];
        if cb != 0.0 {
            let row = &sc.t[i * cols..(i + 1) * cols];
            for (dj, tij) in sc.d.iter_mut().zip(row) {
                *dj -= cb * tij;
            }
        }
    }
}

fn pivot(sc: &mut SimplexScratch, r: usize, j: usize) {
    let cols = sc.cols();
    let p = sc.t[r * cols + j];
    {
        let row = &mut sc.t[r * cols..(r + 1) * cols];
        let inv = 1.0 / p;
        row.iter_mut().for_each(|v| *v *= inv);
        row[j] = 1.0;
    }
    let (before, rest) = sc.t.split_at_mut(r * cols);
    let (prow, after) = rest.split_at_mut(cols);
    for row in before
        .chunks_exact_mut(cols)
        .chain(after.chunks_exact_mut(cols))
    {
        let f = row[j];
        if f != 0.0 {
            for (v, pv) in row.iter_mut().zip(prow.iter()) {
                *v -= f * pv;
            }
            row[j] = 0.0;
        }
    }
    let f = sc.d[j];
    if f != 0.0 {
        for (v, pv) in sc.d.iter_mut().zip(prow.iter()) {
            *v -= f * pv;
        }
        sc.d[j] = 0.0;
    }
    let leave = sc.head[r];
    sc.row_of[leave] = usize::MAX;
    sc.head[r] = j;
    sc.row_of[j] = r;
}

/// Runs the primal simplex to optimality of the current cost. Returns false on the pivot
/// limit or an unbounded ray (numerical trouble: the level LPs are bounded).
fn simplex(sc: &mut SimplexScratch, pivots: &mut usize, limit: usize) -> bool {
    let (rows, cols) = (sc.rows(), sc.cols());
    let mut degenerate = 0usize;
    loop {
        if *pivots >= limit {
            return false;
        }
        let bland = degenerate > 2 * cols;
        // Pricing.
        let mut enter = usize::MAX;
        let mut dir = 0.0;
        let mut best = 0.0;
        for j in 0..cols {
            if sc.row_of[j] != usize::MAX || sc.lb[j] == sc.ub[j] {
                continue;
            }
            let dj = sc.d[j];
            let cand = if dj < -PRICE_TOL && sc.x[j] < sc.ub[j] {
                1.0
            } else if dj > PRICE_TOL && sc.x[j] > sc.lb[j] {
                -1.0
            } else {
                continue;
            };
            if bland {
                enter = j;
                dir = cand;
                break;
            }
            if dj.abs() > best {
                best = dj.abs();
                enter = j;
                dir = cand;
            }
        }
        if enter == usize::MAX {
            return true;
        }
        let j = enter;
        // Harris ratio test, pass 1.
        let mut colmax = 0.0_f64;
        for i in 0..rows {
            colmax = colmax.max(sc.t[i * cols + j].abs());
        }
        let ptol = 1e-9 * colmax.max(1.0);
        // Row i's change `alpha` per unit move of the entering variable and the room of its
        // basic variable to the bound it moves towards; `None` for a pivot too small to block.
        let blocking = |i: usize| {
            let alpha = dir * sc.t[i * cols + j];
            if alpha.abs() <= ptol {
                return None;
            }
            let b = sc.head[i];
            let room = if alpha > 0.0 {
                sc.x[b] - sc.lb[b]
            } else {
                sc.ub[b] - sc.x[b]
            };
            Some((alpha, room))
        };
        let mut tmax = f64::INFINITY;
        for i in 0..rows {
            if let Some((alpha, room)) = blocking(i)
                && room.is_finite()
            {
                tmax = tmax.min((room.max(0.0) + HARRIS_TOL) / alpha.abs());
            }
        }
        // Pass 2: largest pivot among the rows that block within tmax.
        let mut leave = usize::MAX;
        let mut step = f64::INFINITY;
        let mut big = 0.0;
        for i in 0..rows {
            let Some((alpha, room)) = blocking(i) else {
                continue;
            };
            if !room.is_finite() {
                continue;
            }
            let ratio = room.max(0.0) / alpha.abs();
            if ratio <= tmax && alpha.abs() > big {
                big = alpha.abs();
                leave = i;
                step = ratio;
            }
        }
        let own = if dir > 0.0 {
            sc.ub[j] - sc.x[j]
        } else {
            sc.x[j] - sc.lb[j]
        };
        *pivots += 1;
        if own <= step {
            if !own.is_finite() {
                return false; // unbounded
            }
            // Bound flip.
            move_along(sc, j, dir, own);
            sc.x[j] = if dir > 0.0 { sc.ub[j] } else { sc.lb[j] };
            degenerate = if own == 0.0 { degenerate + 1 } else { 0 };
            continue;
        }
        if leave == usize::MAX {
            return false;
        }
        move_along(sc, j, dir, step);
        let alpha = dir * sc.t[leave * cols + j];
        let b = sc.head[leave];
        sc.x[b] = if alpha > 0.0 { sc.lb[b] } else { sc.ub[b] };
        pivot(sc, leave, j);
        degenerate = if step == 0.0 { degenerate + 1 } else { 0 };
    }
}

fn move_along(sc: &mut SimplexScratch, j: usize, dir: f64, step: f64) {
    if step == 0.0 {
        return;
    }
    let cols = sc.cols();
    sc.x[j] += dir * step;
    for i in 0..sc.rows() {
        let b = sc.head[i];
        sc.x[b] -= dir * step * sc.t[i * cols + j];
    }
}

/// Checks the current level's optimum from the original data and marks the determined
/// activities in `sc.det`. Returns false when a check fails or nothing is determined.
fn certify(sc: &mut SimplexScratch) -> bool {
    let (m, n) = (sc.m, sc.n);
    let beta = sc.x[sc.beta()];
    // Multipliers from the reduced costs: π_e = −σ_e d_art(e), z_r = d_s(r).
    let mut lmax = 0.0_f64;
    for e in 0..m {
        sc.lambda[e] = -sc.sigma[e] * sc.d[sc.art(e)];
        lmax = lmax.max(sc.lambda[e].abs());
    }
    for r in 0..sc.pm.len() {
        sc.z[r] = sc.d[sc.slack(r)];
    }
    let mut amax = beta.abs();
    let mut gmax = 0.0_f64;
    for k in 0..n {
        amax = amax.max(sc.x[k].abs());
        let col = &sc.g[k * m..(k + 1) * m];
        gmax = gmax.max(col.iter().map(|v| v.abs()).sum::<f64>());
    }
    let ep = CERT_TOL * amax.max(1.0);
    let ed = CERT_TOL * (gmax * lmax).max(1.0);
    // Primal: equilibrium.
    let tmax = sc.tau.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    for e in 0..m {
        let mut r = -sc.tau[e];
        let mut mag = sc.tau[e].abs();
        for k in 0..n {
            let v = sc.g[k * m + e] * sc.x[k];
            r += v;
            mag = mag.max(v.abs());
        }
        if r.abs() > 1e-10 * mag.max(tmax).max(1.0) {
            return false;
        }
    }
    // Primal: bounds and min/max rows; dual: z ≥ 0 and complementarity.
    for k in 0..n {
        if sc.x[k] < sc.lo[k] - ep || sc.x[k] > sc.hi[k] + ep {
            return false;
        }
    }
    let mut zsum = 0.0;
    for (r, &(k, s)) in sc.pm.iter().enumerate() {
        let z = sc.z[r];
        if sc.fixed[k] {
            if z.abs() > ed {
                return false;
            }
            continue;
        }
        let slack = beta - s * sc.x[k];
        if slack < -ep || z < -ed || (z > ed && slack > ep) {
            return false;
        }
        zsum += z;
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
    sc.det.iter_mut().for_each(|v| *v = false);
    let mut any = false;
    for k in 0..n {
        if sc.fixed[k] {
            continue;
        }
        let col = &sc.g[k * m..(k + 1) * m];
        let mut u = 0.0;
        for e in 0..m {
            u -= col[e] * sc.lambda[e];
        }
        let at_lo = sc.x[k] - sc.lo[k] <= ep;
        let at_hi = sc.hi[k] - sc.x[k] <= ep;
        let mut det = false;
        for (r, &(kk, s)) in sc.pm.iter().enumerate() {
            if kk == k {
                u += s * sc.z[r];
                if sc.z[r] > DETERMINED {
                    det = true;
                }
            }
        }
        if (u > ed && !at_lo) || (u < -ed && !at_hi) {
            return false;
        }
        let udet = DETERMINED.max(100.0 * ed);
        if (u > udet && at_lo) || (u < -udet && at_hi) {
            det = true;
        }
        if dbeta > DETERMINED && beta <= ep {
            det = true;
        }
        sc.det[k] = det;
        any |= det;
    }
    any
}

/// Checks the phase-1 multipliers as a Farkas certificate that `G a = τ, lo ≤ a ≤ hi` has no
/// solution (β is unbounded above, so the min/max rows never cause infeasibility):
/// `V = yᵀτ − Σ_k max(s_k lo_k, s_k hi_k) > 0` with `s_k = g_kᵀy`, where an infinite bound in
/// the direction of `s_k` is allowed only for `|s_k|` at rounding level. Recomputed from `G`.
fn farkas(sc: &SimplexScratch) -> bool {
    let (m, n) = (sc.m, sc.n);
    // π_e from the artificial's reduced cost: d_art = 1 − σ_e π_e.
    let mut y = [0.0_f64; 64];
    if m > y.len() {
        return false;
    }
    for e in 0..m {
        y[e] = sc.sigma[e] * (1.0 - sc.d[sc.art(e)]);
    }
    let ymax = y[..m].iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    if !(ymax > 0.0 && ymax.is_finite()) {
        return false;
    }
    let mut v = 0.0;
    let mut mag = 0.0;
    for e in 0..m {
        v += y[e] * sc.tau[e];
        mag += (y[e] * sc.tau[e]).abs();
    }
    for k in 0..n {
        let col = &sc.g[k * m..(k + 1) * m];
        let mut s = 0.0;
        let mut sm = 0.0;
        for e in 0..m {
            s += col[e] * y[e];
            sm += (col[e] * y[e]).abs();
        }
        if s.abs() <= 1e-13 * sm {
            continue;
        }
        let bound = if s > 0.0 { sc.hi[k] } else { sc.lo[k] };
        if !bound.is_finite() {
            return false;
        }
        v -= s * bound;
        mag += (s * bound).abs();
    }
    v > 1e-9 * mag.max(1e-300)
}

/// Solves min/max strict for `block` of `frame` (upper bounds enforced when `ub`).
pub(crate) fn solve(
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    sc: &mut SimplexScratch,
) -> LexOutcome {
    load(problem, block, frame, ub, sc);
    init(sc);
    let (m, n) = (sc.m, sc.n);
    let limit = 20 * (sc.rows() + sc.cols());
    let mut pivots = 0;
    if !simplex(sc, &mut pivots, limit) {
        return LexOutcome::Failed;
    }
    // Phase 1 optimum: infeasible if the artificials cannot reach 0.
    let tmax = sc.tau.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let infeas: f64 = (0..m).map(|e| sc.x[sc.art(e)]).sum();
    if infeas > 1e-9 * tmax.max(1.0) {
        return if farkas(sc) {
            LexOutcome::InfeasibleCertified
        } else {
            LexOutcome::Infeasible
        };
    }
    for e in 0..m {
        let ar = sc.art(e);
        sc.lb[ar] = 0.0;
        sc.ub[ar] = 0.0;
        if sc.row_of[ar] == usize::MAX {
            sc.x[ar] = 0.0;
        }
    }
    // Phase 2: minimise β, level after level.
    sc.c.iter_mut().for_each(|v| *v = 0.0);
    let b = sc.beta();
    sc.c[b] = 1.0;
    reduced_costs(sc);
    let mut levels = 0;
    while sc.fixed.iter().any(|f| !f) {
        if !simplex(sc, &mut pivots, limit) {
            return LexOutcome::Failed;
        }
        if !certify(sc) {
            return LexOutcome::Failed;
        }
        levels += 1;
        for k in 0..n {
            if sc.det[k] {
                sc.fixed[k] = true;
                sc.lb[k] = sc.x[k];
                sc.ub[k] = sc.x[k];
                for r in 0..sc.pm.len() {
                    if sc.pm[r].0 == k {
                        let sl = sc.slack(r);
                        sc.lb[sl] = f64::NEG_INFINITY;
                    }
                }
            }
        }
    }
    sc.a.copy_from_slice(&sc.x[..n]);
    LexOutcome::Certified { levels, pivots }
}
