//! Dense output, event location, the step hook, rejected-step counting and error handling of
//! the adaptive DOPRI5.

use recruit::replay::integrator::{
    Direction, Dopri5, Dopri5Settings, Event, Fallible, FixedMethod, FixedStep, IntegratorError,
    Span, StepControl, StepView, StopReason, Tolerance,
};
use std::f64::consts::PI;

/// x'' = −x with x(0) = 1, x'(0) = 0: x = cos t.
fn oscillator(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = -y[0];
}

#[test]
fn dense_output_matches_closed_form_inside_steps() {
    for tol in [1e-5, 1e-8, 1e-11] {
        let mut integ = Dopri5::new(2, Dopri5Settings::with_tolerances(tol, tol)).unwrap();
        let mut y = vec![1.0, 0.0];
        let mut max_dense = 0.0f64;
        let mut max_grid = 0.0f64;
        let mut samples = 0usize;
        let mut buf = [0.0; 2];
        let mut hook = |v: &StepView<'_>| {
            max_grid = max_grid.max((v.y[0] - v.t.cos()).abs());
            // Ten interior points of every step, and the two ends.
            for j in 0..=10 {
                let t = v.t_prev + (v.t - v.t_prev) * j as f64 / 10.0;
                v.dense.eval(t, &mut buf);
                let e = (buf[0] - t.cos()).abs().max((buf[1] + t.sin()).abs());
                max_dense = max_dense.max(e);
                assert_eq!(v.dense.eval_component(t, 0), buf[0]);
                samples += 1;
            }
            StepControl::Continue
        };
        let span = Span::new(0.0, 10.0);
        let out = integ
            .integrate(&mut oscillator, span, &mut y, &mut [], Some(&mut hook))
            .unwrap();
        println!(
            "tol {tol:e}: {} steps, grid error {max_grid:.2e}, dense error {max_dense:.2e} ({samples} samples)",
            out.stats.accepted
        );
        assert_eq!(samples, 11 * out.stats.accepted);
        // The continuous extension is of order 4, one less than the solution: its error inside
        // a step is of the size of the local error, so it stays within a small multiple of the
        // error at the grid points (and of the tolerance).
        assert!(
            max_dense < 3.0 * max_grid.max(tol),
            "dense {max_dense:e} vs grid {max_grid:e}"
        );
        assert!(max_dense < 30.0 * tol);
    }
}

#[test]
fn dense_output_is_exact_at_step_ends() {
    let mut integ = Dopri5::new(2, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0, 0.0];
    let mut prev = [1.0, 0.0];
    let mut buf = [0.0; 2];
    let mut hook = |v: &StepView<'_>| {
        v.dense.eval(v.t_prev, &mut buf);
        assert_eq!(
            &buf[..],
            &prev[..],
            "dense output at t_prev is the previous state"
        );
        v.dense.eval(v.t, &mut buf);
        for (b, y) in buf.iter().zip(v.y) {
            assert!((b - y).abs() <= 1e-15 * (1.0 + y.abs()));
        }
        prev.copy_from_slice(v.y);
        StepControl::Continue
    };
    let span = Span::new(0.0, 3.0);
    integ
        .integrate(&mut oscillator, span, &mut y, &mut [], Some(&mut hook))
        .unwrap();
}

#[test]
fn first_zero_of_cos_located_to_1e_10() {
    let settings = Dopri5Settings::with_tolerances(1e-12, 1e-12);
    let mut integ = Dopri5::new(2, settings).unwrap();
    let mut y = vec![1.0, 0.0];
    let mut events = [Event::new(|_t, y: &[f64]| y[0]).terminal()];
    let span = Span::new(0.0, 10.0);
    let out = integ
        .integrate(&mut oscillator, span, &mut y, &mut events, None)
        .unwrap();
    assert_eq!(out.stop, StopReason::TerminalEvent { index: 0 });
    assert_eq!(out.events.len(), 1);
    println!("event at {:.17}, error {:.2e}", out.t, out.t - PI / 2.0);
    assert!((out.t - PI / 2.0).abs() < 1e-10, "t = {}", out.t);
    assert_eq!(out.events[0].t, out.t);
    // The returned state is the dense output at the event.
    assert!(
        y[0].abs() < 1e-10 && (y[1] + 1.0).abs() < 1e-10,
        "y = {y:?}"
    );
    assert_eq!(out.events[0].y, y);
}

