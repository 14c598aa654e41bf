//! Recruitment benchmarks: per-frame time for 18 muscles + 10 actuators per criterion (with
//! and without the certified shortcuts), the 151-frame trial per criterion on 1 and 2 threads,
//! and scaling with the muscle count. Synthetic gait-like data (`recruit::recruit::synthetic`).
//!
//! Figures measured 2026-12-14 (release; 2-core machine with load average ~7 from other jobs,
//! so absolute times are pessimistic and 2 threads gain little; OpenSim Static Optimization
//! on Gait10dof18musc here: about 10 ms per frame):
//!
//! | criterion | per frame, shortcuts on | per frame, Clarabel only | 151 frames, 1 / 2 threads |
//! |---|---:|---:|---:|
//! | linear | 149 µs | 157 µs | 17.2 / 15.6 ms |
//! | quadratic (Σa²) | **17 µs** | 123 µs | 2.7 / 2.6 ms |
//! | polynomial p = 3 | 50 µs | 680 µs | 10.4 / 11.4 ms |
//! | polynomial p = 10 | 321 µs | 1.8 ms | 67 / 68 ms |
//! | polynomial p = 50 | 4.2 ms | 11.1 ms | 720 / 556 ms |
//! | min/max strict | **19 µs** | 721 µs | 4.6 / 2.9 ms |
//! | MinMaxAux | (none) 230–360 µs | 230 µs | 52 / 59 ms |
//! | one-shot min/max | (none) 101 µs | 107 µs | 20 / 23 ms |
//!
//! Scaling, µs per frame (muscles split over two legs; shortcuts on):
//!
//! | muscles | Σa² | p = 3 | min/max strict |
//! |---:|---:|---:|---:|
//! | 10 | 21 | 66 | 13 |
//! | 50 | 40 | 258 | 143 |
//! | 100 | 79 | 395 | 702 |
//! | 300 | 276 | 1580 | 7766 |
//!
//! The "Clarabel only" column includes the certified Newton polish of the smooth criteria.
//!
//! 2026-12-17: min/max strict by the revised simplex on the equilibrium rows, 233 k → 171 k
//! instructions per frame (callgrind), about 14 µs per frame (README, "Min/max strict by a
//! revised simplex").
//!
//! 2026-12-17: min/max strict from the previous frame's optimal bases within a chunk, ≈ 106 k
//! instructions per frame (≈ 179 k with every frame cold), about 8.6 µs per frame by instruction
//! count (README, "Min/max strict: warm start from the previous frame").

use std::hint::black_box;
use std::time::Duration;

use criterion::{Criterion as Bench, criterion_group, criterion_main};
use recruit::recruit::synthetic::{GaitOptions, gait_like};
use recruit::recruit::{Criterion, RecruitSettings, Recruiter, solve_trial};

const CRITERIA: [(&str, Criterion); 8] = [
    ("linear", Criterion::Linear),
    ("quadratic", Criterion::Quadratic { linear_weight: 0.0 }),
    ("poly3", Criterion::Polynomial { power: 3.0 }),
    ("poly10", Criterion::Polynomial { power: 10.0 }),
    ("poly50", Criterion::Polynomial { power: 50.0 }),
    ("minmax_strict", Criterion::MinMaxStrict),
    (
        "minmax_aux",
        Criterion::MinMaxAux {
            eps1: 1e-3,
            eps2: 1e-3,
        },
    ),
    ("minmax_oneshot", Criterion::MinMax),
];

/// A one-thread pool, built once per benchmark (outside the timed loop: building a pool
/// spawns a thread, which is not part of a frame's cost).
fn one_thread_pool() -> rayon::ThreadPool {
    rayon::ThreadPoolBuilder::new()
        .num_threads(1)
        .build()
        .unwrap()
}

fn per_frame(c: &mut Bench) {
    let (p, frames) = gait_like(&GaitOptions::default());
    let mut g = c.benchmark_group("per_frame_18m_10a");
    for (name, crit) in CRITERIA {
        for fast in [true, false] {
            let s = RecruitSettings {
                fast_path: fast,
                ..RecruitSettings::with_criterion(crit)
            };
            let rec = Recruiter::new(p.clone(), s, &frames[0]).unwrap();
            // A whole trial on one thread, divided by its frame count: includes the warm start.
            let pool = one_thread_pool();
            g.bench_function(format!("{name}/fast_{fast}"), |b| {
                b.iter_custom(|iters| {
                    let t = std::time::Instant::now();
                    for _ in 0..iters {
                        black_box(pool.install(|| solve_trial(&rec, &frames)));
                    }
                    t.elapsed() / frames.len() as u32
                })
            });
        }
    }
    g.finish();
}

fn trial_threads(c: &mut Bench) {
    let (p, frames) = gait_like(&GaitOptions::default());
    let mut g = c.benchmark_group("trial_151_frames");
    for (name, crit) in CRITERIA {
        let rec =
            Recruiter::new(p.clone(), RecruitSettings::with_criterion(crit), &frames[0]).unwrap();
        for threads in [1, 2] {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            g.bench_function(format!("{name}/threads_{threads}"), |b| {
                b.iter(|| black_box(pool.install(|| solve_trial(&rec, &frames))))
            });
        }
    }
    g.finish();
}

fn scaling(c: &mut Bench) {
    let mut g = c.benchmark_group("scaling_muscles_per_frame");
    for muscles in [10, 50, 100, 300] {
        let (p, frames) = gait_like(&GaitOptions {
            muscles,
            frames: 30,
            ..Default::default()
        });
        for (name, crit) in [CRITERIA[1], CRITERIA[2], CRITERIA[5]] {
            let rec = Recruiter::new(p.clone(), RecruitSettings::with_criterion(crit), &frames[0])
                .unwrap();
            let pool = one_thread_pool();
            g.bench_function(format!("{name}/{muscles}"), |b| {
                b.iter_custom(|iters| {
                    let t = std::time::Instant::now();
                    for _ in 0..iters {
                        black_box(pool.install(|| solve_trial(&rec, &frames)));
                    }
                    t.elapsed() / frames.len() as u32
                })
            });
        }
    }
    g.finish();
}

criterion_group! {
    name = benches;
    config = Bench::default().sample_size(10).warm_up_time(Duration::from_millis(300)).measurement_time(Duration::from_secs(1));
    targets = per_frame, trial_threads, scaling
}
criterion_main!(benches);
