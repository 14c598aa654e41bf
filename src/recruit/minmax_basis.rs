//! The basis inverse of the revised simplex (`minmax_revised.rs`), kept from step to step.
//!
//! A step changes one or two columns of the `m × m` basis: the entering variable's column
//! replaces the leaving one's, and β's column `h = Σ_tied s_k g_k` changes when an activity
//! ties or unties. Inverting from scratch at every step (Gauss–Jordan, `O(m³)`, `m` = 5 or 6
//! on Rajagopal's legs and pelvis) was the largest single cost of the min/max strict
//! recruitment. Here each changed column is a product-form update of the explicit inverse,
//! `O(m²)`: with `u = B⁻¹ a` for the new column `a` at position `i`, row `i` of the new inverse
//! is row `i` / `u_i` and every other row `r` loses `u_r` times it. The inverse is recomputed
//! from scratch when more than [`MAX_CHANGED`] columns differ (a warm start's basis, a new
//! frame), after [`REFRESH`] updates (to bound the drift), and when a pivot `u_i` is small
//! against `u`, whose basis the full inversion then accepts or rejects by its own test. The
//! solver still recomputes the basic values from the data and certifies every level from the
//! data, so the inverse only has to be accurate, not exact.

use super::super::short_vectors::{add_scaled, dot, max_abs};

/// Most columns replaced by updates; more are inverted from scratch.
const MAX_CHANGED: usize = 2;
/// Updates after which the inverse is recomputed from scratch.
const REFRESH: usize = 24;
/// Smallest update pivot `|u_i|` relative to `max |u|`.
const PIVOT_TOL: f64 = 1e-9;

/// The basis matrix's columns and its inverse.
#[derive(Debug, Default, Clone)]
pub(super) struct Basis {
    /// Columns the caller wants inverted (column-major: column `i` at `i·m..(i+1)·m`).
    pub(super) next: Vec<f64>,
    /// Inverse of `cols` (row-major, row `i`: basis position `i`) when `valid`.
    pub(super) inv: Vec<f64>,
    /// Columns `inv` is the inverse of (column-major).
    cols: Vec<f64>,
    /// Row-major copy destroyed by the inversion from scratch, the inverse it makes (kept
    /// apart, so that a singular basis leaves `inv` valid), and `B⁻¹ a` of an update.
    work: Vec<f64>,
    spare: Vec<f64>,
    u: Vec<f64>,
    valid: bool,
    updates: usize,
    /// Changes of `inv` so far (each update or inversion), to tell whether it changed.
    pub(super) version: u64,
}

impl Basis {
    /// Sizes the buffers for `m` rows and forgets the inverse (a new frame's data).
    pub(super) fn size(&mut self, m: usize) {
        for v in [
            &mut self.next,
            &mut self.inv,
            &mut self.cols,
            &mut self.work,
            &mut self.spare,
        ] {
            v.clear();
            v.resize(m * m, 0.0);
        }
        self.u.clear();
        self.u.resize(m, 0.0);
        self.valid = false;
        self.updates = 0;
    }

    /// Makes `inv` the inverse of `next`: by updates of the current inverse when few columns
    /// changed, else from scratch. False when `next` is singular by [`invert`]'s test.
    pub(super) fn refactor(&mut self, m: usize) -> bool {
        self.update(m) || self.invert_next(m)
    }

    /// Makes `inv` the inverse of `next` by updates only; false when that is not possible
    /// (too many changes or a small pivot), `inv` then still the inverse of `cols`.
    pub(super) fn update(&mut self, m: usize) -> bool {
        if !self.valid || self.updates >= REFRESH {
            return false;
        }
        // The positions that changed, compared once.
        let mut changed = [0usize; MAX_CHANGED];
        let mut count = 0;
        for i in 0..m {
            if self.differs(m, i) {
                if count == MAX_CHANGED {
                    return false;
                }
                changed[count] = i;
                count += 1;
            }
        }
        changed[..count].iter().all(|&i| self.replace(m, i))
    }

    /// Column `i` of `next` is not the one `inv` inverts.
    fn differs(&self, m: usize, i: usize) -> bool {
        self.cols[i * m..(i + 1) * m] != self.next[i * m..(i + 1) * m]
    }

