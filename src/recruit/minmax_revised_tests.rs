//! The revised simplex against the dense tableau (an independent implementation of the same
//! level sequence, certified by the same checks) on the gait trials, random coupled problems
//! and degenerate and infeasible cases. Clarabel comparisons of the whole shortcut are in
//! `tests/it/recruitment/minmax_fast.rs` and `minmax_revised.rs`.

use nalgebra::{DMatrix, DVector};

use super::super::blocks::{self, Block};
use super::super::minmax_simplex::{self, LexOutcome, SimplexScratch};
use super::super::problem::{Frame, RecruitProblem, Unknown};
use super::super::synthetic::{GaitOptions, Rng, gait_like, random_bounded};
use super::{LexScratch, RevisedScratch, revised};

/// Both methods on one block: (revised outcome, tableau outcome, largest activity difference
/// when both are certified).
fn both(
    p: &RecruitProblem,
    b: &Block,
    f: &Frame,
    ub: bool,
    rs: &mut RevisedScratch,
    ts: &mut SimplexScratch,
) -> (LexOutcome, LexOutcome, f64) {
    let r = revised(p, b, f, ub, rs);
    let t = minmax_simplex::solve(p, b, f, ub, ts);
    let mut d = 0.0_f64;
    if matches!(r, LexOutcome::Certified { .. }) && matches!(t, LexOutcome::Certified { .. }) {
        for k in 0..b.unknowns.len() {
            d = d.max((rs.x[k] - ts.a[k]).abs());
        }
    }
    (r, t, d)
}

fn certified(o: LexOutcome) -> bool {
    matches!(o, LexOutcome::Certified { .. })
}

/// The gait trials (with upper bounds or not): the default, without upper bounds, and a heavily
/// loaded variant with strong actuators and bounded reserves.
fn gait_trials() -> [(GaitOptions, bool); 3] {
    [
        (GaitOptions::default(), true),
        (GaitOptions::default(), false),
        (
            GaitOptions {
                frames: 60,
                tau_scale: 2.5,
                reserve_bound: Some(50.0),
                actuator_strength: (20.0, 40.0),
                ..Default::default()
            },
            true,
        ),
    ]
}

#[test]
fn revised_certifies_every_gait_block_as_the_tableau() {
    let mut rs = RevisedScratch::default();
    let mut ts = SimplexScratch::default();
    for (opt, ub) in gait_trials() {
        let (p, frames) = gait_like(&opt);
        let split = blocks::split_blocks(&p);
        let (mut total, mut pivots) = (0, 0);
        for f in &frames {
            for b in split.blocks.iter().filter(|b| b.unknowns.len() > 1) {
                let (r, t, d) = both(&p, b, f, ub, &mut rs, &mut ts);
                assert!(certified(t), "tableau {t:?} at t = {}", f.time);
                assert!(
                    certified(r),
                    "revised {r:?} (tableau {t:?}) at t = {}",
                    f.time
                );
                assert!(d < 1e-9, "differ by {d:e} at t = {}", f.time);
                if let LexOutcome::Certified { pivots: pv, .. } = r {
                    pivots += pv;
                }
                total += 1;
            }
        }
        println!(
            "{opt:?} ub {ub}: {total} blocks, {:.1} revised steps per block",
            pivots as f64 / total as f64
        );
    }
}

#[test]
fn warm_start_from_the_previous_frame_matches_the_cold_start_with_fewer_steps() {
    // Least share of warm frames in % and least step ratio cold / warm, per trial.
    for ((opt, ub), (warm_pct, ratio)) in gait_trials().into_iter().zip([(75, 5), (75, 5), (50, 2)])
    {
        let (p, frames) = gait_like(&opt);
        let split = blocks::split_blocks(&p);
        let coupled: Vec<&Block> = split
            .blocks
            .iter()
            .filter(|b| b.unknowns.len() > 1)
            .collect();
        // One scratch per block, as the solver keeps them: warm from the previous frame, and
        // one that forgets its basis before every frame.
        let mut warm = vec![RevisedScratch::default(); coupled.len()];
        let mut cold = vec![RevisedScratch::default(); coupled.len()];
        let (mut steps_warm, mut steps_cold, mut from_warm, mut total) = (0, 0, 0, 0);
        let mut repaired = 0;
        for f in &frames {
            for (bi, b) in coupled.iter().enumerate() {
                cold[bi].reset_warm();
                let c = revised(&p, b, f, ub, &mut cold[bi]);
                let w = revised(&p, b, f, ub, &mut warm[bi]);
                let (
                    LexOutcome::Certified { pivots: pc, .. },
                    LexOutcome::Certified { pivots: pw, .. },
                ) = (c, w)
                else {
                    panic!("cold {c:?}, warm {w:?} at t = {}", f.time);
                };
                assert!(!cold[bi].from_warm);
                let d = (0..b.unknowns.len())
                    .map(|k| (warm[bi].x[k] - cold[bi].x[k]).abs())
                    .fold(0.0_f64, f64::max);
                assert!(d < 1e-9, "warm and cold differ by {d:e} at t = {}", f.time);
                steps_cold += pc;
                steps_warm += pw;
                from_warm += warm[bi].from_warm as usize;
                repaired += warm[bi].repaired as usize;
                total += 1;
            }
        }
        println!(
            "{opt:?} ub {ub}: {total} blocks, {from_warm} from the warm start ({repaired} \
             repaired), steps per block {:.2} cold, {:.2} warm",
            steps_cold as f64 / total as f64,
            steps_warm as f64 / total as f64
        );
        // Most frames start warm (measured: 86 %, 88 % and 62 %) with far fewer steps
        // (measured: 11.5 -> 1.6, 11.2 -> 1.5 and 12.3 -> 4.6 per block).
        assert!(
            from_warm * 100 >= total * warm_pct,
            "{from_warm} of {total} from the warm start"
        );
        assert!(
            steps_warm * ratio < steps_cold,
            "{steps_warm} warm steps, {steps_cold} cold"
        );
    }
}