#[test]
fn non_terminal_events_with_direction() {
    let settings = Dopri5Settings::with_tolerances(1e-10, 1e-10);
    let mut integ = Dopri5::new(2, settings).unwrap();
    let mut y = vec![1.0, 0.0];
    // Zeros of cos t in (0, 10): π/2, 3π/2, 5π/2 (falling at π/2 and 5π/2).
    let mut events = [
        Event::new(|_t, y: &[f64]| y[0]),
        Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Falling),
        Event::new(|_t, y: &[f64]| y[0]).direction(Direction::Rising),
        // A time event: t = 4.
        Event::new(|t, _y: &[f64]| t - 4.0),
    ];
    let span = Span::new(0.0, 10.0);
    let out = integ
        .integrate(&mut oscillator, span, &mut y, &mut events, None)
        .unwrap();
    assert_eq!(out.stop, StopReason::Completed);
    assert_eq!(out.t, 10.0);
    let times = |i: usize| -> Vec<f64> {
        out.events
            .iter()
            .filter(|e| e.index == i)
            .map(|e| e.t)
            .collect()
    };
    let close = |got: Vec<f64>, want: &[f64]| {
        assert_eq!(got.len(), want.len(), "{got:?} vs {want:?}");
        for (g, w) in got.iter().zip(want) {
            assert!((g - w).abs() < 1e-8, "{got:?} vs {want:?}");
        }
    };
    close(times(0), &[PI / 2.0, 1.5 * PI, 2.5 * PI]);
    close(times(1), &[PI / 2.0, 2.5 * PI]);
    close(times(2), &[1.5 * PI]);
    close(times(3), &[4.0]);
    // Time order overall.
    assert!(out.events.windows(2).all(|w| w[0].t <= w[1].t));
}

#[test]
fn terminal_event_keeps_earlier_events_and_drops_later_ones() {
    // A divergence bound: y' = y from 1; stop when y > 100 (t = ln 100), and a non-terminal
    // event at y = 10 (t = ln 10), both very likely within one long step at loose tolerance.
    let settings = Dopri5Settings::with_tolerances(1e-3, 1e-6);
    let mut integ = Dopri5::new(1, settings).unwrap();
    let mut y = vec![1.0];
    let mut events = [
        Event::new(|_t, y: &[f64]| y[0] - 1000.0),
        Event::new(|_t, y: &[f64]| y[0] - 100.0).terminal(),
        Event::new(|_t, y: &[f64]| y[0] - 10.0),
    ];
    let out = integ
        .integrate(
            &mut |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0],
            Span::new(0.0, 20.0),
            &mut y,
            &mut events,
            None,
        )
        .unwrap();
    assert_eq!(out.stop, StopReason::TerminalEvent { index: 1 });
    let idx: Vec<usize> = out.events.iter().map(|e| e.index).collect();
    assert_eq!(idx, vec![2, 1]);
    assert!((out.t - 100f64.ln()).abs() < 1e-2);
    assert!(
        (y[0] - 100.0).abs() < 1e-9,
        "state on the event surface: {}",
        y[0]
    );
}

#[test]
fn hook_can_stop_and_sees_every_step() {
    let mut integ = Dopri5::new(2, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0, 0.0];
    let mut calls = 0;
    let mut last_t = 0.0;
    let mut hook = |v: &StepView<'_>| {
        calls += 1;
        assert!(v.t > v.t_prev && v.t_prev == last_t);
        assert_eq!(v.stats.accepted, calls);
        last_t = v.t;
        if v.t > 2.0 {
            StepControl::Stop
        } else {
            StepControl::Continue
        }
    };
    let span = Span::new(0.0, 10.0);
    let out = integ
        .integrate(&mut oscillator, span, &mut y, &mut [], Some(&mut hook))
        .unwrap();
    assert_eq!(out.stop, StopReason::Hook);
    assert!(out.t > 2.0 && out.t < 10.0);
    assert_eq!(calls, out.stats.accepted);
    assert!((y[0] - out.t.cos()).abs() < 1e-5);
}

