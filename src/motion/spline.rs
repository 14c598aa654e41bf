//! Interpolating splines: cubic (natural or clamped ends) and quintic (natural ends, or Hermite
//! from given first and second derivatives).
//!
//! Both store one polynomial per interval in powers of `t − x[i]`, so evaluation is a binary
//! search plus Horner's rule and never allocates. Outside `[x[0], x[n−1]]` the end polynomial
//! is extended (extrapolation; callers that must not extrapolate check the range themselves).

use super::error::MotionError;
use super::quintic_fit::NaturalQuintic;

pub(super) fn check_knots(x: &[f64], y: &[f64], min: usize, what: &str) -> Result<(), MotionError> {
    if x.len() != y.len() {
        return Err(MotionError::Settings {
            name: "spline data",
            value: format!("{} knots, {} values", x.len(), y.len()),
            hint: format!("{what}: give one value per knot"),
        });
    }
    if x.len() < min {
        return Err(MotionError::TooFewSamples {
            file: "(spline data)".into(),
            what: what.into(),
            needed: min,
            found: x.len(),
            hint: "use a longer motion".into(),
        });
    }
    for i in 0..x.len() {
        if !x[i].is_finite() || !y[i].is_finite() {
            return Err(MotionError::Settings {
                name: "spline data",
                value: format!("knot {i}: ({}, {})", x[i], y[i]),
                hint: format!("{what}: knots and values must be finite"),
            });
        }
        if i > 0 && x[i] <= x[i - 1] {
            return Err(MotionError::Settings {
                name: "spline knots",
                value: format!("x[{}] = {} after x[{}] = {}", i, x[i], i - 1, x[i - 1]),
                hint: format!("{what}: knots must increase strictly"),
            });
        }
    }
    Ok(())
}

/// Index of the interval `[x[i], x[i+1]]` holding `t` (the end intervals for `t` outside).
#[inline]
/// The piece of a piecewise polynomial on knots `x` that holds `t`, and `t`'s offset into it;
/// `None` exactly at the last knot, where the splines return their stored end values.
fn piece(x: &[f64], t: f64) -> Option<(usize, f64)> {
    if t == x[x.len() - 1] {
        return None;
    }
    let i = interval(x, t);
    Some((i, t - x[i]))
}

/// `value`, `first` and `second` of a spline type, from its `eval(t) -> (f, f', f'')`.
macro_rules! value_and_derivatives {
    () => {
        /// Value at `t`.
        pub fn value(&self, t: f64) -> f64 {
            self.eval(t).0
        }
        /// First derivative at `t`.
        pub fn first(&self, t: f64) -> f64 {
            self.eval(t).1
        }
        /// Second derivative at `t`.
        pub fn second(&self, t: f64) -> f64 {
            self.eval(t).2
        }
    };
}

fn interval(x: &[f64], t: f64) -> usize {
    let n = x.len();
    if t <= x[0] {
        return 0;
    }
    if t >= x[n - 2] {
        return n - 2;
    }
    // x[lo] <= t < x[hi]
    let (mut lo, mut hi) = (0, n - 1);
    while hi - lo > 1 {
        let mid = (lo + hi) / 2;
        if x[mid] <= t {
            lo = mid;
        } else {
            hi = mid;
        }
    }
    lo
}

/// End condition of a [`CubicSpline`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum CubicEnds {
    /// Second derivative zero at both ends.
    Natural,
    /// Given first derivatives at the first and last knot.
    Clamped {
        /// f'(x₀).
        start: f64,
        /// f'(xₙ₋₁).
        end: f64,
    },
}

/// A C² piecewise-cubic interpolant of `(x[i], y[i])`.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    x: Vec<f64>,
    /// (f, f', f'') at the last knot, returned exactly there.
    end: (f64, f64, f64),
    /// `c[i] = [a, b, c, d]`: f = a + b s + c s² + d s³ with s = t − x[i].
    c: Vec<[f64; 4]>,
}

