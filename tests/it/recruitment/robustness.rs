//! Gait-like trials with strengths differing by 10⁴, overload, thread-count independence, and
//! errors that name the frame, coordinate or parameter.

use nalgebra::{DMatrix, DVector};
use recruit::recruit::synthetic::{GaitOptions, gait_like};
use recruit::recruit::{
    Criterion, Frame, RecruitError, RecruitProblem, RecruitSettings, Recruiter, Unknown,
    solve_trial,
};

#[test]
fn weak_actuators_next_to_strong_muscles_p3() {
    // 18 muscles of 1000–5000 N, 10 actuators of 1–2 N (ratio up to 5000), gait-sized τ
    // (150 N·m, 800 N on pelvis_ty). Reserves bounded |a| ≤ 60 and τ scaled ×1.5 so that some
    // frames overload.
    let opt = GaitOptions {
        reserve_bound: Some(60.0),
        tau_scale: 1.5,
        ..Default::default()
    };
    let (p, frames) = gait_like(&opt);
    for splitting in [true, false] {
        let s = RecruitSettings {
            block_splitting: splitting,
            ..RecruitSettings::with_criterion(Criterion::Polynomial { power: 3.0 })
        };
        let rec = Recruiter::new(p.clone(), s, &frames[0]).unwrap();
        let sol = solve_trial(&rec, &frames);
        let errs: Vec<String> = sol.failures().map(|e| e.to_string()).collect();
        assert!(
            errs.is_empty(),
            "splitting {splitting}: {} failed frames, first: {:?}",
            errs.len(),
            errs.first()
        );
        let frames_out = sol.into_result().unwrap();
        let over = frames_out.iter().filter(|f| f.overloaded).count();
        assert!(
            over > 0,
            "splitting {splitting}: expected overloaded frames"
        );
        for f in &frames_out {
            let tmax = frames[f.frame].tau.amax();
            assert!(
                f.residual <= 1e-6 * tmax,
                "frame {}: residual {} (max|tau| {tmax})",
                f.frame,
                f.residual
            );
            if f.overloaded {
                let amax = f.activities.iter().fold(0.0_f64, |m, a| m.max(a.abs()));
                assert!(
                    amax > 1.0,
                    "frame {} overloaded but max |a| = {amax}",
                    f.frame
                );
            } else {
                assert!(
                    f.max_activity <= 1.0 + 1e-7,
                    "frame {}: max activity {}",
                    f.frame,
                    f.max_activity
                );
            }
        }
        println!(
            "splitting {splitting}: {over} of {} frames overloaded",
            frames_out.len()
        );
    }
}

#[test]
fn every_criterion_solves_the_gait_trial() {
    let (p, frames) = gait_like(&GaitOptions {
        frames: 40,
        ..Default::default()
    });
    for crit in [
        Criterion::Linear,
        Criterion::Quadratic { linear_weight: 0.0 },
        Criterion::Quadratic { linear_weight: 0.1 },
        Criterion::Polynomial { power: 3.0 },
        Criterion::Polynomial { power: 10.0 },
        Criterion::Polynomial { power: 20.0 },
        Criterion::Polynomial { power: 50.0 },
        Criterion::MinMaxStrict,
        Criterion::MinMaxAux {
            eps1: 1e-3,
            eps2: 1e-3,
        },
        Criterion::MinMax,
    ] {
        let rec =
            Recruiter::new(p.clone(), RecruitSettings::with_criterion(crit), &frames[0]).unwrap();
        let out = solve_trial(&rec, &frames)
            .into_result()
            .unwrap_or_else(|e| panic!("{crit:?}: {e}"));
        // The smooth criteria and min/max strict are certified on every frame (shortcuts or
        // Clarabel + polish); the others carry Clarabel's answers.
        let certifiable = matches!(
            crit,
            Criterion::Quadratic { .. } | Criterion::Polynomial { .. } | Criterion::MinMaxStrict
        );
        let certified = out.iter().filter(|f| f.certified).count();
        println!("{crit:?}: certified {certified} of {}", out.len());
        if crit == (Criterion::Polynomial { power: 50.0 }) {
            // Known limit: with the weak signed reserves (strength 1–2) of these leg blocks the
            // polish (dual Newton, Minty Newton, continuation in p) converges on only part of
            // the frames at p = 50; the others keep Clarabel's answer, flagged uncertified.
            assert!(
                certified >= out.len() / 2,
                "{crit:?}: certified {certified}"
            );
        } else if certifiable {
            assert_eq!(certified, out.len(), "{crit:?}");
        } else {
            assert_eq!(certified, 0, "{crit:?}");
        }
        for f in &out {
            assert!(
                f.residual <= 1e-6 * frames[f.frame].tau.amax(),
                "{crit:?} frame {}: residual {}",
                f.frame,
                f.residual
            );
        }
    }
}

