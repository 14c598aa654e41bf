//! The linear system of the natural interpolating quintic spline ([`QuinticSpline::natural`]),
//! assembled and factored once per knot set.
//!
//! The system's matrix depends on the knots only and its right-hand side linearly on the
//! values, so the columns of a motion, which share their time column, need one band
//! factorization between them instead of one each. [`NaturalQuintic::fit`] replays, on each
//! column's right-hand side, exactly the operations a per-column elimination would do (the same
//! pivots, multipliers and order), so the splines are the same to the last bit.

use super::error::MotionError;
use super::spline::{QuinticSpline, check_knots, third_fourth};

/// The natural quintic spline system of one set of knots, factored: fits any column of values
/// on those knots ([`NaturalQuintic::fit`]).
#[derive(Clone, Debug)]
pub struct NaturalQuintic {
    x: Vec<f64>,
    /// Mean knot spacing (the unknowns' scale).
    hs: f64,
    /// The right-hand side as `(row, coefficient, knot)`: `rhs[row] -= coefficient · y[knot]`,
    /// in the order the equations are assembled.
    rhs_terms: Vec<(usize, f64, usize)>,
    /// The factored band matrix; `None` when the knots are invalid (fewer than 3, not finite or
    /// not strictly increasing: [`NaturalQuintic::fit`] reports that) or the system is
    /// singular.
    lu: Option<BandLu>,
}

impl NaturalQuintic {
    /// Assembles and factors the system of the knots `x`. Invalid knots are reported by
    /// [`NaturalQuintic::fit`], with the values, as [`QuinticSpline::natural`] reports them.
    pub fn new(x: &[f64]) -> Self {
        let n = x.len();
        let valid = n >= 3 && x.iter().all(|v| v.is_finite()) && x.windows(2).all(|w| w[1] > w[0]);
        if !valid {
            return Self {
                x: x.to_vec(),
                hs: f64::NAN,
                rhs_terms: Vec::new(),
                lu: None,
            };
        }
        let hs = (x[n - 1] - x[0]) / (n - 1) as f64;
        // Unknown vector z: z[2i] = f'(x_i)·hs, z[2i+1] = f''(x_i)·hs². Each equation involves
        // knots i-1..=i+1 (or 0..=1, n-2..=n-1), so at most 6 unknowns around column 2i.
        let m = 2 * n;
        let mut band = Banded::new(m, 3, 3);
        let mut rhs_terms = Vec::with_capacity(4 * m);
        // Contribution of interval k (knots k, k+1) to f''' and f'''' at its ends, as a linear
        // map of [y_k, d_k, a_k, y_{k+1}, d_{k+1}, a_{k+1}].
        // (Computed once per interval: each is used by up to four equations.)
        let local: Vec<[[f64; 6]; 4]> = x
            .windows(2)
            .map(|w| {
                let hk = w[1] - w[0];
                let mut out = [[0.0; 6]; 4];
                for j in 0..6 {
                    let mut v = [0.0; 6];
                    v[j] = 1.0;
                    let r = third_fourth(hk, v);
                    for q in 0..4 {
                        out[q][j] = r[q];
                    }
                }
                out
            })
            .collect();
        let (hs3, hs4) = (hs.powi(3), hs.powi(4));
        // Equation row `row` gets sign·(local[q]) of interval k; scaled by hs^(3 or 4).
        let mut add = |band: &mut Banded, row: usize, k: usize, q: usize, sign: f64| {
            let l = &local[k];
            let scale = if q.is_multiple_of(2) { hs3 } else { hs4 };
            for (end, knot) in [(0, k), (1, k + 1)] {
                let cy = l[q][3 * end];
                let cd = l[q][3 * end + 1];
                let ca = l[q][3 * end + 2];
                rhs_terms.push((row, sign * scale * cy, knot));
                band.add(row, 2 * knot, sign * scale * cd / hs);
                band.add(row, 2 * knot + 1, sign * scale * ca / (hs * hs));
            }
        };
        // Ends: f'''(x0) = 0, f''''(x0) = 0 (rows 0, 1); f'''(x_{n-1}) = 0, f'''' = 0 (rows m-2, m-1).
        add(&mut band, 0, 0, 0, 1.0);
        add(&mut band, 1, 0, 1, 1.0);
        for i in 1..n - 1 {
            // Right end of interval i-1 equals left end of interval i.
            add(&mut band, 2 * i, i - 1, 2, 1.0);
            add(&mut band, 2 * i, i, 0, -1.0);
            add(&mut band, 2 * i + 1, i - 1, 3, 1.0);
            add(&mut band, 2 * i + 1, i, 1, -1.0);
        }
        add(&mut band, m - 2, n - 2, 2, 1.0);
        add(&mut band, m - 1, n - 2, 3, 1.0);
        Self {
            x: x.to_vec(),
            hs,
            rhs_terms,
            lu: band.factor(),
        }
    }

