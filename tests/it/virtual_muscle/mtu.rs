//! The MTU state-space system: tendon equilibrium at every output time, the consistent
//! initial state, the rigid-tendon limit, RODAS4 against Dormand–Prince, and bad inputs.

use super::dynamics::{mtu, tight};
use recruit::muscle::virtual_muscle::elements::SeriesElastic;
use recruit::muscle::virtual_muscle::*;

/// A gait-like trial: the MTU length oscillates by ±3 % around `base` (m) at 1 Hz and the
/// input pulses between 0.2 and 1.5 f0.5.
fn trial(base: f64, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let w = 2.0 * std::f64::consts::PI;
    let times: Vec<f64> = (0..n).map(|k| k as f64 / (n - 1) as f64 * 1.2).collect();
    let length = times
        .iter()
        .map(|&t| base * (1.0 + 0.03 * (w * t).sin()))
        .collect();
    let speed = times
        .iter()
        .map(|&t| base * 0.03 * w * (w * t).cos())
        .collect();
    let neural = times
        .iter()
        .map(|&t| if (t * 4.0).fract() < 0.4 { 1.5 } else { 0.2 })
        .collect();
    (times, length, speed, neural)
}

#[test]
fn compliant_tendon_balances_the_fibre_at_every_output_time() {
    for (set, alpha0) in [(FibreSet::Seed, 0.0), (FibreSet::HumanFast, 0.35)] {
        let p = mtu("balance", alpha0);
        let m = VirtualMuscle::new(
            p.clone(),
            Composition::single(set),
            ActivationOptions::default(),
            Tendon::Compliant,
        )
        .unwrap();
        let (times, length, speed, neural) = trial(0.3, 241);
        let input = MtuInput {
            times: &times,
            length: &length,
            speed: &speed,
            neural: &neural,
        };
        let r = tendon_force(&m, &input, &SimulationSettings::default()).unwrap();
        let se = SeriesElastic::default();
        for k in 0..times.len() {
            // Independent recomputation of the tendon force from the fibre length.
            let l = r.fibre_length[k];
            let x = l * r.cos_alpha[k];
            let lt = (length[k] - x) / p.tendon_length_at_f0;
            let f_se = se.force(lt) * p.max_isometric_force;
            let fibre = (r.active_force[k] + r.passive_force[k]) * r.cos_alpha[k];
            assert!((r.tendon_force[k] - f_se).abs() < 1e-9 * p.max_isometric_force);
            assert!(
                (f_se - fibre).abs() < 1e-9 * p.max_isometric_force,
                "{} k {k}: F_SE {f_se} vs fibre {fibre}",
                set.name()
            );
        }
        assert!(r.tendon_force.iter().cloned().fold(0.0, f64::max) > 0.3 * p.max_isometric_force);
    }
}

#[test]
fn initial_state_is_consistent() {
    let p = mtu("init", 0.2);
    let m = VirtualMuscle::new(
        p.clone(),
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Compliant,
    )
    .unwrap();
    let mut y = vec![0.0; m.state_dimension()];
    let (l_mt, v_mt) = (0.31, 0.05);
    m.initial_state(0.0, l_mt, v_mt, 1.0, &mut y).unwrap();
    let mut d = vec![0.0; y.len()];
    let o = m.evaluate(l_mt, v_mt, 1.0, &y, Some(&mut d), 0.0);
    // fibre force = tendon force, and the fibre takes the MTU speed (tendon not stretching)
    assert!((o.tendon_force - (o.active + o.passive) * o.cos_alpha).abs() < 1e-10);
    let x = o.fibre_length * o.cos_alpha;
    let x_dot = v_mt / p.optimal_fiber_length;
    let want = x * x_dot / o.fibre_length;
    assert!((d[0] - want).abs() < 1e-6, "{} vs {want}", d[0]);
    // activation at steady state
    assert!(d[1].abs() < 1e-12 && d[2].abs() < 1e-12 && d[3].abs() < 1e-12);
}

/// Largest |rigid − stiffened compliant| tendon force (in F0) over the gait-like trial, for a
/// tendon of `l0t` (m) at F0 stiffened `stiffening` times.
fn rigid_minus_stiffened(l0t: f64, stiffening: f64) -> f64 {
    let p = MtuParameters {
        tendon_length_at_f0: l0t,
        ..mtu("rigid", 0.15)
    };
    let (times, length, speed, neural) = trial(p.optimal_fiber_length + l0t, 241);
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let options = ActivationOptions::default();
    let rigid =
        VirtualMuscle::new(p.clone(), Composition::default(), options, Tendon::Rigid).unwrap();
    let stiff = VirtualMuscle::new(
        p.clone(),
        Composition::default(),
        options,
        Tendon::Compliant,
    )
    .unwrap()
    .with_series_elastic(SeriesElastic {
        stiffening,
        ..SeriesElastic::default()
    });
    // rtol 1e-8 resolves differences of 1e-5 F0; 1e-10 makes the ×1000 tendon take 200 000 steps.
    let settings = SimulationSettings {
        rtol: 1e-8,
        atol: 1e-10,
        ..SimulationSettings::default()
    };
    let a = tendon_force(&rigid, &input, &settings).unwrap();
    let b = tendon_force(&stiff, &input, &settings).unwrap();
    a.tendon_force
        .iter()
        .zip(&b.tendon_force)
        .map(|(x, y)| (x - y).abs() / p.max_isometric_force)
        .fold(0.0, f64::max)
}

