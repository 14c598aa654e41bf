//! OpenSim's smooth segmented curves (`SmoothSegmentedFunction`, Millard 2012): quintic Bézier
//! "corners" joined end to end, each the C-shaped blend between two lines, with linear
//! extrapolation outside the curve's domain.
//!
//! A corner from `(x0, y0)` with slope `dydx0` to `(x1, y1)` with slope `dydx1` has six control
//! points per axis: both ends, twice each a point pulled from the end towards the intersection
//! `C` of the two lines by the curviness `c ∈ [0, 1]` (`P0 + c·(C − P0)`, `P1 + c·(C − P1)`).
//! (Millard, Uchida, Seth & Delp 2013, *J. Biomech. Eng.* 135(2), appendix; the construction
//! is OpenSim's `SegmentedQuinticBezierToolkit::calcQuinticBezierCornerControlPoints`.)
//! A curve's value at `x` solves `x(u) = x` for the Bézier parameter `u ∈ [0, 1]` of the corner
//! that holds `x` (safeguarded Newton to round-off) and returns `y(u)`.

/// One quintic Bézier corner: control points `x[0..6]`, `y[0..6]`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Corner {
    /// x control points (non-decreasing for a valid corner).
    pub x: [f64; 6],
    /// y control points.
    pub y: [f64; 6],
}

/// Why a corner cannot be built.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct CornerError;

impl Corner {
    /// The corner between the line through `(x0, y0)` with slope `dydx0` and the line through
    /// `(x1, y1)` with slope `dydx1`, with (already scaled) curviness `c ∈ [0, 1]`. Parallel
    /// lines (slopes within √ε) meet at the mid-abscissa. Errors when the two points and the
    /// lines' intersection do not make a C-shaped corner (the distance between the points must
    /// exceed both distances to the intersection), as OpenSim refuses them.
    pub fn new(
        (x0, y0, dydx0): (f64, f64, f64),
        (x1, y1, dydx1): (f64, f64, f64),
        c: f64,
    ) -> Result<Self, CornerError> {
        if !(0.0..=1.0).contains(&c) {
            return Err(CornerError);
        }
        let xc = if (dydx0 - dydx1).abs() > f64::EPSILON.sqrt() {
            (y1 - y0 - x1 * dydx1 + x0 * dydx0) / (dydx0 - dydx1)
        } else {
            (x1 + x0) / 2.0
        };
        let yc = (xc - x1) * dydx1 + y1;
        let to0 = (xc - x0).powi(2) + (yc - y0).powi(2);
        let to1 = (xc - x1).powi(2) + (yc - y1).powi(2);
        let span = (x1 - x0).powi(2) + (y1 - y0).powi(2);
        if !(span > to0 && span > to1) {
            return Err(CornerError);
        }
        let (xm0, ym0) = (x0 + c * (xc - x0), y0 + c * (yc - y0));
        let (xm1, ym1) = (x1 + c * (xc - x1), y1 + c * (yc - y1));
        Ok(Self {
            x: [x0, xm0, xm0, xm1, xm1, x1],
            y: [y0, ym0, ym0, ym1, ym1, y1],
        })
    }

    /// `y` at abscissa `x` (which must lie in `[x[0], x[5]]`).
    pub fn value_at(&self, x: f64) -> f64 {
        bernstein(self.parameter_at(x), &self.y)
    }

    /// The Bézier parameter `u ∈ [0, 1]` with `x(u) = x`: Newton's method kept inside a
    /// shrinking bracket (bisection when a step would leave it), to round-off.
    pub fn parameter_at(&self, x: f64) -> f64 {
        let p = &self.x;
        let width = p[5] - p[0];
        if width <= 0.0 {
            return 0.0;
        }
        let (mut lo, mut hi) = (0.0f64, 1.0f64);
        let mut u = ((x - p[0]) / width).clamp(0.0, 1.0);
        let tol = 4.0 * f64::EPSILON * (p[0].abs().max(p[5].abs()).max(1.0));
        for _ in 0..200 {
            let f = bernstein(u, p) - x;
            if f.abs() <= tol {
                break;
            }
            if f > 0.0 {
                hi = u;
            } else {
                lo = u;
            }
            let df = bernstein_derivative(u, p);
            let newton = u - f / df;
            u = if df > 0.0 && newton > lo && newton < hi {
                newton
            } else {
                0.5 * (lo + hi)
            };
            if hi - lo <= f64::EPSILON {
                break;
            }
        }
        u
    }
}

