//! Certified shortcut for min/max strict by a bounded-variable revised simplex on the
//! equilibrium rows only: the whole lexicographic sequence of level LPs (see
//! `minmax_certificate.rs`) with an `m × m` basis (`m` = 3 for a leg), instead of the dense
//! tableau's `(m + #min/max rows) × (n + 1 + #rows + m)` (18 × 31 for a leg).
//!
//! The min/max rows `s·a_k ≤ β` are not rows here. An activity whose row is tight is *tied* to
//! β (`a_k = s β`, its row's slack nonbasic at 0) and eliminated: β's column in the equilibrium
//! rows is `h = Σ_tied s_k g_k`. The basis holds `m` of {untied activities, β, artificials};
//! every other activity is nonbasic at a bound, at an interior value where a step stopped
//! (superbasic: free to move both ways), or tied. The moves priced are: an untied nonbasic
//! activity up or down (column `g_k`, reduced cost `−g_kᵀy`), untying a tied one (its row's
//! slack, column `−s g_k`, reduced cost `s g_kᵀy = z_r`) and β when nonbasic (column `h`,
//! reduced cost `1 − hᵀy`). The ratio test covers the basic variables' bounds, the tied
//! activities' bounds as β moves, and every untied activity's rows against the moving β (a
//! blocking row ties the activity). A tied activity that β's decrease drives onto its bound
//! (`a_k = β` at `lo_k > 0`) pins β there: it stays tied, β leaves the basis and may only rise,
//! and at the optimum β's reduced cost is that row's multiplier. Each step updates the small
//! basis inverse for the columns that changed (`minmax_basis.rs`) and moves the values along
//! the step; the basic values are recomputed from the data at every optimum (and every
//! [`REBASE`] steps), so what is priced and certified does not drift; Dantzig pricing, Harris
//! two-pass ratio test, Bland's rule after a run of degenerate steps (`minmax_step.rs`). The loops run over the
//! free activities only (`free`): a later level has most of them fixed.
//!
//! Phase 1 minimises the artificials of `G a = τ` within the bounds (β plays no part); an
//! infeasible phase 1 is checked as a Farkas certificate from its duals. Phase 2 starts from β
//! at the largest `s·a_k` and runs the levels as the tableau does: each optimum is certified by
//! `certify_level` (`λ = y`, `z_r` of the tied rows) before its determined activities are fixed
//! at their values (untied, bounds clamped). [`solve`] runs this first and falls back to the
//! tableau (`minmax_simplex.rs`) when it is not certified, then the caller to Clarabel.
//!
//! Two shortcuts keep the work per frame small (each still certified from the data). The
//! previous frame's first-level basis is the start; when it is slightly infeasible on the new
//! frame (a basic activity past a bound, an untied one above β: half of Rajagopal's leg
//! frames), a few steps of the composite phase 1 on the sum of infeasibilities from that basis
//! ([`warm::repair`]) make it feasible, where starting cold took some thirty steps. And a level
//! whose free activities' columns have full column rank is decided by the equilibrium alone
//! (`minmax_unique.rs`): every free activity at once, without a simplex run, on a block of at
//! most `m` free activities from the start (the pelvis's residuals) as after earlier levels.

#![allow(clippy::needless_range_loop)] // index loops mirror the formulas

use super::blocks::Block;
use super::minmax_certificate::{LexData, certify_level, farkas};
use super::minmax_simplex::{self, LexOutcome, SimplexScratch};
use super::problem::{Frame, RecruitProblem};
use super::short_vectors::{add_scaled, dot};
use basis::Basis;
#[cfg(test)]
use basis::invert3;
use step::{Move, Stop, duals, pinned, price, rates, ratio};
use unique::{UniqueScratch, fix_free, full_rank, solve_unique};
use warm::{Saved, WarmBasis, keep_basis, repair, violations, warm_level, warm_start};

