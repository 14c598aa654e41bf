//! Σa² recruitment with `strength = "opensim"` on Gait10dof18musc walking against OpenSim 4.6
//! Static Optimization with `use_muscle_physiology = true` (the recipe of
//! `data/reference/opensim_so/` with physiology on: `data/reference/opensim_so_physiology/`).
//!
//! With physiology SO's "optimal force" of a muscle is its
//! `calcInextensibleTendonActiveFiberForce(s, 1)`, recruit's `opensim` strength; the rest of
//! the problem is the one of `tests/it/opensim_static_optimization.rs` (Σa² over muscles,
//! residuals and reserves, `min_control ≤ a ≤ max_control`, SO's own q, u, udot). Criterion:
//! per muscle, the RMS of (ours − SO) force over the 151 frames below 1 % of that muscle's peak
//! SO force, for `opensim-as-released` (what SO computes). The default `opensim` (the
//! corrected pennation cosine; 14 of the 18 muscles are pennated) is measured against it too.

use super::reference;
use crate::common::opensim_oracles::{
    column, frame_with_loads, gait10dof_with_reserves as model_with_reserves, table,
};
use recruit::io::read_external_loads;
use recruit::model::Model;
use recruit::motion::Table;
use recruit::muscle::opensim::OpensimConvention;
use recruit::muscle::strength::{MuscleParameters, StrengthModel};
use recruit::recruit::{
    Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, Unknown, solve_trial,
};
use recruit::trial::{FrameSpec, FrameWorkspace};
use std::path::Path;

/// Frames at SO's kinematics with `strength`, and each frame's muscle strengths (N).
pub(super) struct Trial {
    pub frames: Vec<Frame>,
    pub strengths: Vec<Vec<f64>>,
    pub unknowns: Vec<Unknown>,
    pub rows: Vec<String>,
}

fn trial(data: &Path, model: &Model, strength: &StrengthModel) -> Trial {
    let kin = table(&reference("opensim_so").join("so_kinematics.csv"));
    let names = model.coordinate_names();
    let pick = |suffix: &str, k: usize| -> Vec<f64> {
        names
            .iter()
            .map(|n| column(&kin, &format!("{n}{suffix}"))[k])
            .collect()
    };
    let loads = read_external_loads(
        data.join("opensim/gait10dof18musc/subject01_walk_grf.xml"),
        model,
    )
    .unwrap();
    let params: Vec<MuscleParameters> = model
        .muscles
        .iter()
        .map(MuscleParameters::from_muscle)
        .collect();
    let balanced = model.independent_coordinates();
    let spec = FrameSpec {
        model,
        strength,
        params: &params,
        balanced: &balanced,
    };
    let mut ws = FrameWorkspace::new(model);
    let (mut frames, mut strengths) = (Vec::new(), Vec::new());
    for k in 0..kin.rows() {
        let t = kin.time[k];
        let (q, u, udot) = (pick("_q", k), pick("_u", k), pick("_udot", k));
        let frame = frame_with_loads(&spec, &mut ws, t, (&q, &u, &udot), &loads);
        frames.push(frame);
        strengths.push(ws.strength.clone());
    }
    Trial {
        frames,
        strengths,
        unknowns: spec.unknowns(true),
        rows: spec.row_names(),
    }
}

/// Σa² of every frame: activities `[unknown][frame]`.
pub(super) fn solve(t: &Trial) -> Vec<Vec<f64>> {
    let problem =
        RecruitProblem::from_frames(t.rows.clone(), t.unknowns.clone(), &t.frames).unwrap();
    let settings = RecruitSettings::with_criterion(Criterion::Quadratic { linear_weight: 0.0 });
    let recruiter = Recruiter::new(problem, settings, &t.frames[0]).unwrap();
    let sol = solve_trial(&recruiter, &t.frames).into_result().unwrap();
    (0..t.unknowns.len())
        .map(|j| sol.iter().map(|f| f.activities[j]).collect())
        .collect()
}

