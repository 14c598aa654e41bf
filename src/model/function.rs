//! Scalar functions of one coordinate, as OpenSim uses them for joint transform axes and
//! moving path points. Each returns its value and first and second derivatives, so that
//! kinematics, moment arms and velocity-product terms are exact.
//!
//! The spline variants reproduce OpenSim 4.6 to the last bit of its algorithm (not merely "a
//! cubic spline through the points"): `SimmSpline` and `NaturalCubicSpline` share SIMM's
//! Forsythe–Malcolm–Moler construction, whose end conditions match the third derivative of the
//! cubic through the first (last) four points — despite its name, `NaturalCubicSpline` is *not* a
//! natural spline in OpenSim. Outside the knots both extrapolate linearly with the end slope (and
//! report a zero second derivative there).

/// Value and derivatives of a function at a point.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct FunctionValue {
    /// f(x)
    pub value: f64,
    /// f'(x)
    pub first: f64,
    /// f''(x)
    pub second: f64,
}

/// A scalar function of one variable.
#[derive(Clone, Debug, PartialEq)]
#[non_exhaustive]
pub enum Function {
    /// f(x) = c.
    Constant(f64),
    /// f(x) = slope·x + intercept (OpenSim `LinearFunction`, coefficients `slope intercept`).
    Linear {
        /// Slope.
        slope: f64,
        /// Intercept.
        intercept: f64,
    },
    /// f(x) = scale · g(x) (OpenSim `MultiplierFunction`).
    Multiplier {
        /// Scale factor.
        scale: f64,
        /// The scaled function.
        function: Box<Function>,
    },
    /// OpenSim `SimmSpline` (and `NaturalCubicSpline`, which OpenSim computes identically):
    /// SIMM's interpolating cubic spline, see [`CubicSpline`].
    SimmSpline(Box<CubicSpline>),
    /// OpenSim `PiecewiseLinearFunction`: straight lines between the knots, extrapolated with
    /// the first/last segment's slope; second derivative zero.
    PiecewiseLinear(Box<PiecewiseLinear>),
    /// OpenSim `PolynomialFunction`: `coefficients` in order of *decreasing* power
    /// (`c[0]·xⁿ + … + c[n]`), as SimTK's `Function::Polynomial`.
    Polynomial {
        /// Coefficients, highest power first.
        coefficients: Vec<f64>,
    },
}

/// Why a spline or piecewise-linear function could not be built.
#[derive(Debug, Clone, PartialEq, thiserror::Error)]
#[non_exhaustive]
pub enum FunctionError {
    /// `x` and `y` differ in length.
    #[error("x has {x} values but y has {y}: give one y per x")]
    LengthMismatch {
        /// Number of x values.
        x: usize,
        /// Number of y values.
        y: usize,
    },
    /// Fewer than two points.
    #[error("{count} point(s) given: a spline needs at least 2")]
    TooFewPoints {
        /// Number of points.
        count: usize,
    },
    /// The knots do not increase.
    #[error("x[{index}] = {value} does not exceed x[{}] = {previous}: knots must strictly increase", index - 1)]
    NotIncreasing {
        /// Offending index.
        index: usize,
        /// Its value.
        value: f64,
        /// The previous knot.
        previous: f64,
    },
    /// A value is NaN or infinite.
    #[error("non-finite value {value} at index {index}")]
    NotFinite {
        /// Index.
        index: usize,
        /// The value.
        value: f64,
    },
}

/// SIMM's `TINY_NUMBER`: the smallest knot spacing the spline algorithms divide by.
const TINY_NUMBER: f64 = 1e-7;
/// SIMM's `ROUNDOFF_ERROR`: abscissae this close to an end knot are treated as the knot.
const ROUNDOFF_ERROR: f64 = 2e-13;

fn check_points(x: &[f64], y: &[f64]) -> Result<(), FunctionError> {
    if x.len() != y.len() {
        return Err(FunctionError::LengthMismatch {
            x: x.len(),
            y: y.len(),
        });
    }
    if x.len() < 2 {
        return Err(FunctionError::TooFewPoints { count: x.len() });
    }
    for (index, &value) in x.iter().chain(y.iter()).enumerate() {
        if !value.is_finite() {
            return Err(FunctionError::NotFinite {
                index: index % x.len(),
                value,
            });
        }
    }
    for index in 1..x.len() {
        if x[index] <= x[index - 1] {
            return Err(FunctionError::NotIncreasing {
                index,
                value: x[index],
                previous: x[index - 1],
            });
        }
    }
    Ok(())
}