    /// Replaces column `i` by that of `next` in `cols` and `inv`; false (nothing changed)
    /// when the pivot is small.
    fn replace(&mut self, m: usize, i: usize) -> bool {
        let a = &self.next[i * m..(i + 1) * m];
        for r in 0..m {
            let row = &self.inv[r * m..(r + 1) * m];
            self.u[r] = dot(row, a);
        }
        let umax = max_abs(0.0, &self.u);
        let alpha = self.u[i];
        if !(alpha.abs() > PIVOT_TOL * umax && umax.is_finite()) {
            return false;
        }
        let d = 1.0 / alpha;
        for e in 0..m {
            self.inv[i * m + e] *= d;
        }
        for r in 0..m {
            let f = self.u[r];
            if r == i || f == 0.0 {
                continue;
            }
            let (target, pivot) = two_rows(&mut self.inv, m, r, i);
            add_scaled(target, -f, pivot);
        }
        self.cols[i * m..(i + 1) * m].copy_from_slice(a);
        self.updates += 1;
        self.version += 1;
        true
    }

    /// Inverts `next` from scratch; when it is singular, `inv` stays what it was.
    fn invert_next(&mut self, m: usize) -> bool {
        for i in 0..m {
            for e in 0..m {
                self.work[e * m + i] = self.next[i * m + e];
            }
        }
        if !invert(m, &mut self.work, &mut self.spare) {
            return false;
        }
        std::mem::swap(&mut self.inv, &mut self.spare);
        self.cols.copy_from_slice(&self.next);
        self.updates = 0;
        self.version += 1;
        self.valid = true;
        true
    }
}

/// Inverse of the `m × m` row-major `a` (destroyed) into `inv`: for `m = 3` (a leg) by the
/// adjugate, false when `|det|` is below `1e-12` of the product of the column norms (Hadamard's
/// bound); otherwise by Gauss–Jordan with partial pivoting, false when a pivot is below `1e-11`
/// of the largest entry. Either way the basic values are recomputed from it and certified.
pub(super) fn invert(m: usize, a: &mut [f64], inv: &mut [f64]) -> bool {
    if m == 3 {
        return invert3(a, inv);
    }
    let scale = max_abs(0.0, a);
    if !(scale > 0.0 && scale.is_finite()) {
        return false;
    }
    inv.iter_mut().for_each(|v| *v = 0.0);
    for i in 0..m {
        inv[i * m + i] = 1.0;
    }
    for c in 0..m {
        let mut p = c;
        let mut best = a[c * m + c].abs();
        for r in c + 1..m {
            if a[r * m + c].abs() > best {
                best = a[r * m + c].abs();
                p = r;
            }
        }
        if best <= 1e-11 * scale {
            return false;
        }
        if p != c {
            for j in 0..m {
                a.swap(c * m + j, p * m + j);
                inv.swap(c * m + j, p * m + j);
            }
        }
        let d = 1.0 / a[c * m + c];
        for j in 0..m {
            a[c * m + j] *= d;
            inv[c * m + j] *= d;
        }
        for r in 0..m {
            if r == c {
                continue;
            }
            let f = a[r * m + c];
            if f != 0.0 {
                let (target, pivot) = two_rows(a, m, r, c);
                add_scaled(target, -f, pivot);
                let (target, pivot) = two_rows(inv, m, r, c);
                add_scaled(target, -f, pivot);
            }
        }
    }
    true
}

/// Rows `r` (mutable) and `p` (`r ≠ p`) of the row-major `m`-column matrix `a`.
fn two_rows(a: &mut [f64], m: usize, r: usize, p: usize) -> (&mut [f64], &[f64]) {
    if r < p {
        let (lo, hi) = a.split_at_mut(p * m);
        (&mut lo[r * m..(r + 1) * m], &hi[..m])
    } else {
        let (lo, hi) = a.split_at_mut(r * m);
        (&mut hi[..m], &lo[p * m..(p + 1) * m])
    }
}

/// The 3 × 3 case of [`invert`].
pub(super) fn invert3(a: &[f64], inv: &mut [f64]) -> bool {
    let &[a0, a1, a2, a3, a4, a5, a6, a7, a8] = a else {
        return false;
    };
    let c = [
        a4 * a8 - a5 * a7,
        a2 * a7 - a1 * a8,
        a1 * a5 - a2 * a4,
        a5 * a6 - a3 * a8,
        a0 * a8 - a2 * a6,
        a2 * a3 - a0 * a5,
        a3 * a7 - a4 * a6,
        a1 * a6 - a0 * a7,
        a0 * a4 - a1 * a3,
    ];
    let det = a0 * c[0] + a1 * c[3] + a2 * c[6];
    let norm = |i: usize| (a[i] * a[i] + a[3 + i] * a[3 + i] + a[6 + i] * a[6 + i]).sqrt();
    let bound = norm(0) * norm(1) * norm(2);
    if !(det.abs() > 1e-12 * bound && bound.is_finite()) {
        return false;
    }
    let d = 1.0 / det;
    for (o, ci) in inv.iter_mut().zip(c) {
        *o = ci * d;
    }
    true
}
