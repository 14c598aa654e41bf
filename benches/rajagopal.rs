//! Rajagopal 2016 walk (80 muscles, 42 wrapping; the pipeline's 6 residuals and 10 reserves plus
//! the model's 17 coordinate actuators, 33 in all; 29 balanced coordinates), the ID window 0.45–1.8
//! s (136 frames) on the ID tool's 6 Hz kinematics: per-frame recruitment alone (Σa² and min/max
//! strict, one thread) and with the frame's assembly (forward kinematics, the 80 paths with their
//! wrapping and `−∂L/∂q`, actuator columns, external loads, RNEA). Needs
//! `../shared/data/opensim/rajagopal2016/`; without it the benchmarks print a message and do
//! nothing. Figures (README, "Rajagopal 2016"; 2026-12-17 14:03 UTC, idle 2-core machine at load
//! average 1.2–1.6): Σa² 14.6 µs per frame alone and 1.18 ms with the assembly; min/max strict
//! 72.8 µs and 1.46 ms; assembly alone 1.34 ms (the wrapping muscles' central differences, mostly
//! the gastrocnemii's tangency refinement).

use std::hint::black_box;
use std::path::{Path, PathBuf};
use std::time::{Duration, Instant};

use criterion::{Criterion as Bench, criterion_group, criterion_main};
use recruit::dynamics::ExternalLoad;
use recruit::io::{ExternalLoads, read_actuators, read_external_loads, read_osim};
use recruit::model::Model;
use recruit::motion::read_table;
use recruit::muscle::strength::{MuscleParameters, StrengthModel};
use recruit::recruit::{Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, solve_trial};
use recruit::spatial::Vec3;
use recruit::trial::{FrameSpec, FrameWorkspace, recruitment_frame};

fn data() -> Option<PathBuf> {
    let d = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data/opensim/rajagopal2016");
    if d.is_dir() {
        Some(d)
    } else {
        eprintln!("{} not found: Rajagopal benchmarks skipped", d.display());
        None
    }
}

struct Trial {
    model: Model,
    loads: ExternalLoads,
    params: Vec<MuscleParameters>,
    balanced: Vec<usize>,
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    udot: Vec<Vec<f64>>,
}

fn trial(dir: &Path) -> Trial {
    let (model, _) = read_osim(dir.join("subject_scaled_walk.osim")).unwrap();
    let (specs, _) = read_actuators(dir.join("cmc_actuators.xml"), &model).unwrap();
    let mut b = model.to_builder();
    b.actuators.extend(specs);
    let model = b.build().unwrap();
    let kin = read_table(dir.join("reference/id_kinematics_lp6.csv")).unwrap();
    let names = model.coordinate_names();
    let pick = |s: &str| -> Vec<Vec<f64>> {
        (0..kin.rows())
            .map(|k| {
                names
                    .iter()
                    .map(|n| kin.column(&format!("{n}{s}")).unwrap()[k])
                    .collect()
            })
            .collect()
    };
    Trial {
        loads: read_external_loads(dir.join("grf_walk.xml"), &model).unwrap(),
        params: model
            .muscles
            .iter()
            .map(MuscleParameters::from_muscle)
            .collect(),
        balanced: model.independent_coordinates(),
        time: kin.time.clone(),
        q: pick("_q"),
        u: pick("_u"),
        udot: pick("_udot"),
        model,
    }
}

/// Assembles every frame into `frames` (allocated once by the caller).
fn assemble(t: &Trial, ws: &mut FrameWorkspace, frames: &mut [Frame]) {
    let strength = StrengthModel::Constant;
    let spec = FrameSpec {
        model: &t.model,
        strength: &strength,
        params: &t.params,
        balanced: &t.balanced,
    };
    let zero = ExternalLoad {
        body: 0,
        force: Vec3::zeros(),
        point: Vec3::zeros(),
        torque: Vec3::zeros(),
    };
    for (k, frame) in frames.iter_mut().enumerate() {
        let time = t.time[k];
        recruitment_frame(
            &spec,
            ws,
            time,
            &t.q[k],
            &t.u[k],
            &t.udot[k],
            |w, out| {
                out.resize(t.loads.len(), zero);
                t.loads.evaluate(time, w, out);
                Ok::<(), ()>(())
            },
            frame,
        )
        .unwrap();
    }
}

fn frames(t: &Trial) -> Vec<Frame> {
    let strength = StrengthModel::Constant;
    let spec = FrameSpec {
        model: &t.model,
        strength: &strength,
        params: &t.params,
        balanced: &t.balanced,
    };
    let mut frames = vec![spec.empty_frame(); t.time.len()];
    assemble(
        t,
        &mut FrameWorkspace::for_balanced(&t.model, &t.balanced),
        &mut frames,
    );
    frames
}

fn recruiter(t: &Trial, frames: &[Frame], criterion: Criterion) -> Recruiter {
    let strength = StrengthModel::Constant;
    let spec = FrameSpec {
        model: &t.model,
        strength: &strength,
        params: &t.params,
        balanced: &t.balanced,
    };
    let problem =
        RecruitProblem::from_frames(spec.row_names(), spec.unknowns(true), frames).unwrap();
    Recruiter::new(
        problem,
        RecruitSettings::with_criterion(criterion),
        &frames[0],
    )
    .unwrap()
}

const CRITERIA: [(&str, Criterion); 2] = [
    ("quadratic", Criterion::Quadratic { linear_weight: 0.0 }),
    ("minmax_strict", Criterion::MinMaxStrict),
];

fn per_frame(c: &mut Bench) {
    let Some(dir) = data() else { return };
    let t = trial(&dir);
    let mut frames = frames(&t);
    let pool = rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap();
    let mut g = c.benchmark_group("rajagopal_80m_33a_per_frame");
    for (name, crit) in CRITERIA {
        let rec = recruiter(&t, &frames, crit);
        let n = frames.len() as u32;
        g.bench_function(format!("{name}/recruitment"), |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    black_box(pool.install(|| solve_trial(&rec, &frames)));
                }
                start.elapsed() / n
            })
        });
        let mut ws = FrameWorkspace::for_balanced(&t.model, &t.balanced);
        g.bench_function(format!("{name}/with_geometry"), |b| {
            b.iter_custom(|iters| {
                let start = Instant::now();
                for _ in 0..iters {
                    assemble(&t, &mut ws, &mut frames);
                    black_box(pool.install(|| solve_trial(&rec, &frames)));
                }
                start.elapsed() / n
            })
        });
    }
    let mut ws = FrameWorkspace::for_balanced(&t.model, &t.balanced);
    g.bench_function("geometry_only", |b| {
        b.iter_custom(|iters| {
            let start = Instant::now();
            for _ in 0..iters {
                assemble(&t, &mut ws, &mut frames);
            }
            start.elapsed() / frames.len() as u32
        })
    });
    g.finish();
}

criterion_group! {
    name = benches;
    config = Bench::default().sample_size(10).warm_up_time(Duration::from_millis(500)).measurement_time(Duration::from_secs(3));
    targets = per_frame
}
criterion_main!(benches);
