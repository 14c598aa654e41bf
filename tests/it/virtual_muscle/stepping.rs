//! The piecewise stepping of the MTU simulator (restarts at every input sample and at every
//! rise/fall switch of eq. 4.18) against the continuous integration it replaced, on a
//! gait-like trial with a jagged 60 Hz input like the inverted recruitment inputs of the walk
//! benchmark: the same solution at tight tolerance, within the tolerance's accuracy at
//! rtol 1e-6, and with far fewer rejected steps.

use super::dynamics::mtu;
use recruit::muscle::virtual_muscle::*;

/// 1.5 s at 60 Hz: the MTU length oscillates by ±3 % around 0.3 m at 1 Hz; the input is a
/// slow wave plus a deterministic jagged component, with runs at 0 and isolated spikes (the
/// shape of the activation-stage inverse along recruited activities).
fn jagged_trial() -> (Vec<f64>, Vec<f64>, Vec<f64>, Vec<f64>) {
    let n = 91;
    let w = 2.0 * std::f64::consts::PI;
    let times: Vec<f64> = (0..n).map(|k| k as f64 / 60.0).collect();
    let length = times
        .iter()
        .map(|&t| 0.3 * (1.0 + 0.03 * (w * t).sin()))
        .collect();
    let speed = times
        .iter()
        .map(|&t| 0.3 * 0.03 * w * (w * t).cos())
        .collect();
    let mut state = 0x2545_f491_4f6c_dd1d_u64;
    let neural = times
        .iter()
        .enumerate()
        .map(|(k, &t)| {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            let jitter = (state >> 11) as f64 / (1u64 << 53) as f64 - 0.5;
            match k % 23 {
                5 | 6 => 0.0,
                7 => 1.4,
                _ => (0.5 + 0.35 * (1.3 * w * t).sin() + 0.15 * jitter).max(0.0),
            }
        })
        .collect();
    (times, length, speed, neural)
}

fn worst_difference(a: &MtuResponse, b: &MtuResponse, f0: f64) -> f64 {
    a.tendon_force
        .iter()
        .zip(&b.tendon_force)
        .map(|(x, y)| (x - y).abs() / f0)
        .fold(0.0, f64::max)
}

#[test]
fn piecewise_stepping_gives_the_continuous_solution_with_few_rejected_steps() {
    let (times, length, speed, neural) = jagged_trial();
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    for set in [FibreSet::Seed, FibreSet::HumanFast] {
        let p = mtu("stepping", 0.2);
        let f0 = p.max_isometric_force;
        let m = VirtualMuscle::new(
            p,
            Composition::single(set),
            ActivationOptions::default(),
            Tendon::Compliant,
        )
        .unwrap();
        let tight = |stepping| SimulationSettings {
            rtol: 1e-10,
            atol: 1e-12,
            max_steps: 1_000_000,
            stepping,
            ..SimulationSettings::default()
        };
        let reference = tendon_force(&m, &input, &tight(Stepping::Continuous)).unwrap();
        // The same ODE: at rtol 1e-10 both steppings agree to the tolerance.
        let piecewise_tight = tendon_force(&m, &input, &tight(Stepping::Piecewise)).unwrap();
        let same = worst_difference(&piecewise_tight, &reference, f0);
        assert!(same < 1e-7, "{}: rtol 1e-10, {same} F0", set.name());
        for method in [Method::Rodas4, Method::Dopri5] {
            let at = |stepping| SimulationSettings {
                method,
                stepping,
                ..SimulationSettings::default()
            };
            let fast = tendon_force(&m, &input, &at(Stepping::Piecewise)).unwrap();
            let old = tendon_force(&m, &input, &at(Stepping::Continuous)).unwrap();
            let e_fast = worst_difference(&fast, &reference, f0);
            let e_old = worst_difference(&old, &reference, f0);
            eprintln!(
                "{} {method:?}: piecewise {:?} error {e_fast:.2e} F0; continuous {:?} error {e_old:.2e} F0",
                set.name(),
                fast.stats.steps,
                old.stats.steps
            );
            // rtol 1e-6 on states of order 1: the global force error stays within 1e-4 F0
            // (the tendon stiffness, c_T·L0/L0T ≈ 14 F0 per L0 here, times the fibre-length
            // error), as the continuous integration's does.
            assert!(e_fast < 1e-4, "{} {method:?}: {e_fast} F0", set.name());
            assert!(e_old < 1e-4, "{} {method:?}: {e_old} F0", set.name());
            // The kinks and switches no longer cost rejected steps.
            assert!(
                4 * fast.stats.steps.rejected <= old.stats.steps.rejected,
                "{} {method:?}: rejected {} vs {}",
                set.name(),
                fast.stats.steps.rejected,
                old.stats.steps.rejected
            );
            assert!(fast.stats.steps.steps() < old.stats.steps.steps());
        }
    }
}

#[test]
fn piecewise_stepping_reports_the_sampled_state_at_every_input_time() {
    // Each piece ends at a sample time, so the outputs are the integrated states there, and
    // they match a much tighter integration (rtol 1e-13) to 1e-8. (The continuous
    // integration's dense output is not the reference here: stepping across the jump of T_f at
    // a rise/fall switch it is itself 1.8e-8 off in f_int at rtol 1e-10, while the piecewise
    // states are within 4e-11.)
    let (times, length, speed, neural) = jagged_trial();
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let m = VirtualMuscle::new(
        mtu("states", 0.0),
        Composition::single(FibreSet::HumanSlow),
        ActivationOptions::default(),
        Tendon::Compliant,
    )
    .unwrap();
    let run = |rtol: f64| {
        tendon_force(
            &m,
            &input,
            &SimulationSettings {
                rtol,
                atol: rtol * 1e-2,
                max_steps: 10_000_000,
                stepping: Stepping::Piecewise,
                ..SimulationSettings::default()
            },
        )
        .unwrap()
    };
    let (a, b) = (run(1e-10), run(1e-13));
    assert_eq!(a.states.len(), b.states.len());
    let worst = a
        .states
        .iter()
        .zip(&b.states)
        .map(|(x, y)| (x - y).abs())
        .fold(0.0, f64::max);
    assert!(worst < 1e-8, "{worst}");
    assert!(a.states.iter().all(|x| x.is_finite()));
}
