//! Activation dynamics against closed forms, through the whole muscle (rigid tendon,
//! isometric unless stated), integrated by RODAS4 at tight tolerance.

use recruit::muscle::strength::{Curves, MuscleParameters, StrengthModel, strength};
use recruit::muscle::virtual_muscle::activation::af;
use recruit::muscle::virtual_muscle::*;

pub(super) fn mtu(name: &str, alpha0: f64) -> MtuParameters {
    MtuParameters {
        name: name.into(),
        max_isometric_force: 1000.0,
        optimal_fiber_length: 0.1,
        pennation_angle: alpha0,
        tendon_length_at_f0: 0.2,
        l_max: 1.2,
    }
}

pub(super) fn tight() -> SimulationSettings {
    SimulationSettings {
        rtol: 1e-10,
        atol: 1e-12,
        ..SimulationSettings::default()
    }
}

/// A rigid-tendon muscle held at fibre length `l` (α0 = 0), `n` samples over `[0, t_end]`, the
/// input `before` at t = 0 and `after` from the second sample (1 µs) on.
fn step_run(
    set: FibreSet,
    options: ActivationOptions,
    l: f64,
    before: f64,
    after: f64,
    t_end: f64,
) -> (Vec<f64>, MtuResponse, VirtualMuscle) {
    let m = VirtualMuscle::new(
        mtu("step", 0.0),
        Composition::single(set),
        options,
        Tendon::Rigid,
    )
    .unwrap();
    let mut times = vec![0.0, 1e-9];
    times.extend((1..=2000).map(|k| k as f64 * t_end / 2000.0));
    let n = times.len();
    let length = vec![0.2 + 0.1 * l; n];
    let speed = vec![0.0; n];
    let mut neural = vec![after; n];
    neural[0] = before;
    let r = tendon_force(
        &m,
        &MtuInput {
            times: &times,
            length: &length,
            speed: &speed,
            neural: &neural,
        },
        &tight(),
    )
    .unwrap();
    (times, r, m)
}

const PLAIN: ActivationOptions = ActivationOptions {
    effective_length: true,
    sag: false,
    yield_: false,
};

#[test]
fn rise_of_each_stage_is_first_order_with_the_rise_time_constant() {
    for set in [FibreSet::HumanSlow, FibreSet::HumanFast, FibreSet::Seed] {
        let p = set.parameters();
        let (l, f) = (0.9, 1.5);
        let (times, r, m) = step_run(set, PLAIN, l, 0.0, f, 0.5);
        let dim = m.state_dimension();
        let tf = p.tf1 * l * l + p.tf2 * f;
        for (k, &t) in times.iter().enumerate().skip(2) {
            let f_int = r.states[k * dim];
            let f_eff = r.states[k * dim + 1];
            let x = t / tf;
            // f_int: one lag; f_eff: two equal lags in cascade (the same T_f).
            let want_int = f * (1.0 - (-x).exp());
            let want_eff = f * (1.0 - (-x).exp() * (1.0 + x));
            assert!(
                (f_int - want_int).abs() < 1e-6,
                "{} t {t}: {f_int} vs {want_int}",
                set.name()
            );
            assert!(
                (f_eff - want_eff).abs() < 1e-6,
                "{} t {t}: {f_eff} vs {want_eff}",
                set.name()
            );
        }
        // 63 % of the step at t = T_f for the first stage.
        let k = times.iter().position(|&t| t >= tf).unwrap();
        let frac = r.states[k * dim] / f;
        let want = 1.0 - (-times[k] / tf).exp();
        assert!(
            (frac - want).abs() < 1e-6 && (want - 0.632).abs() < 0.01,
            "{frac}"
        );
        // The 10–90 % rise of f_eff equals the two-lag analytic 3.3579·T_f.
        let cross = |level: f64| {
            let j = (0..times.len())
                .find(|&j| r.states[j * dim + 1] >= level * f)
                .unwrap();
            let (a, b) = (r.states[(j - 1) * dim + 1], r.states[j * dim + 1]);
            times[j - 1] + (level * f - a) / (b - a) * (times[j] - times[j - 1])
        };
        let rise = cross(0.9) - cross(0.1);
        let g = |x: f64| 1.0 - (-x).exp() * (1.0 + x);
        let solve = |level: f64| {
            let (mut a, mut b) = (0.0, 20.0);
            for _ in 0..200 {
                let c = 0.5 * (a + b);
                if g(c) < level { a = c } else { b = c }
            }
            a
        };
        let want = (solve(0.9) - solve(0.1)) * tf;
        assert!(
            (rise - want).abs() < 2e-5,
            "{} rise {rise} vs {want}",
            set.name()
        );
    }
}

