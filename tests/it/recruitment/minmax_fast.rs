//! The certified simplex shortcut of min/max strict against Clarabel's LP sequence (the solver
//! of record): same activities to 1e-7 on gait-like trials (with and without overload) and on
//! random coupled problems with signed actuators, active upper bounds and positive lower bounds.

use recruit::recruit::synthetic::{GaitOptions, Rng, gait_like, random_bounded};
use recruit::recruit::{
    Criterion, DeterminedTest, Frame, FrameSolution, RecruitProblem, RecruitSettings, Recruiter,
    SolveStatus, solve_trial,
};

fn trial(p: &RecruitProblem, frames: &[Frame], s: RecruitSettings) -> Vec<FrameSolution> {
    let rec = Recruiter::new(p.clone(), s, &frames[0]).unwrap();
    solve_trial(&rec, frames).into_result().unwrap()
}

/// The shortcut (`fast`), or Clarabel's LP sequence at a tolerance of 1e-10: at its default
/// 1e-8, Clarabel's activities in a tied group spread by up to ~1e-7 (its own error; the
/// lexicographic solution has exactly equal activities in a group, as the shortcut returns).
fn strict(fast: bool) -> RecruitSettings {
    RecruitSettings {
        fast_path: fast,
        tolerance: if fast { 1e-8 } else { 1e-10 },
        ..RecruitSettings::with_criterion(Criterion::MinMaxStrict)
    }
}

fn compare(fast: &[FrameSolution], slow: &[FrameSolution], tol: f64, what: &str) -> usize {
    let mut certified = 0;
    for (a, b) in fast.iter().zip(slow) {
        assert_eq!(a.overloaded, b.overloaded, "{what}: frame {}", a.frame);
        let d = a
            .activities
            .iter()
            .zip(&b.activities)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            d <= tol,
            "{what}: frame {} differs by {d:e}: fast {:?} clarabel {:?}",
            a.frame,
            a.activities,
            b.activities
        );
        assert!(
            a.residual <= 1e-8 * 800.0,
            "{what}: residual {}",
            a.residual
        );
        if a.status == SolveStatus::FastPath {
            certified += 1;
        }
    }
    certified
}

#[test]
fn shortcut_matches_clarabel_on_the_gait_trial() {
    let (p, frames) = gait_like(&GaitOptions::default());
    let fast = trial(&p, &frames, strict(true));
    let slow = trial(&p, &frames, strict(false));
    let n = compare(&fast, &slow, 1e-7, "gait");
    // Every frame's leg blocks should be certified (the pelvis blocks are closed forms).
    assert!(
        n >= frames.len() * 95 / 100,
        "certified {n} of {}",
        frames.len()
    );
    assert!(slow.iter().all(|s| s.status >= SolveStatus::Solved));
    assert!(
        fast.iter()
            .all(|s| s.iterations == 0 || s.status >= SolveStatus::Solved)
    );
}

#[test]
fn shortcut_matches_clarabel_when_muscles_saturate_or_overload() {
    // Heavy moments with bounded reserves: some frames saturate muscles at 1 (bounds active at
    // intermediate levels), some cannot be balanced within a ≤ 1 and fall back (overloaded).
    for (scale, bound) in [(2.5, Some(50.0)), (6.0, Some(5.0))] {
        let (p, frames) = gait_like(&GaitOptions {
            frames: 60,
            tau_scale: scale,
            reserve_bound: bound,
            actuator_strength: (20.0, 40.0),
            ..Default::default()
        });
        let fast = trial(&p, &frames, strict(true));
        let slow = trial(&p, &frames, strict(false));
        let n = compare(&fast, &slow, 1e-7, &format!("scale {scale}"));
        let over = fast.iter().filter(|s| s.overloaded).count();
        let saturated = fast
            .iter()
            .filter(|s| s.activities.iter().any(|&a| (a - 1.0).abs() < 1e-9))
            .count();
        // Overload detected by the shortcut's Farkas certificate: no Clarabel solve at all.
        let over_fast = fast
            .iter()
            .filter(|s| s.overloaded && s.iterations == 0)
            .count();
        println!(
            "scale {scale}: certified {n}, overloaded {over} ({over_fast} by certificate), \
             saturated {saturated}"
        );
        assert_eq!(over_fast, over, "scale {scale}");
        assert!(n >= 50, "scale {scale}: certified only {n} of 60");
        assert!(over + saturated > 0, "scale {scale}: nothing saturates");
    }
}

