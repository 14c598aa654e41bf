//! Messages name what a user can change (flags and setup keys), not Rust API names.

use crate::common::cli::{recruit, recruit_id, scratch, text};

#[test]
fn ground_reaction_columns_used_as_loads_are_not_called_ignored() {
    let out = scratch("messages", "ignored");
    let r = recruit_id(&["--no-plots", "--out", out.join("run").to_str().unwrap()]);
    let t = text(&r);
    assert!(r.status.success(), "{t}");
    for l in t.lines().filter(|l| l.contains("were ignored")) {
        assert!(!l.contains("grf_"), "load columns listed as ignored: {l}");
    }
}

#[test]
fn an_external_loads_file_given_to_grf_points_to_external_loads() {
    let data = require_data!();
    let dir = data.join("opensim/gait10dof18musc");
    let out = scratch("messages", "grf-xml");
    let run = |grf: &str| {
        recruit(&[
            "id",
            "--model",
            dir.join("subject01.osim").to_str().unwrap(),
            "--motion",
            dir.join("subject01_walk_IK.mot").to_str().unwrap(),
            "--grf",
            dir.join(grf).to_str().unwrap(),
            "--out",
            out.join("run").to_str().unwrap(),
        ])
    };
    let r = run("subject01_walk_grf.xml");
    assert_eq!(r.status.code(), Some(2));
    assert!(text(&r).contains("--external-loads"), "{}", text(&r));
    let r = run("subject01_walk_grf.mot");
    let t = text(&r);
    assert_eq!(r.status.code(), Some(2), "{t}");
    assert!(
        t.contains("--external-loads") && t.contains("subject01_walk_grf.xml"),
        "{t}"
    );
    assert!(!out.join("run").exists());
}

#[test]
fn recruitment_errors_name_setup_keys_not_api_calls() {
    use recruit::recruit::RecruitError;
    let e = RecruitError::UnactuatedCoordinate {
        index: 0,
        name: "pelvis_tx".into(),
    };
    let m = e.to_string();
    assert!(
        m.contains("[recruitment] exclude_coordinates") && !m.contains("::"),
        "{m}"
    );
    let e = RecruitError::Infeasible {
        frame: 0,
        time: 1.0,
        block: 0,
        status: "PrimalInfeasible".into(),
        hint: "",
    };
    assert!(!e.to_string().contains("PrimalInfeasible"), "{e}");
}