impl CubicSpline {
    /// The interpolating cubic spline with the given end conditions (at least 2 knots,
    /// strictly increasing). Solved as the tridiagonal system for the knot second derivatives.
    pub fn new(x: &[f64], y: &[f64], ends: CubicEnds) -> Result<Self, MotionError> {
        check_knots(x, y, 2, "a cubic spline")?;
        let n = x.len();
        let h: Vec<f64> = x.windows(2).map(|w| w[1] - w[0]).collect();
        let slope: Vec<f64> = (0..n - 1).map(|i| (y[i + 1] - y[i]) / h[i]).collect();
        // Tridiagonal system for m = f'' at the knots: sub a, diag b, super c, rhs r.
        let mut a = vec![0.0; n];
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut r = vec![0.0; n];
        for i in 1..n - 1 {
            a[i] = h[i - 1];
            b[i] = 2.0 * (h[i - 1] + h[i]);
            c[i] = h[i];
            r[i] = 6.0 * (slope[i] - slope[i - 1]);
        }
        match ends {
            CubicEnds::Natural => {
                b[0] = 1.0;
                b[n - 1] = 1.0;
            }
            CubicEnds::Clamped { start, end } => {
                b[0] = 2.0 * h[0];
                c[0] = h[0];
                r[0] = 6.0 * (slope[0] - start);
                a[n - 1] = h[n - 2];
                b[n - 1] = 2.0 * h[n - 2];
                r[n - 1] = 6.0 * (end - slope[n - 2]);
            }
        }
        // Thomas algorithm (the matrix is diagonally dominant).
        for i in 1..n {
            let w = a[i] / b[i - 1];
            b[i] -= w * c[i - 1];
            r[i] -= w * r[i - 1];
        }
        let mut m = vec![0.0; n];
        m[n - 1] = r[n - 1] / b[n - 1];
        for i in (0..n - 1).rev() {
            m[i] = (r[i] - c[i] * m[i + 1]) / b[i];
        }
        let coef = (0..n - 1)
            .map(|i| {
                let hi = h[i];
                [
                    y[i],
                    slope[i] - hi * (2.0 * m[i] + m[i + 1]) / 6.0,
                    m[i] / 2.0,
                    (m[i + 1] - m[i]) / (6.0 * hi),
                ]
            })
            .collect();
        Ok(Self {
            x: x.to_vec(),
            c: coef,
            end: (y[n - 1], 0.0, m[n - 1]),
        }
        .with_end_slope())
    }

    fn with_end_slope(mut self) -> Self {
        let n = self.x.len();
        let s = self.x[n - 1] - self.x[n - 2];
        let [_, b, c, d] = self.c[n - 2];
        self.end.1 = b + s * (2.0 * c + 3.0 * d * s);
        self
    }

    /// Natural cubic spline (f'' = 0 at both ends).
    pub fn natural(x: &[f64], y: &[f64]) -> Result<Self, MotionError> {
        Self::new(x, y, CubicEnds::Natural)
    }

    /// Knots.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// Value, first and second derivative at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let Some((i, s)) = piece(&self.x, t) else {
            return self.end;
        };
        let [a, b, c, d] = self.c[i];
        (
            a + s * (b + s * (c + s * d)),
            b + s * (2.0 * c + 3.0 * d * s),
            2.0 * c + 6.0 * d * s,
        )
    }
    value_and_derivatives!();
}

/// A piecewise-quintic interpolant of `(x[i], y[i])`.
///
/// [`QuinticSpline::natural`] is the natural interpolating spline of degree 5 (C⁴, with
/// f''' = f'''' = 0 at both ends): the function OpenSim's `GCVSpline` of degree 5 builds with
/// error variance 0 (Woltring's GCVSPL in interpolation mode), which is what OpenSim's tools
/// fit to coordinates. [`QuinticSpline::hermite`] joins given values, first and second
/// derivatives (C²).
#[derive(Clone, Debug, PartialEq)]
pub struct QuinticSpline {
    x: Vec<f64>,
    /// (f, f', f'') at the last knot, returned exactly there.
    end: (f64, f64, f64),
    /// Powers of s = t − x[i], degree 0..5.
    c: Vec<[f64; 6]>,
}

/// Coefficients s³, s⁴, s⁵ of the quintic with value/first/second derivative (y0, d0, a0) at
/// s = 0 and (y1, d1, a1) at s = h.
#[inline]
pub(super) fn hermite_high(
    h: f64,
    y0: f64,
    d0: f64,
    a0: f64,
    y1: f64,
    d1: f64,
    a1: f64,
) -> [f64; 3] {
    let dd = y1 - y0 - d0 * h - 0.5 * a0 * h * h;
    let e = d1 - d0 - a0 * h;
    let f = a1 - a0;
    let (h2, h3) = (h * h, h * h * h);
    [
        (10.0 * dd - 4.0 * e * h + 0.5 * f * h2) / h3,
        (-15.0 * dd + 7.0 * e * h - f * h2) / (h3 * h),
        (6.0 * dd - 3.0 * e * h + 0.5 * f * h2) / (h3 * h2),
    ]
}

