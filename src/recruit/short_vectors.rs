//! Kernels on the short vectors of one block's equilibrium rows (`m` ≤ 8 in the revised
//! simplex, `minmax_revised.rs`): dot products and scaled additions whose length is matched
//! once per call to a fixed size, so that the compiler unrolls them. The min/max strict
//! recruitment spends most of its time in such loops of length `m` (the basis inverse's rows,
//! `gₖᵀy` for every free activity, the basic values, the certificates), where the loop of
//! unknown length cost more in counters and branches than in arithmetic.
//!
//! The sums run in index order from `−0.0`, as `Iterator::sum` does, so the results are the
//! same bits as the iterator loops they replace.

/// `Σ a_i b_i` in index order; `a` and `b` of equal length.
#[inline(always)]
pub(crate) fn dot(a: &[f64], b: &[f64]) -> f64 {
    debug_assert_eq!(a.len(), b.len());
    match a.len() {
        1 => dot_fixed::<1>(a, b),
        2 => dot_fixed::<2>(a, b),
        3 => dot_fixed::<3>(a, b),
        4 => dot_fixed::<4>(a, b),
        5 => dot_fixed::<5>(a, b),
        6 => dot_fixed::<6>(a, b),
        7 => dot_fixed::<7>(a, b),
        8 => dot_fixed::<8>(a, b),
        _ => a.iter().zip(b).map(|(x, y)| x * y).sum(),
    }
}

/// `y_i += s · x_i`; `y` and `x` of equal length. A subtraction `y − s·x` is
/// `add_scaled(y, −s, x)`: `y + (−s)·x` is the same number, bit for bit (rounding is symmetric).
#[inline(always)]
pub(crate) fn add_scaled(y: &mut [f64], s: f64, x: &[f64]) {
    debug_assert_eq!(y.len(), x.len());
    match y.len() {
        1 => add_fixed::<1>(y, s, x),
        2 => add_fixed::<2>(y, s, x),
        3 => add_fixed::<3>(y, s, x),
        4 => add_fixed::<4>(y, s, x),
        5 => add_fixed::<5>(y, s, x),
        6 => add_fixed::<6>(y, s, x),
        7 => add_fixed::<7>(y, s, x),
        8 => add_fixed::<8>(y, s, x),
        _ => y.iter_mut().zip(x).for_each(|(a, b)| *a += s * b),
    }
}

/// `max(start, max_i |x_i|)`, NaN entries skipped as in a fold of `f64::max` (the same
/// value), by a comparison that compiles to one instruction where `f64::max`'s NaN rules
/// take several.
#[inline(always)]
pub(crate) fn max_abs(start: f64, xs: &[f64]) -> f64 {
    let mut m = start;
    for x in xs {
        let a = x.abs();
        if a > m {
            m = a;
        }
    }
    m
}

#[inline(always)]
fn dot_fixed<const N: usize>(a: &[f64], b: &[f64]) -> f64 {
    let (a, b): (&[f64; N], &[f64; N]) = (a.try_into().unwrap(), b.try_into().unwrap());
    let mut s = -0.0;
    for i in 0..N {
        s += a[i] * b[i];
    }
    s
}

#[inline(always)]
fn add_fixed<const N: usize>(y: &mut [f64], s: f64, x: &[f64]) {
    let (y, x): (&mut [f64; N], &[f64; N]) = (y.try_into().unwrap(), x.try_into().unwrap());
    for i in 0..N {
        y[i] += s * x[i];
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    /// Every fixed size and the fallback give the iterator loops' bits (the sums of products
    /// that cancel are where a different order would show).
    #[test]
    fn kernels_equal_the_iterator_loops_bit_for_bit() {
        for len in 0..=11 {
            let a: Vec<f64> = (0..len).map(|i| (i as f64 * 0.7).sin() * 1e3).collect();
            let b: Vec<f64> = (0..len)
                .map(|i| (i as f64 * 1.3 + 0.1).cos() / 3.0)
                .collect();
            let want: f64 = a.iter().zip(&b).map(|(x, y)| x * y).sum();
            assert_eq!(dot(&a, &b).to_bits(), want.to_bits(), "dot, length {len}");
            let s = -0.3711;
            let (mut y1, mut y2) = (b.clone(), b.clone());
            add_scaled(&mut y1, s, &a);
            y2.iter_mut().zip(&a).for_each(|(p, q)| *p += s * q);
            assert_eq!(y1, y2, "add_scaled, length {len}");
            let (mut y1, mut y2) = (b.clone(), b.clone());
            add_scaled(&mut y1, -s, &a);
            y2.iter_mut().zip(&a).for_each(|(p, q)| *p -= q * s);
            assert_eq!(y1, y2, "subtraction by add_scaled, length {len}");
        }
        let xs = [0.5, f64::NAN, -3.0, 2.0, -0.0];
        let want = xs.iter().fold(1.0_f64, |a, v| a.max(v.abs()));
        assert_eq!(max_abs(1.0, &xs), want);
        assert_eq!(max_abs(0.0, &[f64::NAN]), 0.0);
        assert!(
            dot(&[], &[]).is_sign_negative(),
            "the empty sum is −0.0, as Iterator::sum's"
        );
    }
}
