//! Exact delays through the dense-output history: `ẋ = −k·x(t − τ)` with `x = 1` for `t ≤ 0`.

use std::cell::RefCell;

use recruit::replay::integrator::{DelayIntegrator, DenseHistory, Dopri5Settings, Span, StepView};

/// The method-of-steps solution: on `[(n − 1)τ, nτ]`,
/// `x(t) = Σ_{j=0}^{n} (−k)^j·(t − (j − 1)τ)^j / j!`.
fn method_of_steps(k: f64, tau: f64, t: f64) -> f64 {
    let n = (t / tau).floor() as usize + 1;
    let mut sum = 0.0;
    let mut fact = 1.0;
    for j in 0..=n {
        if j > 0 {
            fact *= j as f64;
        }
        let arg = t - (j as f64 - 1.0) * tau;
        if arg <= 0.0 {
            break;
        }
        sum += (-k).powi(j as i32) * arg.powi(j as i32) / fact;
    }
    sum
}

/// Integrates the delay equation and returns `(t, x)` at every accepted step's end plus the
/// dense output at `samples`.
fn run(k: f64, tau: f64, t_end: f64, rtol: f64, samples: &[f64]) -> (Vec<(f64, f64)>, Vec<f64>) {
    let history = RefCell::new(DenseHistory::new(0.0, &[1.0], tau));
    let mut integ = DelayIntegrator::new(
        1,
        Dopri5Settings::with_tolerances(rtol, rtol * 1e-2),
        &[tau],
    )
    .unwrap();
    let mut steps = Vec::new();
    let mut dense = vec![f64::NAN; samples.len()];
    let mut next = 0;
    let mut hook = |v: &StepView<'_>| {
        steps.push((v.t, v.y[0]));
        while next < samples.len() && samples[next] <= v.t {
            dense[next] = v.dense.eval_component(samples[next], 0);
            next += 1;
        }
        recruit::replay::integrator::StepControl::Continue
    };
    let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
        dx[0] = -k * history.borrow().eval_component(t - tau, 0);
    };
    let mut x = [1.0];
    integ
        .integrate(
            &mut sys,
            Span::new(0.0, t_end),
            &mut x,
            &history,
            Some(&mut hook),
        )
        .unwrap();
    (steps, dense)
}

#[test]
fn delayed_decay_matches_the_method_of_steps() {
    let (k, tau) = (1.3, 0.37);
    let samples: Vec<f64> = (1..=997).map(|i| i as f64 * 0.005_017).collect();
    let (steps, dense) = run(k, tau, 5.0, 1e-10, &samples);
    let mut max_err = 0.0f64;
    for &(t, x) in &steps {
        max_err = max_err.max((x - method_of_steps(k, tau, t)).abs());
    }
    for (&t, &x) in samples.iter().zip(&dense) {
        max_err = max_err.max((x - method_of_steps(k, tau, t)).abs());
    }
    assert!(max_err < 1e-8, "max error {max_err:e}");
    // The history's derivative is the delayed right-hand side: ẋ(t) = −k·x(t − τ).
    let history = RefCell::new(DenseHistory::new(0.0, &[1.0], 10.0));
    let mut integ =
        DelayIntegrator::new(1, Dopri5Settings::with_tolerances(1e-10, 1e-12), &[tau]).unwrap();
    let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
        dx[0] = -k * history.borrow().eval_component(t - tau, 0);
    };
    integ
        .integrate(&mut sys, Span::new(0.0, 3.0), &mut [1.0], &history, None)
        .unwrap();
    let mut max_der_err = 0.0f64;
    for &t in samples.iter().filter(|&&t| t < 3.0) {
        let d = history.borrow().derivative_component(t, 0);
        max_der_err = max_der_err.max((d + k * method_of_steps(k, tau, t - tau)).abs());
    }
    assert!(max_der_err < 1e-6, "derivative error {max_der_err:e}");
    // τ is no multiple of the steps taken: the steps are adaptive and shorter than τ.
    let h_max = steps
        .windows(2)
        .map(|w| w[1].0 - w[0].0)
        .fold(0.0f64, f64::max);
    assert!(h_max < tau, "{h_max}");
    // The check has teeth: the solution changes sign and is far from the delay-free e^{−kt}.
    let x5 = steps.last().unwrap().1;
    assert!((x5 - (-k * 5.0f64).exp()).abs() > 1e-3, "{x5}");
}