    /// The knots.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// The natural quintic spline through `(x[i], y[i])` on these knots: the same as
    /// [`QuinticSpline::natural`]`(x, y)`, errors included.
    pub fn fit(&self, y: &[f64]) -> Result<QuinticSpline, MotionError> {
        check_knots(&self.x, y, 3, "a natural quintic spline")?;
        let x = &self.x;
        let n = x.len();
        let singular = || {
            MotionError::Settings {
            name: "spline knots",
            value: format!("{n} knots from {} to {}", x[0], x[n - 1]),
            hint: "the natural quintic spline system is singular; knots must be distinct and not extremely uneven".into(),
        }
        };
        let lu = self.lu.as_ref().ok_or_else(singular)?;
        let mut z = vec![0.0; 2 * n];
        for &(row, c, knot) in &self.rhs_terms {
            z[row] -= c * y[knot];
        }
        if !lu.solve_in_place(&mut z) {
            return Err(singular());
        }
        let hs = self.hs;
        let d: Vec<f64> = (0..n).map(|i| z[2 * i] / hs).collect();
        let a: Vec<f64> = (0..n).map(|i| z[2 * i + 1] / (hs * hs)).collect();
        Ok(QuinticSpline::from_hermite(x, y, &d, &a))
    }
}

/// A square band matrix with `kl` sub- and `ku` super-diagonals, stored with room for the
/// fill-in of partial pivoting (LAPACK `gbtrf` layout, row-major here).
#[derive(Clone, Debug)]
struct Banded {
    n: usize,
    kl: usize,
    /// Upper bandwidth after fill-in: ku + kl.
    kw: usize,
    /// `a[i][j - i + kl]` for j in i-kl ..= i+kw.
    a: Vec<f64>,
    width: usize,
}

/// A [`Banded`] matrix after Gaussian elimination with partial pivoting: `U` in the band, the
/// row exchanges and the multipliers, to apply to any right-hand side.
#[derive(Clone, Debug)]
struct BandLu {
    /// `U` (the entries below the diagonal are not used).
    u: Banded,
    /// Row exchanged with row k at step k.
    pivot: Vec<usize>,
    /// Multiplier of row k subtracted from row k + 1 + r at step k: `mult[k · kl + r]`.
    mult: Vec<f64>,
}

impl Banded {
    fn new(n: usize, kl: usize, ku: usize) -> Self {
        let kw = ku + kl;
        let width = kl + kw + 1;
        Self {
            n,
            kl,
            kw,
            a: vec![0.0; n * width],
            width,
        }
    }
    fn idx(&self, i: usize, j: usize) -> usize {
        debug_assert!(j + self.kl >= i && j <= i + self.kw);
        i * self.width + (j + self.kl - i)
    }
    fn add(&mut self, i: usize, j: usize, v: f64) {
        let k = self.idx(i, j);
        self.a[k] += v;
    }
    fn get(&self, i: usize, j: usize) -> f64 {
        if j + self.kl < i || j > i + self.kw {
            0.0
        } else {
            self.a[self.idx(i, j)]
        }
    }
    /// Gaussian elimination with partial pivoting; `None` if singular.
    fn factor(mut self) -> Option<BandLu> {
        let n = self.n;
        let kl = self.kl;
        let mut pivot = vec![0; n];
        let mut mult = vec![0.0; n * kl];
        for k in 0..n {
            // Pivot among rows k..=k+kl.
            let last = (k + kl).min(n - 1);
            let mut p = k;
            let mut best = self.get(k, k).abs();
            for i in k + 1..=last {
                let v = self.get(i, k).abs();
                if v > best {
                    best = v;
                    p = i;
                }
            }
            if best == 0.0 || !best.is_finite() {
                return None;
            }
            pivot[k] = p;
            let jmax = (k + self.kw).min(n - 1);
            if p != k {
                for j in k..=jmax {
                    let (ia, ib) = (self.idx(k, j), self.idx(p, j));
                    // Row p may not store column j if j > p + kw: impossible since p >= k.
                    self.a.swap(ia, ib);
                }
            }
            let piv = self.get(k, k);
            for i in k + 1..=last {
                let f = self.get(i, k) / piv;
                mult[k * kl + (i - k - 1)] = f;
                if f == 0.0 {
                    continue;
                }
                for j in k..=jmax {
                    let v = self.get(k, j);
                    let ii = self.idx(i, j);
                    self.a[ii] -= f * v;
                }
            }
        }
        Some(BandLu {
            u: self,
            pivot,
            mult,
        })
    }
}

impl BandLu {
    /// Solves in place for the right-hand side `b`; false if the solution is not finite.
    fn solve_in_place(&self, b: &mut [f64]) -> bool {
        let u = &self.u;
        let (n, kl) = (u.n, u.kl);
        for k in 0..n {
            let p = self.pivot[k];
            if p != k {
                b.swap(k, p);
            }
            let last = (k + kl).min(n - 1);
            for i in k + 1..=last {
                let f = self.mult[k * kl + (i - k - 1)];
                if f == 0.0 {
                    continue;
                }
                b[i] -= f * b[k];
            }
        }
        for k in (0..n).rev() {
            let jmax = (k + u.kw).min(n - 1);
            let mut s = b[k];
            for (j, bj) in b.iter().enumerate().take(jmax + 1).skip(k + 1) {
                s -= u.get(k, j) * bj;
            }
            b[k] = s / u.get(k, k);
        }
        b.iter().all(|v| v.is_finite())
    }
}
