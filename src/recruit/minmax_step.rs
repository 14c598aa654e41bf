//! One step of the revised simplex of `minmax_revised.rs`: the duals of the current basis,
//! Dantzig pricing of the moves (an untied activity up or down, untying a tied one, β) with
//! Bland's rule after a run of degenerate steps, the rates of the basic variables along the
//! chosen move, and Harris's two-pass ratio test over bounds and min/max rows.

use super::super::short_vectors::{add_scaled, dot, max_abs};
use super::{HARRIS_TOL, NONE, PRICE_TOL, RevisedScratch, column};

/// The entering move of a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Move {
    /// An untied nonbasic activity, up (`+1`) or down (`−1`).
    Activity(usize, f64),
    /// A tied activity leaves its row (the row's slack grows).
    Untie(usize),
    /// β, nonbasic, up or down.
    Beta(f64),
}

/// What blocks a step.
#[derive(Debug, Clone, Copy, PartialEq)]
pub(super) enum Stop {
    /// Variable reaches a bound.
    Bound(usize),
    /// Activity reaches its row `s·a = β` (becomes tied with sign `s`).
    Tie(usize, f64),
}

/// Duals `y = B⁻ᵀ c_B` of the phase's cost (phase 1: the artificials; phase 2: β) and
/// `g_kᵀ y`.
pub(super) fn duals(sc: &mut RevisedScratch) {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    sc.y.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..m {
        let v = sc.head[i];
        let c = if sc.repair {
            sc.cost[v]
        } else if sc.phase1 {
            (v > n) as u8 as f64
        } else {
            (v == n) as u8 as f64
        };
        if c != 0.0 {
            add_scaled(&mut sc.y, c, &sc.basis.inv[i * m..(i + 1) * m]);
        }
    }
    // Read for the free activities only (pricing, the tied rows' multipliers).
    for (&k, g) in sc.free.iter().zip(sc.free_g.chunks_exact(m.max(1))) {
        sc.gy[k] = dot(g, &sc.y);
    }
}

/// The improving move of largest reduced cost (the first one under Bland's rule), if any.
pub(super) fn price(sc: &RevisedScratch, bland: bool) -> Option<Move> {
    let n = sc.data.b.n;
    let mut best = 0.0;
    let mut pick = None;
    for &k in &sc.free {
        if sc.pos[k] != NONE {
            continue;
        }
        let (mv, dj) = if sc.tied[k] != 0.0 {
            let dj = sc.tied[k] * sc.gy[k];
            if dj >= -PRICE_TOL {
                continue;
            }
            (Move::Untie(k), dj)
        } else {
            let dj = if sc.repair {
                sc.cost[k] - sc.gy[k]
            } else {
                -sc.gy[k]
            };
            if dj < -PRICE_TOL && sc.x[k] < sc.ub[k] {
                (Move::Activity(k, 1.0), dj)
            } else if dj > PRICE_TOL && sc.x[k] > sc.lb[k] {
                (Move::Activity(k, -1.0), dj)
            } else {
                continue;
            }
        };
        if dj.abs() > best {
            best = dj.abs();
            pick = Some(mv);
            if bland {
                return pick;
            }
        }
    }
    if !sc.phase1 && sc.pos[n] == NONE {
        let hy = dot(&sc.h, &sc.y);
        let dj = if sc.repair { sc.cost[n] } else { 1.0 } - hy;
        let mv = if dj > PRICE_TOL && sc.x[n] > 0.0 && pinned(sc).is_none() {
            Some(Move::Beta(-1.0))
        } else if dj < -PRICE_TOL {
            Some(Move::Beta(1.0))
        } else {
            None
        };
        if mv.is_some() && dj.abs() > best {
            pick = mv;
        }
    }
    pick
}

/// A tied activity at the bound that β's decrease would push it through (`a_k = β` at
/// `lo_k > 0`, or `a_k = −β` at `hi_k < 0`): β cannot decrease below it.
pub(super) fn pinned(sc: &RevisedScratch) -> Option<usize> {
    sc.free.iter().copied().find(|&k| {
        (sc.tied[k] > 0.0 && sc.x[k] <= sc.lb[k]) || (sc.tied[k] < 0.0 && sc.x[k] >= sc.ub[k])
    })
}

