//! Σa² recruitment with `strength = "opensim"` on the Rajagopal 2016 walk (0.45–0.85 s, 41
//! frames) against OpenSim 4.6 Static Optimization with `use_muscle_physiology = true`
//! (`data/reference/opensim_so_physiology/`; the recipe of `data/reference/opensim_so_rajagopal/`
//! with physiology on). As in `tests/it/rajagopal/static_optimization.rs`, the wrapping
//! muscles' moment arms are replaced by OpenSim's (`so_moment_arms.csv`), since SO applies a
//! tension through OpenSim's MomentArmSolver moment arm and recruit through its own −∂L/∂q.

use super::reference;
use super::so_gait10dof::{Trial, compare, report, solve, worst_strength};
use crate::common::opensim_oracles::{
    column, frame_with_loads, rajagopal_with_cmc_actuators as model_with_actuators, table,
};
use recruit::io::read_external_loads;
use recruit::model::Model;
use recruit::motion::Table;
use recruit::muscle::opensim::OpensimConvention;
use recruit::muscle::strength::{MuscleParameters, StrengthModel, strength as strength_at};
use recruit::trial::{FrameSpec, FrameWorkspace};
use std::path::Path;

/// Whose strengths the wrapping muscles get.
#[derive(Clone, Copy, PartialEq)]
enum WrappingStrength {
    /// recruit's, at its own wrapped length and `dL/dt`.
    Ours,
    /// recruit's `opensim` curves at its own wrapped length and at OpenSim's lengthening speed,
    /// `−Σ r·u` with OpenSim's MomentArmSolver moment arms (`getLengtheningSpeed` of a wrapped
    /// path), which is not the derivative of the length.
    AtOpenSimsSpeed,
}

