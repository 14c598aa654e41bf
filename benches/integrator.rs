//! Integrating a passive double pendulum (`ModelBuilder` → `forward_dynamics`) for 5 s with
//! adaptive DOPRI5 at rtol = atol = 1e-8, and with fixed-step RK4 at h = 1 ms for comparison.
//!
//! Needs in Cargo.toml:
//! ```toml
//! [[bench]]
//! name = "integrator"
//! harness = false
//! ```

use criterion::{Criterion, criterion_group, criterion_main};
use recruit::dynamics::{Workspace, forward_dynamics};
use recruit::model::{Body, JointSpec, Model, ModelBuilder};
use recruit::replay::integrator::{Dopri5, Dopri5Settings, Fallible, FixedMethod, FixedStep, Span};
use recruit::spatial::{Mat3, Transform, Vec3};
use std::hint::black_box;

fn pin(name: &str, parent: &str, child: &str, at: Vec3) -> JointSpec {
    JointSpec::pin(
        name,
        parent,
        child,
        Transform::from_pose(Mat3::identity(), at),
        format!("{name}_angle"),
    )
}

fn link(name: &str, m: f64, c: f64, l: f64) -> Body {
    let i = m * l * l / 12.0;
    Body {
        name: name.into(),
        mass: m,
        com: Vec3::new(0.0, -c, 0.0),
        inertia: Mat3::from_diagonal(&Vec3::new(i, i, i)),
    }
}

fn double_pendulum() -> Model {
    let mut b = ModelBuilder::new("double_pendulum");
    b.bodies.push(link("upper", 1.3, 0.45, 0.9));
    b.bodies.push(link("lower", 0.8, 0.35, 0.7));
    b.joints
        .push(pin("shoulder", "ground", "upper", Vec3::zeros()));
    b.joints
        .push(pin("elbow", "upper", "lower", Vec3::new(0.0, -0.9, 0.0)));
    b.build().unwrap()
}

fn bench(c: &mut Criterion) {
    let model = double_pendulum();
    let mut ws = Workspace::new(&model);
    let zeros = [0.0; 2];
    let mut sys = Fallible(|_t: f64, y: &[f64], d: &mut [f64]| {
        forward_dynamics(&model, &mut ws, &y[..2], &y[2..], &zeros, &[])?;
        d[..2].copy_from_slice(&y[2..]);
        d[2..].copy_from_slice(ws.qdd.as_slice());
        Ok::<(), recruit::dynamics::CholeskyError>(())
    });
    let y0 = [1.2, -0.8, 0.0, 0.5];
    let mut dopri = Dopri5::new(4, Dopri5Settings::with_tolerances(1e-8, 1e-8)).unwrap();
    c.bench_function("double_pendulum_dopri5_rtol1e-8_5s", |b| {
        b.iter(|| {
            let mut y = y0;
            let out = dopri.solve(&mut sys, Span::new(0.0, 5.0), &mut y).unwrap();
            black_box((y, out.stats))
        })
    });
    let mut rk4 = FixedStep::new(FixedMethod::Rk4, 4);
    c.bench_function("double_pendulum_rk4_h1ms_5s", |b| {
        b.iter(|| {
            let mut y = y0;
            rk4.integrate(&mut sys, Span::new(0.0, 5.0), &mut y, 5000)
                .unwrap();
            black_box(y)
        })
    });
}

criterion_group!(benches, bench);
criterion_main!(benches);