#[test]
fn shortcut_matches_clarabel_on_random_problems() {
    let mut rng = Rng::new(21);
    let mut certified = 0;
    let mut total = 0;
    let mut no_reference = 0;
    for trial_no in 0..60 {
        let m = 1 + trial_no % 4;
        let (p, f) = random_bounded(&mut rng, m, 4 + trial_no % 9, trial_no % 3);
        for ub in [true, false] {
            let run = |fast: bool, test: DeterminedTest, tol: f64| {
                let s = RecruitSettings {
                    upper_bound: ub,
                    determined_test: test,
                    tolerance: tol,
                    ..strict(fast)
                };
                let rec = Recruiter::new(p.clone(), s, &f).unwrap();
                let mut ws = rec.workspace().unwrap();
                rec.solve_frame(&mut ws, 0, &f)
            };
            let fast = run(true, DeterminedTest::Duals, 1e-8);
            // Reference: Clarabel at 1e-10 (at its default 1e-8 it is off by up to ~4e-5 on a
            // few of these). Where the tight tolerance makes Clarabel stall (e.g.
            // AlmostPrimalInfeasible at a late step), there is no reference: counted below.
            let slow = run(false, DeterminedTest::Duals, 1e-10);
            let (fast, slow) = match (fast, slow) {
                (Ok(a), Ok(b)) => (a, b),
                // Infeasible even without bounds (no actuator): both must fail.
                (Err(_), Err(_)) if run(false, DeterminedTest::Duals, 1e-8).is_err() => continue,
                (Ok(_), Err(_)) => {
                    no_reference += 1;
                    continue;
                }
                (a, b) => panic!("trial {trial_no} ub {ub}: fast {a:?}\nclarabel {b:?}"),
            };
            total += 1;
            certified += compare(
                std::slice::from_ref(&fast),
                std::slice::from_ref(&slow),
                1e-7,
                &format!("trial {trial_no} ub {ub}"),
            );
            if let Ok(robust) = run(false, DeterminedTest::LinearPrograms { delta: 1e-6 }, 1e-10) {
                compare(
                    std::slice::from_ref(&fast),
                    std::slice::from_ref(&robust),
                    1e-6,
                    &format!("trial {trial_no} ub {ub} vs LP test"),
                );
            }
        }
    }
    println!("no Clarabel reference at 1e-10 for {no_reference} cases");
    assert!(
        no_reference * 20 <= total,
        "{no_reference} cases without reference"
    );
    println!("certified {certified} of {total}");
    assert!(
        certified * 10 >= total * 9,
        "certified {certified} of {total}"
    );
}

#[test]
fn overload_fallback_per_block_or_per_frame() {
    use recruit::recruit::OverloadFallback;
    // Heavy moments with bounded reserves: some frames overload one leg only.
    let (p, frames) = gait_like(&GaitOptions {
        frames: 60,
        tau_scale: 2.2,
        reserve_bound: Some(5.0),
        actuator_strength: (20.0, 40.0),
        ..Default::default()
    });
    let crit = Criterion::Polynomial { power: 3.0 };
    let run = |overload: OverloadFallback, splitting: bool| {
        let s = RecruitSettings {
            overload,
            block_splitting: splitting,
            ..RecruitSettings::with_criterion(crit)
        };
        trial(&p, &frames, s)
    };
    let per_block = run(OverloadFallback::PerBlock, true);
    let per_frame = run(OverloadFallback::PerFrame, true);
    let minmax_unbounded = trial(
        &p,
        &frames,
        RecruitSettings {
            upper_bound: false,
            ..strict(true)
        },
    );
    let leg = |k: usize| k % 2; // muscles alternate right (0) / left (1)
    let mut partial = 0;
    let mut overloaded_frames = 0;
    for ((b, f), m) in per_block.iter().zip(&per_frame).zip(&minmax_unbounded) {
        assert_eq!(b.overloaded, f.overloaded, "frame {}", b.frame);
        if !f.overloaded {
            assert_eq!(b.activities, f.activities, "frame {}", b.frame);
            continue;
        }
        overloaded_frames += 1;
        // Per frame: the whole frame is min/max strict without upper bounds (AnyBody).
        let d = f
            .activities
            .iter()
            .zip(&m.activities)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            d < 1e-9,
            "frame {}: per-frame fallback differs by {d:e}",
            f.frame
        );
        // Per block: a leg that is feasible keeps its p = 3 answer (≤ 1); an overloaded one
        // equals the per-frame (min/max) answer.
        for l in 0..2 {
            let muscles: Vec<usize> = (0..18).filter(|&k| leg(k) == l).collect();
            let over = muscles.iter().any(|&k| b.activities[k] > 1.0 + 1e-9);
            let same = muscles
                .iter()
                .all(|&k| (b.activities[k] - f.activities[k]).abs() < 1e-9);
            if over {
                assert!(same, "frame {} leg {l}: overloaded leg differs", b.frame);
            } else {
                partial += 1;
                assert!(
                    muscles.iter().all(|&k| b.activities[k] <= 1.0 + 1e-12),
                    "frame {} leg {l}",
                    b.frame
                );
            }
        }
    }
    println!(
        "{overloaded_frames} overloaded frames; legs kept at p = 3 there (per block): {partial}"
    );
    assert!(partial > 0, "no frame overloads only one leg");
    // Per block keeps separability: the same answers without block splitting are impossible
    // to compare (splitting off solves the frame whole, so any overload is frame-wide there),
    // but per-frame without splitting equals per-frame with splitting.
    let whole = run(OverloadFallback::PerFrame, false);
    for (a, b) in whole.iter().zip(&per_frame) {
        assert_eq!(a.overloaded, b.overloaded, "frame {}", a.frame);
        let d = a
            .activities
            .iter()
            .zip(&b.activities)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            d < 1e-6,
            "frame {}: whole vs split per-frame differ by {d:e}",
            a.frame
        );
    }
}