#[test]
fn revised_matches_the_tableau_on_random_problems() {
    let mut rng = Rng::new(7);
    let mut rs = RevisedScratch::default();
    let mut ts = SimplexScratch::default();
    let (mut agree, mut revised_only_failed, mut infeasible, mut cases) = (0, 0, 0, 0);
    for case in 0..600 {
        let m = 1 + case % 6;
        let n = m + 1 + (case * 7) % 15;
        let act = case % 3;
        // τ scaled further so that a third of the cases are far from and a third far beyond
        // the muscles' strength.
        let (p, mut f) = random_bounded(&mut rng, m, n, act);
        f.tau *= [0.3, 1.0, 2.0][case % 3];
        let b = &blocks::whole(&p).blocks[0];
        for ub in [true, false] {
            cases += 1;
            let (r, t, d) = both(&p, b, &f, ub, &mut rs, &mut ts);
            match (r, t) {
                (LexOutcome::Certified { .. }, LexOutcome::Certified { .. }) => {
                    assert!(d < 1e-8, "case {case} ub {ub}: differ by {d:e}");
                    agree += 1;
                }
                (LexOutcome::InfeasibleCertified, t) => {
                    // A Farkas certificate is a proof: the tableau must not find a point.
                    assert!(
                        !certified(t),
                        "case {case}: revised infeasible, tableau {t:?}"
                    );
                    infeasible += 1;
                }
                (LexOutcome::Certified { .. }, t) => {
                    assert!(
                        !matches!(t, LexOutcome::InfeasibleCertified),
                        "case {case}: revised certified an infeasible problem"
                    );
                }
                (r, t) => {
                    if certified(t) || t == LexOutcome::InfeasibleCertified {
                        revised_only_failed += 1;
                        println!("case {case} m {m} n {n} ub {ub}: revised {r:?}, tableau {t:?}");
                    }
                }
            }
        }
    }
    println!(
        "{cases} cases: {agree} certified by both, {infeasible} proved infeasible, \
         {revised_only_failed} left to the tableau"
    );
    assert!(
        agree > cases / 2,
        "only {agree} of {cases} certified by both"
    );
    assert!(infeasible > 0, "no infeasible case exercised");
    assert!(
        revised_only_failed * 50 <= cases,
        "the revised simplex left {revised_only_failed} of {cases} to the tableau"
    );
}

#[test]
fn blocks_that_the_equilibrium_decides_in_one_level_match_the_tableau() {
    // Square blocks (n = m, as the pelvis's residuals): the equilibrium alone decides the
    // activities, one level without a simplex run when they are within their bounds; a
    // repeated column (rank deficient) must not be taken as decided.
    let mut rng = Rng::new(11);
    let mut rs = RevisedScratch::default();
    let mut ts = SimplexScratch::default();
    let (mut one_level, mut agree) = (0, 0);
    for case in 0..300 {
        let m = 1 + case % 6;
        let (mut p, mut f) = random_bounded(&mut rng, m, m, 0);
        f.tau *= [0.1, 0.5, 2.0][case % 3];
        // (A zero first column would make both zero: β = 0 then decides everything at once.)
        let twins = case % 5 == 4 && m > 1 && f.c.column(0).iter().any(|&v| v != 0.0);
        if twins {
            let first: Vec<f64> = f.c.column(0).iter().copied().collect();
            f.c.column_mut(1).copy_from_slice(&first);
            let names = (0..m).map(|i| format!("q{i}")).collect();
            p = RecruitProblem::from_frames(names, p.unknowns().to_vec(), std::slice::from_ref(&f))
                .unwrap();
        }
        let b = &blocks::whole(&p).blocks[0];
        for ub in [true, false] {
            rs.reset_warm();
            let (r, t, d) = both(&p, b, &f, ub, &mut rs, &mut ts);
            if let (LexOutcome::Certified { levels, pivots }, LexOutcome::Certified { .. }) = (r, t)
            {
                assert!(d < 1e-8, "case {case} ub {ub}: differ by {d:e}");
                agree += 1;
                // A cold start takes phase-1 steps: none, on one level, is the shortcut.
                if levels == 1 && pivots == 0 {
                    one_level += 1;
                    assert!(
                        !twins,
                        "case {case}: a rank-deficient block decided at once"
                    );
                }
            } else {
                assert!(
                    !certified(r) || !matches!(t, LexOutcome::InfeasibleCertified),
                    "case {case} ub {ub}: revised {r:?}, tableau {t:?}"
                );
            }
        }
    }
    println!("{agree} certified by both, {one_level} decided by the equilibrium at once");
    assert!(one_level > 100, "only {one_level} decided at once");
}