/// Largest block (equilibrium rows) solved by the revised simplex; larger blocks go to the
/// tableau directly (the basis inverse is dense, `O(m²)` per update, `minmax_basis.rs`).
pub(crate) const MAX_ROWS: usize = 8;
/// Reduced-cost tolerance of the pricing.
const PRICE_TOL: f64 = 1e-11;
/// Harris ratio-test tolerance (activity units).
const HARRIS_TOL: f64 = 1e-11;
/// No basis position / no row.
const NONE: usize = usize::MAX;
/// Steps after which the basic values are recomputed from the data (between optima, where they
/// always are).
const REBASE: usize = 16;

/// Buffers of both shortcuts of one block, and the activities of the last certified solve.
#[derive(Debug, Default, Clone)]
pub(crate) struct LexScratch {
    revised: RevisedScratch,
    tableau: SimplexScratch,
    /// True when the last [`solve`] fell back to the tableau.
    pub(crate) by_tableau: bool,
    /// Result: the block's activities.
    pub a: Vec<f64>,
}

impl LexScratch {
    /// Forgets the previous frame's basis (see [`RevisedScratch::reset_warm`]).
    pub(crate) fn reset_warm(&mut self) {
        self.revised.reset_warm();
    }
}

/// Solves min/max strict for `block` of `frame` (upper bounds enforced when `ub`): the revised
/// simplex, else the dense tableau. Activities in `sc.a` when certified.
pub(crate) fn solve(
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    sc: &mut LexScratch,
) -> LexOutcome {
    sc.by_tableau = false;
    if block.coordinates.len() <= MAX_ROWS {
        let out = revised(problem, block, frame, ub, &mut sc.revised);
        match out {
            LexOutcome::Certified { .. } => {
                sc.a.clear();
                sc.a.extend_from_slice(&sc.revised.x[..block.unknowns.len()]);
                return out;
            }
            LexOutcome::InfeasibleCertified => return out,
            LexOutcome::Infeasible | LexOutcome::Failed => {}
        }
    }
    sc.by_tableau = true;
    let out = minmax_simplex::solve(problem, block, frame, ub, &mut sc.tableau);
    if let LexOutcome::Certified { .. } = out {
        sc.a.clear();
        sc.a.extend_from_slice(&sc.tableau.a);
    }
    out
}

/// Reusable buffers of the revised simplex.
#[derive(Debug, Default, Clone)]
pub(crate) struct RevisedScratch {
    data: LexData,
    /// Values: activities `0..n`, β at `n`, artificial `e` at `n + 1 + e`.
    x: Vec<f64>,
    lb: Vec<f64>,
    ub: Vec<f64>,
    /// Sign `s` of the min/max row an activity is tied to (`a_k = s β`), 0 when untied.
    tied: Vec<f64>,
    fixed: Vec<bool>,
    /// The activities not fixed, in increasing order (what every scan visits), and their
    /// columns of `G` side by side (`free_g`, `m` each), so that the scans read them in order.
    free: Vec<usize>,
    free_g: Vec<f64>,
    /// Variable at each basis position, and basis position of each variable (`NONE`).
    head: Vec<usize>,
    pos: Vec<usize>,
    /// Sign of each artificial's column.
    sigma: Vec<f64>,
    /// Index in `data.pm` of each activity's `+` and `−` row (`NONE`: no such row).
    row_p: Vec<usize>,
    row_m: Vec<usize>,
    /// The basis matrix's columns and its inverse `basis.inv` (row `i`: basis position `i`).
    basis: Basis,
    /// β's column, duals, entering column and its image `B⁻¹ col`, right-hand side.
    h: Vec<f64>,
    y: Vec<f64>,
    col: Vec<f64>,
    w: Vec<f64>,
    rhs: Vec<f64>,
    /// `g_kᵀ y`.
    gy: Vec<f64>,
    /// Change of each variable per unit step of the entering move.
    rate: Vec<f64>,
    z: Vec<f64>,
    det: Vec<bool>,
    phase1: bool,
    /// Phase 2's repair of an infeasible warm start (`minmax_warm.rs`, [`warm::repair`]): the
    /// cost is the sum of infeasibilities, `cost` per variable (`viol`: −1 below its lower
    /// bound, +1 above its upper bound, 0 inside; rows violated by more than `rtol`).
    repair: bool,
    cost: Vec<f64>,
    viol: Vec<i8>,
    rtol: f64,
    /// The levels' optima of the last certified solve: the next frame's start.
    warm: WarmBasis,
    /// A level's state before its warm start.
    saved: Saved,
    /// The last solve was certified from the warm start.
    pub(crate) from_warm: bool,
    /// ... after repairing it ([`warm::repair`]).
    pub(crate) repaired: bool,
    /// Buffers of the levels that the equilibrium alone decides (`minmax_unique.rs`).
    unique: UniqueScratch,
    /// The basic values were just computed from the data for the current basis (a warm
    /// start that [`warm::try_basis`] found feasible): the next [`run`] need not recompute
    /// them unless its first factorization changes the inverse.
    fresh: bool,
    /// The ratio test's blocking candidates: (event, room, |rate|).
    cand: Vec<(Stop, f64, f64)>,
}

