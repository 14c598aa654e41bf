//! RODAS4 against closed forms: accuracy and convergence under tolerance, its dense output,
//! stiff stability, and the step counts against Dormand–Prince on a stiff problem.

use recruit::replay::integrator::{
    Dopri5, Dopri5Settings, Rodas4, Rodas4Settings, RodasStepView, Span, StepControl,
};

/// Prothero–Robinson: y' = λ(y − φ(t)) + φ'(t), φ = sin t, exact y = sin t for y(0) = 0 —
/// stiff for large |λ|, non-autonomous (exercises the ∂f/∂t terms).
fn prothero(lambda: f64) -> impl FnMut(f64, &[f64], &mut [f64]) {
    move |t, y, d| d[0] = lambda * (y[0] - t.sin()) + t.cos()
}

#[test]
fn accurate_on_a_non_autonomous_problem_and_convergent_in_tolerance() {
    let mut errs = Vec::new();
    for tol in [1e-4, 1e-6, 1e-8, 1e-10] {
        // a mildly stiff and a very stiff case, plus an oscillator with known solution
        let mut r = Rodas4::new(2, Rodas4Settings::with_tolerances(tol, tol)).unwrap();
        let mut y = [1.0, 0.0];
        let mut osc = |t: f64, y: &[f64], d: &mut [f64]| {
            d[0] = y[1];
            d[1] = -y[0] + 0.0 * t;
        };
        r.integrate(&mut osc, Span::new(0.0, 10.0), &mut y, None)
            .unwrap();
        let e = ((y[0] - 10f64.cos()).powi(2) + (y[1] + 10f64.sin()).powi(2)).sqrt();
        errs.push(e);
        assert!(e < 200.0 * tol, "tol {tol}: error {e}");
    }
    assert!(errs[3] < errs[0] * 1e-4, "{errs:?}");
    let mut steps = Vec::new();
    for lambda in [-10.0, -1e6] {
        let mut r = Rodas4::new(1, Rodas4Settings::with_tolerances(1e-8, 1e-10)).unwrap();
        let mut y = [0.0];
        let out = r
            .integrate(&mut prothero(lambda), Span::new(0.0, 5.0), &mut y, None)
            .unwrap();
        assert!((y[0] - 5f64.sin()).abs() < 1e-7, "λ {lambda}: {}", y[0]);
        steps.push(out.stats.steps.steps());
    }
    // stiffness does not cost steps: λ = −10⁶ takes no more than λ = −10
    assert!(steps[1] <= steps[0], "{steps:?}");
}

#[test]
fn dense_output_is_third_order() {
    // y' = y, one step of length h from y = 1: the interpolant's midpoint error scales like h⁴.
    let mut errs = Vec::new();
    for h in [0.2, 0.1, 0.05] {
        let mut r = Rodas4::new(
            1,
            Rodas4Settings {
                h_init: Some(h),
                h_max: Some(h),
                ..Rodas4Settings::with_tolerances(1.0, 1.0)
            },
        )
        .unwrap();
        let mut y = [1.0];
        let mut mid = f64::NAN;
        let mut hook = |v: &RodasStepView<'_>| {
            if v.t_prev == 0.0 {
                mid = v.dense.eval_component(0.5 * h, 0);
            }
            StepControl::Continue
        };
        let mut f = |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0];
        r.integrate(&mut f, Span::new(0.0, h), &mut y, Some(&mut hook))
            .unwrap();
        errs.push((mid - (0.5 * h).exp()).abs());
    }
    let order1 = (errs[0] / errs[1]).log2();
    let order2 = (errs[1] / errs[2]).log2();
    assert!(order1 > 3.6 && order2 > 3.6, "{errs:?} {order1} {order2}");
}

#[test]
fn far_fewer_steps_than_dopri5_on_a_stiff_problem() {
    let mut r = Rodas4::new(1, Rodas4Settings::with_tolerances(1e-6, 1e-9)).unwrap();
    let mut y = [0.0];
    let ro = r
        .integrate(&mut prothero(-1e4), Span::new(0.0, 2.0), &mut y, None)
        .unwrap();
    let mut d = Dopri5::new(1, Dopri5Settings::with_tolerances(1e-6, 1e-9)).unwrap();
    let mut y2 = [0.0];
    let dout = d
        .solve(&mut prothero(-1e4), Span::new(0.0, 2.0), &mut y2)
        .unwrap();
    assert!((y[0] - 2f64.sin()).abs() < 1e-5 && (y2[0] - 2f64.sin()).abs() < 1e-5);
    assert!(
        dout.stats.steps() > 20 * ro.stats.steps.steps(),
        "dopri5 {:?} rodas4 {:?}",
        dout.stats,
        ro.stats
    );
}
