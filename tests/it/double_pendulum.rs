//! Passive planar double pendulum and an inverted pendulum built with `ModelBuilder`, integrated
//! through `forward_dynamics`: energy conservation to the method's order, energy drift under
//! adaptive DOPRI5 within what the tolerance allows, and the linearised growth rate of an
//! upright pendulum.

use crate::common::models::double_pendulum;
use recruit::dynamics::{Workspace, crba, forward_dynamics};
use recruit::model::{Model, ModelBuilder};
use recruit::replay::integrator::{
    Direction, Dopri5, Dopri5Settings, Event, FixedMethod, FixedStep, OdeSystem, RhsError, Span,
    StepControl, StepView, StopReason,
};
use recruit::spatial::Vec3;

use crate::common::models::{G, link, pin};

struct Params {
    m: [f64; 2],
    l1: f64,
    c: [f64; 2],
    i: [f64; 2],
}

const P: Params = Params {
    m: [1.3, 0.8],
    l1: 0.9,
    c: [0.45, 0.35],
    i: [1.3 * 0.9 * 0.9 / 12.0, 0.8 * 0.7 * 0.7 / 12.0],
};

/// Total energy `½ uᵀ M(q) u + Σ m_i g y_com,i` (J) from CRBA and forward kinematics.
fn energy(model: &Model, ws: &mut Workspace, y: &[f64]) -> f64 {
    let n = model.nq();
    let (q, u) = y.split_at(n);
    crba(model, ws, q); // also runs the position stage of forward kinematics
    let mut kinetic = 0.0;
    for i in 0..n {
        for j in 0..n {
            kinetic += 0.5 * u[i] * ws.mass_matrix[(i, j)] * u[j];
        }
    }
    let mut potential = 0.0;
    for (b, body) in model.bodies.iter().enumerate().skip(1) {
        let com = ws.origin[b] + ws.rotation[b] * body.com;
        potential -= body.mass * model.gravity.dot(&com);
    }
    kinetic + potential
}

/// The pendulum as a first-order system `y = [q; u]`, `y' = [u; M⁻¹(τ − b)]` with `τ = 0`,
/// owning its dynamics workspace.
struct Passive<'a> {
    model: &'a Model,
    ws: Workspace,
    zeros: Vec<f64>,
}

impl<'a> Passive<'a> {
    fn new(model: &'a Model) -> Self {
        Self {
            model,
            ws: Workspace::new(model),
            zeros: vec![0.0; model.nv()],
        }
    }
}

impl OdeSystem for Passive<'_> {
    fn rhs(&mut self, _t: f64, y: &[f64], d: &mut [f64]) -> Result<(), RhsError> {
        let n = self.model.nq();
        let (q, u) = y.split_at(n);
        forward_dynamics(self.model, &mut self.ws, q, u, &self.zeros, &[]).map_err(|e| {
            RhsError {
                message: e.to_string(),
            }
        })?;
        d[..n].copy_from_slice(u);
        d[n..].copy_from_slice(self.ws.qdd.as_slice());
        Ok(())
    }
}