#[test]
fn fall_decays_at_l_over_tf3_plus_tf4_af_at_every_instant() {
    let set = FibreSet::HumanSlow;
    let p = set.parameters();
    let l = 1.1;
    let (times, r, m) = step_run(set, PLAIN, l, 2.0, 0.0, 0.3);
    let dim = m.state_dimension();
    let mut checked = 0;
    for k in 3..times.len() - 1 {
        let (a, b, c) = (
            r.states[(k - 1) * dim],
            r.states[k * dim],
            r.states[(k + 1) * dim],
        );
        if b < 1e-3 {
            break;
        }
        let rate = -(c.ln() - a.ln()) / (times[k + 1] - times[k - 1]);
        let want = l / (p.tf3 + p.tf4 * r.activation[k]);
        assert!(
            (rate - want).abs() < 1e-4 * want,
            "t {}: {rate} vs {want}",
            times[k]
        );
        checked += 1;
    }
    assert!(checked > 100);
}

#[test]
fn sag_overshoot_decays_with_t_s() {
    let set = FibreSet::HumanFast;
    let s = set.parameters().sag.unwrap();
    let options = ActivationOptions { sag: true, ..PLAIN };
    let (times, r, m) = step_run(set, options, 1.0, 0.0, 1.0, 1.0);
    let dim = m.state_dimension();
    let si = m.layout()[0].sag.unwrap();
    assert_eq!(r.states[si], 1.76);
    // After f_eff passes 0.1 f0.5, S − a_S2 decays as exp(−t/T_S).
    let kc = (0..times.len())
        .find(|&k| r.states[k * dim + 1] >= 0.1)
        .unwrap();
    for k in (kc + 5..times.len()).step_by(50) {
        let d0 = r.states[(kc + 1) * dim + si] - s.a_s2;
        let d = r.states[k * dim + si] - s.a_s2;
        let want = d0 * (-(times[k] - times[kc + 1]) / s.t_s).exp();
        assert!((d - want).abs() < 1e-6, "t {}: {d} vs {want}", times[k]);
    }
    // Sagged, the force settles at Af(a_S2·f)/Af(f) of the sag-free force.
    let (_, r0, _) = step_run(set, PLAIN, 1.0, 0.0, 1.0, 1.0);
    let p = set.parameters();
    let ratio = r.active_force.last().unwrap() / r0.active_force.last().unwrap();
    let want = af(&p, s.a_s2, 1.0, 1.0, 1.0) / af(&p, 1.0, 1.0, 1.0, 1.0);
    assert!((ratio - want).abs() < 1e-6, "{ratio} vs {want}");
    // Early on (S > 1) the sagging muscle is ahead of the sag-free one.
    let k = (0..times.len()).find(|&k| times[k] >= 0.03).unwrap();
    assert!(r.active_force[k] > 1.1 * r0.active_force[k]);
}

#[test]
fn yield_at_large_speed_scales_activation_and_recovers_with_t_y() {
    let set = FibreSet::HumanSlow;
    let p = set.parameters();
    let yp = p.yield_.unwrap();
    let options = ActivationOptions {
        effective_length: false,
        sag: false,
        yield_: true,
    };
    let m = VirtualMuscle::new(
        mtu("yield", 0.0),
        Composition::single(set),
        options,
        Tendon::Rigid,
    )
    .unwrap();
    // Hold 0.5 s at 0.6 L0, lengthen at V = 0.5 L0/s for 1.6 s, then hold for 1 s.
    let v = 0.5;
    let (t1, t2) = (0.5, 2.1);
    let times: Vec<f64> = (0..=3100).map(|k| k as f64 * 1e-3).collect();
    let fib = |t: f64| 0.6 + v * (t.clamp(t1, t2) - t1);
    let length: Vec<f64> = times.iter().map(|&t| 0.2 + 0.1 * fib(t)).collect();
    let speed: Vec<f64> = times
        .iter()
        .map(|&t| if t > t1 && t < t2 { 0.1 * v } else { 0.0 })
        .collect();
    let neural = vec![1.0; times.len()];
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let r = tendon_force(&m, &input, &tight()).unwrap();
    let dim = m.state_dimension();
    let yi = m.layout()[0].yield_.unwrap();
    let y = |k: usize| r.states[k * dim + yi];
    assert!((y(400) - 1.0).abs() < 1e-12);
    // During the ramp Y relaxes to its target with T_Y: d ln(Y − target)/dt = −1/T_Y.
    let target = 1.0 - yp.c_y * (1.0 - (-v / yp.v_y).exp());
    for k in (560..=1500).step_by(20) {
        let rate = -((y(k + 1) - target).ln() - (y(k - 1) - target).ln()) / 2e-3;
        assert!((rate * yp.t_y - 1.0).abs() < 1e-3, "t {}: {rate}", times[k]);
    }
    // At the end of the ramp the activation is Af(Y·f)/Af(f) of its yield-free value,
    // ≈ Af((1 − c_Y) f)/Af(f) since |V| ≫ V_Y.
    let k = 2100;
    let l = fib(times[k]);
    let ratio = r.activation[k] / af(&p, 1.0, l, 1.0, 1.0);
    let want = af(&p, y(k), l, 1.0, 1.0) / af(&p, 1.0, l, 1.0, 1.0);
    assert!((ratio - want).abs() < 1e-9);
    let limit = af(&p, 1.0 - yp.c_y, l, 1.0, 1.0) / af(&p, 1.0, l, 1.0, 1.0);
    assert!((ratio - limit).abs() < 0.01, "{ratio} vs {limit}");
    // Recovery towards 1 with T_Y once the motion stops.
    for k in (2160..=3000).step_by(20) {
        let rate = -((1.0 - y(k + 1)).ln() - (1.0 - y(k - 1)).ln()) / 2e-3;
        assert!((rate * yp.t_y - 1.0).abs() < 1e-3, "t {}: {rate}", times[k]);
    }
}

