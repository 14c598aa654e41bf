//! Σa² recruitment with constant strength on the Rajagopal walk against OpenSim 4.6 Static
//! Optimization (`use_muscle_physiology = false`, IPOPT tolerance 1e-6, the pipeline's
//! residuals and reserves plus the model's coordinate actuators) on SO's own kinematics; the
//! oracle and its provenance: `data/reference/opensim_so_rajagopal/README.md`.
//!
//! SO applies each muscle's tension through OpenSim's moment arm (the generalized force per
//! newton of tension, `so_moment_arms.csv`, about every coordinate SO balances), recruit through
//! its own `−∂L/∂q`. For the 38 straight muscles the two agree to 9e-10 m; for the 42 wrapping
//! ones they do not (up to 18 mm for the gastrocnemii about the knee, and the two-wrap
//! gastrocnemii also push on the pelvis, up to 0.4 mm per newton, where `−∂L/∂q` is exactly 0).
//! The first test replaces recruit's moment arms of the wrapping muscles by OpenSim's and
//! reproduces SO within 1 % of every muscle's peak force. The second keeps recruit's own moment
//! arms: SO's activations balance the frames with OpenSim's moment arms far better than
//! recruit's own, which places the whole difference in the moment-arm definition.

use super::folder;
use crate::common::opensim_oracles::{
    column, frame_with_loads, rajagopal_with_cmc_actuators as model_with_actuators, table,
};
use nalgebra::DVector;
use recruit::io::read_external_loads;
use recruit::model::Model;
use recruit::muscle::strength::{MuscleParameters, StrengthModel};
use recruit::recruit::{
    Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, Unknown, solve_trial,
};
use recruit::trial::{FrameSpec, FrameWorkspace};
use std::path::{Path, PathBuf};

fn oracle_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/reference/opensim_so_rajagopal")
}

/// Everything the tests share.
struct Setup {
    model: Model,
    balanced: Vec<usize>,
    time: Vec<f64>,
    /// Frames with recruit's own moment arms.
    ours: Vec<Frame>,
    /// The same with the wrapping muscles' balanced rows from OpenSim's moment arms.
    opensims: Vec<Frame>,
    unknowns: Vec<Unknown>,
    /// SO's activations, `[unknown][frame]`.
    so: Vec<Vec<f64>>,
}

fn setup(dir: &Path) -> Setup {
    let model = model_with_actuators(dir);
    let kin = table(&oracle_dir().join("so_kinematics.csv"));
    let names = model.coordinate_names();
    let pick = |suffix: &str, k: usize| -> Vec<f64> {
        names
            .iter()
            .map(|n| column(&kin, &format!("{n}{suffix}"))[k])
            .collect()
    };
    let loads = read_external_loads(dir.join("grf_walk.xml"), &model).unwrap();
    let params: Vec<MuscleParameters> = model
        .muscles
        .iter()
        .map(MuscleParameters::from_muscle)
        .collect();
    let balanced = model.independent_coordinates();
    let strength = StrengthModel::Constant;
    let spec = FrameSpec {
        model: &model,
        strength: &strength,
        params: &params,
        balanced: &balanced,
    };
    let arms = table(&oracle_dir().join("so_moment_arms.csv"));
    let pairs: Vec<(usize, usize, &[f64])> = arms
        .names
        .iter()
        .map(|h| {
            let (m, c) = h.split_once('@').unwrap();
            let m = model.muscle_index(m).unwrap();
            let c = model.coordinate_index(c).unwrap();
            let row = balanced.iter().position(|&b| b == c).unwrap();
            (m, row, column(&arms, h))
        })
        .collect();
    let wrapping: Vec<usize> = (0..model.muscles.len())
        .filter(|&m| !model.path_wraps[m].is_empty())
        .collect();
    assert_eq!(wrapping.len(), 42);
    let mut ws = FrameWorkspace::new(&model);
    let (mut ours, mut opensims) = (Vec::new(), Vec::new());
    for k in 0..kin.rows() {
        let t = kin.time[k];
        assert!((arms.time[k] - t).abs() < 1e-9);
        // SO's forward dynamics holds the patella on its coupler: beta's acceleration is the
        // knee's (the file's beta udot is a separate spline, equal to rounding).
        let (mut q, mut u, mut udot) = (pick("_q", k), pick("_u", k), pick("_udot", k));
        model.enforce_couplers(&mut q, &mut u, Some(&mut udot));
        let frame = frame_with_loads(&spec, &mut ws, t, (&q, &u, &udot), &loads);
        let mut theirs = frame.clone();
        for &m in &wrapping {
            for i in 0..balanced.len() {
                theirs.c[(i, m)] = 0.0;
            }
        }
        for &(m, row, values) in &pairs {
            theirs.c[(row, m)] = values[k] * model.muscles[m].max_isometric_force;
        }
        ours.push(frame);
        opensims.push(theirs);
    }
    let unknowns = spec.unknowns(true);
    let act = table(&oracle_dir().join("rajagopal_walk_SO_StaticOptimization_activation.sto"));
    assert_eq!(act.rows(), kin.rows());
    let so = unknowns
        .iter()
        .map(|u| column(&act, &u.name).to_vec())
        .collect();
    Setup {
        time: kin.time.clone(),
        balanced,
        ours,
        opensims,
        unknowns,
        so,
        model,
    }
}

