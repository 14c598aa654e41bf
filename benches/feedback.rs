//! Proprioceptive feedback costs: one evaluation of 18 muscles' Ia (Chen & Poppele), II
//! (Poppele & Bouwman) and Ib (Houk & Simon) filters and rates, and a 5 s delay-differential
//! run (`ẋ = −k·x(t − τ)` at rtol 1e-10) through the dense-output history; and one
//! muscle-driven swing replay with every afferent on (homonymous Ia, II and Ib loops of every
//! muscle at the default gains and delays, feedforward from 151 recruited samples): seed
//! setup 5 (9 muscles) and Gait10dof18musc's walk (18 muscles, its right swing window), when the
//! reference data is present.

use std::cell::RefCell;
use std::hint::black_box;

use criterion::{Criterion, criterion_group, criterion_main};
use recruit::feedback::{
    AfferentBank, AfferentKind, ChenPoppele, FeedbackSettings, HoukSimon, IaModel, IiModel,
    MuscleSignals, Offset, PoppeleBouwman, ReflexLoop,
};
use recruit::replay::integrator::{DelayIntegrator, DenseHistory, Dopri5Settings, Span};

fn settings(muscles: usize) -> FeedbackSettings {
    let mut loops = Vec::new();
    for m in 0..muscles {
        for afferent in AfferentKind::ALL {
            loops.push(ReflexLoop {
                target: m,
                source: m,
                afferent,
                gain: 1e-3,
                offset: Offset::Reference,
                delay: 0.01,
            });
        }
    }
    FeedbackSettings {
        ia: IaModel::ChenPoppele(ChenPoppele::default()),
        ii: IiModel::PoppeleBouwman(PoppeleBouwman::default()),
        muscle_delays: vec![0.01; muscles],
        loops,
    }
}

fn bench(c: &mut Criterion) {
    let _ = HoukSimon::default();
    let bank = AfferentBank::new(&settings(18)).unwrap();
    let signals: Vec<MuscleSignals> = (0..18)
        .map(|m| MuscleSignals {
            stretch: 1e-3 * m as f64,
            velocity: 0.01,
            force: 0.3,
            emg: 0.2,
        })
        .collect();
    let mut x = vec![0.0; bank.order()];
    bank.steady_state(&signals, &mut x);
    let mut dx = vec![0.0; bank.order()];
    c.bench_function("feedback/bank_18_muscles_3_afferents", |b| {
        b.iter(|| {
            bank.derivative(black_box(&signals), black_box(&x), &mut dx);
            let mut sum = 0.0;
            for ch in 0..bank.channels.len() {
                sum += bank.rate(ch, &signals, &x);
            }
            black_box(sum)
        })
    });
    let (k, tau) = (1.3, 0.37);
    c.bench_function("feedback/dde_delayed_decay_5s_rtol1e-10", |b| {
        let history = RefCell::new(DenseHistory::new(0.0, &[1.0], tau));
        let mut integ =
            DelayIntegrator::new(1, Dopri5Settings::with_tolerances(1e-10, 1e-12), &[tau]).unwrap();
        b.iter(|| {
            history.borrow_mut().reset(0.0, &[1.0]);
            let mut sys = |t: f64, _x: &[f64], dx: &mut [f64]| {
                dx[0] = -k * history.borrow().eval_component(t - tau, 0);
            };
            let mut y = [1.0];
            integ
                .integrate(&mut sys, Span::new(0.0, 5.0), &mut y, &history, None)
                .unwrap();
            black_box(y[0])
        })
    });
}

fn muscle_driven(c: &mut Criterion) {
    use recruit::pipeline::replay::{
        DRIVE_TABLE_STEP, MuscleContext, MuscleDriveMode, MuscleRunOptions, default_table,
    };
    use recruit::replay::muscle_driven::MuscleIntegrator;
    use recruit::setup::{StrengthChoice, read_setup};
    let root = std::path::Path::new(env!("CARGO_MANIFEST_DIR"));
    if !root.join("../shared/data").is_dir() {
        eprintln!("skipped the muscle-driven benches: ../shared/data not found");
        return;
    }
    for (label, file, swing) in [
        (
            "feedback/muscle_driven_swing_all_afferents_9_muscles",
            "setup5.toml",
            false,
        ),
        (
            "feedback/muscle_driven_swing_all_afferents_18_muscles",
            "gait10dof18musc-walk.toml",
            true,
        ),
    ] {
        let mut setup = read_setup(&root.join("problems").join(file)).unwrap();
        setup.strength = StrengthChoice::VirtualMuscle;
        if swing {
            // The walk's muscles over the right swing (as the swing setup, all 18 muscles).
            let sw = read_setup(&root.join("problems/gait10dof18musc-swing.toml")).unwrap();
            setup.window = sw.window;
            setup.coordinates = sw.coordinates.clone();
            setup.criterion = sw.criterion;
        }
        let ctx = MuscleContext::new(&setup, None).unwrap();
        let table = ctx.feedback(&default_table(ctx.model())).unwrap();
        let forces = ctx.sampled_forces(151).unwrap();
        let opts = MuscleRunOptions {
            drive: MuscleDriveMode::Sampled(151),
            integrator: MuscleIntegrator::Dopri5 {
                rtol: 1e-6,
                atol: 1e-8,
            },
            feedback: Some(table),
            free: None,
            tabulate: Some(DRIVE_TABLE_STEP),
            ..MuscleRunOptions::default()
        };
        // As the study runs it: the feedforward tabulated once per sample count (its own
        // bench), then each replay interpolates it.
        let drive = ctx.drive_table(&opts, Some(&forces)).unwrap();
        let run = ctx.run_with_table(&opts, &drive).unwrap();
        eprintln!(
            "{label}: {} accepted + {} rejected steps, {:?}",
            run.replay.stats.accepted, run.replay.stats.rejected, run.replay.status
        );
        c.bench_function(&format!("{label}_drive_table"), |b| {
            b.iter(|| black_box(ctx.drive_table(&opts, Some(&forces)).unwrap().step()))
        });
        c.bench_function(label, |b| {
            b.iter(|| {
                black_box(
                    ctx.run_with_table(&opts, &drive)
                        .unwrap()
                        .replay
                        .metrics
                        .max,
                )
            })
        });
    }
}

criterion_group!(benches, bench, muscle_driven);
criterion_main!(benches);