/// Index `k` of the interval `[x[k], x[k+1]]` holding `t` (`x[0] < t < x[n-1]`), by SIMM's
/// binary search.
fn interval(x: &[f64], t: f64) -> usize {
    let n = x.len();
    if n < 3 {
        return 0;
    }
    let (mut i, mut j) = (0, n);
    loop {
        let k = (i + j) / 2;
        if t < x[k] {
            j = k;
        } else if t > x[k + 1] {
            i = k;
        } else {
            return k;
        }
    }
}

/// The knots `(x, y)` of a spline or piecewise-linear function (`x` strictly increasing, at
/// least two, all finite).
#[derive(Clone, Debug, PartialEq)]
pub struct Knots {
    x: Vec<f64>,
    y: Vec<f64>,
}

/// Where an abscissa falls among the knots, by SIMM's tests in SIMM's order.
enum Place {
    /// Beyond end knot `e` (0 or n − 1): linear extrapolation with the end slope.
    Outside(usize),
    /// Within `ROUNDOFF_ERROR` of end knot `e`: the knot's value.
    AtEnd(usize),
    /// In the interval `[x[k], x[k+1]]`.
    Inside(usize),
}

impl Knots {
    fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        check_points(&x, &y)?;
        Ok(Self { x, y })
    }
    /// The abscissae.
    pub fn x(&self) -> &[f64] {
        &self.x
    }
    /// The values at the knots.
    pub fn y(&self) -> &[f64] {
        &self.y
    }
    /// Whether every value is the same (the spline or line through them is constant).
    fn is_flat(&self) -> bool {
        self.y.iter().all(|&v| v == self.y[0])
    }
    fn place(&self, t: f64) -> Place {
        let (x, last) = (&self.x, self.x.len() - 1);
        if t < x[0] {
            Place::Outside(0)
        } else if t > x[last] {
            Place::Outside(last)
        } else if (t - x[0]).abs() <= ROUNDOFF_ERROR {
            Place::AtEnd(0)
        } else if (t - x[last]).abs() <= ROUNDOFF_ERROR {
            Place::AtEnd(last)
        } else {
            Place::Inside(interval(x, t))
        }
    }
    /// `y[e] + (t − x[e])·slope`: the straight line through knot `e`.
    fn line(&self, e: usize, t: f64, slope: f64) -> f64 {
        self.y[e] + (t - self.x[e]) * slope
    }
}

/// SIMM's cubic spline `y = yₖ + bₖ dx + cₖ dx² + dₖ dx³` with `dx = x − xₖ` on `[xₖ, xₖ₊₁]`
/// (Forsythe, Malcolm & Moler 1977, `spline`): for four or more points the end conditions make
/// the third derivative at each end equal that of the cubic through the four end points; three
/// points use zero-curvature-change ends; two points give a straight line.
#[derive(Clone, Debug, PartialEq)]
pub struct CubicSpline {
    knots: Knots,
    b: Vec<f64>,
    c: Vec<f64>,
    d: Vec<f64>,
}