#[test]
fn results_do_not_depend_on_thread_count() {
    let (p, frames) = gait_like(&GaitOptions {
        frames: 60,
        ..Default::default()
    });
    for crit in [
        Criterion::Quadratic { linear_weight: 0.0 },
        Criterion::Polynomial { power: 3.0 },
        Criterion::Polynomial { power: 20.0 },
        Criterion::MinMaxStrict,
    ] {
        let s = RecruitSettings {
            chunk_frames: 8,
            ..RecruitSettings::with_criterion(crit)
        };
        let rec = Recruiter::new(p.clone(), s, &frames[0]).unwrap();
        let run = |threads: usize| {
            let pool = rayon::ThreadPoolBuilder::new()
                .num_threads(threads)
                .build()
                .unwrap();
            pool.install(|| solve_trial(&rec, &frames))
                .into_result()
                .unwrap()
        };
        let (one, two) = (run(1), run(2));
        for (a, b) in one.iter().zip(&two) {
            assert_eq!(a.activities, b.activities, "{crit:?} frame {}", a.frame);
            assert_eq!(a.status, b.status);
            assert_eq!(a.certified, b.certified);
        }
    }
}

#[test]
fn quadratic_fast_path_matches_clarabel_on_gait() {
    let (p, frames) = gait_like(&GaitOptions {
        frames: 60,
        ..Default::default()
    });
    let run = |fast: bool| {
        let s = RecruitSettings {
            fast_path: fast,
            ..RecruitSettings::with_criterion(Criterion::Quadratic { linear_weight: 0.0 })
        };
        let rec = Recruiter::new(p.clone(), s, &frames[0]).unwrap();
        solve_trial(&rec, &frames).into_result().unwrap()
    };
    let (fast, slow) = (run(true), run(false));
    let used = fast.iter().filter(|f| f.iterations == 0).count();
    assert!(
        used > 30,
        "fast path solved all blocks of only {used} of 60 frames"
    );
    for (a, b) in fast.iter().zip(&slow) {
        for k in 0..a.activities.len() {
            assert!(
                (a.activities[k] - b.activities[k]).abs() < 1e-8,
                "frame {} a[{k}]",
                a.frame
            );
        }
    }
}

fn tiny() -> (Vec<String>, Vec<Unknown>, Frame) {
    let names = vec!["hip".to_string(), "knee".to_string()];
    let unknowns = vec![Unknown::muscle("a", 1000.0), Unknown::muscle("b", 1000.0)];
    let f = Frame {
        time: 0.5,
        c: DMatrix::from_row_slice(2, 2, &[0.05, 0.0, 0.0, 0.04]),
        tau: DVector::from_row_slice(&[10.0, 5.0]),
    };
    (names, unknowns, f)
}