/// The frames at SO's kinematics with OpenSim's moment arms for the wrapping muscles.
fn trial(
    dir: &Path,
    model: &Model,
    strength: &StrengthModel,
    wrapping_strength: WrappingStrength,
) -> Trial {
    let so = reference("opensim_so_rajagopal");
    let kin = table(&so.join("so_kinematics.csv"));
    let arms = table(&so.join("so_moment_arms.csv"));
    let names = model.coordinate_names();
    let pick = |suffix: &str, k: usize| -> Vec<f64> {
        names
            .iter()
            .map(|n| column(&kin, &format!("{n}{suffix}"))[k])
            .collect()
    };
    let loads = read_external_loads(dir.join("grf_walk.xml"), model).unwrap();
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
    let mut ws = FrameWorkspace::new(model);
    let (mut frames, mut strengths) = (Vec::new(), Vec::new());
    for k in 0..kin.rows() {
        let t = kin.time[k];
        let (mut q, mut u, mut udot) = (pick("_q", k), pick("_u", k), pick("_udot", k));
        model.enforce_couplers(&mut q, &mut u, Some(&mut udot));
        let mut frame = frame_with_loads(&spec, &mut ws, t, (&q, &u, &udot), &loads);
        for &m in &wrapping {
            for i in 0..balanced.len() {
                frame.c[(i, m)] = 0.0;
            }
            if wrapping_strength == WrappingStrength::AtOpenSimsSpeed {
                let speed: f64 = -pairs
                    .iter()
                    .filter(|p| p.0 == m)
                    .map(|&(_, row, values)| values[k] * u[balanced[row]])
                    .sum::<f64>();
                let length = ws.geometry.lengths[m];
                ws.strength[m] = strength_at(strength, &params[m], length, speed).strength;
            }
        }
        for &(m, row, values) in &pairs {
            frame.c[(row, m)] = values[k] * ws.strength[m];
        }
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

fn so_table(what: &str) -> Table {
    table(&reference("opensim_so_physiology").join(format!(
        "rajagopal_walk_SO_physiology_StaticOptimization_{what}.sto"
    )))
}

fn as_released() -> StrengthModel {
    StrengthModel::OpenSim {
        convention: OpensimConvention::AsReleased,
    }
}

#[test]
fn strengths_of_the_straight_muscles_are_the_ones_static_optimization_used() {
    let Some(dir) = crate::rajagopal::folder() else {
        return;
    };
    let model = model_with_actuators(&dir);
    let t = trial(&dir, &model, &as_released(), WrappingStrength::Ours);
    let (force, act) = (so_table("force"), so_table("activation"));
    let wraps = |m: usize| !model.path_wraps[m].is_empty();
    let (e, at) = worst_strength(&model, &t, &force, &act, |m| !wraps(m));
    let (ew, atw) = worst_strength(&model, &t, &force, &act, wraps);
    let at_speed = trial(
        &dir,
        &model,
        &as_released(),
        WrappingStrength::AtOpenSimsSpeed,
    );
    let single = |m: usize| model.path_wraps[m].len() == 1;
    let double = |m: usize| model.path_wraps[m].len() > 1;
    let (es, ats) = worst_strength(&model, &at_speed, &force, &act, single);
    let (ed, atd) = worst_strength(&model, &at_speed, &force, &act, double);
    eprintln!(
        "Rajagopal strength vs SO's force/activation: 38 straight muscles worst {e:.2e} F0 ({at}); 42 wrapping muscles worst {ew:.2e} F0 at recruit's dL/dt ({atw}); at OpenSim's lengthening speed, 38 one-wrap muscles worst {es:.2e} F0 ({ats}), the 4 two-wrap gastrocnemii {ed:.2e} F0 ({atd})"
    );
    // Straight paths: lengths and speeds are OpenSim's to the files' digits (the .sto keeps 10
    // digits and a ≥ 0.01).
    assert!(e < 1e-6, "{e:e} of F0: {at}");
    // One-wrap paths: recruit's curves at its own length (OpenSim's to 1.2e-9 m) and at
    // OpenSim's lengthening speed −Σ r·u give SO's strengths; at recruit's dL/dt they do not
    // (README "Strength as OpenSim computes it"): the speed is the whole difference. The
    // two-wrap gastrocnemii come within 1.4e-2 F0 only: the speed SO used for them is not
    // −Σ r·u of the moment arms OpenSim reports (README "Static Optimization on Rajagopal").
    assert!(es < 1e-6, "{es:e} of F0 at OpenSim's speed: {ats}");
    assert!(
        ed < ew / 10.0,
        "two-wrap {ed:e} of F0 at OpenSim's speed vs {ew:e} at dL/dt"
    );
    assert!(
        ew > 1e-3,
        "{ew:e} of F0 at dL/dt: the two speeds no longer differ?"
    );
}

#[test]
#[ignore = "known gap, README \"Static Optimization on Rajagopal\": with recruit's own strengths of the wrapping muscles (at its dL/dt) gasmed_r differs by 7.4 %, soleus_r 6.4 % of peak; OpenSim's lengthening speed of a wrapped path is not the derivative of its length (gasmed_l at 0.84 s: -0.046 vs -0.010 m/s), and with OpenSim's moment arms and lengthening speeds (−Σ r·u) for those muscles the match is within 1 % (the next test)"]
fn sum_of_squares_with_opensim_strength_matches_static_optimization_with_physiology() {
    let Some(dir) = crate::rajagopal::folder() else {
        return;
    };
    let model = model_with_actuators(&dir);
    let t = trial(&dir, &model, &as_released(), WrappingStrength::Ours);
    let rows = compare(&model, &t, &solve(&t), &so_table("force"));
    report(
        "Rajagopal, as released, OpenSim's moment arms, vs SO with physiology",
        &rows,
    );
    let (n, e, _) = &rows[0];
    assert!(
        *e < 0.01,
        "{n} differs from SO by {:.3} % of its peak",
        e * 100.0
    );
}

/// The whole difference from SO with physiology is OpenSim's two definitions for wrapped
/// paths: with its moment arms (MomentArmSolver, not −∂L/∂q) and its lengthening speed of the
/// 42 wrapping muscles (`−Σ r·u` with those moment arms, not dL/dt) — recruit's own `opensim`
/// strength everywhere else — Σa² reproduces SO within 1 % of every muscle's peak force.
#[test]
fn with_opensims_wrapped_path_definitions_sum_of_squares_matches_static_optimization_with_physiology()
 {
    let Some(dir) = crate::rajagopal::folder() else {
        return;
    };
    let model = model_with_actuators(&dir);
    let t = trial(
        &dir,
        &model,
        &as_released(),
        WrappingStrength::AtOpenSimsSpeed,
    );
    let rows = compare(&model, &t, &solve(&t), &so_table("force"));
    report(
        "Rajagopal, as released, OpenSim's moment arms and lengthening speeds of wrapped paths, vs SO with physiology",
        &rows,
    );
    let (n, e, _) = &rows[0];
    assert!(
        *e < 0.01,
        "{n} differs from SO by {:.3} % of its peak",
        e * 100.0
    );
}
