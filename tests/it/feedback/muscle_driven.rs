//! The muscle-driven replay with every loop off reproduces the force-driven one: strength
//! `virtual-muscle`, continuous recruitment, the feedforward inverted at the integrator's
//! times; on frames where no muscle is overloaded the Virtual Muscles' tendon forces equal the
//! recruited forces within 1e-6·F0, and the motion equals the continuous force-driven replay
//! within the integrator's tolerance (seed setup 5 and Gait10dof18musc's swing).

use recruit::pipeline::replay::{MuscleContext, MuscleRunOptions};
use recruit::replay::muscle_driven::MuscleIntegrator;
use recruit::setup::{StrengthChoice, read_setup};
use std::path::Path;

fn setup(name: &str) -> recruit::setup::Setup {
    let mut s = read_setup(
        &Path::new(env!("CARGO_MANIFEST_DIR"))
            .join("problems")
            .join(name),
    )
    .unwrap();
    s.strength = StrengthChoice::VirtualMuscle;
    s
}

/// Runs both replays and checks the two claims; returns (force error / F0 on clean frames,
/// motion difference in rad, overloaded frames, frames).
fn check(name: &str, integrator: MuscleIntegrator) -> (f64, f64, usize, usize) {
    let mut ctx = MuscleContext::new(&setup(name), None).unwrap();
    let opts = MuscleRunOptions {
        integrator,
        ..MuscleRunOptions::default()
    };
    let md = ctx.run(&opts, None).unwrap();
    assert!(
        md.replay.status.completed(),
        "{name}: {:?}",
        md.replay.status
    );
    let fd = ctx.force_replay_continuous(1e-8, 1e-10).unwrap();
    assert!(fd.status.completed(), "{name}: {:?}", fd.status);
    let f0: Vec<f64> = ctx
        .model()
        .muscles
        .iter()
        .map(|m| m.max_isometric_force)
        .collect();
    let nm = f0.len();
    let nr = md.replay.times.len();
    let mut force_err = 0.0f64;
    let mut worst = (0, 0);
    let mut clean = 0;
    for r in 0..nr {
        if md.overloaded[r] {
            continue;
        }
        clean += 1;
        for m in 0..nm {
            let e = (md.force[(r, m)] - md.target_force[(r, m)]).abs() / f0[m];
            if e > force_err {
                force_err = e;
                worst = (r, m);
            }
        }
    }
    // Motion: the same 1 ms grid.
    assert_eq!(fd.times.len(), nr, "{name}: grids differ");
    let mut motion = 0.0f64;
    for r in 0..nr {
        assert!((fd.times[r] - md.replay.times[r]).abs() < 1e-12);
        for k in 0..md.replay.q.ncols() {
            motion = motion.max((fd.q[(r, k)] - md.replay.q[(r, k)]).abs());
        }
    }
    eprintln!(
        "{name}: {} frames, {} overloaded ({} clean); max |F − F_rec|/F0 = {force_err:.3e} (t = {:.4} s, {}); max |q_md − q_fd| = {motion:.3e} rad; force-driven max error vs measured {:.3e} rad; steps {:?}",
        nr,
        md.overloaded_frames(),
        clean,
        md.replay.times[worst.0],
        ctx.model().muscles[worst.1].name,
        fd.metrics.max,
        md.replay.stats
    );
    for m in 0..nm {
        let n = (0..nr).filter(|&r| md.overloaded_muscle[(r, m)]).count();
        if n > 0 {
            eprintln!("  {} overloaded on {n} frames", ctx.model().muscles[m].name);
        }
    }
    (force_err, motion, md.overloaded_frames(), nr)
}

#[test]
fn setup5_muscle_driven_without_feedback_equals_force_driven() {
    crate::require_data!();
    let (force, motion, overloaded, frames) = check("setup5.toml", MuscleIntegrator::default());
    assert!(overloaded < frames, "every frame overloaded");
    assert!(force <= 1e-6, "muscle force error {force:e} F0");
    assert!(motion <= 1e-6, "motion difference {motion:e} rad");
}

#[test]
fn gait_swing_muscle_driven_without_feedback_equals_force_driven() {
    crate::require_data!();
    let (force, motion, overloaded, frames) =
        check("gait10dof18musc-swing.toml", MuscleIntegrator::default());
    assert!(overloaded < frames, "every frame overloaded");
    assert!(force <= 1e-6, "muscle force error {force:e} F0");
    assert!(motion <= 1e-6, "motion difference {motion:e} rad");
}
