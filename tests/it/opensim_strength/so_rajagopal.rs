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
use recruit::muscle::strength::{MuscleParameters, StrengthModel};
use recruit::trial::{FrameSpec, FrameWorkspace};
use std::path::Path;

/// The frames at SO's kinematics with OpenSim's moment arms for the wrapping muscles.
fn trial(dir: &Path, model: &Model, strength: &StrengthModel) -> Trial {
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
    let t = trial(&dir, &model, &as_released());
    let (force, act) = (so_table("force"), so_table("activation"));
    let wraps = |m: usize| !model.path_wraps[m].is_empty();
    let (e, at) = worst_strength(&model, &t, &force, &act, |m| !wraps(m));
    let (ew, atw) = worst_strength(&model, &t, &force, &act, wraps);
    eprintln!(
        "Rajagopal strength vs SO's force/activation: 38 straight muscles worst {e:.2e} F0 ({at}); 42 wrapping muscles worst {ew:.2e} F0 ({atw})"
    );
    // Straight paths: lengths and speeds are OpenSim's to the files' digits (the .sto keeps 10
    // digits and a ≥ 0.01). Wrapping paths are not asserted: recruit evaluates them at its own
    // wrapped length and dL/dt, which differ from OpenSim's (README "Strength as OpenSim
    // computes it").
    assert!(e < 1e-6, "{e:e} of F0: {at}");
}

#[test]
#[ignore = "known gap, README \"Static Optimization on Rajagopal\": measured gaslat_l 23.4 %, gasmed_l 13.9 %, gasmed_r 7.5 % of peak, 19 muscles over 1 % (with constant strength the same test is at 25 %); the wrapping muscles' strengths also differ from SO's (up to 0.18 F0, gasmed_l at 0.84 s) evaluated at recruit's dL/dt, while OpenSim's lengthening speed of a wrapped path is not the derivative of its length (gasmed_l at 0.84 s: -0.046 vs -0.010 m/s)"]
fn sum_of_squares_with_opensim_strength_matches_static_optimization_with_physiology() {
    let Some(dir) = crate::rajagopal::folder() else {
        return;
    };
    let model = model_with_actuators(&dir);
    let t = trial(&dir, &model, &as_released());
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