/// Rates of change of every variable per unit step of `mv`.
pub(super) fn rates(sc: &mut RevisedScratch, mv: Move) {
    let (m, n) = (sc.data.b.m, sc.data.b.n);
    let (v, dir) = match mv {
        Move::Activity(k, d) => (k, d),
        Move::Untie(k) => (k, 1.0),
        Move::Beta(d) => (n, d),
    };
    column(&sc.data, &sc.h, &sc.sigma, v, &mut sc.col);
    if let Move::Untie(k) = mv {
        let s = -sc.tied[k];
        sc.col.iter_mut().for_each(|c| *c *= s);
    }
    for i in 0..m {
        let row = &sc.basis.inv[i * m..(i + 1) * m];
        sc.w[i] = dot(row, &sc.col);
    }
    sc.rate.iter_mut().for_each(|r| *r = 0.0);
    match mv {
        Move::Activity(k, d) => sc.rate[k] = d,
        Move::Beta(d) => sc.rate[n] = d,
        Move::Untie(_) => {}
    }
    for i in 0..m {
        sc.rate[sc.head[i]] = -dir * sc.w[i];
    }
    let rb = sc.rate[n];
    for &k in &sc.free {
        if sc.tied[k] != 0.0 {
            sc.rate[k] = sc.tied[k] * rb;
        }
    }
    if let Move::Untie(k) = mv {
        sc.rate[k] = sc.tied[k] * (rb - 1.0);
        sc.tied[k] = 0.0;
    }
}

/// Harris two-pass ratio test over the bounds of every moving variable and, in phase 2, the
/// rows of the untied activities against β: the blocking event and the step. The first pass
/// scans every variable and row and keeps the few that block at all (`cand`); the second
/// picks among those, in the same order.
pub(super) fn ratio(sc: &mut RevisedScratch) -> Option<(Stop, f64)> {
    let rmax = max_abs(1.0, &sc.rate);
    let ptol = 1e-9 * rmax;
    let mut tmax = f64::INFINITY;
    let mut cand = std::mem::take(&mut sc.cand);
    cand.clear();
    candidates(sc, ptol, |ev, room, a| {
        tmax = tmax.min((room.max(0.0) + HARRIS_TOL) / a);
        cand.push((ev, room, a));
    });
    let mut pick = None;
    if tmax.is_finite() {
        let mut big = 0.0;
        for &(ev, room, a) in &cand {
            let ratio = room.max(0.0) / a;
            if ratio <= tmax && a > big {
                big = a;
                pick = Some((ev, ratio));
            }
        }
    }
    sc.cand = cand;
    pick
}

/// Every candidate of the ratio test as (event, room, |rate|), rates below `ptol` ignored
/// (generic, so that both passes inline their closure).
fn candidates(sc: &RevisedScratch, ptol: f64, mut f: impl FnMut(Stop, f64, f64)) {
    let n = sc.data.b.n;
    let rb = sc.rate[n];
    let beta = sc.x[n];
    for (v, &r) in sc.rate.iter().enumerate() {
        if sc.repair && sc.viol[v] != 0 {
            // Outside its bounds: blocks where it comes back to the violated one.
            if sc.viol[v] < 0 && r > ptol {
                f(Stop::Bound(v), sc.lb[v] - sc.x[v], r);
            } else if sc.viol[v] > 0 && r < -ptol {
                f(Stop::Bound(v), sc.x[v] - sc.ub[v], -r);
            }
            continue;
        }
        if r > ptol && sc.ub[v].is_finite() {
            f(Stop::Bound(v), sc.ub[v] - sc.x[v], r);
        } else if r < -ptol && sc.lb[v].is_finite() {
            f(Stop::Bound(v), sc.x[v] - sc.lb[v], -r);
        }
    }
    if sc.phase1 {
        return;
    }
    for &k in &sc.free {
        if sc.tied[k] != 0.0 {
            continue;
        }
        let rk = sc.rate[k];
        for (row, s) in [(sc.row_p[k], 1.0), (sc.row_m[k], -1.0)] {
            if row == NONE {
                continue;
            }
            // The row's slack β − s·a_k and its rate.
            let (slack, sr) = (beta - s * sc.x[k], rb - s * rk);
            if sc.repair && slack < -sc.rtol {
                // Violated: blocks where it comes back to the row (the activity ties).
                if sr > ptol {
                    f(Stop::Tie(k, s), -slack, sr);
                }
            } else if sr < -ptol {
                f(Stop::Tie(k, s), slack, -sr);
            }
        }
    }
}