#[test]
fn rejected_steps_are_counted_on_a_stiff_problem() {
    // y' = −λ (y − cos t), λ = 500 (Hairer & Wanner's test equation, stiffer): after the
    // transient the explicit method runs at its stability limit |hλ| ≈ 3.3, where the classical
    // controller (β = 0) oscillates between accepted and rejected steps; Lund's PI
    // stabilisation (β = 0.04, the default) is designed to remove most of those rejections.
    let lambda = 500.0;
    let run = |beta: f64| {
        let s = Dopri5Settings {
            beta,
            ..Dopri5Settings::with_tolerances(1e-3, 1e-5)
        };
        let mut integ = Dopri5::new(1, s).unwrap();
        let mut y = vec![0.0];
        let out = integ
            .solve(
                &mut |t: f64, y: &[f64], d: &mut [f64]| d[0] = -lambda * (y[0] - t.cos()),
                Span::new(0.0, 10.0),
                &mut y,
            )
            .unwrap();
        // Closed form: y = λ/(λ² + 1) (λ cos t + sin t) − λ²/(λ² + 1) e^{−λt}.
        let exact = lambda / (lambda * lambda + 1.0) * (lambda * 10f64.cos() + 10f64.sin());
        assert!((y[0] - exact).abs() < 1e-3, "{} vs {exact}", y[0]);
        assert_eq!(out.stats.evaluations, 2 + 6 * out.stats.steps());
        out.stats
    };
    let classical = run(0.0);
    let pi = run(0.04);
    println!("beta 0: {classical:?}; beta 0.04: {pi:?}");
    assert!(classical.rejected > 50, "{classical:?}");
    assert!(
        pi.rejected < classical.rejected / 10,
        "{pi:?} vs {classical:?}"
    );
    // Step count set by stability, not accuracy: about T·λ/3.3.
    let stability_steps = 10.0 * lambda / 3.3;
    for s in [classical, pi] {
        let r = s.accepted as f64 / stability_steps;
        assert!(r > 0.9 && r < 1.2, "{s:?}: {r}");
    }
}

#[test]
fn reuse_gives_identical_results() {
    let mut integ = Dopri5::new(2, Dopri5Settings::default()).unwrap();
    let mut a = vec![1.0, 0.0];
    let mut b = vec![1.0, 0.0];
    let s1 = integ
        .solve(&mut oscillator, Span::new(0.0, 5.0), &mut a)
        .unwrap();
    let s2 = integ
        .solve(&mut oscillator, Span::new(0.0, 5.0), &mut b)
        .unwrap();
    assert_eq!(a, b);
    assert_eq!(s1.stats, s2.stats);
}

#[test]
fn settings_are_validated() {
    let bad = |s: Dopri5Settings, field: &str| match Dopri5::new(2, s) {
        Err(IntegratorError::InvalidSetting { field: f, .. }) => assert_eq!(f, field),
        other => panic!("expected InvalidSetting({field}), got {:?}", other.err()),
    };
    let d = Dopri5Settings::default;
    bad(
        Dopri5Settings {
            rtol: 0.0.into(),
            ..d()
        },
        "rtol",
    );
    bad(
        Dopri5Settings {
            rtol: (-1e-6).into(),
            ..d()
        },
        "rtol",
    );
    bad(
        Dopri5Settings {
            rtol: f64::NAN.into(),
            ..d()
        },
        "rtol",
    );
    bad(
        Dopri5Settings {
            atol: (-1.0).into(),
            ..d()
        },
        "atol",
    );
    bad(
        Dopri5Settings {
            atol: f64::NAN.into(),
            ..d()
        },
        "atol",
    );
    bad(
        Dopri5Settings {
            atol: Tolerance::PerComponent(vec![1e-9, f64::INFINITY]),
            ..d()
        },
        "atol",
    );
    bad(
        Dopri5Settings {
            h_init: Some(0.0),
            ..d()
        },
        "h_init",
    );
    bad(
        Dopri5Settings {
            h_max: Some(-1.0),
            ..d()
        },
        "h_max",
    );
    bad(
        Dopri5Settings {
            h_max: Some(f64::NAN),
            ..d()
        },
        "h_max",
    );
    bad(
        Dopri5Settings {
            max_steps: 0,
            ..d()
        },
        "max_steps",
    );
    bad(Dopri5Settings { safety: 1.5, ..d() }, "safety");
    bad(
        Dopri5Settings {
            min_factor: 0.0,
            ..d()
        },
        "min_factor",
    );
    bad(
        Dopri5Settings {
            max_factor: 0.5,
            ..d()
        },
        "max_factor",
    );
    bad(Dopri5Settings { beta: 0.3, ..d() }, "beta");
    // Atol 0 (pure relative) is allowed.
    assert!(
        Dopri5::new(
            2,
            Dopri5Settings {
                atol: 0.0.into(),
                ..d()
            }
        )
        .is_ok()
    );
    match Dopri5::new(
        2,
        Dopri5Settings {
            rtol: Tolerance::PerComponent(vec![1e-6]),
            ..d()
        },
    ) {
        Err(IntegratorError::DimensionMismatch {
            what: "rtol",
            expected: 2,
            got: 1,
        }) => {}
        other => panic!("{:?}", other.err()),
    }
    let e = Dopri5::new(
        2,
        Dopri5Settings {
            rtol: 0.0.into(),
            ..d()
        },
    )
    .err()
    .unwrap();
    assert!(e.to_string().contains("rtol"), "{e}");
}