/// The issue asks for 1e-3 F0 at ×100 stiffening. The residual is the tendon's own stretch,
/// not numerics: the ×100 tendon still changes length by `L0T·ΔF/k` as the force changes, so
/// its fibre is up to 1e-4 L0 longer than the rigid one's and, above all, moves at a speed that
/// differs by `L0T·(dF/dt)/k`, which the steep force–velocity curve near V = 0 turns into force.
/// Both scale with L0T: 2.3e-3 F0 for the fixture's L0T = 2 L0, 9.2e-4 F0 for L0T = L0/2, so
/// the 1e-3 holds at ×100 for tendons shorter than about L0 only. (A ×1000 tendon is no cleaner
/// reference: its stiff mode chatters at the force–velocity kink at V = 0 and leaves 1.1e-3 F0
/// at rtol 1e-8, while rtol 1e-10 exceeds 200 000 steps.)
#[test]
fn rigid_tendon_is_the_limit_of_a_stiffened_compliant_tendon() {
    let l0 = mtu("rigid", 0.15).optimal_fiber_length;
    let long = rigid_minus_stiffened(2.0 * l0, 100.0);
    let short = rigid_minus_stiffened(0.5 * l0, 100.0);
    eprintln!(
        "rigid vs ×100 stiffened tendon: L0T = 2 L0 {long:.2e} F0, L0T = L0/2 {short:.2e} F0"
    );
    assert!(short < 1e-3, "L0T = L0/2: {short} F0");
    assert!(long < 3e-3, "L0T = 2 L0: {long} F0");
    // the difference is the tendon's stretch: it shrinks with the tendon
    assert!(short / long < 0.5, "{short} vs {long}");
}

#[test]
fn rigid_and_seed_tendons_differ() {
    let p = mtu("rigid", 0.15);
    let (times, length, speed, neural) = trial(0.3, 241);
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let options = ActivationOptions::default();
    let rigid =
        VirtualMuscle::new(p.clone(), Composition::default(), options, Tendon::Rigid).unwrap();
    let a = tendon_force(&rigid, &input, &tight()).unwrap();
    let f0 = p.max_isometric_force;
    // the seed's own (compliant) tendon is really different
    let c = VirtualMuscle::new(p, Composition::default(), options, Tendon::Compliant).unwrap();
    let c = tendon_force(&c, &input, &SimulationSettings::default()).unwrap();
    let diff = a
        .tendon_force
        .iter()
        .zip(&c.tendon_force)
        .map(|(x, y)| (x - y).abs() / f0)
        .fold(0.0, f64::max);
    assert!(diff > 1e-2, "{diff}");
}

#[test]
fn rodas4_and_dopri5_agree_and_rodas4_needs_fewer_steps() {
    let p = mtu("methods", 0.1);
    let m = VirtualMuscle::new(
        p.clone(),
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Compliant,
    )
    .unwrap();
    let (times, length, speed, neural) = trial(0.3, 241);
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let ro = tendon_force(&m, &input, &SimulationSettings::default()).unwrap();
    let dp = tendon_force(
        &m,
        &input,
        &SimulationSettings {
            method: Method::Dopri5,
            ..SimulationSettings::default()
        },
    )
    .unwrap();
    let worst = ro
        .tendon_force
        .iter()
        .zip(&dp.tendon_force)
        .map(|(x, y)| (x - y).abs() / p.max_isometric_force)
        .fold(0.0, f64::max);
    assert!(worst < 1e-4, "{worst}");
    eprintln!(
        "seed tendon: rodas4 {:?}\n             dopri5 {:?}",
        ro.stats, dp.stats
    );
    // A stiff tendon (×100): Dormand–Prince is held to its stability limit, RODAS4 is not.
    let stiff = m.clone().with_series_elastic(SeriesElastic {
        stiffening: 100.0,
        ..SeriesElastic::default()
    });
    let ro = tendon_force(&stiff, &input, &SimulationSettings::default()).unwrap();
    let dp = tendon_force(
        &stiff,
        &input,
        &SimulationSettings {
            method: Method::Dopri5,
            ..SimulationSettings::default()
        },
    )
    .unwrap();
    eprintln!(
        "×100 tendon: rodas4 {:?}\n             dopri5 {:?}",
        ro.stats, dp.stats
    );
    let worst = ro
        .tendon_force
        .iter()
        .zip(&dp.tendon_force)
        .map(|(x, y)| (x - y).abs() / p.max_isometric_force)
        .fold(0.0, f64::max);
    // Each method holds the fibre length to about rtol; the ×100 tendon turns a fibre-length
    // error δ into a force error k·δ with k = 100·c_T·L0/L0T = 1390 F0/L0 here.
    let k = 100.0 * 27.8 * p.optimal_fiber_length / p.tendon_length_at_f0;
    assert!(worst < 20.0 * k * (1e-6 + 1e-8), "{worst}");
    assert!(dp.stats.steps.steps() > 3 * ro.stats.steps.steps());
}

