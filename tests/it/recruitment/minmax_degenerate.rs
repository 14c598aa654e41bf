//! Degenerate min/max strict blocks, where a simplex shortcut can cycle, stall or read wrong
//! multipliers off a degenerate basis: identical muscles (one tied group), an activity fixed by
//! its bounds, τ = 0 (β = 0, everything determined at once) and an overload proved by the
//! shortcut's Farkas certificate, each against Clarabel's LP sequence (the solver of record).

use recruit::recruit::{Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, SolveStatus};

fn settings(fast: bool) -> RecruitSettings {
    RecruitSettings {
        fast_path: fast,
        tolerance: if fast { 1e-8 } else { 1e-10 },
        ..RecruitSettings::with_criterion(Criterion::MinMaxStrict)
    }
}

#[test]
fn degenerate_blocks_match_clarabel() {
    // q0..q2 coupled by four identical muscles; a muscle held at 0.3 by lo = hi and a reserve
    // on q2, another muscle on q1. Frames: feasible; τ = (0, 0, 3), balanced by the held muscle
    // alone (β = 0); overloaded.
    let (unknowns, c, taus) = recruit::recruit::synthetic::degenerate_block();
    let frames: Vec<Frame> = taus
        .into_iter()
        .enumerate()
        .map(|(k, tau)| Frame {
            time: k as f64 * 0.01,
            c: c.clone(),
            tau,
        })
        .collect();
    let names = (0..3).map(|i| format!("q{i}")).collect();
    let p = RecruitProblem::from_frames(names, unknowns, &frames).unwrap();
    let fast = Recruiter::new(p.clone(), settings(true), &frames[0]).unwrap();
    let slow = Recruiter::new(p, settings(false), &frames[0]).unwrap();
    let (mut wf, mut ws) = (fast.workspace().unwrap(), slow.workspace().unwrap());
    for (k, f) in frames.iter().enumerate() {
        wf.reset_guesses();
        let a = fast.solve_frame(&mut wf, k, f).unwrap();
        let b = slow.solve_frame(&mut ws, k, f).unwrap();
        assert_eq!(a.status, SolveStatus::FastPath, "frame {k}: {a:?}");
        assert_eq!(a.overloaded, b.overloaded, "frame {k}");
        for (x, y) in a.activities.iter().zip(&b.activities) {
            assert!(
                (x - y).abs() < 1e-7,
                "frame {k}: {:?} vs {:?}",
                a.activities,
                b.activities
            );
        }
        let twins = &a.activities[..4];
        let spread = twins.iter().fold(f64::NEG_INFINITY, |m, &v| m.max(v))
            - twins.iter().fold(f64::INFINITY, |m, &v| m.min(v));
        assert!(spread < 1e-12, "frame {k}: twins {twins:?}");
        assert!(
            (a.activities[4] - 0.3).abs() < 1e-12 || a.overloaded,
            "frame {k}"
        );
        assert!(
            a.residual < 1e-9 * 400.0,
            "frame {k}: residual {}",
            a.residual
        );
    }
}