impl CubicSpline {
    /// Fits the spline through `(x, y)`; `x` must strictly increase.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        let knots = Knots::new(x, y)?;
        let (x, y) = (&knots.x, &knots.y);
        let n = x.len();
        let mut b = vec![0.0; n];
        let mut c = vec![0.0; n];
        let mut d = vec![0.0; n];
        if n == 2 {
            let t = TINY_NUMBER.max(x[1] - x[0]);
            b[0] = (y[1] - y[0]) / t;
            b[1] = b[0];
            return Ok(Self { knots, b, c, d });
        }
        let nm1 = n - 1;
        let nm2 = n - 2;
        // Tridiagonal system: b = diagonal, d = off-diagonal, c = right-hand side.
        d[0] = TINY_NUMBER.max(x[1] - x[0]);
        c[1] = (y[1] - y[0]) / d[0];
        for i in 1..nm1 {
            d[i] = TINY_NUMBER.max(x[i + 1] - x[i]);
            b[i] = 2.0 * (d[i - 1] + d[i]);
            c[i + 1] = (y[i + 1] - y[i]) / d[i];
            c[i] = c[i + 1] - c[i];
        }
        // End conditions: third derivatives at the ends from divided differences.
        b[0] = -d[0];
        b[nm1] = -d[nm2];
        c[0] = 0.0;
        c[nm1] = 0.0;
        if n > 3 {
            let d31 = TINY_NUMBER.max(x[3] - x[1]);
            let d20 = TINY_NUMBER.max(x[2] - x[0]);
            let d1 = TINY_NUMBER.max(x[nm1] - x[n - 3]);
            let d2 = TINY_NUMBER.max(x[nm2] - x[n - 4]);
            let d30 = TINY_NUMBER.max(x[3] - x[0]);
            let d3 = TINY_NUMBER.max(x[nm1] - x[n - 4]);
            c[0] = c[2] / d31 - c[1] / d20;
            c[nm1] = c[nm2] / d1 - c[n - 3] / d2;
            c[0] = c[0] * d[0] * d[0] / d30;
            c[nm1] = -c[nm1] * d[nm2] * d[nm2] / d3;
        }
        // Forward elimination.
        for i in 1..n {
            let t = d[i - 1] / b[i - 1];
            b[i] -= t * d[i - 1];
            c[i] -= t * c[i - 1];
        }
        // Back substitution.
        c[nm1] /= b[nm1];
        for i in (0..nm1).rev() {
            c[i] = (c[i] - d[i] * c[i + 1]) / b[i];
        }
        // Polynomial coefficients.
        b[nm1] = (y[nm1] - y[nm2]) / d[nm2] + d[nm2] * (c[nm2] + 2.0 * c[nm1]);
        for i in 0..nm1 {
            b[i] = (y[i + 1] - y[i]) / d[i] - d[i] * (c[i + 1] + 2.0 * c[i]);
            d[i] = (c[i + 1] - c[i]) / d[i];
            c[i] *= 3.0;
        }
        c[nm1] *= 3.0;
        d[nm1] = d[nm2];
        Ok(Self { knots, b, c, d })
    }

    /// The knots.
    pub fn knots(&self) -> &Knots {
        &self.knots
    }

    /// Value and derivatives at `t`, exactly as OpenSim's `SimmSpline::calcValue` /
    /// `calcDerivative`.
    pub fn evaluate(&self, t: f64) -> FunctionValue {
        let (x, y, b, c, d) = (&self.knots.x, &self.knots.y, &self.b, &self.c, &self.d);
        match self.knots.place(t) {
            Place::Outside(e) => FunctionValue {
                value: self.knots.line(e, t, b[e]),
                first: b[e],
                second: 0.0,
            },
            Place::AtEnd(e) => FunctionValue {
                value: y[e],
                first: b[e],
                second: 2.0 * c[e],
            },
            Place::Inside(k) => {
                let dx = t - x[k];
                FunctionValue {
                    value: y[k] + dx * (b[k] + dx * (c[k] + dx * d[k])),
                    first: b[k] + dx * (2.0 * c[k] + 3.0 * dx * d[k]),
                    second: 2.0 * c[k] + 6.0 * dx * d[k],
                }
            }
        }
    }
}

/// Straight lines between knots (OpenSim `PiecewiseLinearFunction`).
#[derive(Clone, Debug, PartialEq)]
pub struct PiecewiseLinear {
    knots: Knots,
    slope: Vec<f64>,
}

impl PiecewiseLinear {
    /// Builds the function through `(x, y)`; `x` must strictly increase.
    pub fn new(x: Vec<f64>, y: Vec<f64>) -> Result<Self, FunctionError> {
        let knots = Knots::new(x, y)?;
        let (x, y) = (&knots.x, &knots.y);
        let n = x.len();
        let mut slope = vec![0.0; n];
        for i in 0..n - 1 {
            slope[i] = (y[i + 1] - y[i]) / TINY_NUMBER.max(x[i + 1] - x[i]);
        }
        slope[n - 1] = slope[n - 2];
        Ok(Self { knots, slope })
    }

    /// The knots.
    pub fn knots(&self) -> &Knots {
        &self.knots
    }

    /// Value and derivatives at `t` (as OpenSim: the slope of the segment holding `t`).
    pub fn evaluate(&self, t: f64) -> FunctionValue {
        let (y, b) = (&self.knots.y, &self.slope);
        let (value, first) = match self.knots.place(t) {
            Place::Outside(e) => (self.knots.line(e, t, b[e]), b[e]),
            Place::AtEnd(e) => (y[e], b[e]),
            Place::Inside(k) => (self.knots.line(k, t, b[k]), b[k]),
        };
        FunctionValue {
            value,
            first,
            second: 0.0,
        }
    }
}