#[test]
fn model_matches_closed_form_mass_matrix_and_potential() {
    // Guards the energy function itself against an independent textbook formula.
    let model = double_pendulum();
    let mut ws = Workspace::new(&model);
    for (q1, q2) in [(0.0, 0.0), (0.7, -1.1), (-2.0, 2.5)] {
        let q = [q1, q2];
        crba(&model, &mut ws, &q);
        let [m1, m2] = P.m;
        let [c1, c2] = P.c;
        let [i1, i2] = P.i;
        let l1 = P.l1;
        let m11 = i1 + m1 * c1 * c1 + i2 + m2 * (l1 * l1 + c2 * c2 + 2.0 * l1 * c2 * q2.cos());
        let m12 = i2 + m2 * (c2 * c2 + l1 * c2 * q2.cos());
        let m22 = i2 + m2 * c2 * c2;
        let m = &ws.mass_matrix;
        for (got, want) in [
            (m[(0, 0)], m11),
            (m[(0, 1)], m12),
            (m[(1, 0)], m12),
            (m[(1, 1)], m22),
        ] {
            assert!((got - want).abs() < 1e-12, "M at {q:?}: {got} vs {want}");
        }
        let v = energy(&model, &mut ws, &[q1, q2, 0.0, 0.0]);
        let v_want = G * (-m1 * c1 * q1.cos() - m2 * (l1 * q1.cos() + c2 * (q1 + q2).cos()));
        assert!((v - v_want).abs() < 1e-12, "V at {q:?}: {v} vs {v_want}");
    }
    // Forward dynamics agrees with M q̈ = −b: at rest at q = (π/2, 0) the accelerations are
    // M⁻¹ times the gravity moments −∂V/∂q.
    let q = [std::f64::consts::FRAC_PI_2, 0.0];
    forward_dynamics(&model, &mut ws, &q, &[0.0, 0.0], &[0.0, 0.0], &[]).unwrap();
    let qdd = ws.qdd.clone();
    crba(&model, &mut ws, &q);
    let tau = &ws.mass_matrix * &qdd;
    let (m1, m2, c1, c2, l1) = (P.m[0], P.m[1], P.c[0], P.c[1], P.l1);
    let g1 = -G * (m1 * c1 + m2 * (l1 + c2)); // −∂V/∂q1 at q1 = π/2, q2 = 0
    let g2 = -G * m2 * c2;
    assert!(
        (tau[0] - g1).abs() < 1e-10 && (tau[1] - g2).abs() < 1e-10,
        "{tau} vs ({g1}, {g2})"
    );
}

/// Largest |E(t) − E(0)| over an RK4 run with step `h`.
fn rk4_energy_error(model: &Model, y0: &[f64], t_end: f64, h: f64) -> f64 {
    let mut ews = Workspace::new(model);
    let mut sys = Passive::new(model);
    let mut integ = FixedStep::new(FixedMethod::Rk4, y0.len());
    let mut y = y0.to_vec();
    let e0 = energy(model, &mut ews, &y);
    let steps = (t_end / h).round() as usize;
    let mut worst = 0.0f64;
    for k in 0..steps {
        integ.step(&mut sys, k as f64 * h, &mut y, h).unwrap();
        worst = worst.max((energy(model, &mut ews, &y) - e0).abs());
    }
    worst
}

#[test]
fn rk4_energy_error_is_fourth_order() {
    let model = double_pendulum();
    let y0 = [1.2, -0.8, 0.0, 0.5];
    let hs = [0.01, 0.005, 0.0025];
    let errs: Vec<f64> = hs
        .iter()
        .map(|&h| rk4_energy_error(&model, &y0, 4.0, h))
        .collect();
    let scale = (P.m[0] + P.m[1]) * G * P.l1; // J
    println!(
        "RK4 max energy error (J): {}; scale {scale:.2} J",
        errs.iter()
            .map(|e| format!("{e:.3e}"))
            .collect::<Vec<_>>()
            .join(", ")
    );
    for w in errs.windows(2) {
        let r = w[0] / w[1];
        println!("halving h: error ratio {r:.2}");
        assert!(
            r > 12.0 && r < 20.0,
            "halving the step cut the energy error {r:.2}×, expected ~16×"
        );
    }
    assert!(errs[0] < 1e-3 * scale && errs[2] > 1e-12 * scale);
}