impl RevisedScratch {
    /// Forgets the warm start (a chunk's first frame starts cold, so that a frame's result
    /// does not depend on which frames a thread solved before).
    pub(crate) fn reset_warm(&mut self) {
        self.warm.valid = false;
        self.warm.count = 0;
    }
}

fn reset<T: Clone>(v: &mut Vec<T>, len: usize, value: T) {
    v.clear();
    v.resize(len, value);
}

/// The revised simplex of one block: from the previous frame's first-level basis when it is
/// still feasible ([`warm_start`](warm::warm_start)), else from phase 1 (the later levels still from the previous
/// frame's bases, [`warm_level`](warm::warm_level)); when the warm path is not certified, all cold. Every level
/// is certified the same way whichever its start.
fn revised(
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    sc: &mut RevisedScratch,
) -> LexOutcome {
    sc.data.load(problem, block, frame, ub);
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    let limit = 20 * (2 * m + n + 1 + 2 * sc.data.pm.len());
    let mut pivots = 0;
    sc.from_warm = false;
    sc.repaired = false;
    // At most m free activities (the pelvis's residuals): the equilibrium may decide them all.
    if (0..n)
        .filter(|&k| sc.data.b.lo[k] != sc.data.b.hi[k])
        .count()
        <= m
    {
        prepare(sc);
        if solve_unique(sc) {
            // The next frame that this does not decide starts cold.
            sc.reset_warm();
            return LexOutcome::Certified { levels: 1, pivots };
        }
    }
    // Whether the later levels may still start from the previous frame's bases: yes when only
    // the first level's start was infeasible, no after a failure on the warm path.
    let mut keep_levels = false;
    if sc.warm.valid && sc.warm.ub == ub {
        prepare(sc);
        // The previous frame's basis, made feasible by a few steps when it is not.
        let (feasible, repaired) = match warm_start(sc) {
            Some(true) => (true, false),
            Some(false) => (repair(sc, &mut pivots, limit), true),
            None => (false, false),
        };
        if feasible {
            let out = levels(sc, &mut pivots, limit, ub);
            if let LexOutcome::Certified { .. } = out {
                sc.from_warm = true;
                sc.repaired = repaired;
                return out;
            }
        } else {
            keep_levels = true;
        }
    }
    if !keep_levels {
        sc.reset_warm();
    }
    prepare(sc);
    // Phase 1: activities at the bound-clamped zero, artificials basic.
    for e in 0..m {
        let mut res = sc.data.b.tau[e];
        for k in 0..n {
            res -= sc.data.b.g[k * m + e] * sc.x[k];
        }
        sc.sigma[e] = if res < 0.0 { -1.0 } else { 1.0 };
        let v = n + 1 + e;
        sc.x[v] = res.abs();
        sc.head[e] = v;
        sc.pos[v] = e;
    }
    sc.phase1 = true;
    if !run(sc, &mut pivots, limit) {
        return LexOutcome::Failed;
    }
    let infeas: f64 = sc.x[n + 1..].iter().sum();
    if infeas > 1e-9 * sc.data.b.tau_max().max(1.0) {
        return if farkas(&sc.data, &sc.y) {
            LexOutcome::InfeasibleCertified
        } else {
            LexOutcome::Infeasible
        };
    }
    // Phase 2: artificials held at 0, β nonbasic at the smallest value the rows allow.
    for v in n + 1..n + 1 + m {
        sc.ub[v] = 0.0;
        if sc.pos[v] == NONE {
            sc.x[v] = 0.0;
        }
    }
    sc.phase1 = false;
    let mut beta = 0.0_f64;
    for &(k, s) in &sc.data.pm {
        if !sc.fixed[k] {
            beta = beta.max(s * sc.x[k]);
        }
    }
    sc.x[n] = beta;
    levels(sc, &mut pivots, limit, ub)
}