#[test]
fn isometric_steady_state_is_the_static_strength_times_af() {
    for set in [FibreSet::Seed, FibreSet::HumanSlow, FibreSet::HumanFast] {
        let p = set.parameters();
        for l in [0.8, 1.0, 1.15] {
            for f in [0.5, 1.0, 2.0] {
                let (_, r, _) = step_run(set, PLAIN, l, f, f, 0.2);
                let active = *r.active_force.last().unwrap();
                let s = strength(
                    &StrengthModel::RigidTendon {
                        curves: Curves::VirtualMuscle(p.static_curves()),
                        passive: None,
                    },
                    &MuscleParameters {
                        max_isometric_force: 1000.0,
                        optimal_fiber_length: 0.1,
                        tendon_length: 0.2,
                        pennation_angle: 0.0,
                        max_contraction_velocity: 10.0,
                        curves: Default::default(),
                    },
                    0.2 + 0.1 * l,
                    0.0,
                );
                let want = s.strength * af(&p, f, l, 1.0, 1.0);
                assert!(
                    (active - want).abs() < 1e-9 * 1000.0,
                    "{} {l} {f}: {active} vs {want}",
                    set.name()
                );
            }
        }
    }
}

#[test]
fn the_activation_inverse_reproduces_a_prescribed_activation() {
    let set = FibreSet::HumanFast;
    let p = set.parameters();
    let times: Vec<f64> = (0..=1000).map(|k| k as f64 * 1e-3).collect();
    let a = |t: f64| 0.3 + 0.2 * (2.0 * std::f64::consts::PI * 2.0 * t).sin();
    let ad =
        |t: f64| 0.2 * 4.0 * std::f64::consts::PI * (2.0 * std::f64::consts::PI * 2.0 * t).cos();
    let act: Vec<f64> = times.iter().map(|&t| a(t)).collect();
    let rate: Vec<f64> = times.iter().map(|&t| ad(t)).collect();
    let lf = vec![1.0; times.len()];
    let inv = neural_input(&p, &times, &act, &rate, &lf);
    let neg: Vec<(usize, f64)> = inv
        .f_env
        .iter()
        .enumerate()
        .filter(|(_, v)| **v <= 0.0)
        .map(|(k, v)| (k, *v))
        .collect();
    assert_eq!(inv.clipped, 0, "{neg:?} {:?}", &inv.f_env[..20]);
    let options = ActivationOptions {
        effective_length: false,
        ..PLAIN
    };
    let m = VirtualMuscle::new(
        mtu("inv", 0.0),
        Composition::single(set),
        options,
        Tendon::Rigid,
    )
    .unwrap();
    let length = vec![0.3; times.len()];
    let speed = vec![0.0; times.len()];
    // Start from the state the inverse implies (f_int ≠ f_eff at t = 0): run from a settled
    // prefix instead by comparing after 0.2 s.
    let r = tendon_force(
        &m,
        &MtuInput {
            times: &times,
            length: &length,
            speed: &speed,
            neural: &inv.f_env,
        },
        &tight(),
    )
    .unwrap();
    let mut worst: f64 = 0.0;
    for k in 300..times.len() {
        worst = worst.max((r.activation[k] - act[k]).abs());
    }
    eprintln!("activation inverse: worst |Af − prescribed| = {worst}");
    assert!(worst < 5e-4, "worst activation error {worst}");
}
