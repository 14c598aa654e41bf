//! Musculotendon lengths and moment arms of the scaled Rajagopal model against OpenSim 4.6's
//! MuscleAnalysis on every IK frame, and moment arms against −∂L/∂q.
use super::{folder, ik_frames, scaled_model};
use crate::common::read_numeric_csv;
use recruit::dynamics::{Workspace, forward_kinematics};
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry, muscle_length};

#[test]
fn lengths_of_all_80_muscles_match_opensim_on_every_ik_frame() {
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    assert_eq!(model.muscles.len(), 80);
    assert_eq!(
        model.path_wraps.iter().filter(|w| !w.is_empty()).count(),
        42
    );
    let (times, frames) = ik_frames(&dir, &model);
    let (header, rows) = read_numeric_csv(&dir.join("reference/mtu_length.csv"));
    assert_eq!(rows.len(), frames.len());
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let zeros = vec![0.0; model.nv()];
    let mut worst = vec![(0.0f64, 0usize); model.muscles.len()];
    for (k, q) in frames.iter().enumerate() {
        assert!((rows[k][0] - times[k]).abs() < 1e-9);
        forward_kinematics(&model, &mut ws, q, &zeros, &zeros);
        for (m, muscle) in model.muscles.iter().enumerate() {
            let c = header.iter().position(|h| h == &muscle.name).unwrap();
            let l = muscle_length(&model, &ws, m, q, &mut pw);
            let e = (l - rows[k][c]).abs();
            if e > worst[m].0 {
                worst[m] = (e, k);
            }
        }
    }
    let mut report: Vec<String> = model
        .muscles
        .iter()
        .zip(&worst)
        .filter(|(_, (e, _))| *e > 1e-9)
        .map(|(m, (e, k))| format!("{}: {e:.3e} m at t = {:.2}", m.name, times[*k]))
        .collect();
    report.sort();
    let max = worst.iter().map(|w| w.0).fold(0.0, f64::max);
    eprintln!(
        "largest length difference {max:.3e} m; over 1e-9 m:\n{}",
        report.join("\n")
    );
    assert!(
        max < 1e-6,
        "lengths differ from OpenSim:\n{}",
        report.join("\n")
    );
}

#[test]
fn moment_arms_match_minus_dl_dq_of_opensim_lengths() {
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    let (times, frames) = ik_frames(&dir, &model);
    let (header, rows) = read_numeric_csv(&dir.join("reference/moment_arm_dLdq.csv"));
    let pairs: Vec<(usize, usize, usize)> = header
        .iter()
        .enumerate()
        .skip(1)
        .map(|(col, h)| {
            let (m, c) = h.split_once('@').unwrap();
            (
                col,
                model.muscle_index(m).unwrap(),
                model.coordinate_index(c).unwrap(),
            )
        })
        .collect();
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut g = MuscleGeometry::new(&model);
    let zeros = vec![0.0; model.nv()];
    let mut worst = vec![(0.0f64, 0usize); pairs.len()];
    for (k, q) in frames.iter().enumerate() {
        forward_kinematics(&model, &mut ws, q, &zeros, &zeros);
        muscle_geometry(&model, &ws, q, &zeros, &mut pw, &mut g);
        for (p, &(col, m, c)) in pairs.iter().enumerate() {
            let e = (g.moment_arms[(c, m)] - rows[k][col]).abs();
            if e > worst[p].0 {
                worst[p] = (e, k);
            }
        }
    }
    let mut report: Vec<String> = pairs
        .iter()
        .zip(&worst)
        .filter(|(_, (e, _))| *e > 1e-7)
        .map(|(&(col, ..), (e, k))| format!("{}: {e:.3e} m at t = {:.2}", header[col], times[*k]))
        .collect();
    report.sort();
    let max = worst.iter().map(|w| w.0).fold(0.0, f64::max);
    eprintln!(
        "{} pairs; largest moment-arm difference {max:.3e} m; over 1e-7 m:\n{}",
        pairs.len(),
        report.join("\n")
    );
    assert!(
        max < 1e-6,
        "moment arms differ from −dL/dq:\n{}",
        report.join("\n")
    );
}

#[test]
fn differences_from_opensims_moment_arm_solver_are_the_wrapping_muscles_only() {
    // OpenSim's MomentArmSolver reports the generalized force per newton of tension of its
    // point forces along the path; recruit's is −∂L/∂q. For a straight path they are the same;
    // for a wrapped one OpenSim's tangent points are not those of the shortest path and the two
    // differ. Every (muscle, coordinate) pair over 1e-6 m is printed (the README lists them).
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    let (times, frames) = ik_frames(&dir, &model);
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut g = MuscleGeometry::new(&model);
    let zeros = vec![0.0; model.nv()];
    let coords = [
        "hip_flexion",
        "hip_adduction",
        "hip_rotation",
        "knee_angle",
        "ankle_angle",
        "subtalar_angle",
        "mtp_angle",
    ];
    let mut tables = Vec::new();
    for side in ["r", "l"] {
        for c in coords {
            let name = format!("{c}_{side}");
            let (h, rows) = read_numeric_csv(&dir.join(format!("reference/moment_arm_{name}.csv")));
            tables.push((model.coordinate_index(&name).unwrap(), h, rows));
        }
    }
    // (muscle, coordinate) → (worst |difference|, frame, largest |r_OpenSim|).
    let mut worst: std::collections::BTreeMap<(usize, usize), (f64, usize, f64)> =
        Default::default();
    for (k, q) in frames.iter().enumerate() {
        forward_kinematics(&model, &mut ws, q, &zeros, &zeros);
        muscle_geometry(&model, &ws, q, &zeros, &mut pw, &mut g);
        for (c, h, rows) in &tables {
            for (col, name) in h.iter().enumerate().skip(1) {
                let m = model.muscle_index(name).unwrap();
                // Locked coordinates (subtalar, mtp): OpenSim's solver unlocks the one it is
                // asked about; recruit's geometry gives −∂L/∂q about every coordinate.
                let e = (g.moment_arms[(*c, m)] - rows[k][col]).abs();
                let w = worst.entry((m, *c)).or_insert((0.0, 0, 0.0));
                w.2 = w.2.max(rows[k][col].abs());
                if e > w.0 {
                    w.0 = e;
                    w.1 = k;
                }
            }
        }
    }
    let mut over = Vec::new();
    for (&(m, c), &(e, k, r)) in &worst {
        let wraps = !model.path_wraps[m].is_empty();
        if e > 1e-6 {
            over.push(format!(
                "| {} | {} | {:.2e} | {:.2} | {:.4} |",
                model.muscles[m].name, model.coordinates[c].name, e, times[k], r
            ));
            assert!(
                wraps,
                "{} about {} differs by {e} without wrapping",
                model.muscles[m].name, model.coordinates[c].name
            );
        }
    }
    let straight = worst
        .iter()
        .filter(|((m, _), _)| model.path_wraps[*m].is_empty())
        .map(|(_, w)| w.0)
        .fold(0.0, f64::max);
    eprintln!(
        "{} pairs; straight muscles within {straight:.2e} m; {} pairs over 1e-6 m (muscle | coordinate | max |Δr| m | t s | max |r| m):\n{}",
        worst.len(),
        over.len(),
        over.join("\n")
    );
    assert!(straight < 1e-8);
}