#[test]
fn dopri5_energy_drift_within_tolerance() {
    let model = double_pendulum();
    let y0 = [1.2, -0.8, 0.0, 0.5];
    let t_end = 10.0;
    let scale = (P.m[0] + P.m[1]) * G * P.l1;
    let mut drifts = Vec::new();
    for rtol in [1e-6, 1e-8, 1e-10] {
        let mut ews = Workspace::new(&model);
        let e0 = energy(&model, &mut ews, &y0);
        let mut sys = Passive::new(&model);
        let mut integ = Dopri5::new(4, Dopri5Settings::with_tolerances(rtol, rtol)).unwrap();
        let mut y = y0.to_vec();
        let mut worst = 0.0f64;
        let mut hook = |v: &StepView<'_>| {
            worst = worst.max((energy(&model, &mut ews, v.y) - e0).abs());
            StepControl::Continue
        };
        let out = integ
            .integrate(
                &mut sys,
                Span::new(0.0, t_end),
                &mut y,
                &mut [],
                Some(&mut hook),
            )
            .unwrap();
        println!(
            "rtol {rtol:e}: {:?}, max energy drift {worst:.3e} J = {:.3e} of m·g·l",
            out.stats,
            worst / scale
        );
        // Each accepted step commits a local error of at most ~tol (relative to the state,
        // whose size here is O(1) rad and rad/s), so the energy, a smooth function of the state
        // with gradient O(scale), can drift by at most about accepted·tol·scale; the error
        // control keeps it far below that bound.
        assert!(
            worst < out.stats.accepted as f64 * rtol * scale,
            "drift {worst:e}"
        );
        assert!(
            worst < 10.0 * rtol * scale,
            "drift {worst:e} J exceeds 10·rtol·m·g·l"
        );
        drifts.push(worst);
    }
    // Tightening the tolerance 100× reduces the drift by well over 10×.
    for w in drifts.windows(2) {
        assert!(w[0] / w[1] > 10.0, "drifts {drifts:?}");
    }
}

#[test]
fn inverted_pendulum_grows_at_the_linearised_rate() {
    // One nearly point-mass rod (COM at d = 1 m, I_com = 1e-3 kg·m² ≪ m d²), released 1e-6 rad
    // from upright. Linearised about θ = π: I_p φ̈ = m g d φ with I_p = I_com + m d², so
    // φ(t) = ε cosh(λ t), λ = √(m g d / I_p) → √(g/d) as I_com → 0.
    let (m, d, i_com) = (1.0, 1.0, 1e-3);
    let mut b = ModelBuilder::new("inverted_pendulum");
    b.bodies
        .push(link("rod", m, Vec3::new(0.0, -d, 0.0), i_com));
    b.joints.push(pin("pivot", "ground", "rod", Vec3::zeros()));
    let model = b.build().unwrap();
    let lambda = (m * G * d / (i_com + m * d * d)).sqrt();
    let point_mass = (G / d).sqrt();
    assert!((lambda / point_mass - 1.0).abs() < 1e-3);

    let eps = 1e-6;
    let bound = 1e-3;
    let mut sys = Passive::new(&model);
    let mut integ = Dopri5::new(2, Dopri5Settings::with_tolerances(1e-11, 1e-14)).unwrap();
    let mut y = vec![std::f64::consts::PI + eps, 0.0];
    // Divergence bound as a terminal event: |φ| reaches 1e-3.
    let mut samples: Vec<(f64, f64)> = Vec::new();
    let mut hook = |v: &StepView<'_>| {
        samples.push((v.t, v.y[0] - std::f64::consts::PI));
        StepControl::Continue
    };
    let mut events = [
        Event::new(|_t, y: &[f64]| (y[0] - std::f64::consts::PI).abs() - bound)
            .direction(Direction::Rising)
            .terminal(),
    ];
    let out = integ
        .integrate(
            &mut sys,
            Span::new(0.0, 20.0),
            &mut y,
            &mut events,
            Some(&mut hook),
        )
        .unwrap();
    assert_eq!(out.stop, StopReason::TerminalEvent { index: 0 });
    let t_pred = (bound / eps).acosh() / lambda;
    println!(
        "λ = {lambda:.6} 1/s (√(g/d) = {point_mass:.6}); |φ| = 1e-3 at t = {:.6} s, predicted {t_pred:.6} s",
        out.t
    );
    assert!(
        (out.t / t_pred - 1.0).abs() < 1e-5,
        "t* = {} vs {t_pred}",
        out.t
    );
    // Growth rate from each accepted step: acosh(φ/ε)/t.
    for &(t, phi) in samples.iter().filter(|s| s.0 > 0.5) {
        let rate = (phi / eps).acosh() / t;
        assert!(
            (rate / lambda - 1.0).abs() < 1e-5,
            "t = {t}: rate {rate} vs λ = {lambda}"
        );
    }
    // A point mass would grow at √(g/d): the measured rate is within the inertia correction.
    let rate = (bound / eps).acosh() / out.t;
    assert!((rate / point_mass - 1.0).abs() < 1e-3);
}