/// (f''', f'''') at s = 0 and at s = h of the Hermite quintic on one interval.
#[inline]
pub(super) fn third_fourth(h: f64, v: [f64; 6]) -> [f64; 4] {
    let [c3, c4, c5] = hermite_high(h, v[0], v[1], v[2], v[3], v[4], v[5]);
    [
        6.0 * c3,
        24.0 * c4,
        6.0 * c3 + 24.0 * c4 * h + 60.0 * c5 * h * h,
        24.0 * c4 + 120.0 * c5 * h,
    ]
}

impl QuinticSpline {
    /// The natural interpolating quintic spline: C⁴, f''' = f'''' = 0 at the first and last
    /// knot (at least 3 knots, strictly increasing).
    ///
    /// Unknowns are f' and f'' at the knots (scaled by the mean spacing); the equations are
    /// continuity of f''' and f'''' at interior knots and the four end conditions, a banded
    /// system solved by Gaussian elimination with partial pivoting. The system depends on the
    /// knots only: to fit several columns on the same knots, factor it once with
    /// [`NaturalQuintic::new`] and call [`NaturalQuintic::fit`] per column (the same numbers).
    pub fn natural(x: &[f64], y: &[f64]) -> Result<Self, MotionError> {
        NaturalQuintic::new(x).fit(y)
    }

    /// The C² piecewise quintic through `(x[i], y[i])` with first derivatives `dy[i]` and
    /// second derivatives `ddy[i]` at the knots (at least 2 knots).
    pub fn hermite(x: &[f64], y: &[f64], dy: &[f64], ddy: &[f64]) -> Result<Self, MotionError> {
        check_knots(x, y, 2, "a Hermite quintic")?;
        check_knots(x, dy, 2, "a Hermite quintic (first derivatives)")?;
        check_knots(x, ddy, 2, "a Hermite quintic (second derivatives)")?;
        Ok(Self::from_hermite(x, y, dy, ddy))
    }

    pub(super) fn from_hermite(x: &[f64], y: &[f64], d: &[f64], a: &[f64]) -> Self {
        let c = (0..x.len() - 1)
            .map(|i| {
                let h = x[i + 1] - x[i];
                let [c3, c4, c5] = hermite_high(h, y[i], d[i], a[i], y[i + 1], d[i + 1], a[i + 1]);
                [y[i], d[i], 0.5 * a[i], c3, c4, c5]
            })
            .collect();
        let n = x.len();
        Self {
            x: x.to_vec(),
            c,
            end: (y[n - 1], d[n - 1], a[n - 1]),
        }
    }

    /// Knots.
    pub fn knots(&self) -> &[f64] {
        &self.x
    }

    /// Value, first and second derivative at `t`.
    pub fn eval(&self, t: f64) -> (f64, f64, f64) {
        let Some((i, s)) = piece(&self.x, t) else {
            return self.end;
        };
        let c = &self.c[i];
        let v = c[0] + s * (c[1] + s * (c[2] + s * (c[3] + s * (c[4] + s * c[5]))));
        let d1 = c[1] + s * (2.0 * c[2] + s * (3.0 * c[3] + s * (4.0 * c[4] + s * 5.0 * c[5])));
        let d2 = 2.0 * c[2] + s * (6.0 * c[3] + s * (12.0 * c[4] + s * 20.0 * c[5]));
        (v, d1, d2)
    }
    value_and_derivatives!();
    /// Third derivative at `t`.
    pub fn third(&self, t: f64) -> f64 {
        let i = interval(&self.x, t);
        let s = t - self.x[i];
        let c = &self.c[i];
        6.0 * c[3] + s * (24.0 * c[4] + s * 60.0 * c[5])
    }
    /// Fourth derivative at `t`.
    pub fn fourth(&self, t: f64) -> f64 {
        let i = interval(&self.x, t);
        let s = t - self.x[i];
        24.0 * self.c[i][4] + 120.0 * self.c[i][5] * s
    }
}
