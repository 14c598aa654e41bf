//! The integrators do not allocate per step: after construction, a whole adaptive integration
//! (with a hook, and with non-triggering events) and a fixed-step run perform no heap
//! allocation at all. Counted with a global allocator wrapper.

use crate::common::alloc::allocations;
use recruit::replay::integrator::{
    Dopri5, Dopri5Settings, Event, FixedMethod, FixedStep, Span, StepControl, StepView,
};

fn oscillator(_t: f64, y: &[f64], d: &mut [f64]) {
    d[0] = y[1];
    d[1] = -y[0];
}

// One test only, so no other test thread allocates while counting.
#[test]
fn integration_does_not_allocate() {
    let mut integ = Dopri5::new(2, Dopri5Settings::with_tolerances(1e-10, 1e-10)).unwrap();
    let mut fixed = FixedStep::new(FixedMethod::Dopri5, 2);
    let mut y = [1.0, 0.0];
    let mut steps = 0usize;
    let mut hook = |_v: &StepView<'_>| {
        steps += 1;
        StepControl::Continue
    };
    // An event that never fires (y[0] > −2 always).
    let mut events = [Event::new(|_t, y: &[f64]| y[0] + 2.0)];

    let before = allocations();
    let out = integ
        .integrate(
            &mut oscillator,
            Span::new(0.0, 50.0),
            &mut y,
            &mut events,
            Some(&mut hook),
        )
        .unwrap();
    fixed
        .integrate(&mut oscillator, Span::new(0.0, 10.0), &mut y, 1000)
        .unwrap();
    let after = allocations();

    assert!(out.stats.accepted > 500, "{:?}", out.stats);
    assert_eq!(steps, out.stats.accepted);
    assert!(out.events.is_empty());
    assert_eq!(after - before, 0, "allocations during integration");
}