#[test]
fn bad_interval_and_state_are_errors() {
    let mut integ = Dopri5::new(2, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0, 0.0];
    for (t0, t1) in [
        (0.0, 0.0),
        (1.0, 0.0),
        (f64::NAN, 1.0),
        (0.0, f64::INFINITY),
    ] {
        assert!(matches!(
            integ.solve(&mut oscillator, Span::new(t0, t1), &mut y),
            Err(IntegratorError::InvalidInterval { .. })
        ));
    }
    let mut short = vec![1.0];
    assert!(matches!(
        integ.solve(&mut oscillator, Span::new(0.0, 1.0), &mut short),
        Err(IntegratorError::DimensionMismatch {
            what: "y",
            expected: 2,
            got: 1
        })
    ));
    let mut nan = vec![1.0, f64::NAN];
    match integ.solve(&mut oscillator, Span::new(0.5, 1.0), &mut nan) {
        Err(IntegratorError::NonFinite {
            what: "state",
            t,
            component: 1,
            ..
        }) => assert_eq!(t, 0.5),
        other => panic!("{other:?}"),
    }
    let mut fixed = FixedStep::new(FixedMethod::Rk4, 2);
    assert!(
        fixed
            .integrate(&mut oscillator, Span::new(0.0, 1.0), &mut y, 0)
            .is_err()
    );
    assert!(
        fixed
            .integrate(&mut oscillator, Span::new(1.0, 0.0), &mut y, 4)
            .is_err()
    );
    assert!(fixed.step(&mut oscillator, 0.0, &mut y, f64::NAN).is_err());
}

#[test]
fn nan_derivative_is_an_error_with_its_time() {
    // f becomes NaN for t > 0.5 (e.g. a force table that ends): the integrator shrinks the step
    // towards 0.5 and then reports the non-finite trial with the time reached.
    let mut integ = Dopri5::new(1, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0];
    let f = |t: f64, _y: &[f64], d: &mut [f64]| d[0] = if t > 0.5 { f64::NAN } else { 1.0 };
    match integ.solve(&mut { f }, Span::new(0.0, 2.0), &mut y) {
        Err(e @ IntegratorError::NonFinite { t, .. }) => {
            println!("{e}");
            assert!((t - 0.5).abs() < 1e-9, "t = {t}");
        }
        other => panic!("{other:?}"),
    }
    // NaN already at t0.
    let mut y = vec![1.0];
    let g = |_t: f64, _y: &[f64], d: &mut [f64]| d[0] = f64::NAN;
    assert!(matches!(
        integ.solve(&mut { g }, Span::new(0.0, 1.0), &mut y),
        Err(IntegratorError::NonFinite {
            what: "derivative",
            ..
        })
    ));
    // Fixed-step: the state becomes NaN.
    let mut fixed = FixedStep::new(FixedMethod::Dopri5, 1);
    let mut y = vec![1.0];
    match fixed.integrate(&mut { f }, Span::new(0.0, 2.0), &mut y, 20) {
        Err(IntegratorError::NonFinite {
            what: "state", t, ..
        }) => assert!((t - 0.5).abs() < 1e-12, "t = {t}"),
        other => panic!("{other:?}"),
    }
}