/// Sizes every buffer for the loaded block and puts the activities at the bound-clamped zero,
/// nonbasic, untied; the basis empty, β at 0.
fn prepare(sc: &mut RevisedScratch) {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    let nv = n + 1 + m;
    reset(&mut sc.x, nv, 0.0);
    reset(&mut sc.lb, nv, 0.0);
    reset(&mut sc.ub, nv, f64::INFINITY);
    reset(&mut sc.tied, n, 0.0);
    reset(&mut sc.fixed, n, false);
    reset(&mut sc.head, m, NONE);
    reset(&mut sc.pos, nv, NONE);
    reset(&mut sc.sigma, m, 1.0);
    reset(&mut sc.row_p, n, NONE);
    reset(&mut sc.row_m, n, NONE);
    sc.basis.size(m);
    for v in [&mut sc.h, &mut sc.y, &mut sc.col, &mut sc.w, &mut sc.rhs] {
        reset(v, m, 0.0);
    }
    reset(&mut sc.gy, n, 0.0);
    reset(&mut sc.rate, nv, 0.0);
    reset(&mut sc.z, sc.data.pm.len(), 0.0);
    reset(&mut sc.det, n, false);
    sc.unique.size(m);
    reset(&mut sc.cost, nv, 0.0);
    reset(&mut sc.viol, nv, 0);
    sc.cand.clear();
    sc.cand.reserve(nv + sc.data.pm.len());
    sc.repair = false;
    sc.fresh = false;
    // Sized here so that a level's warm start does not allocate.
    reset(&mut sc.saved.x, nv, 0.0);
    reset(&mut sc.saved.head, m, NONE);
    reset(&mut sc.saved.pos, nv, NONE);
    reset(&mut sc.saved.tied, n, 0.0);
    for (r, &(k, s)) in sc.data.pm.iter().enumerate() {
        if s > 0.0 {
            sc.row_p[k] = r;
        } else {
            sc.row_m[k] = r;
        }
    }
    for k in 0..n {
        let (lo, hi) = (sc.data.b.lo[k], sc.data.b.hi[k]);
        sc.x[k] = 0.0_f64.clamp(lo, hi);
        sc.lb[k] = lo;
        sc.ub[k] = hi;
        sc.fixed[k] = lo == hi;
    }
    refresh_free(sc);
}

/// Lists the activities not fixed (no allocation once sized).
fn refresh_free(sc: &mut RevisedScratch) {
    sc.free.clear();
    sc.free.extend((0..sc.data.b.n).filter(|&k| !sc.fixed[k]));
    sc.free_g.clear();
    for &k in &sc.free {
        sc.free_g.extend_from_slice(sc.data.b.col(k));
    }
}