/// The quintic Bézier polynomial with control points `p` at `u`.
fn bernstein(u: f64, p: &[f64; 6]) -> f64 {
    let v = 1.0 - u;
    let (u2, v2) = (u * u, v * v);
    let (u3, v3) = (u2 * u, v2 * v);
    v3 * v2 * p[0]
        + 5.0 * u * v2 * v2 * p[1]
        + 10.0 * u2 * v3 * p[2]
        + 10.0 * u3 * v2 * p[3]
        + 5.0 * u2 * u2 * v * p[4]
        + u3 * u2 * p[5]
}

/// d/du of [`bernstein`].
fn bernstein_derivative(u: f64, p: &[f64; 6]) -> f64 {
    let v = 1.0 - u;
    let (u2, v2) = (u * u, v * v);
    5.0 * (v2 * v2 * (p[1] - p[0])
        + 4.0 * u * v2 * v * (p[2] - p[1])
        + 6.0 * u2 * v2 * (p[3] - p[2])
        + 4.0 * u2 * u * v * (p[4] - p[3])
        + u2 * u2 * (p[5] - p[4]))
}

/// `N` corners joined end to end over `[corners[0].x[0], corners[N-1].x[5]]`, extended by the
/// lines through the end points with the end slopes.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SegmentedCurve<const N: usize> {
    /// The corners, left to right.
    pub corners: [Corner; N],
    /// Slope of the line left of the domain.
    pub left_slope: f64,
    /// Slope of the line right of the domain.
    pub right_slope: f64,
}

impl<const N: usize> SegmentedCurve<N> {
    /// The curve's value at `x`.
    pub fn value(&self, x: f64) -> f64 {
        let first = &self.corners[0];
        let last = &self.corners[N - 1];
        let (x0, x1) = (first.x[0], last.x[5]);
        if x < x0 {
            return first.y[0] + self.left_slope * (x - x0);
        }
        if x > x1 {
            return last.y[5] + self.right_slope * (x - x1);
        }
        let corner = self
            .corners
            .iter()
            .find(|c| x >= c.x[0] && x < c.x[5])
            .unwrap_or(last);
        corner.value_at(x)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn a_corner_meets_its_end_points_and_slopes() {
        let c = Corner::new((0.0, 0.0, 0.0), (1.0, 1.0, 2.0), 0.5).unwrap();
        assert_eq!(c.value_at(0.0), 0.0);
        assert!((c.value_at(1.0) - 1.0).abs() < 1e-15);
        // intersection of y = 0 and y = 1 + 2 (x - 1): x = 0.5
        assert_eq!(c.x, [0.0, 0.25, 0.25, 0.75, 0.75, 1.0]);
        let h = 1e-6;
        let slope_end = (c.value_at(1.0) - c.value_at(1.0 - h)) / h;
        assert!((slope_end - 2.0).abs() < 1e-4, "{slope_end}");
        let slope_start = (c.value_at(h) - c.value_at(0.0)) / h;
        assert!(slope_start.abs() < 1e-4, "{slope_start}");
        for k in 0..=100 {
            let x = k as f64 / 100.0;
            let u = c.parameter_at(x);
            assert!((bernstein(u, &c.x) - x).abs() < 1e-15);
        }
    }

    #[test]
    fn an_s_shaped_pair_of_lines_is_refused() {
        assert_eq!(
            Corner::new((0.0, 0.0, 5.0), (1.0, 1.0, 5.0), 0.5),
            Err(CornerError)
        );
    }

    #[test]
    fn the_derivative_is_the_polynomials() {
        let p = [0.1, 0.3, 0.2, 0.9, 1.4, 2.0];
        for k in 1..10 {
            let u = k as f64 / 10.0;
            let h = 1e-6;
            let fd = (bernstein(u + h, &p) - bernstein(u - h, &p)) / (2.0 * h);
            assert!((fd - bernstein_derivative(u, &p)).abs() < 1e-8);
        }
    }
}
