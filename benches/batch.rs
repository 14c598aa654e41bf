//! `recruit batch` over 100 trials of OpenSim's Gait10dof18musc walk (the same trial under 100
//! ids, plots off) on 2 jobs, against one `solve` of the same trial written the same way: the
//! batch's trials per second and its overhead per trial (manifest, hashing of the inputs, the
//! trial folder, trial.json and timing.json, the summary). Needs `../shared/data`; skipped
//! without it.

use criterion::{Criterion as Bench, criterion_group, criterion_main};
use indicatif::ProgressBar;
use recruit::batch::{BatchSettings, read_manifest, run_batch};
use recruit::pipeline::{RunDir, SolveWriteOptions, run_solve, write_solve_outputs_with};
use recruit::setup::{Override, read_setup_with};
use std::hint::black_box;
use std::path::PathBuf;
use std::time::{Duration, Instant};

const TRIALS: usize = 100;

fn batch(c: &mut Bench) {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR"));
    let setup_path = root.join("problems/gait10dof18musc-walk.toml");
    if !root.join("../shared/data/opensim/gait10dof18musc").is_dir() {
        eprintln!("batch bench skipped: ../shared/data/opensim/gait10dof18musc is absent");
        return;
    }
    let dir = std::env::temp_dir().join(format!("recruit-bench-batch-{}", std::process::id()));
    std::fs::create_dir_all(&dir).unwrap();
    let mut text = String::from("id,setup,output.plots\n");
    for k in 0..TRIALS {
        text.push_str(&format!("walk{k:03},{},false\n", setup_path.display()));
    }
    let manifest_path = dir.join("trials.csv");
    std::fs::write(&manifest_path, text).unwrap();
    let manifest = read_manifest(&manifest_path).unwrap();
    let settings = BatchSettings {
        jobs: Some(2),
        ..BatchSettings::new(dir.join("out"))
    };
    let no_plots = [Override::new("output.plots", "false", "bench")];
    let single_out = dir.join("single");
    let single = || {
        let setup = read_setup_with(&setup_path, &no_plots).unwrap();
        let run = RunDir::prepare(&single_out, "recruit solve").unwrap();
        let r = run_solve(&setup).unwrap();
        let options = SolveWriteOptions {
            plots: false,
            ..SolveWriteOptions::default()
        };
        write_solve_outputs_with(&r, run.path(), &options).unwrap();
        run.finish().unwrap();
    };
    let whole = || {
        let _ = std::fs::remove_dir_all(&settings.out);
        let run = run_batch(&manifest, &settings, &ProgressBar::hidden()).unwrap();
        assert!(run.all_succeeded());
        black_box(run);
    };
    let mut g = c.benchmark_group("batch_gait10dof18musc_walk");
    g.sample_size(10).measurement_time(Duration::from_secs(20));
    g.bench_function("single_solve_written", |b| b.iter(single));
    g.bench_function("batch_100_trials_2_jobs", |b| b.iter(whole));
    g.finish();
    // The derived figures, from one more timing of each (medians of 5 singles).
    let mut singles: Vec<f64> = (0..5)
        .map(|_| {
            let t = Instant::now();
            single();
            t.elapsed().as_secs_f64()
        })
        .collect();
    singles.sort_by(f64::total_cmp);
    let t = Instant::now();
    whole();
    let wall = t.elapsed().as_secs_f64();
    // Both on the same 2 cores: a single solve parallelises over frames, the batch over trials.
    let per_trial = wall / TRIALS as f64;
    eprintln!(
        "batch: {TRIALS} trials in {wall:.2} s on 2 jobs = {:.1} trials/s; {:.1} ms wall per trial against {:.1} ms for one solve written alone: overhead {:+.1} ms per trial",
        TRIALS as f64 / wall,
        per_trial * 1e3,
        singles[2] * 1e3,
        (per_trial - singles[2]) * 1e3
    );
    let _ = std::fs::remove_dir_all(&dir);
}

criterion_group!(benches, batch);
criterion_main!(benches);