#[test]
fn finite_time_blow_up_is_an_error_near_the_singularity() {
    // y' = y², y(0) = 1: y = 1/(1 − t) blows up at t = 1.
    let mut integ = Dopri5::new(1, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0];
    let r = integ.solve(
        &mut |_t: f64, y: &[f64], d: &mut [f64]| d[0] = y[0] * y[0],
        Span::new(0.0, 2.0),
        &mut y,
    );
    match r {
        Err(
            ref e @ (IntegratorError::StepSizeUnderflow { t, .. }
            | IntegratorError::NonFinite { t, .. }),
        ) => {
            println!("{e}");
            assert!((t - 1.0).abs() < 1e-6, "t = {t}");
        }
        other => panic!("{other:?}"),
    }
}

#[test]
fn max_steps_and_rhs_failures_are_errors() {
    let settings = Dopri5Settings {
        max_steps: 10,
        ..Dopri5Settings::with_tolerances(1e-10, 1e-10)
    };
    let mut integ = Dopri5::new(2, settings).unwrap();
    let mut y = vec![1.0, 0.0];
    match integ.solve(&mut oscillator, Span::new(0.0, 100.0), &mut y) {
        Err(IntegratorError::MaxSteps {
            t, max_steps: 10, ..
        }) => assert!(t > 0.0 && t < 100.0),
        other => panic!("{other:?}"),
    }
    let mut integ = Dopri5::new(1, Dopri5Settings::default()).unwrap();
    let mut y = vec![1.0];
    let mut sys = Fallible(|t: f64, _y: &[f64], d: &mut [f64]| {
        d[0] = 1.0;
        if t > 0.25 {
            Err(format!("no force data after 0.25 s (asked for {t})"))
        } else {
            Ok(())
        }
    });
    match integ.solve(&mut sys, Span::new(0.0, 1.0), &mut y) {
        Err(IntegratorError::Rhs { t, message }) => {
            assert!(t > 0.25 && message.contains("no force data"));
        }
        other => panic!("{other:?}"),
    }
    // A NaN event value is an error too.
    let mut y = vec![1.0];
    let mut events = [Event::new(
        |t, _y: &[f64]| if t > 0.5 { f64::NAN } else { 1.0 },
    )];
    assert!(matches!(
        integ.integrate(
            &mut |_t: f64, _y: &[f64], d: &mut [f64]| d[0] = 1.0,
            Span::new(0.0, 1.0),
            &mut y,
            &mut events,
            None
        ),
        Err(IntegratorError::EventNonFinite { index: 0, .. })
    ));
}

#[test]
fn h_max_is_respected() {
    let settings = Dopri5Settings {
        h_max: Some(0.01),
        ..Dopri5Settings::default()
    };
    let mut integ = Dopri5::new(2, settings).unwrap();
    let mut y = vec![1.0, 0.0];
    let mut hook = |v: &StepView<'_>| {
        assert!(v.t - v.t_prev <= 0.01 * (1.0 + 1e-12));
        StepControl::Continue
    };
    let span = Span::new(0.0, 1.0);
    let out = integ
        .integrate(&mut oscillator, span, &mut y, &mut [], Some(&mut hook))
        .unwrap();
    assert!(out.stats.accepted >= 100);
}

#[test]
fn grid_sampler_reads_dense_output_at_prescribed_times() {
    use recruit::replay::integrator::GridSampler;
    let times: Vec<f64> = (0..=100).map(|k| k as f64 * 0.07).collect(); // 0 … 7
    let mut out = vec![0.0; 2 * times.len()];
    let mut sampler = GridSampler::new(&times, 2, &mut out).unwrap();
    let mut integ = Dopri5::new(2, Dopri5Settings::with_tolerances(1e-9, 1e-9)).unwrap();
    let mut y = vec![1.0, 0.0];
    let mut hook = |v: &StepView<'_>| sampler.on_step(v);
    let span = Span::new(0.0, 5.0);
    integ
        .integrate(&mut oscillator, span, &mut y, &mut [], Some(&mut hook))
        .unwrap();
    for (k, &t) in times.iter().enumerate() {
        let (x, v) = (out[2 * k], out[2 * k + 1]);
        if t <= 5.0 {
            assert!(
                (x - t.cos()).abs() < 1e-8 && (v + t.sin()).abs() < 1e-8,
                "t = {t}"
            );
        } else {
            assert!(x.is_nan() && v.is_nan(), "after t_end: NaN");
        }
    }
    let mut small = vec![0.0; 3];
    assert!(GridSampler::new(&times, 2, &mut small).is_none());
    assert!(GridSampler::new(&[1.0, 0.5], 1, &mut [0.0; 2]).is_none());
}
