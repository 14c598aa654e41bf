//! The warm start of the revised simplex (`minmax_revised.rs`): each level's certified optimal
//! basis kept for the next frame of the chunk, tried there when it is still feasible. Nothing
//! here certifies anything: every level is certified by the caller whichever its start.

use super::super::short_vectors::max_abs;
use super::{HARRIS_TOL, NONE, RevisedScratch, basics, factor, run};

/// The optimal bases of the levels of the last certified solve, the next frame's start.
/// Consecutive frames are close, so a level's basis is usually feasible and nearly optimal for
/// the same level of the next frame: the first level starts there without phase 1, each later
/// one there instead of at the previous level's optimum.
#[derive(Debug, Default, Clone)]
pub(super) struct WarmBasis {
    pub(super) valid: bool,
    /// The upper bounds were enforced (the overload fallback solves without them).
    pub(super) ub: bool,
    /// One basis per level; the first `count` are set.
    levels: Vec<LevelBasis>,
    pub(super) count: usize,
}

/// One level's optimal basis (β basic): the basis, the tied activities and where each nonbasic
/// activity stood.
#[derive(Debug, Default, Clone)]
struct LevelBasis {
    head: Vec<usize>,
    tied: Vec<f64>,
    /// Activity values; a nonbasic activity restarts at its bound (`at`: −1 lower, +1 upper)
    /// or, between them (`at` = 0), at its value clamped to the new bounds.
    x: Vec<f64>,
    at: Vec<i8>,
}

/// The state a level's warm start changes, to go back to when that start is not feasible.
#[derive(Debug, Default, Clone)]
pub(super) struct Saved {
    pub(super) x: Vec<f64>,
    pub(super) head: Vec<usize>,
    pub(super) pos: Vec<usize>,
    pub(super) tied: Vec<f64>,
}

/// Phase 2's start from the previous frame's first-level basis on the freshly [`prepare`]d
/// block: artificials held at 0, then [`try_basis`]: `Some(true)` feasible, `Some(false)` in
/// place but infeasible (see [`repair`]), `None` not usable (the cold path starts from
/// scratch).
pub(super) fn warm_start(sc: &mut RevisedScratch) -> Option<bool> {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    for v in n + 1..n + 1 + m {
        sc.ub[v] = 0.0;
        sc.x[v] = 0.0;
    }
    sc.phase1 = false;
    try_basis(sc, 0)
}

/// Puts the previous frame's basis of `level` in place (phase 2, the activities fixed so far
/// kept): its tied set and basis, its nonbasic activities where they were (clamped to this
/// frame's bounds), the basic values from this frame's data. True when that point is feasible
/// (bounds and the free activities' min/max rows, to a tolerance far below the certificate's).
/// `Some(false)`: the basis is in place with its basic values, but they are infeasible;
/// `None`: no such basis. Unless `Some(true)` the state is partly overwritten: the caller
/// repairs, restores or starts cold.
fn try_basis(sc: &mut RevisedScratch, level: usize) -> Option<bool> {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    sc.fresh = false;
    if level >= sc.warm.count {
        return None;
    }
    let w = &sc.warm.levels[level];
    if w.head.len() != m || w.tied.len() != n || !w.head.contains(&n) {
        return None;
    }
    sc.pos.iter_mut().for_each(|p| *p = NONE);
    for k in 0..n {
        if sc.fixed[k] {
            sc.tied[k] = 0.0;
            continue;
        }
        let s = w.tied[k];
        let has_row = if s > 0.0 {
            sc.row_p[k] != NONE
        } else {
            s == 0.0 || sc.row_m[k] != NONE
        };
        if !has_row {
            return None;
        }
        sc.tied[k] = s;
        sc.x[k] = match w.at[k] {
            -1 => sc.lb[k],
            1 => sc.ub[k],
            _ => w.x[k].clamp(sc.lb[k], sc.ub[k]),
        };
    }
    for (i, &v) in w.head.iter().enumerate() {
        if v < n && sc.fixed[v] {
            return None;
        }
        sc.head[i] = v;
        sc.pos[v] = i;
    }
    for v in n + 1..n + 1 + m {
        if sc.pos[v] == NONE {
            sc.x[v] = 0.0;
        }
    }
    if !factor(sc) || sc.pos[n] == NONE {
        return None;
    }
    basics(sc);
    let scale = max_abs(1.0, &sc.x);
    let tol = HARRIS_TOL * scale;
    let beta = sc.x[n];
    let inside = (0..sc.x.len()).all(|v| sc.x[v] >= sc.lb[v] - tol && sc.x[v] <= sc.ub[v] + tol);
    let rows = (sc.data.pm.iter()).all(|&(k, s)| sc.fixed[k] || s * sc.x[k] <= beta + tol);
    let feasible = inside && rows && beta >= -tol;
    sc.fresh = feasible;
    Some(feasible)
}