/// `λ = −k·e^{−λτ}`: stable for `kτ < π/2`, growing above, and at `kτ = π/2` a sustained
/// oscillation at `ω = k`.
#[test]
fn delayed_decay_loses_stability_at_k_tau_half_pi() {
    let k = 2.0;
    let boundary = std::f64::consts::FRAC_PI_2 / k;
    let grid: Vec<f64> = (1..=12_000).map(|i| i as f64 * 0.01).collect();
    let envelope = |tau: f64| {
        let (_, x) = run(k, tau, 120.0, 1e-9, &grid);
        let amp = |a: f64, b: f64| {
            grid.iter()
                .zip(&x)
                .filter(|(t, _)| **t >= a && **t <= b)
                .map(|(_, x)| x.abs())
                .fold(0.0f64, f64::max)
        };
        (amp(40.0, 60.0), amp(100.0, 120.0), x)
    };
    let (early, late, _) = envelope(0.97 * boundary);
    assert!(
        late < 0.5 * early,
        "kτ = 0.97·π/2 must decay: {early} → {late}"
    );
    let (early, late, _) = envelope(1.03 * boundary);
    assert!(
        late > 2.0 * early,
        "kτ = 1.03·π/2 must grow: {early} → {late}"
    );
    let (early, late, x) = envelope(boundary);
    assert!(
        (late / early - 1.0).abs() < 0.05,
        "kτ = π/2 must neither grow nor decay: {early} → {late}"
    );
    // Frequency from the zero crossings of the dense output after t = 20 s.
    let crossings: Vec<f64> = (1..grid.len())
        .filter(|&i| grid[i - 1] > 20.0 && (x[i - 1] > 0.0) != (x[i] > 0.0))
        .map(|i| grid[i - 1] - x[i - 1] * (grid[i] - grid[i - 1]) / (x[i] - x[i - 1]))
        .collect();
    let half_periods = (crossings.len() - 1) as f64;
    let omega = std::f64::consts::PI * half_periods / (crossings.last().unwrap() - crossings[0]);
    assert!((omega / k - 1.0).abs() < 0.01, "ω = {omega}, k = {k}");
}

/// After a first run has grown the history's ring, runs of any length allocate the same
/// (constant) amount: nothing per step.
#[test]
fn delay_history_does_not_allocate_per_step() {
    let (k, tau) = (1.3, 0.37);
    let history = RefCell::new(DenseHistory::new(0.0, &[1.0], tau));
    let mut integ =
        DelayIntegrator::new(1, Dopri5Settings::with_tolerances(1e-10, 1e-12), &[tau]).unwrap();
    let mut run = |t_end: f64| {
        history.borrow_mut().reset(0.0, &[1.0]);
        let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
            dx[0] = -k * history.borrow().eval_component(t - tau, 0);
        };
        let before = crate::common::alloc::allocations();
        let out = integ
            .integrate(&mut sys, Span::new(0.0, t_end), &mut [1.0], &history, None)
            .unwrap();
        (
            crate::common::alloc::allocations() - before,
            out.stats.accepted,
        )
    };
    run(20.0);
    let (short, short_steps) = run(5.0);
    let (long, long_steps) = run(20.0);
    assert!(
        long_steps >= short_steps + 30,
        "{short_steps} vs {long_steps} steps"
    );
    assert_eq!(
        short, long,
        "allocations: {short} for {short_steps} steps, {long} for {long_steps}"
    );
}