#[test]
fn pools_of_slow_and_fast_fibres() {
    let p = mtu("pools", 0.0);
    let c = Composition::from_fractions(
        "pools",
        &[(FibreSet::HumanSlow, 0.4), (FibreSet::HumanFast, 0.6)],
    )
    .unwrap();
    let m = VirtualMuscle::new(p, c, ActivationOptions::default(), Tendon::Rigid).unwrap();
    assert_eq!(m.state_dimension(), 6);
    let (times, length, speed, neural) = trial(0.3, 121);
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let r = tendon_force(&m, &input, &SimulationSettings::default()).unwrap();
    // Each pool has its own states: the fast pool follows the pulses faster.
    let (slow, fast) = (r.states[60 * 6 + 1], r.states[60 * 6 + 4]);
    assert!((slow - fast).abs() > 1e-3, "{slow} {fast}");
}

#[test]
fn bad_settings_name_the_muscle_and_parameter() {
    let msg = |e: VirtualMuscleError| e.to_string();
    let e = Composition::from_fractions(
        "vasti",
        &[(FibreSet::HumanSlow, 0.4), (FibreSet::HumanFast, 0.5)],
    )
    .unwrap_err();
    assert!(msg(e).contains("'vasti'"));
    let mut bad = FibreSet::HumanSlow.parameters();
    bad.tf3 = -0.01;
    let e = Composition::from_pools(
        "soleus",
        vec![Pool {
            set: None,
            parameters: bad,
            fraction: 1.0,
        }],
    )
    .unwrap_err();
    let s = msg(e);
    assert!(s.contains("'soleus'") && s.contains("tf3"), "{s}");
    let mut p = mtu("tibant", 0.0);
    p.optimal_fiber_length = 0.0;
    let e = VirtualMuscle::new(
        p,
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Rigid,
    )
    .unwrap_err();
    let s = msg(e);
    assert!(
        s.contains("'tibant'") && s.contains("optimal_fiber_length"),
        "{s}"
    );
    let mut p = mtu("glut_max", 0.0);
    p.tendon_length_at_f0 = 0.0;
    let e = VirtualMuscle::new(
        p,
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Compliant,
    )
    .unwrap_err();
    assert!(msg(e).contains("rigid"));
    // a negative input
    let m = VirtualMuscle::new(
        mtu("rf", 0.0),
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Compliant,
    )
    .unwrap();
    let times = [0.0, 0.1, 0.2];
    let e = tendon_force(
        &m,
        &MtuInput {
            times: &times,
            length: &[0.3; 3],
            speed: &[0.0; 3],
            neural: &[0.5, -0.1, 0.5],
        },
        &SimulationSettings::default(),
    )
    .unwrap_err();
    let s = msg(e);
    assert!(
        s.contains("'rf'") && s.contains("neural") && s.contains("sample 1"),
        "{s}"
    );
}

/// A rigid-tendon MTU no longer than its tendon is slack: it transmits no force whatever its
/// activation, and the inverse says so instead of asking for an activation. Just taut, the
/// force is the curves' (the Virtual Muscle's FL is about 0.32 at zero length).
#[test]
fn a_slack_rigid_tendon_transmits_nothing() {
    let p = mtu("slack", 0.15);
    let l0t = p.tendon_length_at_f0;
    let f0 = p.max_isometric_force;
    let vm = VirtualMuscle::new(
        p,
        Composition::default(),
        ActivationOptions::default(),
        Tendon::Rigid,
    )
    .unwrap();
    let mut y = vec![0.0; vm.state_dimension()];
    vm.initial_state(0.0, l0t + 0.1, 0.0, 5.0, &mut y).unwrap();
    let taut = vm.evaluate(l0t + 0.1, 0.0, 5.0, &y, None, 0.0);
    assert!(taut.tendon_force > 0.1, "{}", taut.tendon_force);
    for l_mt in [l0t, l0t - 0.01] {
        let out = vm.evaluate(l_mt, 0.0, 5.0, &y, None, 0.0);
        assert_eq!(
            (out.tendon_force, out.active, out.passive),
            (0.0, 0.0, 0.0),
            "at {l_mt} m"
        );
        let inv = vm.rigid_activation(l_mt, 0.0, 0.2 * f0).unwrap();
        assert!(inv.slack && inv.activation == 0.0, "{inv:?}");
    }
    let inv = vm.rigid_activation(l0t + 0.1, 0.0, 0.2 * f0).unwrap();
    assert!(
        !inv.slack && inv.activation > 0.0 && inv.activation < 1.0,
        "{inv:?}"
    );
}