/// Makes an infeasible warm start (`try_basis` gave `Some(false)`) feasible by the primal simplex
/// on the sum of infeasibilities from that basis (the textbook composite phase 1): each basic
/// variable outside its bounds costs its distance to them and each violated min/max row its
/// excess; a violated bound or row blocks a step only where it becomes satisfied, the
/// satisfied ones stay satisfied. Consecutive frames are close, so the previous optimum is
/// usually a step or two from feasible and close to optimal, where the cold path's phase 1
/// from zero and phase 2 from an empty tied set take some thirty. Only the start changes:
/// phase 2 and its certificates follow. False (the cold path) when a tied activity is outside
/// its bounds, or when no step reduces the infeasibility within a few steps.
pub(super) fn repair(sc: &mut RevisedScratch, pivots: &mut usize, limit: usize) -> bool {
    let m = sc.data.b.m;
    let scale = max_abs(1.0, &sc.x);
    let tol = HARRIS_TOL * scale;
    let tied_out = (sc.free.iter())
        .any(|&k| sc.tied[k] != 0.0 && (sc.x[k] < sc.lb[k] - tol || sc.x[k] > sc.ub[k] + tol));
    if tied_out {
        return false;
    }
    sc.repair = true;
    let cap = limit.min(*pivots + 4 * m + 8);
    let ok = run(sc, pivots, cap);
    sc.repair = false;
    ok
}

/// The costs of [`repair`] at the current point: true when some basic variable is outside its
/// bounds or some free untied activity above its row, by more than `HARRIS_TOL` of the values'
/// scale (as [`try_basis`] tests).
pub(super) fn violations(sc: &mut RevisedScratch) -> bool {
    let n = sc.data.b.n;
    let scale = max_abs(1.0, &sc.x);
    let tol = HARRIS_TOL * scale;
    sc.rtol = tol;
    sc.cost.iter_mut().for_each(|c| *c = 0.0);
    sc.viol.iter_mut().for_each(|c| *c = 0);
    let mut any = false;
    for v in 0..sc.x.len() {
        if sc.pos[v] == NONE {
            continue;
        }
        if sc.x[v] < sc.lb[v] - tol {
            sc.viol[v] = -1;
            sc.cost[v] = -1.0;
            any = true;
        } else if sc.x[v] > sc.ub[v] + tol {
            sc.viol[v] = 1;
            sc.cost[v] = 1.0;
            any = true;
        }
    }
    for &(k, s) in &sc.data.pm {
        if !sc.fixed[k] && sc.tied[k] == 0.0 && s * sc.x[k] - sc.x[n] > tol {
            sc.cost[k] += s;
            sc.cost[n] -= 1.0;
            any = true;
        }
    }
    any
}

/// Tries the previous frame's basis of `level` ([`try_basis`]) from a feasible point, and goes
/// back to that point when it is not feasible.
pub(super) fn warm_level(sc: &mut RevisedScratch, level: usize) {
    if level >= sc.warm.count {
        return;
    }
    let mut saved = std::mem::take(&mut sc.saved);
    saved.store(sc);
    if try_basis(sc, level) != Some(true) {
        saved.restore(sc);
    }
    sc.saved = saved;
}

impl Saved {
    /// Copies what [`try_basis`] changes (no allocation once sized by the caller's `prepare`).
    fn store(&mut self, sc: &RevisedScratch) {
        self.x.clone_from(&sc.x);
        self.head.clone_from(&sc.head);
        self.pos.clone_from(&sc.pos);
        self.tied.clone_from(&sc.tied);
    }

    /// Puts the stored state back.
    fn restore(&self, sc: &mut RevisedScratch) {
        sc.x.clone_from(&self.x);
        sc.head.clone_from(&self.head);
        sc.pos.clone_from(&self.pos);
        sc.tied.clone_from(&self.tied);
    }
}

/// Keeps the certified optimum of `level` (of a solve with upper bounds when `ub`) as the next
/// frame's start for that level. The buffers of every possible level (at most one per
/// activity) are sized on the first call, so that later frames do not allocate.
pub(super) fn keep_basis(sc: &mut RevisedScratch, ub: bool, level: usize) {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    let w = &mut sc.warm;
    if level == 0 {
        w.valid = true;
        w.ub = ub;
    }
    if w.levels.len() < n {
        w.levels.resize_with(n, || LevelBasis {
            head: Vec::with_capacity(m),
            tied: Vec::with_capacity(n),
            x: Vec::with_capacity(n),
            at: Vec::with_capacity(n),
        });
    }
    let Some(l) = w.levels.get_mut(level) else {
        return;
    };
    // Levels beyond this solve's last stay from earlier frames of the chunk: still a start
    // that is checked before use.
    w.count = w.count.max(level + 1);
    l.head.clone_from(&sc.head);
    l.tied.clone_from(&sc.tied);
    l.x.clear();
    l.x.extend_from_slice(&sc.x[..n]);
    l.at.clear();
    l.at.extend((0..n).map(|k| {
        if sc.x[k] <= sc.lb[k] {
            -1
        } else if sc.x[k] >= sc.ub[k] {
            1
        } else {
            0
        }
    }));
}
