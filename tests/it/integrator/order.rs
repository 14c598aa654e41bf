//! Convergence order of the fixed-step formulas and tolerance proportionality of adaptive
//! DOPRI5, on problems with closed-form solutions.

use recruit::replay::integrator::{Dopri5, Dopri5Settings, FixedMethod, FixedStep, Span};

/// Least-squares slope of `ln e` against `ln x`.
fn slope(x: &[f64], e: &[f64]) -> f64 {
    let lx: Vec<f64> = x.iter().map(|v| v.ln()).collect();
    let le: Vec<f64> = e.iter().map(|v| v.ln()).collect();
    let n = lx.len() as f64;
    let mx = lx.iter().sum::<f64>() / n;
    let me = le.iter().sum::<f64>() / n;
    let sxy: f64 = lx.iter().zip(&le).map(|(a, b)| (a - mx) * (b - me)).sum();
    let sxx: f64 = lx.iter().map(|a| (a - mx).powi(2)).sum();
    sxy / sxx
}

type Problem = (
    &'static str,
    fn(f64, &[f64], &mut [f64]),
    Vec<f64>,
    f64,
    fn(f64) -> Vec<f64>,
);

fn problems() -> Vec<Problem> {
    vec![
        // y' = λy, λ = −0.7: y = e^{λt}.
        (
            "exponential",
            |_t, y, d| d[0] = -0.7 * y[0],
            vec![1.0],
            4.0,
            |t| vec![(-0.7 * t).exp()],
        ),
        // Harmonic oscillator x'' = −ω² x, ω = 2: x = cos 2t, v = −2 sin 2t.
        (
            "harmonic",
            |_t, y, d| {
                d[0] = y[1];
                d[1] = -4.0 * y[0];
            },
            vec![1.0, 0.0],
            5.0,
            |t| vec![(2.0 * t).cos(), -2.0 * (2.0 * t).sin()],
        ),
        // Non-autonomous, nonlinear in t: y' = y cos t, y = e^{sin t}. (Ends at t = 3: at t = 6
        // the RK4 end-point error changes sign between h = 6/16 and 6/32, so its leading term
        // nearly cancels there and the fitted slope is meaningless.)
        (
            "exp-sin",
            |t, y, d| d[0] = y[0] * t.cos(),
            vec![1.0],
            3.0,
            |t| vec![t.sin().exp()],
        ),
        // Logistic y' = y(1 − y), y0 = 0.1: y = 1/(1 + 9 e^{−t}).
        (
            "logistic",
            |_t, y, d| d[0] = y[0] * (1.0 - y[0]),
            vec![0.1],
            8.0,
            |t| vec![1.0 / (1.0 + 9.0 * (-t).exp())],
        ),
    ]
}

fn max_err(a: &[f64], b: &[f64]) -> f64 {
    a.iter()
        .zip(b)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max)
}

#[test]
fn fixed_step_orders() {
    for method in [FixedMethod::Rk4, FixedMethod::Dopri5] {
        for (name, mut f, y0, t_end, exact) in problems() {
            let mut hs = Vec::new();
            let mut errs = Vec::new();
            let mut integ = FixedStep::new(method, y0.len());
            for steps in [16usize, 32, 64, 128] {
                let mut y = y0.clone();
                let stats = integ
                    .integrate(&mut f, Span::new(0.0, t_end), &mut y, steps)
                    .unwrap();
                let per_step = if method == FixedMethod::Rk4 { 4 } else { 6 };
                assert_eq!(stats.evaluations, per_step * steps);
                assert_eq!(stats.accepted, steps);
                hs.push(t_end / steps as f64);
                errs.push(max_err(&y, &exact(t_end)));
            }
            let p = slope(&hs, &errs);
            println!(
                "{method:?} {name}: errors {}, fitted order {p:.3}",
                errs.iter()
                    .map(|e| format!("{e:.2e}"))
                    .collect::<Vec<_>>()
                    .join(" ")
            );
            let order = method.order() as f64;
            assert!(
                (p - order).abs() < 0.35,
                "{method:?} on {name}: fitted order {p:.3}, expected {order} (errors {errs:?})"
            );
            assert!(
                errs.last().unwrap() > &1e-13,
                "{name}: errors reach round-off, test useless"
            );
        }
    }
}

#[test]
fn adaptive_error_proportional_to_tolerance() {
    for (name, mut f, y0, t_end, exact) in problems() {
        let tols = [1e-4, 1e-6, 1e-8, 1e-10];
        let mut errs = Vec::new();
        let mut steps = Vec::new();
        for &tol in &tols {
            let mut integ =
                Dopri5::new(y0.len(), Dopri5Settings::with_tolerances(tol, tol)).unwrap();
            let mut y = y0.clone();
            let out = integ.solve(&mut f, Span::new(0.0, t_end), &mut y).unwrap();
            assert_eq!(out.t, t_end);
            // FSAL: one evaluation at t0, one in the starting-step estimate, six per attempt.
            assert_eq!(out.stats.evaluations, 2 + 6 * out.stats.steps());
            let e = max_err(&y, &exact(t_end));
            errs.push(e);
            steps.push(out.stats.accepted);
            // The global error stays within a modest factor of the tolerance.
            assert!(
                e < 30.0 * tol,
                "{name}: tol {tol:e}: global error {e:e} is more than 30× the tolerance"
            );
        }
        let p = slope(&tols, &errs);
        println!(
            "dopri5 {name}: errors {}, steps {steps:?}, slope {p:.3}",
            errs.iter()
                .map(|e| format!("{e:.2e}"))
                .collect::<Vec<_>>()
                .join(" ")
        );
        assert!(
            p > 0.75 && p < 1.25,
            "{name}: error ∝ tol^{p:.3}, expected close to 1 (errors {errs:?})"
        );
        // Steps grow like tol^(−1/5): 100× tighter → about 2.5× more steps.
        for w in steps.windows(2) {
            let r = w[1] as f64 / w[0] as f64;
            assert!(r > 1.5 && r < 4.0, "{name}: step counts {steps:?}");
        }
    }
}