impl Function {
    /// The identity f(x) = x.
    pub fn identity() -> Self {
        Function::Linear {
            slope: 1.0,
            intercept: 0.0,
        }
    }

    /// Value and first two derivatives at `x`.
    pub fn evaluate(&self, x: f64) -> FunctionValue {
        match self {
            Function::Constant(c) => FunctionValue {
                value: *c,
                first: 0.0,
                second: 0.0,
            },
            Function::Linear { slope, intercept } => FunctionValue {
                value: slope * x + intercept,
                first: *slope,
                second: 0.0,
            },
            Function::Multiplier { scale, function } => {
                let g = function.evaluate(x);
                FunctionValue {
                    value: scale * g.value,
                    first: scale * g.first,
                    second: scale * g.second,
                }
            }
            Function::SimmSpline(s) => s.evaluate(x),
            Function::PiecewiseLinear(p) => p.evaluate(x),
            Function::Polynomial { coefficients } => {
                // Horner for p, p', p'' together.
                let (mut p, mut dp, mut ddp) = (0.0, 0.0, 0.0);
                for &c in coefficients {
                    ddp = ddp * x + 2.0 * dp;
                    dp = dp * x + p;
                    p = p * x + c;
                }
                FunctionValue {
                    value: p,
                    first: dp,
                    second: ddp,
                }
            }
        }
    }

