//! Min/max strict vs the one-shot LP, polynomial → min/max as p grows, and separability.

use nalgebra::{DMatrix, DVector};
use recruit::recruit::synthetic::{Rng, random_coupled};
use recruit::recruit::{
    Criterion, Frame, FrameSolution, RecruitProblem, RecruitSettings, Recruiter, Unknown,
};

fn solve(p: &RecruitProblem, f: &Frame, s: RecruitSettings) -> Vec<f64> {
    let rec = Recruiter::new(p.clone(), s, f).unwrap();
    let mut ws = rec.workspace().unwrap();
    let sol = rec.solve_frame(&mut ws, 0, f).unwrap();
    assert!(
        sol.residual <= 1e-6 * f.tau.amax(),
        "residual {}",
        sol.residual
    );
    sol.activities
}

fn solve_full(p: &RecruitProblem, f: &Frame, s: RecruitSettings) -> FrameSolution {
    let rec = Recruiter::new(p.clone(), s, f).unwrap();
    let mut ws = rec.workspace().unwrap();
    let sol = rec.solve_frame(&mut ws, 0, f).unwrap();
    assert!(
        sol.residual <= 1e-6 * f.tau.amax(),
        "residual {}",
        sol.residual
    );
    sol
}

/// Joint and apart agree to ~3e-12 for every power (p = 50 included) once the Newton polish is
/// certified; 1e-9 leaves room for rounding.
const SEPARABLE_TOL: f64 = 1e-9;

fn unit_muscles(n: usize) -> Vec<Unknown> {
    (0..n)
        .map(|i| Unknown::muscle(format!("m{i}"), 1.0))
        .collect()
}

/// Muscle A acts on both coordinates; B and C (lever 1 and 2) only on the second.
/// τ = (0.8, 1.4): A = 0.8 is forced, then B + 2C = 0.6.
fn coupled() -> (RecruitProblem, Frame) {
    let c = DMatrix::from_row_slice(2, 3, &[1.0, 0.0, 0.0, 1.0, 1.0, 2.0]);
    let f = Frame {
        time: 0.0,
        c,
        tau: DVector::from_row_slice(&[0.8, 1.4]),
    };
    let p = RecruitProblem::from_frames(
        vec!["q0".into(), "q1".into()],
        unit_muscles(3),
        std::slice::from_ref(&f),
    )
    .unwrap();
    (p, f)
}

#[test]
fn strict_is_unique_where_one_shot_is_not() {
    let (p, f) = coupled();
    let strict = solve(
        &p,
        &f,
        RecruitSettings::with_criterion(Criterion::MinMaxStrict),
    );
    for (k, want) in [0.8, 0.2, 0.2].iter().enumerate() {
        assert!((strict[k] - want).abs() < 1e-7, "strict a = {strict:?}");
    }
    let one_shot = solve(&p, &f, RecruitSettings::with_criterion(Criterion::MinMax));
    // Same maximum, but the rest is undetermined: every B in [0, 0.6] with C = (0.6 − B)/2 is
    // optimal for the one-shot LP; the solver returns one of them (not the strict one here).
    assert!((one_shot[0] - 0.8).abs() < 1e-7);
    assert!((one_shot[1] + 2.0 * one_shot[2] - 0.6).abs() < 1e-7);
    assert!(one_shot[1].max(one_shot[2]) >= strict[1].max(strict[2]) - 1e-9);
    println!(
        "one-shot B, C = {:.4}, {:.4}; strict 0.2, 0.2",
        one_shot[1], one_shot[2]
    );
}

fn random_one_coordinate(rng: &mut Rng, n: usize) -> (RecruitProblem, Frame) {
    let unknowns: Vec<Unknown> = (0..n)
        .map(|i| Unknown::muscle(format!("m{i}"), rng.uniform(300.0, 3000.0)))
        .collect();
    let c = DMatrix::from_fn(1, n, |_, _| rng.uniform(0.005, 0.06));
    let f = Frame {
        time: 0.0,
        c,
        tau: DVector::from_element(1, 30.0),
    };
    let p =
        RecruitProblem::from_frames(vec!["q".into()], unknowns, std::slice::from_ref(&f)).unwrap();
    (p, f)
}

const POWERS: [f64; 6] = [2.0, 3.0, 5.0, 10.0, 20.0, 50.0];

