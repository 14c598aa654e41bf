//! Closed-loop replays (PD and spindle feedback), the PD gain search, and muscle forces
//! applied along their paths at the replayed posture.

use crate::common::models as replay_models;

use nalgebra::DMatrix;
use recruit::dynamics::{Workspace, forward_kinematics};
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry};
use recruit::replay::{
    ContinuousForces, Derivatives, Feedback, ForceBuffers, GrowthSettings, Interpolation,
    InverseDynamicsTorques, ONE_DEGREE, PdSearch, ReferenceState, Replay, ReplayIntegrator,
    ReplaySettings, ReplayStatus, SampledForces, growth_rate, sample_kinematics,
    sampled_inverse_dynamics, smallest_pd_scale, uniform_times,
};
use replay_models::*;

fn dopri(rtol: f64) -> ReplaySettings {
    ReplaySettings {
        integrator: ReplayIntegrator::Dopri5 {
            rtol,
            atol: rtol * 1e-2,
        },
        ..ReplaySettings::default()
    }
}

#[test]
fn pd_closed_loop_linearisation_matches_characteristic_roots() {
    // Upright pendulum with PD: ë = (λ² − s·kp) e − s·kv ė, roots of r² + s·kv r + s·kp − λ².
    let l = 0.9;
    let model = inverted_pendulum(l);
    let reference = Sines {
        terms: vec![(0.0, vec![])],
    }
    .reference((0.0, 1.0));
    let lambda2 = G / l;
    for scale in [0.05, 0.2, 1.0] {
        let s = ReplaySettings {
            feedback: Feedback::cmc(scale),
            ..dopri(1e-9)
        };
        let replay = Replay::new(&model, s).unwrap();
        let mut id = InverseDynamicsTorques::new(&model);
        let g = growth_rate(
            &replay,
            &reference,
            &mut id,
            0.0,
            1.0,
            &GrowthSettings::default(),
        )
        .unwrap();
        let (b, c) = (scale * 20.0, scale * 100.0 - lambda2);
        let disc = b * b - 4.0 * c;
        let want = if disc >= 0.0 {
            (-b + disc.sqrt()) / 2.0
        } else {
            -b / 2.0
        };
        println!(
            "scale {scale}: rate {:.6}, closed form {want:.6}",
            g.mean_jacobian_rate
        );
        assert!((g.mean_jacobian_rate - want).abs() < 1e-5 * (1.0 + want.abs()));
    }
}

#[test]
fn smallest_pd_scale_holds_an_unstable_replay_within_one_degree() {
    let model = inverted_double_pendulum();
    let t_end = 1.0;
    let reference = Sines {
        terms: vec![(0.0, vec![(0.15, 4.0, 0.0)]), (0.0, vec![(-0.2, 6.0, 0.5)])],
    }
    .reference((0.0, t_end));
    let times = uniform_times(0.0, t_end, 21).unwrap();
    let kin = sample_kinematics(&reference, &times, Derivatives::Spline).unwrap();
    let tau = sampled_inverse_dynamics(&model, &kin);
    let mut forces =
        SampledForces::generalized(&model, &times, &tau, Interpolation::Linear).unwrap();
    let replay = Replay::new(&model, dopri(1e-8)).unwrap();
    let open = replay.run(&reference, &mut forces, 0.0, t_end).unwrap();
    println!(
        "open loop: {}, max {:.3}°",
        open.status.describe(),
        open.metrics.max.to_degrees()
    );
    assert!(!open.status.completed() || open.metrics.max > ONE_DEGREE);
    let found = smallest_pd_scale(
        &replay,
        &reference,
        &mut forces,
        0.0,
        t_end,
        &PdSearch::default(),
    )
    .unwrap();
    let share = found.result.feedback.as_ref().unwrap();
    println!(
        "smallest scale {:.5} (fails at {:.5}) after {} replays: max error {:.4}°, feedback share {:.4}, RMS feedback {:?} vs open {:?}",
        found.scale,
        found.failing_scale,
        found.replays,
        found.result.metrics.max.to_degrees(),
        share.joint_share,
        share.rms_feedback,
        share.rms_open
    );
    assert!(found.result.status.completed());
    assert!(found.result.metrics.max < ONE_DEGREE);
    assert!(found.scale - found.failing_scale <= 0.01 * found.scale);
    // Independent check of the bracket: just below it, the error exceeds 1°.
    let below = replay
        .with_settings(ReplaySettings {
            feedback: Feedback::cmc(found.failing_scale),
            ..replay.settings().clone()
        })
        .unwrap()
        .run(&reference, &mut forces, 0.0, t_end)
        .unwrap();
    assert!(!below.status.completed() || below.metrics.max >= ONE_DEGREE);
    assert!(share.joint_share > 0.0 && share.joint_share < 0.5);
}

/// Reference-posture moment arms of the two arm muscles.
fn arm_moment_arms(
    model: &recruit::model::Model,
    ws: &mut Workspace,
    pw: &mut PathWorkspace,
    geom: &mut MuscleGeometry,
    q: f64,
) -> [f64; 2] {
    forward_kinematics(model, ws, &[q], &[0.0], &[0.0]);
    muscle_geometry(model, ws, &[q], &[0.0], pw, geom);
    [geom.moment_arms[(0, 0)], geom.moment_arms[(0, 1)]]
}