/// Phase 2 from a feasible point: the level LPs to the end, each optimum certified before its
/// determined activities are fixed; each level after the first from the previous frame's
/// basis of that level when it is feasible ([`warm_level`](warm::warm_level)). Every level's basis is kept for
/// the next frame (solved with upper bounds when `ub`).
fn levels(sc: &mut RevisedScratch, pivots: &mut usize, limit: usize, ub: bool) -> LexOutcome {
    let n = sc.data.b.n;
    let mut levels = 0;
    while !sc.free.is_empty() {
        if levels > 0 && full_rank(sc) {
            // The certified optimum of the level before is the only point left: every free
            // activity is determined (`minmax_unique.rs`).
            fix_free(sc);
            levels += 1;
            break;
        }
        if levels > 0 {
            warm_level(sc, levels);
        }
        if !run(sc, pivots, limit) {
            return LexOutcome::Failed;
        }
        for (r, &(k, s)) in sc.data.pm.iter().enumerate() {
            sc.z[r] = if !sc.fixed[k] && sc.tied[k] == s {
                s * sc.gy[k]
            } else {
                0.0
            };
        }
        // β held up by a pinned activity: β's reduced cost is that row's multiplier.
        if sc.pos[n] == NONE
            && sc.x[n] > 0.0
            && let Some(k) = pinned(sc)
        {
            let hy = dot(&sc.h, &sc.y);
            let r = if sc.tied[k] > 0.0 {
                sc.row_p[k]
            } else {
                sc.row_m[k]
            };
            sc.z[r] += 1.0 - hy;
        }
        if !certify_level(
            &sc.data,
            &sc.x[..n],
            sc.x[n],
            &sc.fixed,
            &sc.y,
            &sc.z,
            &mut sc.det,
        ) {
            return LexOutcome::Failed;
        }
        keep_basis(sc, ub, levels);
        levels += 1;
        for k in 0..n {
            if sc.det[k] {
                sc.fixed[k] = true;
                sc.tied[k] = 0.0;
                sc.lb[k] = sc.x[k];
                sc.ub[k] = sc.x[k];
            }
        }
        refresh_free(sc);
    }
    LexOutcome::Certified {
        levels,
        pivots: *pivots,
    }
}

/// Column of variable `v` in the equilibrium rows.
fn column(d: &LexData, h: &[f64], sigma: &[f64], v: usize, out: &mut [f64]) {
    let n = d.b.n;
    if v < n {
        out.copy_from_slice(d.b.col(v));
    } else if v == n {
        out.copy_from_slice(h);
    } else {
        out.iter_mut().for_each(|o| *o = 0.0);
        out[v - n - 1] = sigma[v - n - 1];
    }
}

/// Builds `h` and the basis inverse (updated for the columns that changed, see
/// `minmax_basis.rs`). When β is basic and the basis singular (its tied set changed; for
/// certain when nothing is tied, `h = 0`, as at the start of a level), β is swapped for a
/// nonbasic artificial (phase 2: held at 0, so nothing moves) and becomes nonbasic at its
/// value: the first artificial that an update of the inverse accepts, else the first that the
/// inversion from scratch accepts. False when no nonsingular basis is found.
fn factor(sc: &mut RevisedScratch) -> bool {
    let RevisedScratch {
        data,
        h,
        sigma,
        head,
        pos,
        basis,
        tied,
        phase1,
        free,
        free_g,
        ..
    } = sc;
    let (m, n) = (data.b.m, data.b.n);
    h.iter_mut().for_each(|v| *v = 0.0);
    // Only free activities are tied (fixing one unties it).
    for (&k, g) in free.iter().zip(free_g.chunks_exact(m.max(1))) {
        if tied[k] != 0.0 {
            add_scaled(h, tied[k], g);
        }
    }
    let fill = |head: &[usize], next: &mut [f64]| {
        for i in 0..m {
            column(data, h, sigma, head[i], &mut next[i * m..(i + 1) * m]);
        }
    };
    fill(head, &mut basis.next);
    let i = pos[n];
    // A zero column: the inversion would refuse it.
    let beta_zero = i != NONE && h.iter().all(|&v| v == 0.0);
    if !beta_zero && basis.refactor(m) {
        return true;
    }
    if *phase1 || i == NONE {
        return false;
    }
    for full in [false, true] {
        for e in 0..m {
            let v = n + 1 + e;
            if pos[v] != NONE {
                continue;
            }
            head[i] = v;
            fill(head, &mut basis.next);
            if (!full && basis.update(m)) || (full && basis.refactor(m)) {
                pos[v] = i;
                pos[n] = NONE;
                return true;
            }
        }
    }
    head[i] = n;
    false
}

