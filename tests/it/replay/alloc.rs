//! A replay does not allocate per step: the allocation count of a whole replay (muscles,
//! actuator-free model, PD feedback) does not grow with the number of integrator steps.

use crate::common::models as replay_models;

use crate::common::alloc::allocations;
use recruit::replay::{Feedback, Replay, ReplayIntegrator, ReplaySettings};
use replay_models::*;

#[test]
fn replay_allocations_do_not_grow_with_steps() {
    let model = antagonist_arm();
    let reference = Sines {
        terms: vec![(0.0, vec![(0.3, 4.0, 0.0)])],
    }
    .reference((0.0, 10.0));
    // Exact continuous recruitment (the agonist carries the inverse-dynamics moment), so that
    // no error event fires (a located event records its state, which allocates).
    let mut src = agonist_forces();
    let count = |t_end: f64, src: &mut dyn recruit::replay::ForceSource| {
        let replay = Replay::new(
            &model,
            ReplaySettings {
                integrator: ReplayIntegrator::Dopri5 {
                    rtol: 1e-9,
                    atol: 1e-11,
                },
                feedback: Feedback::cmc(1.0),
                output_interval: t_end / 4.0,
                divergence_bound: 100.0,
                ..ReplaySettings::default()
            },
        )
        .unwrap();
        let before = allocations();
        let r = replay.run(&reference, src, 0.0, t_end).unwrap();
        let n = allocations() - before;
        (n, r.stats.accepted, r.times.len())
    };
    let (short, s_steps, s_rows) = count(1.0, &mut src);
    let (long, l_steps, l_rows) = count(8.0, &mut src);
    println!("1 s: {short} allocations, {s_steps} steps; 8 s: {long} allocations, {l_steps} steps");
    assert_eq!(s_rows, l_rows);
    assert!(l_steps > 4 * s_steps);
    assert_eq!(short, long, "allocations grew with the number of steps");
}
