//! Certified shortcut for min/max strict: the whole lexicographic sequence of LPs solved by one
//! dense bounded-variable primal simplex, each level's optimum certified by LP duality from the
//! original data before its determined activities are fixed.
//!
//! Level LP (free set F, the other activities fixed): minimise β subject to
//! `G a = τ`, `lo_i ≤ a_i ≤ hi_i`, `a_i ≤ β` (when `hi_i > 0`) and `−a_i ≤ β` (when `lo_i < 0`)
//! for `i ∈ F`. Standard form: one slack `s_r ≥ 0` per min/max row (`±a_i − β + s_r = 0`) and
//! one artificial per equilibrium row (phase 1). After each optimum an activity is *determined*
//! (equal in every optimal solution) when one of its tight rows has a multiplier above
//! `DETERMINED` (`minmax_certificate.rs`): a min/max row (`|a_i| = β`), a bound row (`a_i` at `lo_i` or `hi_i`), or, when
//! β is held at 0 by its own bound, every free activity. Fixing it means clamping its bounds to
//! its value and freeing its slacks; the current basis stays primal feasible, so the next level
//! continues from it (one tableau for the whole sequence, no re-solve from scratch).
//!
//! Certificate of a level, recomputed from `G`, `τ` and the bounds (not from the tableau): the
//! multipliers `λ` (equilibrium) and `z_r` (min/max rows) are read off the reduced costs and
//! checked by `minmax_certificate::certify_level`, which also takes the determined set from
//! them. Any failed check, a pivot limit or an infeasible phase 1 returns
//! [`LexOutcome::Failed`] / [`LexOutcome::Infeasible`]. This tableau is the fallback of the
//! revised simplex (`minmax_revised.rs`, which runs first); after it, the caller uses
//! Clarabel's LP sequence, the solver of record.
//!
//! Simplex details: Dantzig pricing, Harris two-pass ratio test (largest pivot among near-ties),
//! bound flips, Bland's rule after a run of degenerate pivots. All buffers live in [`SimplexScratch`]
//! and are allocated once per block.

#![allow(clippy::needless_range_loop)] // index loops mirror the tableau layout

use super::blocks::Block;
use super::minmax_certificate::{LexData, certify_level, farkas};
use super::problem::{Frame, RecruitProblem};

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
    /// The block's level data.
    data: LexData,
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
        self.data.b.m + self.data.pm.len()
    }
    fn cols(&self) -> usize {
        self.data.b.n + 1 + self.data.pm.len() + self.data.b.m
    }
    fn beta(&self) -> usize {
        self.data.b.n
    }
    fn slack(&self, r: usize) -> usize {
        self.data.b.n + 1 + r
    }
    fn art(&self, e: usize) -> usize {
        self.data.b.n + 1 + self.data.pm.len() + e
    }
}

/// Loads the block data (activity units) and sizes the buffers.
fn load(problem: &RecruitProblem, block: &Block, frame: &Frame, ub: bool, sc: &mut SimplexScratch) {
    sc.data.load(problem, block, frame, ub);
    let (m, n) = (sc.data.b.m, sc.data.b.n);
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
    sc.z.resize(sc.data.pm.len(), 0.0);
    sc.a.clear();
    sc.a.resize(n, 0.0);
}

/// Sets up phase 1: nonbasic activities at the bound-clamped zero, β at the largest of their
/// magnitudes, slacks and artificials basic.
fn init(sc: &mut SimplexScratch) {
    let (m, n, cols) = (sc.data.b.m, sc.data.b.n, sc.cols());
    let mut beta0 = 0.0_f64;
    for k in 0..n {
        let v = 0.0_f64.clamp(sc.data.b.lo[k], sc.data.b.hi[k]);
        sc.x[k] = v;
        sc.lb[k] = sc.data.b.lo[k];
        sc.ub[k] = sc.data.b.hi[k];
        if sc.data.b.lo[k] == sc.data.b.hi[k] {
            sc.fixed[k] = true;
        }
    }
    for &(k, s) in &sc.data.pm {
        if !sc.fixed[k] {
            beta0 = beta0.max(s * sc.x[k]);
        }
    }
    let b = sc.beta();
    sc.x[b] = beta0;
    sc.lb[b] = 0.0;
    sc.ub[b] = f64::INFINITY;
    // Min/max rows: ±a_k − β + s_r = 0.
    for (r, &(k, s)) in sc.data.pm.iter().enumerate() {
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
        let mut res = sc.data.b.tau[e];
        for k in 0..n {
            res -= sc.data.b.g[k * m + e] * sc.x[k];
        }
        let s = if res < 0.0 { -1.0 } else { 1.0 };
        sc.sigma[e] = s;
        for k in 0..n {
            sc.t[e * cols + k] = s * sc.data.b.g[k * m + e];
        }
        let ar = n + 1 + sc.data.pm.len() + e;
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

/// Checks the current level's optimum from the original data (multipliers read off the reduced
/// costs: `λ_e = −σ_e d_art(e)`, `z_r = d_s(r)`) and marks the determined activities in `sc.det`.
fn certify(sc: &mut SimplexScratch) -> bool {
    for e in 0..sc.data.b.m {
        sc.lambda[e] = -sc.sigma[e] * sc.d[sc.art(e)];
    }
    for r in 0..sc.data.pm.len() {
        sc.z[r] = sc.d[sc.slack(r)];
    }
    let n = sc.data.b.n;
    certify_level(
        &sc.data,
        &sc.x[..n],
        sc.x[sc.beta()],
        &sc.fixed,
        &sc.lambda,
        &sc.z,
        &mut sc.det,
    )
}

/// The phase-1 multipliers `y_e = σ_e (1 − d_art(e))` checked as a Farkas certificate.
fn phase1_farkas(sc: &mut SimplexScratch) -> bool {
    for e in 0..sc.data.b.m {
        sc.lambda[e] = sc.sigma[e] * (1.0 - sc.d[sc.art(e)]);
    }
    farkas(&sc.data, &sc.lambda)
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
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    let limit = 20 * (sc.rows() + sc.cols());
    let mut pivots = 0;
    if !simplex(sc, &mut pivots, limit) {
        return LexOutcome::Failed;
    }
    // Phase 1 optimum: infeasible if the artificials cannot reach 0.
    let tmax = sc.data.b.tau.iter().fold(0.0_f64, |a, v| a.max(v.abs()));
    let infeas: f64 = (0..m).map(|e| sc.x[sc.art(e)]).sum();
    if infeas > 1e-9 * tmax.max(1.0) {
        return if phase1_farkas(sc) {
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
                for r in 0..sc.data.pm.len() {
                    if sc.data.pm[r].0 == k {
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
