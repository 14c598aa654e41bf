//! Grid and calibration on a stub muscle whose force is known in closed form.

use super::*;

/// A static saturating muscle: F = F0 · f / (1 + f) (no dynamics), or F0 · a for an activation.
struct Stub;

impl ForceModel for Stub {
    fn describe(&self) -> String {
        "stub".into()
    }
    fn tendon_force(&self, run: &MuscleRun<'_>, force: &mut [f64]) -> Result<(), EmgError> {
        let f0 = run.drive.parameters.max_isometric_force;
        match run.input {
            NeuralInput::Frequency(f) => {
                for (o, v) in force.iter_mut().zip(f) {
                    *o = f0 * v / (1.0 + v);
                }
            }
            NeuralInput::Activation(a) => {
                for (o, v) in force.iter_mut().zip(a) {
                    *o = f0 * v;
                }
            }
        }
        Ok(())
    }
}

fn drive(name: &str, f0: f64, e: Vec<f64>) -> MuscleDrive {
    let n = e.len();
    MuscleDrive {
        parameters: MuscleParameters {
            name: name.into(),
            max_isometric_force: f0,
            optimal_fiber_length: 0.05,
            tendon_slack_length: 0.3,
            pennation_at_optimal: 0.0,
        },
        length: vec![0.35; n],
        speed: vec![0.0; n],
        moment_arm: vec![-0.05; n],
        excitation: e,
    }
}

/// Soleus (factor s) and a two-muscle gastrocnemius (factor g) with different EMG shapes;
/// the target is the stub's force at (s, g).
fn setup_at(s: f64, g: f64) -> (Vec<MuscleDrive>, Target, [FactorAxis; 2]) {
    let n = 301;
    let t: Vec<f64> = (0..n).map(|k| k as f64 * 1e-3).collect();
    let e1: Vec<f64> = t
        .iter()
        .map(|t| (std::f64::consts::PI * t / 0.3).sin().powi(2))
        .collect();
    let e2: Vec<f64> = t.iter().map(|t| (t / 0.3).powi(3)).collect();
    let drives = vec![
        drive("sol", 3000.0, e1),
        drive("gl", 800.0, e2.clone()),
        drive("gm", 1600.0, e2),
    ];
    let f = |f0: f64, s: f64, e: f64| f0 * s * e / (1.0 + s * e);
    let y: Vec<f64> = (0..n)
        .map(|k| {
            f(3000.0, s, drives[0].excitation[k])
                + f(800.0, g, drives[1].excitation[k])
                + f(1600.0, g, drives[2].excitation[k])
        })
        .collect();
    let target = Target {
        kind: TargetKind::Force,
        moment: y.iter().map(|v| -0.05 * v).collect(),
        reference_arm: vec![-0.05; n],
        time: t,
        cost: CostTarget::constant_band(y, 25.0, 10),
    };
    let axes = [
        FactorAxis {
            name: "soleus".into(),
            muscles: vec!["sol".into()],
            start: 0.0,
            step: 0.1,
            count: 60,
        },
        FactorAxis {
            name: "gastrocnemius".into(),
            muscles: vec!["gl".into(), "gm".into()],
            start: 0.0,
            step: 0.1,
            count: 250,
        },
    ];
    (drives, target, axes)
}

/// The grid problem of `drives` and `target` on the stub muscle, linear neural model, 1 kHz.
fn problem<'a>(drives: &'a [MuscleDrive], target: &'a Target) -> Problem<'a> {
    Problem {
        model: &Stub,
        neural: NeuralModel::Linear,
        drives,
        target,
        dt: 1e-3,
    }
}

/// Off the 0.1 lattice.
fn setup() -> (Vec<MuscleDrive>, Target, [FactorAxis; 2]) {
    setup_at(2.03, 7.07)
}

#[test]
fn grid_finds_a_lattice_target_exactly_and_counts_simulations() {
    let (drives, target, axes) = setup_at(2.0, 7.0);
    let p = problem(&drives, &target);
    let g = run_grid(&p, &axes).unwrap();
    assert_eq!(g.curves, 15_000);
    assert_eq!(g.simulations, 60 + 2 * 250);
    for c in [Cost::Mean, Cost::Absolute, Cost::Squared] {
        let [s, gg] = g.best_factors(c);
        assert!(
            (s - 2.0).abs() < 1e-9 && (gg - 7.0).abs() < 1e-9,
            "{c:?}: {s} {gg}"
        );
    }
    // The band costs are zero on a plateau around the target (a valley of ties: the first
    // in row-major order is reported); the target itself is on it.
    let at = 20 * 250 + 70;
    for c in Cost::ALL {
        assert!(g.best_value(c).abs() < 1e-9, "{c:?}");
        assert!(g.costs[at][c.number() - 1].abs() < 1e-9, "{c:?}");
    }
    assert!(g.near_minimum(Cost::SimpleBand, 0.0) > 1);
    // The summed best curve equals a direct evaluation at the argmin.
    let direct = target.cost.all(&g.best_curves[2]);
    assert_eq!(direct[2], g.best_value(Cost::Squared));
}

#[test]
fn grid_is_independent_of_the_thread_count() {
    let (drives, target, axes) = setup();
    let p = problem(&drives, &target);
    let run = |threads| {
        rayon::ThreadPoolBuilder::new()
            .num_threads(threads)
            .build()
            .unwrap()
            .install(|| run_grid(&p, &axes).unwrap())
    };
    let (a, b) = (run(1), run(3));
    assert_eq!(a.costs, b.costs);
    assert_eq!(a.argmin, b.argmin);
}

#[test]
fn calibration_beats_the_grid_with_ten_times_fewer_curves() {
    let (drives, target, axes) = setup();
    let p = problem(&drives, &target);
    let g = run_grid(&p, &axes).unwrap();
    for c in [Cost::Absolute, Cost::Squared] {
        let s = CalibrationSettings {
            measure: FitMeasure::Cost(c),
            ..Default::default()
        };
        let r = calibrate(&p, &axes, &s).unwrap();
        assert!(r.curves * 10 <= g.curves, "{} curves", r.curves);
        assert!(
            r.objective <= g.best_value(c),
            "{c:?}: {} > {}",
            r.objective,
            g.best_value(c)
        );
        assert!(
            (r.values[0] - 2.03).abs() < 0.02 && (r.values[1] - 7.07).abs() < 0.05,
            "{r:?}"
        );
    }
}

#[test]
fn zero_grid_steps_is_an_error_naming_file_and_setting() {
    let (_, _, mut axes) = setup();
    axes[1].count = 0;
    let e = axes[1]
        .validate("problems/x.toml", "grid.factor[1]")
        .unwrap_err();
    assert!(
        e.to_string().contains("problems/x.toml") && e.to_string().contains("grid.factor[1].count")
    );
    axes[1].count = 5;
    axes[1].step = 0.0;
    assert!(
        axes[1]
            .validate("f", "grid.factor[1]")
            .unwrap_err()
            .to_string()
            .contains("step")
    );
}