#[test]
fn polynomial_tends_to_min_max() {
    let mut rng = Rng::new(5);
    // One coordinate: the maximum activity decreases monotonically to M / Σ r N.
    for _ in 0..5 {
        let (p, f) = random_one_coordinate(&mut rng, 8);
        let level = 30.0
            / (0..8)
                .map(|i| f.c[(0, i)] * p.unknowns()[i].strength)
                .sum::<f64>();
        let mut prev = f64::INFINITY;
        let mut prev_dist = f64::INFINITY;
        for pw in POWERS {
            let sol = solve_full(
                &p,
                &f,
                RecruitSettings::with_criterion(Criterion::Polynomial { power: pw }),
            );
            assert!(sol.certified, "p = {pw}: polish not certified");
            let a = sol.activities;
            let top = a.iter().cloned().fold(0.0, f64::max);
            assert!(top < prev + 1e-12, "p = {pw}: max {top} not below {prev}");
            assert!(top >= level - 1e-9);
            // Min/max strict puts every muscle at the level (all r > 0): the forces converge
            // to it, monotonically (a_i ∝ (r_i N_i)^{1/(p−1)} flattens as p grows).
            let dist = a.iter().map(|v| (v - level).abs()).fold(0.0, f64::max);
            assert!(
                dist < prev_dist,
                "p = {pw}: distance {dist} not below {prev_dist}"
            );
            prev = top;
            prev_dist = dist;
        }
        assert!(
            (prev - level) / level < 0.05,
            "p = 50: max {prev} vs min/max {level}"
        );
    }
    // Coupled problems: the max converges to the min/max optimum and the activities approach
    // the min/max strict solution.
    for trial in 0..5 {
        let (p, f) = random_coupled(&mut rng, 3, 8);
        let strict = solve(
            &p,
            &f,
            RecruitSettings {
                upper_bound: false,
                ..RecruitSettings::with_criterion(Criterion::MinMaxStrict)
            },
        );
        let beta = strict.iter().cloned().fold(0.0, f64::max);
        let mut gaps = Vec::new();
        let mut dists = Vec::new();
        for pw in POWERS {
            let sol = solve_full(
                &p,
                &f,
                RecruitSettings {
                    upper_bound: false,
                    ..RecruitSettings::with_criterion(Criterion::Polynomial { power: pw })
                },
            );
            assert!(
                sol.certified,
                "trial {trial} p = {pw}: polish not certified"
            );
            let a = sol.activities;
            let top = a.iter().cloned().fold(0.0, f64::max);
            assert!(
                top >= beta - 1e-7,
                "trial {trial} p = {pw}: max {top} below min/max {beta}"
            );
            gaps.push(top - beta);
            dists.push(
                a.iter()
                    .zip(&strict)
                    .map(|(x, y)| (x - y).abs())
                    .fold(0.0, f64::max),
            );
        }
        println!("trial {trial}: gaps {gaps:?}\n  dists {dists:?}");
        // The max gap is not monotone when coordinates are coupled (trial 4: p = 3 → 5 rises),
        // and convergence is slow (~1/p), but with every power solved exactly it closes in;
        // the distance to the strict solution decreases from p = 10 on (observed in every
        // trial here; not a theorem).
        assert!(gaps[5] < 0.3 * gaps[0], "trial {trial}: gaps {gaps:?}");
        assert!(
            dists[5] < 0.2 * dists[0],
            "trial {trial}: distances to strict {dists:?}"
        );
        assert!(
            dists[5] <= dists[4] && dists[4] <= dists[3],
            "trial {trial}: distances to strict {dists:?}"
        );
    }
}

/// Two independent random subsystems, as one problem (coordinates 0..2 | 2..4).
fn two_subsystems(rng: &mut Rng) -> ((RecruitProblem, Frame), [(RecruitProblem, Frame); 2]) {
    let (pa, fa) = random_coupled(rng, 2, 5);
    let (pb, fb) = random_coupled(rng, 2, 6);
    let mut c = DMatrix::zeros(4, 11);
    c.view_mut((0, 0), (2, 5)).copy_from(&fa.c);
    c.view_mut((2, 5), (2, 6)).copy_from(&fb.c);
    let tau = DVector::from_iterator(4, fa.tau.iter().chain(fb.tau.iter()).cloned());
    let unknowns: Vec<Unknown> = pa.unknowns().iter().chain(pb.unknowns()).cloned().collect();
    let f = Frame { time: 0.0, c, tau };
    let names = (0..4).map(|i| format!("q{i}")).collect();
    let p = RecruitProblem::from_frames(names, unknowns, std::slice::from_ref(&f)).unwrap();
    ((p, f), [(pa, fa), (pb, fb)])
}

#[test]
fn separable_criteria_solve_subsystems_independently() {
    let mut rng = Rng::new(9);
    for trial in 0..10 {
        let ((p, f), [(pa, fa), (pb, fb)]) = two_subsystems(&mut rng);
        let mut crits: Vec<Criterion> = POWERS
            .iter()
            .map(|&pw| Criterion::Polynomial { power: pw })
            .collect();
        crits.push(Criterion::MinMaxStrict);
        for crit in crits {
            // Together, without block splitting, so the solver really sees the joint problem.
            let s = RecruitSettings {
                block_splitting: false,
                upper_bound: false,
                ..RecruitSettings::with_criterion(crit)
            };
            let joint = solve_full(&p, &f, s.clone());
            let (sa, sb) = (solve_full(&pa, &fa, s.clone()), solve_full(&pb, &fb, s));
            assert!(
                joint.certified && sa.certified && sb.certified,
                "trial {trial} {crit:?}: not certified (joint {}, apart {} {})",
                joint.certified,
                sa.certified,
                sb.certified
            );
            let apart: Vec<f64> = sa.activities.into_iter().chain(sb.activities).collect();
            let joint = joint.activities;
            let diff = (0..11)
                .map(|k| (joint[k] - apart[k]).abs())
                .fold(0.0, f64::max);
            println!("trial {trial} {crit:?}: max |joint - apart| = {diff:e}");
            for k in 0..11 {
                assert!(
                    (joint[k] - apart[k]).abs() < SEPARABLE_TOL,
                    "trial {trial} {crit:?}: a[{k}] joint {} apart {}",
                    joint[k],
                    apart[k]
                );
            }
        }
        // MinMaxAux is not separable: the single β couples the subsystems (AnyBody documents
        // the same). The subsystem with the smaller maximum is pushed up towards β.
        let s = RecruitSettings {
            upper_bound: false,
            ..RecruitSettings::with_criterion(Criterion::MinMaxAux {
                eps1: 0.0,
                eps2: 1e-2,
            })
        };
        let joint = solve(&p, &f, s.clone());
        let apart: Vec<f64> = solve(&pa, &fa, s.clone())
            .into_iter()
            .chain(solve(&pb, &fb, s))
            .collect();
        let diff = joint
            .iter()
            .zip(&apart)
            .map(|(x, y)| (x - y).abs())
            .fold(0.0, f64::max);
        assert!(
            diff > 1e-3,
            "trial {trial}: MinMaxAux joint and apart agree to {diff:e}"
        );
    }
}
