//! Small dense factorizations in caller-owned, column-major buffers, for the Newton systems of
//! the shortcuts (`m` rows for the dual Newton, `m + n` for the Minty Newton: a few to a few
//! tens). They allocate nothing, so the per-frame solves don't either, and follow nalgebra's
//! `Cholesky::new` and `LU::new` step for step (same pivots, same failure conditions).

#![allow(clippy::needless_range_loop)] // index loops mirror the factorizations

/// Column-major index of `(i, j)` in an `n × n` matrix.
#[inline]
fn at(n: usize, i: usize, j: usize) -> usize {
    i + j * n
}

/// `A = L Lᵀ` in place: `a` is `n × n` column-major and symmetric (both triangles set); on
/// success its lower triangle holds `L`. Returns false when a pivot is not positive (or not a
/// number), as `nalgebra::Cholesky::new` returns `None`.
pub(crate) fn cholesky_in_place(a: &mut [f64], n: usize) -> bool {
    debug_assert!(a.len() >= n * n);
    for j in 0..n {
        // Left-looking: column j (rows j..) −= L[j, k] · column k (rows j..), k < j.
        for k in 0..j {
            let factor = -a[at(n, j, k)];
            for i in j..n {
                a[at(n, i, j)] += factor * a[at(n, i, k)];
            }
        }
        let diag = a[at(n, j, j)];
        if diag.is_nan() || diag <= 0.0 {
            return false;
        }
        let denom = diag.sqrt();
        a[at(n, j, j)] = denom;
        for i in j + 1..n {
            a[at(n, i, j)] /= denom;
        }
    }
    true
}

/// Solves `L Lᵀ x = b` in place with the factor of [`cholesky_in_place`].
pub(crate) fn cholesky_solve(l: &[f64], n: usize, b: &mut [f64]) {
    // L y = b, column by column.
    for j in 0..n {
        b[j] /= l[at(n, j, j)];
        let bj = b[j];
        for i in j + 1..n {
            b[i] -= bj * l[at(n, i, j)];
        }
    }
    // Lᵀ x = y, bottom up.
    for i in (0..n).rev() {
        let mut s = b[i];
        for k in i + 1..n {
            s -= l[at(n, k, i)] * b[k];
        }
        b[i] = s / l[at(n, i, i)];
    }
}

/// Adds the ridge `relative · max|a_ii|` (`max|a_ii|` at least 1e-300) to the diagonal of the
/// `n × n` column-major `a`: the regularisation that makes a semidefinite Newton matrix
/// factorable.
pub(crate) fn add_relative_ridge(a: &mut [f64], n: usize, relative: f64) {
    let dmax = (0..n).fold(0.0_f64, |x, i| x.max(a[at(n, i, i)].abs()));
    let reg = relative * dmax.max(1e-300);
    for i in 0..n {
        a[at(n, i, i)] += reg;
    }
}

/// Solves `(A + ridge) x = rhs` for a symmetric `n × n` column-major `a`, the ridge of
/// [`add_relative_ridge`]; `a` is left holding the Cholesky factor. False (and `x` untouched)
/// when the ridged matrix is not positive definite.
pub(crate) fn ridged_cholesky_solve(
    a: &mut [f64],
    n: usize,
    relative: f64,
    rhs: &[f64],
    x: &mut [f64],
) -> bool {
    add_relative_ridge(a, n, relative);
    if !cholesky_in_place(a, n) {
        return false;
    }
    x.copy_from_slice(rhs);
    cholesky_solve(a, n, x);
    true
}

/// `P A = L U` in place with partial pivoting (the largest magnitude in each column, the first
/// one on ties): `a` is `n × n` column-major, `piv[i]` the row swapped with row `i` at step `i`.
/// Returns false when `A` is singular (a zero pivot), where `nalgebra::LU::solve` returns
/// `None`.
pub(crate) fn lu_in_place(a: &mut [f64], n: usize, piv: &mut [usize]) -> bool {
    debug_assert!(a.len() >= n * n && piv.len() >= n);
    let mut regular = true;
    for i in 0..n {
        let mut p = i;
        let mut best = a[at(n, i, i)].abs();
        for r in i + 1..n {
            let v = a[at(n, r, i)].abs();
            if v > best {
                best = v;
                p = r;
            }
        }
        piv[i] = p;
        let diag = a[at(n, p, i)];
        if diag == 0.0 {
            regular = false;
            continue;
        }
        if p != i {
            for j in 0..n {
                a.swap(at(n, i, j), at(n, p, j));
            }
        }
        for r in i + 1..n {
            a[at(n, r, i)] /= diag;
        }
        for j in i + 1..n {
            let u = a[at(n, i, j)];
            if u != 0.0 {
                for r in i + 1..n {
                    a[at(n, r, j)] -= a[at(n, r, i)] * u;
                }
            }
        }
    }
    regular
}

/// Solves `A x = b` in place with the factors of [`lu_in_place`] (which must have returned
/// true).
pub(crate) fn lu_solve(lu: &[f64], n: usize, piv: &[usize], b: &mut [f64]) {
    for i in 0..n {
        b.swap(i, piv[i]);
    }
    // Unit lower triangle.
    for j in 0..n {
        let bj = b[j];
        if bj != 0.0 {
            for i in j + 1..n {
                b[i] -= lu[at(n, i, j)] * bj;
            }
        }
    }
    // Upper triangle.
    for j in (0..n).rev() {
        b[j] /= lu[at(n, j, j)];
        let bj = b[j];
        for i in 0..j {
            b[i] -= lu[at(n, i, j)] * bj;
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::recruit::synthetic::Rng;
    use nalgebra::{DMatrix, DVector};

    #[test]
    fn factorizations_agree_with_nalgebra() {
        let mut rng = Rng::new(11);
        for n in [1, 2, 3, 5, 9, 17] {
            let b0 = DVector::from_fn(n, |_, _| rng.uniform(-1.0, 1.0));
            // Symmetric positive definite.
            let r = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
            let spd = &r * r.transpose() + DMatrix::identity(n, n) * 0.1;
            let mut l = spd.as_slice().to_vec();
            assert!(cholesky_in_place(&mut l, n));
            let mut x = b0.as_slice().to_vec();
            cholesky_solve(&l, n, &mut x);
            let want = spd.clone().cholesky().unwrap().solve(&b0);
            for i in 0..n {
                assert!(
                    (x[i] - want[i]).abs() <= 1e-12 * want.amax().max(1.0),
                    "n {n}"
                );
            }
            // General (pivoting needed: a zero on the diagonal).
            let mut g = DMatrix::from_fn(n, n, |_, _| rng.uniform(-1.0, 1.0));
            g[(0, 0)] = 0.0;
            let mut lu = g.as_slice().to_vec();
            let mut piv = vec![0; n];
            assert!(lu_in_place(&mut lu, n, &mut piv) || n == 1);
            if n > 1 {
                let mut x = b0.as_slice().to_vec();
                lu_solve(&lu, n, &piv, &mut x);
                let res = &g * DVector::from_column_slice(&x) - &b0;
                assert!(res.amax() <= 1e-11, "n {n}: LU residual {}", res.amax());
            }
        }
        // Failure conditions.
        let mut not_pd = vec![1.0, 2.0, 2.0, 1.0];
        assert!(!cholesky_in_place(&mut not_pd, 2));
        let mut singular = vec![1.0, 2.0, 2.0, 4.0];
        let mut piv = [0; 2];
        assert!(!lu_in_place(&mut singular, 2, &mut piv));
    }
}