#[test]
fn degenerate_blocks_tied_groups_zero_moments_and_fixed_activities() {
    let mut rs = RevisedScratch::default();
    let mut ts = SimplexScratch::default();
    // Identical muscles (one tied group), a muscle with lo = hi (fixed from the start), τ
    // balanced by that muscle alone (β = 0: everything determined at once) and an overload.
    let (unknowns, c, taus) = crate::recruit::synthetic::degenerate_block();
    let names: Vec<String> = (0..3).map(|i| format!("q{i}")).collect();
    for tau in taus {
        let f = Frame {
            time: 0.0,
            c: c.clone(),
            tau,
        };
        let p =
            RecruitProblem::from_frames(names.clone(), unknowns.clone(), std::slice::from_ref(&f))
                .unwrap();
        let b = &blocks::whole(&p).blocks[0];
        for ub in [true, false] {
            let (r, t, d) = both(&p, b, &f, ub, &mut rs, &mut ts);
            assert_eq!(
                std::mem::discriminant(&r),
                std::mem::discriminant(&t),
                "τ {:?} ub {ub}: revised {r:?}, tableau {t:?}",
                f.tau
            );
            assert!(d < 1e-9, "τ {:?}: differ by {d:e}", f.tau);
            if certified(r) {
                // The twins share one value (the lexicographic optimum is unique).
                let spread = (0..4).map(|k| rs.x[k]).fold(f64::NEG_INFINITY, f64::max)
                    - (0..4).map(|k| rs.x[k]).fold(f64::INFINITY, f64::min);
                assert!(spread < 1e-12, "twins spread {spread:e}");
                if ub {
                    assert_eq!(rs.x[4], 0.3);
                }
            }
        }
    }
}

#[test]
fn infeasible_block_is_proved_and_solve_falls_back_only_when_needed() {
    // One coordinate, two muscles pulling the same way, τ beyond their strength with a ≤ 1.
    let unknowns = vec![Unknown::muscle("a", 1000.0), Unknown::muscle("b", 1000.0)];
    let c = DMatrix::from_row_slice(1, 2, &[0.05, 0.04]);
    let f = Frame {
        time: 0.0,
        c,
        tau: DVector::from_vec(vec![200.0]),
    };
    let p =
        RecruitProblem::from_frames(vec!["q".into()], unknowns, std::slice::from_ref(&f)).unwrap();
    let b = &blocks::whole(&p).blocks[0];
    let mut sc = LexScratch::default();
    assert_eq!(
        super::solve(&p, b, &f, true, &mut sc),
        LexOutcome::InfeasibleCertified
    );
    assert!(!sc.by_tableau);
    // Without the upper bound: both at 200 / (50 + 40) = 2.22 (one level, tied).
    let out = super::solve(&p, b, &f, false, &mut sc);
    assert!(certified(out), "{out:?}");
    assert!(!sc.by_tableau);
    let want = 200.0 / 90.0;
    assert!((sc.a[0] - want).abs() < 1e-12 && (sc.a[1] - want).abs() < 1e-12);
}

#[test]
fn three_by_three_inverse_by_the_adjugate() {
    let mut rng = Rng::new(3);
    for _ in 0..200 {
        let a: Vec<f64> = (0..9).map(|_| rng.uniform(-100.0, 100.0)).collect();
        let mut inv = [0.0; 9];
        assert!(super::invert3(&a, &mut inv));
        for r in 0..3 {
            for c in 0..3 {
                let v: f64 = (0..3).map(|k| a[r * 3 + k] * inv[k * 3 + c]).sum();
                let want = if r == c { 1.0 } else { 0.0 };
                assert!((v - want).abs() < 1e-9, "A A⁻¹ [{r}][{c}] = {v}");
            }
        }
    }
    // Rank 2 (third column = first + second): refused.
    let a = [1.0, 2.0, 3.0, 4.0, 5.0, 9.0, -1.0, 0.5, -0.5];
    assert!(!super::invert3(&a, &mut [0.0; 9]));
}