/// Basic values from the data: `x_B = B⁻¹ (τ − Σ_nonbasic col_v x_v)`, then the tied
/// activities from β.
fn basics(sc: &mut RevisedScratch) {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    sc.rhs.copy_from_slice(&sc.data.b.tau);
    for (k, g) in sc.data.b.g.chunks_exact(m.max(1)).enumerate() {
        if sc.pos[k] == NONE && sc.tied[k] == 0.0 && sc.x[k] != 0.0 {
            add_scaled(&mut sc.rhs, -sc.x[k], g);
        }
    }
    if sc.pos[n] == NONE && sc.x[n] != 0.0 {
        add_scaled(&mut sc.rhs, -sc.x[n], &sc.h);
    }
    for e in 0..m {
        let v = n + 1 + e;
        if sc.pos[v] == NONE {
            sc.rhs[e] -= sc.sigma[e] * sc.x[v];
        }
    }
    for i in 0..m {
        let row = &sc.basis.inv[i * m..(i + 1) * m];
        sc.x[sc.head[i]] = dot(row, &sc.rhs);
    }
    for &k in &sc.free {
        if sc.tied[k] != 0.0 {
            sc.x[k] = sc.tied[k] * sc.x[n];
        }
    }
}

/// The primal simplex of the current phase to optimality. False on the step limit, an
/// unbounded ray or a singular basis (numerical trouble: the level LPs are bounded).
fn run(sc: &mut RevisedScratch, pivots: &mut usize, limit: usize) -> bool {
    let n = sc.data.b.n;
    let mut degenerate = 0usize;
    // Steps since the basic values were last recomputed from the data (they move with each
    // step in between).
    let mut moved = usize::MAX;
    let mut fresh = std::mem::take(&mut sc.fresh);
    loop {
        let version = sc.basis.version;
        if !factor(sc) {
            return false;
        }
        if moved >= REBASE {
            // The same bits as recomputing: the same basis, inverse and nonbasic values.
            if !(fresh && version == sc.basis.version) {
                basics(sc);
            }
            moved = 0;
        }
        fresh = false;
        if sc.repair && !violations(sc) {
            return true;
        }
        duals(sc);
        let bland = degenerate > 2 * (sc.x.len() + sc.data.pm.len());
        let mv = match price(sc, bland) {
            Some(mv) => mv,
            // Still infeasible and no move reduces that: the repair failed.
            None if sc.repair => return false,
            None if moved > 0 => {
                // An optimum is priced, and returned, on values from the data.
                basics(sc);
                moved = 0;
                match price(sc, bland) {
                    Some(mv) => mv,
                    None => return true,
                }
            }
            None => return true,
        };
        if *pivots >= limit {
            return false;
        }
        *pivots += 1;
        rates(sc, mv);
        let Some((ev, step)) = ratio(sc) else {
            return false;
        };
        for (x, r) in sc.x.iter_mut().zip(&sc.rate) {
            *x += r * step;
        }
        let entering = match mv {
            Move::Activity(k, _) | Move::Untie(k) => k,
            Move::Beta(_) => n,
        };
        let leaving = match ev {
            Stop::Bound(v) => {
                let bound = if sc.repair && sc.viol[v] != 0 {
                    if sc.viol[v] < 0 { sc.lb[v] } else { sc.ub[v] }
                } else if sc.rate[v] > 0.0 {
                    sc.ub[v]
                } else {
                    sc.lb[v]
                };
                sc.x[v] = bound;
                if v < n && sc.tied[v] != 0.0 && sc.rate[n] < 0.0 {
                    // A tied activity at its bound pins β (`s·a_k ≤ β`, a_k at its bound):
                    // it stays tied and β, exactly at `s·bound`, leaves the basis.
                    sc.x[n] = sc.tied[v] * bound;
                    n
                } else {
                    if v < n {
                        sc.tied[v] = 0.0;
                    }
                    v
                }
            }
            Stop::Tie(k, s) => {
                sc.x[k] = s * sc.x[n];
                sc.tied[k] = s;
                k
            }
        };
        let i = sc.pos[leaving];
        if i != NONE && leaving != entering {
            sc.head[i] = entering;
            sc.pos[entering] = i;
            sc.pos[leaving] = NONE;
        }
        degenerate = if step <= 0.0 { degenerate + 1 } else { 0 };
        moved += 1;
    }
}

#[path = "minmax_basis.rs"]
mod basis;

#[path = "minmax_step.rs"]
mod step;

#[path = "minmax_warm.rs"]
mod warm;

#[path = "minmax_unique.rs"]
mod unique;

#[cfg(test)]
#[path = "minmax_revised_tests.rs"]
mod tests;