/// Per muscle: (name, RMS(ours − SO force)/peak SO force, peak SO force), worst first.
pub(super) fn compare(
    model: &Model,
    t: &Trial,
    ours: &[Vec<f64>],
    so_force: &Table,
) -> Vec<(String, f64, f64)> {
    let mut rows: Vec<(String, f64, f64)> = model
        .muscles
        .iter()
        .enumerate()
        .map(|(m, muscle)| {
            let so = column(so_force, &muscle.name);
            assert_eq!(so.len(), t.frames.len());
            let peak = so.iter().fold(0.0f64, |a, v| a.max(v.abs()));
            let ms = (0..so.len())
                .map(|k| (ours[m][k] * t.strengths[k][m] - so[k]).powi(2))
                .sum::<f64>()
                / so.len() as f64;
            (muscle.name.clone(), ms.sqrt() / peak, peak)
        })
        .collect();
    rows.sort_by(|a, b| b.1.total_cmp(&a.1));
    rows
}

pub(super) fn report(label: &str, rows: &[(String, f64, f64)]) {
    let text: Vec<String> = rows
        .iter()
        .take(20)
        .map(|(n, e, p)| format!("  {n}: {:.3} % of peak {p:.1} N", e * 100.0))
        .collect();
    eprintln!("{label}:\n{}", text.join("\n"));
}

fn so_force() -> Table {
    table(
        &reference("opensim_so_physiology")
            .join("gait10dof_SO_physiology_StaticOptimization_force.sto"),
    )
}

#[test]
fn sum_of_squares_with_opensim_strength_matches_static_optimization_with_physiology() {
    let data = require_data!();
    let model = model_with_reserves(&data);
    let so = so_force();
    let run = |convention| {
        let t = trial(&data, &model, &StrengthModel::OpenSim { convention });
        for (k, f) in t.frames.iter().enumerate() {
            assert!((f.time - so.time[k]).abs() < 1e-9, "frame {k}");
        }
        let rows = compare(&model, &t, &solve(&t), &so);
        report(
            &format!("Gait10dof18musc, {convention:?} vs SO with physiology"),
            &rows,
        );
        rows
    };
    // What SO computes: OpenSim 4.6's strength, slips included.
    let as_released = run(OpensimConvention::AsReleased);
    let (n, e, _) = &as_released[0];
    assert!(
        *e < 0.01,
        "{n} differs from SO by {:.3} % of its peak",
        e * 100.0
    );
    // The corrected cosine (14 of the 18 muscles are pennated, up to 25°) moves the answer by
    // several % of peak for some muscles: the flag is what reproduces SO.
    let corrected = run(OpensimConvention::Corrected);
    assert!(
        corrected[0].1 > 0.02,
        "the corrected pennation cosine should change the recruitment measurably: {:?}",
        corrected[0]
    );
}

/// SO's strength of muscle `m` at frame `k` is its force over its activation (both written by
/// OpenSim; activations are ≥ min_control = 0.01): the worst |ours − SO's| / F0 and where.
pub(super) fn worst_strength(
    model: &Model,
    t: &Trial,
    so_force: &Table,
    so_activation: &Table,
    which: impl Fn(usize) -> bool,
) -> (f64, String) {
    let mut worst = (0.0f64, String::new());
    for (m, muscle) in model.muscles.iter().enumerate().filter(|(m, _)| which(*m)) {
        let (f, a) = (
            column(so_force, &muscle.name),
            column(so_activation, &muscle.name),
        );
        for k in 0..t.frames.len() {
            let theirs = f[k] / a[k];
            let d = (t.strengths[k][m] - theirs).abs() / muscle.max_isometric_force;
            if d > worst.0 {
                worst = (
                    d,
                    format!(
                        "{} at t = {:.3}: ours {:.6} N, SO {theirs:.6} N",
                        muscle.name, t.frames[k].time, t.strengths[k][m]
                    ),
                );
            }
        }
    }
    worst
}

#[test]
fn strengths_are_the_ones_static_optimization_used_at_every_frame() {
    let data = require_data!();
    let model = model_with_reserves(&data);
    let t = trial(
        &data,
        &model,
        &StrengthModel::OpenSim {
            convention: OpensimConvention::AsReleased,
        },
    );
    let act = table(
        &reference("opensim_so_physiology")
            .join("gait10dof_SO_physiology_StaticOptimization_activation.sto"),
    );
    let (e, at) = worst_strength(&model, &t, &so_force(), &act, |_| true);
    eprintln!("strength vs SO's force/activation: worst {e:.2e} F0 ({at})");
    // The .sto files keep 12 significant digits and a ≥ 0.01: a few 1e-10 of F0 at most.
    assert!(e < 1e-8, "{e:e} of F0: {at}");
}