/// The same delay equation through RODAS4's method of steps (the implicit integrator of the
/// muscle-driven replay): its 3rd-order dense output feeds the delayed argument.
#[test]
fn delayed_decay_through_rodas4_matches_the_method_of_steps() {
    use recruit::replay::integrator::{DelayRodas4, Rodas4Settings, RodasStepView, StepControl};
    let (k, tau) = (1.3, 0.37);
    let samples: Vec<f64> = (1..=997).map(|i| i as f64 * 0.005_017).collect();
    let history = RefCell::new(DenseHistory::new(0.0, &[1.0], tau));
    let mut integ =
        DelayRodas4::new(1, Rodas4Settings::with_tolerances(1e-10, 1e-12), &[tau]).unwrap();
    let mut steps = Vec::new();
    let mut dense = vec![f64::NAN; samples.len()];
    let mut next = 0;
    let mut hook = |v: &RodasStepView<'_>| {
        steps.push((v.t, v.y[0]));
        while next < samples.len() && samples[next] <= v.t {
            dense[next] = v.dense.eval_component(samples[next], 0);
            next += 1;
        }
        StepControl::Continue
    };
    let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
        dx[0] = -k * history.borrow().eval_component(t - tau, 0);
    };
    let out = integ
        .integrate(
            &mut sys,
            Span::new(0.0, 5.0),
            &mut [1.0],
            &history,
            Some(&mut hook),
        )
        .unwrap();
    assert!((out.t - 5.0).abs() < 1e-12);
    let mut max_err = 0.0f64;
    for &(t, x) in &steps {
        max_err = max_err.max((x - method_of_steps(k, tau, t)).abs());
    }
    for (&t, &x) in samples.iter().zip(&dense) {
        max_err = max_err.max((x - method_of_steps(k, tau, t)).abs());
    }
    assert!(max_err < 1e-8, "max error {max_err:e}");
    let h_max = steps
        .windows(2)
        .map(|w| w[1].0 - w[0].0)
        .fold(0.0f64, f64::max);
    assert!(h_max < tau, "{h_max}");
    let x5 = steps.last().unwrap().1;
    assert!((x5 - (-k * 5.0f64).exp()).abs() > 1e-3, "{x5}");
}

/// Stability boundary through RODAS4: decay below `kτ = π/2`, growth above, oscillation at
/// `ω = k` on it.
#[test]
fn rodas4_delay_loses_stability_at_k_tau_half_pi() {
    use recruit::replay::integrator::{DelayRodas4, Rodas4Settings, RodasStepView, StepControl};
    let k = 2.0;
    let boundary = std::f64::consts::FRAC_PI_2 / k;
    let grid: Vec<f64> = (1..=12_000).map(|i| i as f64 * 0.01).collect();
    let run = |tau: f64| {
        let history = RefCell::new(DenseHistory::new(0.0, &[1.0], tau));
        let mut integ =
            DelayRodas4::new(1, Rodas4Settings::with_tolerances(1e-9, 1e-11), &[tau]).unwrap();
        let mut x = vec![f64::NAN; grid.len()];
        let mut next = 0;
        let mut hook = |v: &RodasStepView<'_>| {
            while next < grid.len() && grid[next] <= v.t {
                x[next] = v.dense.eval_component(grid[next], 0);
                next += 1;
            }
            StepControl::Continue
        };
        let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
            dx[0] = -k * history.borrow().eval_component(t - tau, 0);
        };
        integ
            .integrate(
                &mut sys,
                Span::new(0.0, 120.0),
                &mut [1.0],
                &history,
                Some(&mut hook),
            )
            .unwrap();
        x
    };
    let amp = |x: &[f64], a: f64, b: f64| {
        grid.iter()
            .zip(x)
            .filter(|(t, _)| **t >= a && **t <= b)
            .map(|(_, x)| x.abs())
            .fold(0.0f64, f64::max)
    };
    let x = run(0.97 * boundary);
    assert!(amp(&x, 100.0, 120.0) < 0.5 * amp(&x, 40.0, 60.0));
    let x = run(1.03 * boundary);
    assert!(amp(&x, 100.0, 120.0) > 2.0 * amp(&x, 40.0, 60.0));
    let x = run(boundary);
    let (early, late) = (amp(&x, 40.0, 60.0), amp(&x, 100.0, 120.0));
    assert!((late / early - 1.0).abs() < 0.05, "{early} → {late}");
    let crossings: Vec<f64> = (1..grid.len())
        .filter(|&i| grid[i - 1] > 20.0 && (x[i - 1] > 0.0) != (x[i] > 0.0))
        .map(|i| grid[i - 1] - x[i - 1] * (grid[i] - grid[i - 1]) / (x[i] - x[i - 1]))
        .collect();
    let omega = std::f64::consts::PI * (crossings.len() - 1) as f64
        / (crossings.last().unwrap() - crossings[0]);
    assert!((omega / k - 1.0).abs() < 0.01, "ω = {omega}, k = {k}");
}
