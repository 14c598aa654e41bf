//! Inverse dynamics of the scaled Rajagopal model on the ID tool's own kinematics and the
//! loads OpenSim applied, against OpenSim 4.6's ID (all 39 coordinates, the patella's beta and
//! the locked ones included: the ID tool ignores constraints), unfiltered and at 6 Hz.
use super::{folder, scaled_model};
use crate::common::read_numeric_csv;
use recruit::dynamics::{ExternalLoad, Workspace, rnea};
use recruit::spatial::Vec3;

fn check(kinematics: &str, id: &str, through_builder: bool) {
    let Some(dir) = folder() else { return };
    let mut model = scaled_model(&dir);
    if through_builder {
        // What a setup with actuators or alternatives does to the model it read.
        model = model.to_builder().build().unwrap();
    }
    assert_eq!(model.nv(), 39);
    let refd = dir.join("reference");
    let (kh, kin) = read_numeric_csv(&refd.join(kinematics));
    let (ih, ids) = read_numeric_csv(&refd.join(id));
    let (gh, grf) = read_numeric_csv(&refd.join("grf_applied.csv"));
    let col = |h: &[String], n: &str| {
        h.iter()
            .position(|x| x == n)
            .unwrap_or_else(|| panic!("{n}"))
    };
    let names = model.coordinate_names();
    let calcn = [
        model.body_index("calcn_r").unwrap(),
        model.body_index("calcn_l").unwrap(),
    ];
    let mut ws = Workspace::new(&model);
    let mut worst = vec![(0.0f64, 0.0f64); model.nv()];
    for (k, row) in kin.iter().enumerate() {
        let t = row[0];
        assert!((ids[k][0] - t).abs() < 1e-9);
        let g = grf
            .iter()
            .find(|r| (r[0] - t).abs() < 1e-9)
            .expect("GRF at the ID frame");
        let pick = |s: &str| -> Vec<f64> {
            names
                .iter()
                .map(|n| row[col(&kh, &format!("{n}{s}"))])
                .collect()
        };
        let v = |p: &str| {
            Vec3::new(
                g[col(&gh, &format!("{p}_x"))],
                g[col(&gh, &format!("{p}_y"))],
                g[col(&gh, &format!("{p}_z"))],
            )
        };
        let loads: Vec<ExternalLoad> = ["Right", "Left"]
            .iter()
            .zip(calcn)
            .map(|(s, body)| ExternalLoad {
                body,
                force: v(&format!("{s}_GRF_force")),
                point: v(&format!("{s}_GRF_point")),
                torque: v(&format!("{s}_GRF_torque")),
            })
            .collect();
        rnea(
            &model,
            &mut ws,
            &pick("_q"),
            &pick("_u"),
            &pick("_udot"),
            &loads,
        );
        for (c, n) in names.iter().enumerate() {
            let e = (ws.tau[c] - ids[k][col(&ih, n)]).abs();
            if e > worst[c].0 {
                worst[c] = (e, t);
            }
        }
    }
    let text: Vec<String> = names
        .iter()
        .zip(&worst)
        .map(|(n, (e, t))| format!("{n}: {e:.3e} at t = {t:.2}"))
        .collect();
    eprintln!("{}", text.join("\n"));
    for (c, (e, _)) in worst.iter().enumerate() {
        assert!(
            *e < 1e-3,
            "{} differs from OpenSim by {e}:\n{}",
            names[c],
            text.join("\n")
        );
    }
}

#[test]
fn generalized_forces_match_opensim_on_all_39_coordinates_unfiltered() {
    check("id_kinematics.csv", "id_opensim.csv", false);
}

#[test]
fn generalized_forces_match_opensim_on_all_39_coordinates_at_6_hz() {
    check("id_kinematics_lp6.csv", "id_opensim_lp6.csv", false);
}

/// The model rebuilt from its builder (as a setup with reserves or alternatives rebuilds it)
/// keeps OpenSim's CustomJoint velocity-product term: before the builder carried it, the walker
/// knee's fell back to the exact one and the rebuilt model was 1.05 N·m off OpenSim at the left
/// hip in late swing (Rajagopal SO's 0.75 s), which Static Optimization's residuals then took.
#[test]
fn generalized_forces_match_opensim_after_the_model_is_rebuilt_by_its_builder() {
    check("id_kinematics_lp6.csv", "id_opensim_lp6.csv", true);
}