#[test]
fn errors_name_what_is_wrong() {
    let (names, unknowns, f) = tiny();
    // Unactuated coordinate.
    let p = RecruitProblem::new(names.clone(), unknowns.clone(), &[(0, 0), (0, 1)]).unwrap();
    let e = Recruiter::new(
        p.clone(),
        RecruitSettings::default(),
        &Frame {
            c: DMatrix::from_row_slice(2, 2, &[0.05, 0.03, 0.0, 0.0]),
            ..f.clone()
        },
    )
    .unwrap_err();
    assert!(
        matches!(&e, RecruitError::UnactuatedCoordinate { index: 1, name } if name == "knee"),
        "{e}"
    );
    let mut p2 = p.clone();
    p2.exclude_coordinate(1).unwrap();
    assert!(
        Recruiter::new(
            p2,
            RecruitSettings::default(),
            &Frame {
                c: DMatrix::from_row_slice(2, 2, &[0.05, 0.03, 0.0, 0.0]),
                ..f.clone()
            }
        )
        .is_ok()
    );
    // Invalid criterion parameter.
    let p = RecruitProblem::from_frames(names.clone(), unknowns.clone(), std::slice::from_ref(&f))
        .unwrap();
    let e = Recruiter::new(
        p.clone(),
        RecruitSettings::with_criterion(Criterion::Polynomial { power: 1.0 }),
        &f,
    )
    .unwrap_err();
    assert!(matches!(
        e,
        RecruitError::InvalidParameter { name: "power", .. }
    ));
    // NaN in a frame names frame and entry.
    let rec = Recruiter::new(p.clone(), RecruitSettings::default(), &f).unwrap();
    let mut ws = rec.workspace().unwrap();
    let mut bad = f.clone();
    bad.tau[1] = f64::NAN;
    let e = rec.solve_frame(&mut ws, 7, &bad).unwrap_err();
    assert!(
        matches!(&e, RecruitError::NonFinite { frame: 7, what, .. }
            if what.contains(&format!("coordinate '{}'", names[1])) && what.contains("NaN")),
        "{e}"
    );
    let mut bad_c = f.clone();
    let (c, j) = (0..bad_c.c.nrows())
        .flat_map(|c| (0..bad_c.c.ncols()).map(move |j| (c, j)))
        .find(|&(c, j)| f.c[(c, j)] != 0.0)
        .unwrap();
    bad_c.c[(c, j)] = f64::INFINITY;
    let e = rec.solve_frame(&mut ws, 3, &bad_c).unwrap_err();
    assert!(
        matches!(&e, RecruitError::NonFinite { frame: 3, what, .. }
            if what.contains(&format!("'{}' about coordinate '{}'", unknowns[j].name, names[c]))),
        "{e}"
    );
    // A negative moment the muscles cannot produce: infeasible even without the upper bound.
    let mut neg = f.clone();
    neg.tau[0] = -10.0;
    for crit in [
        Criterion::Polynomial { power: 3.0 },
        Criterion::MinMaxStrict,
        Criterion::Quadratic { linear_weight: 0.0 },
    ] {
        let p3 = RecruitProblem::new(
            names.clone(),
            vec![
                unknowns[0].clone(),
                unknowns[1].clone(),
                Unknown::muscle("c", 500.0),
            ],
            &[(0, 0), (1, 1), (0, 2), (1, 2)],
        )
        .unwrap();
        let mut c3 = DMatrix::zeros(2, 3);
        c3[(0, 0)] = 0.05;
        c3[(1, 1)] = 0.04;
        c3[(0, 2)] = 0.02;
        c3[(1, 2)] = 0.02;
        let fr = Frame {
            time: 1.25,
            c: c3,
            tau: neg.tau.clone(),
        };
        let rec = Recruiter::new(p3, RecruitSettings::with_criterion(crit), &fr).unwrap();
        let mut ws = rec.workspace().unwrap();
        let e = rec.solve_frame(&mut ws, 3, &fr).unwrap_err();
        assert!(
            matches!(e, RecruitError::Infeasible { frame: 3, .. }),
            "{crit:?}: {e}"
        );
        assert!(e.to_string().contains("t = 1.25"), "{e}");
    }
    // Overload of a single-muscle block: reported, not an error.
    let mut big = f.clone();
    big.tau[1] = 80.0; // needs a = 2 on muscle b
    let mut ws = rec.workspace().unwrap();
    let s = rec.solve_frame(&mut ws, 0, &big).unwrap();
    assert!(s.overloaded && (s.activities[1] - 2.0).abs() < 1e-12);
}