#[test]
fn co_contraction_acts_as_a_negative_spring_through_the_moment_arms() {
    // Hanging arm at rest, both muscles pulling f (r₁ = −r₂ at q = 0: no net moment). With the
    // tensions fixed and the moment arms following the posture, the linearised moment is
    // (k − m g c) e with k = f (r₁′ + r₂′): unstable when k > m g c, rate √((k − mgc)/I).
    let model = antagonist_arm();
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut geom = MuscleGeometry::new(&model);
    let r0 = arm_moment_arms(&model, &mut ws, &mut pw, &mut geom, 0.0);
    assert!((r0[0] + r0[1]).abs() < 1e-12, "{r0:?}");
    let h = 1e-5;
    let rp = arm_moment_arms(&model, &mut ws, &mut pw, &mut geom, h);
    let rm = arm_moment_arms(&model, &mut ws, &mut pw, &mut geom, -h);
    let dr = [(rp[0] - rm[0]) / (2.0 * h), (rp[1] - rm[1]) / (2.0 * h)];
    let (m, c, icom) = (2.0, 0.2, 0.02);
    let mgc = m * G * c;
    let inertia = icom + m * c * c;
    let reference = Sines {
        terms: vec![(0.0, vec![])],
    }
    .reference((0.0, 1.0));
    let replay = Replay::new(&model, dopri(1e-9)).unwrap();
    for f in [10.0, 100.0] {
        let k = f * (dr[0] + dr[1]);
        let mut src = ContinuousForces(move |_: &ReferenceState<'_>, out: &mut ForceBuffers| {
            out.muscles.copy_from_slice(&[f, f]);
            Ok(())
        });
        let g = growth_rate(
            &replay,
            &reference,
            &mut src,
            0.0,
            1.0,
            &GrowthSettings::default(),
        )
        .unwrap();
        let want = ((k - mgc) / inertia).max(0.0).sqrt();
        println!(
            "f = {f} N: k = {k:.3} N·m/rad (mgc {mgc:.3}), rate {:.6}, closed form {want:.6}",
            g.mean_jacobian_rate
        );
        assert!((g.mean_jacobian_rate - want).abs() < 1e-4 * (1.0 + want));
    }
    // The same tensions as fixed torques (moment arms frozen at the reference) are neutral:
    // the hanging arm just oscillates.
    let mut id = InverseDynamicsTorques::new(&model);
    let g0 = growth_rate(
        &replay,
        &reference,
        &mut id,
        0.0,
        1.0,
        &GrowthSettings::default(),
    )
    .unwrap();
    assert!(g0.mean_jacobian_rate.abs() < 1e-6);
}

#[test]
fn spindle_feedback_damps_a_perturbed_muscle_replay() {
    let model = antagonist_arm();
    let t_end = 2.0;
    let reference = Sines {
        terms: vec![(0.0, vec![(0.3, 4.0, 0.0)])],
    }
    .reference((0.0, t_end));
    // Continuous unique recruitment: the agonist carries the ID moment.
    let mut src = agonist_forces();
    let base = Replay::new(&model, dopri(1e-8)).unwrap();
    let exact = base.run(&reference, &mut src, 0.0, t_end).unwrap();
    assert!(exact.metrics.max < 1e-6, "{}", exact.metrics.max);
    let mut y0 = base.reference_state(&reference, 0.0).unwrap();
    y0[0] += 0.05;
    let late_max = |r: &recruit::replay::ReplayResult| {
        let mut m = 0.0f64;
        for (i, &t) in r.times.iter().enumerate() {
            if t >= t_end - 0.5 {
                m = m.max((r.q[(i, 0)] - r.q_ref[(i, 0)]).abs());
            }
        }
        m
    };
    let open = base
        .run_from(&reference, &mut src, 0.0, t_end, &y0)
        .unwrap();
    let spindle = |delay_s: f64| {
        Replay::new(
            &model,
            ReplaySettings {
                feedback: Feedback::Spindle {
                    length_gain: 0.2,
                    velocity_gain: 0.02,
                    delay_s,
                },
                ..dopri(1e-8)
            },
        )
        .unwrap()
    };
    let r0 = spindle(0.0)
        .run_from(&reference, &mut src, 0.0, t_end, &y0)
        .unwrap();
    let r_tiny = spindle(1e-4)
        .run_from(&reference, &mut src, 0.0, t_end, &y0)
        .unwrap();
    let r_delay = spindle(0.02)
        .run_from(&reference, &mut src, 0.0, t_end, &y0)
        .unwrap();
    let share = r0.feedback.as_ref().unwrap();
    println!(
        "late error: open {:.4e}, spindle {:.4e}, delay 0.1 ms {:.4e}, delay 20 ms {:.4e}; muscle share {:?}, joint share {:.4}; stats {:?} / {:?}",
        late_max(&open),
        late_max(&r0),
        late_max(&r_tiny),
        late_max(&r_delay),
        share.muscle_share,
        share.joint_share,
        r0.stats,
        r_delay.stats
    );
    assert!(late_max(&open) > 0.02);
    assert!(late_max(&r0) < 0.2 * late_max(&open));
    assert!(late_max(&r_delay) < 0.5 * late_max(&open));
    // A vanishing delay reproduces the undelayed loop (the history interpolation is sound):
    // the trajectories differ by far less than the perturbation.
    let mut diff = 0.0f64;
    for (i, &t) in r0.times.iter().enumerate() {
        if let Some(j) = r_tiny.times.iter().position(|&s| (s - t).abs() < 1e-12) {
            diff = diff.max((r0.q[(i, 0)] - r_tiny.q[(j, 0)]).abs());
        }
    }
    println!("delay 0 vs 0.1 ms: max difference {diff:.3e} rad");
    assert!(diff < 2e-3 * 0.05);
    let ms = share.muscle_share.unwrap();
    assert!(ms > 0.0 && ms < 1.0);
    assert_eq!(r_delay.status, ReplayStatus::Completed);
    let _ = DMatrix::<f64>::zeros(0, 0);
}