/// Σa² of every frame: activities `[unknown][frame]`.
fn solve(s: &Setup, frames: &[Frame]) -> Vec<Vec<f64>> {
    let rows = s
        .balanced
        .iter()
        .map(|&c| s.model.coordinates[c].name.clone())
        .collect();
    let problem = RecruitProblem::from_frames(rows, s.unknowns.clone(), frames).unwrap();
    let settings = RecruitSettings::with_criterion(Criterion::Quadratic { linear_weight: 0.0 });
    let recruiter = Recruiter::new(problem, settings, &frames[0]).unwrap();
    let sol = solve_trial(&recruiter, frames).into_result().unwrap();
    (0..s.unknowns.len())
        .map(|j| sol.iter().map(|f| f.activities[j]).collect())
        .collect()
}

/// Per muscle: RMS of (ours − SO) force over the frames as a fraction of SO's peak force, and
/// the largest |C x − τ| of SO's own activations (how well SO's solution fits the frames).
fn compare(s: &Setup, ours: &[Vec<f64>]) -> Vec<(String, f64, f64)> {
    s.model
        .muscles
        .iter()
        .enumerate()
        .map(|(m, muscle)| {
            let f0 = muscle.max_isometric_force;
            let peak = s.so[m].iter().fold(0.0f64, |a, v| a.max(v.abs())) * f0;
            let ms = ours[m]
                .iter()
                .zip(&s.so[m])
                .map(|(a, b)| ((a - b) * f0).powi(2))
                .sum::<f64>()
                / s.time.len() as f64;
            (muscle.name.clone(), ms.sqrt() / peak, peak)
        })
        .collect()
}

/// Largest |C x − τ| over frames and balanced coordinates, with where (for the message).
fn worst_equilibrium(s: &Setup, frames: &[Frame], x: &[Vec<f64>]) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for (k, f) in frames.iter().enumerate() {
        let xk = DVector::from_iterator(x.len(), x.iter().map(|c| c[k]));
        let r = &f.c * xk - &f.tau;
        for (i, v) in r.iter().enumerate() {
            if v.abs() > worst.0 {
                let name = &s.model.coordinates[s.balanced[i]].name;
                worst = (v.abs(), format!("{name} at t = {:.2}", s.time[k]));
            }
        }
    }
    worst
}

fn report(label: &str, rows: &[(String, f64, f64)]) -> f64 {
    let mut sorted: Vec<&(String, f64, f64)> = rows.iter().collect();
    sorted.sort_by(|a, b| b.1.total_cmp(&a.1));
    let text: Vec<String> = sorted
        .iter()
        .take(12)
        .map(|(n, e, p)| format!("  {n}: {:.3} % of peak {p:.1} N", e * 100.0))
        .collect();
    let worst = sorted[0].1;
    eprintln!(
        "{label}: worst {:.3} % of peak; largest:\n{}",
        worst * 100.0,
        text.join("\n")
    );
    worst
}

#[test]
fn sum_of_squares_with_opensims_moment_arms_matches_static_optimization() {
    let Some(dir) = folder() else { return };
    let s = setup(&dir);
    let (e_so, at) = worst_equilibrium(&s, &s.opensims, &s.so);
    eprintln!(
        "SO's activations in the frames with OpenSim's moment arms: max |C x − τ| = {e_so:.3e} ({at})"
    );
    // SO satisfied its own equations to 4e-11; what is left here is the .sto's 10 digits.
    assert!(e_so < 1e-5, "{e_so} at {at}");
    let ours = solve(&s, &s.opensims);
    let rows = compare(&s, &ours);
    let worst = report("with OpenSim's moment arms", &rows);
    assert!(
        worst < 0.01,
        "a muscle differs from SO by {:.3} % of its peak force",
        worst * 100.0
    );
}

#[test]
fn sum_of_squares_with_minus_dl_dq_differs_from_static_optimization_only_through_wrapping() {
    let Some(dir) = folder() else { return };
    let s = setup(&dir);
    let (e_so, at) = worst_equilibrium(&s, &s.ours, &s.so);
    eprintln!("SO's activations in recruit's own frames: max |C x − τ| = {e_so:.3e} ({at})");
    let (e_theirs, at2) = worst_equilibrium(&s, &s.opensims, &s.so);
    eprintln!("… and with OpenSim's moment arms: {e_theirs:.3e} ({at2})");
    let with_ours = compare(&s, &solve(&s, &s.ours));
    report("with recruit's −∂L/∂q", &with_ours);
    // Only the wrapping muscles' moment arms differ between the two sets of frames; SO's
    // solution balances OpenSim's and not recruit's, so the moment-arm definition is where the
    // difference comes from (the test above: with OpenSim's, every muscle within 1 %).
    assert!(e_so > 10.0 * e_theirs, "{e_so} vs {e_theirs}");
}