    /// True if the function does not depend on its argument.
    pub fn is_constant(&self) -> bool {
        match self {
            Function::Constant(_) => true,
            Function::Linear { slope, .. } => *slope == 0.0,
            Function::Multiplier { scale, function } => *scale == 0.0 || function.is_constant(),
            Function::SimmSpline(s) => s.knots.is_flat(),
            Function::PiecewiseLinear(p) => p.knots.is_flat(),
            Function::Polynomial { coefficients } => {
                let n = coefficients.len();
                coefficients
                    .iter()
                    .take(n.saturating_sub(1))
                    .all(|&c| c == 0.0)
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn check_derivatives(f: &Function, xs: &[f64]) {
        let h = 1e-6;
        for &x in xs {
            let v = f.evaluate(x);
            let fd1 = (f.evaluate(x + h).value - f.evaluate(x - h).value) / (2.0 * h);
            let fd2 = (f.evaluate(x + h).first - f.evaluate(x - h).first) / (2.0 * h);
            let scale = 1.0 + v.first.abs();
            assert!(
                (v.first - fd1).abs() < 1e-7 * scale,
                "f' at {x}: {} vs {fd1}",
                v.first
            );
            let scale2 = 1.0 + v.second.abs();
            assert!(
                (v.second - fd2).abs() < 1e-6 * scale2,
                "f'' at {x}: {} vs {fd2}",
                v.second
            );
        }
    }

    #[test]
    fn derivatives_match_central_differences() {
        let f = Function::Multiplier {
            scale: 2.5,
            function: Box::new(Function::Linear {
                slope: -0.3,
                intercept: 0.1,
            }),
        };
        let x = 0.4;
        let h = 1e-6;
        let v = f.evaluate(x);
        let fd = (f.evaluate(x + h).value - f.evaluate(x - h).value) / (2.0 * h);
        assert!((v.first - fd).abs() < 1e-9);
        assert_eq!(v.value, 2.5 * (-0.3 * 0.4 + 0.1));
    }

    /// The knee's translation spline of gait10dof18musc (`knee_r` translation1).
    #[allow(clippy::approx_constant)] // the knots as written in the model file
    fn knee_spline() -> CubicSpline {
        CubicSpline::new(
            vec![
                -2.0944, -1.74533, -1.39626, -1.0472, -0.698132, -0.349066, -0.174533, 0.197344,
                0.337395, 0.490178, 1.52146, 2.0944,
            ],
            vec![
                -0.0032, 0.00179, 0.00411, 0.0041, 0.00212, -0.001, -0.0031, -0.005227, -0.005435,
                -0.005574, -0.005435, -0.00525,
            ],
        )
        .unwrap()
    }

    #[test]
    fn simm_spline_interpolates_and_is_twice_continuously_differentiable() {
        let s = knee_spline();
        for (&x, &y) in s.knots().x().iter().zip(s.knots().y()) {
            assert!((s.evaluate(x).value - y).abs() < 1e-15);
        }
        // C² at interior knots: left and right limits agree.
        let x = s.knots().x();
        for &x in &x[1..x.len() - 1] {
            let l = s.evaluate(x - 1e-9);
            let r = s.evaluate(x + 1e-9);
            assert!((l.first - r.first).abs() < 1e-7);
            assert!((l.second - r.second).abs() < 1e-6);
        }
        let f = Function::SimmSpline(Box::new(s));
        check_derivatives(&f, &[-2.0, -1.2, -0.5, 0.0, 0.3, 1.0, 2.0]);
    }

    #[test]
    fn simm_spline_reproduces_cubics_with_four_or_more_points() {
        // The FMM end conditions are exact for cubics: the spline of a cubic is the cubic.
        let p = |x: f64| 0.5 * x * x * x - x * x + 0.25 * x - 2.0;
        let x = vec![-1.0, -0.3, 0.2, 0.9, 1.5, 2.2];
        let y = x.iter().map(|&t| p(t)).collect();
        let s = CubicSpline::new(x, y).unwrap();
        for t in [-0.9, -0.1, 0.5, 1.2, 2.0] {
            let v = s.evaluate(t);
            assert!((v.value - p(t)).abs() < 1e-12, "{t}");
            assert!((v.first - (1.5 * t * t - 2.0 * t + 0.25)).abs() < 1e-11);
            assert!((v.second - (3.0 * t - 2.0)).abs() < 1e-10);
        }
    }

    #[test]
    fn simm_spline_special_cases() {
        // Two points: a line, extrapolated with the same slope.
        let s = CubicSpline::new(vec![-2.0944, 0.1745], vec![0.0014, 0.0014]).unwrap();
        assert_eq!(s.evaluate(-3.0).value, 0.0014);
        assert_eq!(s.evaluate(0.0).value, 0.0014);
        let s = CubicSpline::new(vec![0.0, 2.0], vec![1.0, 5.0]).unwrap();
        assert!((s.evaluate(0.5).value - 2.0).abs() < 1e-15);
        assert!((s.evaluate(3.0).value - 7.0).abs() < 1e-15);
        assert_eq!(s.evaluate(3.0).first, 2.0);
        // Outside the knots: linear extrapolation with zero second derivative.
        let k = knee_spline();
        let end = k.evaluate(2.0944);
        let out = k.evaluate(2.2);
        assert!((out.value - (end.value + 0.1056 * end.first)).abs() < 1e-15);
        assert_eq!(out.second, 0.0);
        // Three points interpolate.
        let s = CubicSpline::new(vec![0.0, 1.0, 3.0], vec![0.0, 1.0, 0.0]).unwrap();
        assert!((s.evaluate(1.0).value - 1.0).abs() < 1e-15);
        check_derivatives(&Function::SimmSpline(Box::new(s)), &[0.3, 1.5, 2.7]);
    }

    #[test]
    fn bad_knots_are_rejected() {
        assert!(matches!(
            CubicSpline::new(vec![0.0, 0.0, 1.0], vec![0.0; 3]),
            Err(FunctionError::NotIncreasing { index: 1, .. })
        ));
        assert!(matches!(
            CubicSpline::new(vec![0.0], vec![0.0]),
            Err(FunctionError::TooFewPoints { count: 1 })
        ));
        assert!(matches!(
            PiecewiseLinear::new(vec![0.0, 1.0], vec![0.0]),
            Err(FunctionError::LengthMismatch { x: 2, y: 1 })
        ));
    }

    #[test]
    fn piecewise_linear_and_polynomial() {
        let p = PiecewiseLinear::new(vec![0.0, 1.0, 3.0], vec![0.0, 2.0, 1.0]).unwrap();
        let f = Function::PiecewiseLinear(Box::new(p));
        assert_eq!(f.evaluate(0.5).value, 1.0);
        assert_eq!(f.evaluate(2.0).first, -0.5);
        assert_eq!(f.evaluate(-1.0).value, -2.0);
        assert_eq!(f.evaluate(4.0).value, 0.5);
        let q = Function::Polynomial {
            coefficients: vec![2.0, -1.0, 0.5, 3.0],
        };
        let x: f64 = 0.7;
        let v = q.evaluate(x);
        assert!((v.value - (2.0 * x.powi(3) - x * x + 0.5 * x + 3.0)).abs() < 1e-14);
        assert!((v.first - (6.0 * x * x - 2.0 * x + 0.5)).abs() < 1e-14);
        assert!((v.second - (12.0 * x - 2.0)).abs() < 1e-14);
    }
}
