//! The command-line tool as a user runs it: help, a real run on the shipped data, and clear
//! errors (exit code 2, a message naming the file) on bad input.

use crate::common;
use common::cli::{recruit, recruit_id, scratch, text};
use std::path::Path;

#[test]
fn help_teaches_conventions_and_outputs() {
    let o = recruit(&["--help"]);
    assert!(o.status.success());
    let t = text(&o);
    for needle in [
        "inDegrees",
        "r = -dL/dq",
        "grf_<r|l>_<force|point|torque>_<x|y|z>",
        "recruit id",
    ] {
        assert!(t.contains(needle), "--help lacks '{needle}':\n{t}");
    }
    let o = recruit(&["id", "--help"]);
    let t = text(&o);
    for needle in [
        "generalized_forces.csv",
        "--lowpass",
        "--external-loads",
        "Winter",
    ] {
        assert!(t.contains(needle), "id --help lacks '{needle}'");
    }
    let t = text(&recruit(&["paths", "--help"]));
    assert!(t.contains("moment_arm_<coordinate>.csv"));
}

#[test]
fn id_on_shipped_data_writes_tables_and_plots() {
    let out = scratch("cli", "id");
    let o = recruit_id(&[
        "--compare-winter",
        "data/reference/winter_normal.csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "generalized_forces.csv",
        "generalized_forces.sto",
        "kinematics.csv",
        "joint_moments.png",
        "joint_moments.svg",
        "winter_comparison.md",
        "winter_comparison.png",
    ] {
        let p = out.join(f);
        assert!(
            p.is_file() && std::fs::metadata(&p).unwrap().len() > 100,
            "{f} missing"
        );
    }
    // The .sto reads back with our own OpenSim reader, with one column per coordinate.
    let t = recruit::motion::read_table(out.join("generalized_forces.sto")).unwrap();
    assert_eq!(t.names.len(), 9);
    assert_eq!(t.in_degrees, Some(false));
}

#[test]
fn paths_on_shipped_data_writes_moment_arms() {
    let out = scratch("cli", "paths");
    let o = recruit(&[
        "paths",
        "--model",
        "data/models/seed.toml",
        "--motion",
        "data/motion/subject01-walk.csv",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    for f in [
        "mtu_length.csv",
        "moment_arm_ankle_angle_r.csv",
        "moment_arm_sweep_knee_angle_r.csv",
        "moment_arms.png",
    ] {
        assert!(out.join(f).is_file(), "{f} missing");
    }
}

fn expect_error(args: &[&str], needles: &[&str]) {
    let o = recruit(args);
    assert_eq!(o.status.code(), Some(2), "expected failure: {}", text(&o));
    let t = text(&o);
    assert!(!t.contains("panicked"), "panicked: {t}");
    for n in needles {
        assert!(t.contains(n), "error lacks '{n}':\n{t}");
    }
}

fn write(dir: &Path, name: &str, body: &str) -> String {
    let p = dir.join(name);
    std::fs::write(&p, body).unwrap();
    p.to_str().unwrap().to_string()
}

#[test]
fn bad_inputs_give_errors_naming_the_file() {
    let d = scratch("cli", "bad");
    expect_error(
        &[
            "id",
            "--model",
            "data/models/nope.toml",
            "--motion",
            "data/motion/subject01-walk.csv",
        ],
        &["nope.toml"],
    );
    expect_error(
        &[
            "id",
            "--model",
            "data/models/seed.toml",
            "--motion",
            "nowhere.mot",
        ],
        &["nowhere.mot"],
    );
    // Degrees in a CSV that is radians by default.
    let mut csv = String::from(
        "time,pelvis_tilt,pelvis_tx,pelvis_ty,hip_flexion_r,knee_angle_r,ankle_angle_r,hip_flexion_l,knee_angle_l,ankle_angle_l\n",
    );
    for k in 0..10 {
        csv.push_str(&format!(
            "{},5,0.6,1.0,30,-45,10,-10,-5,0\n",
            k as f64 * 0.01
        ));
    }
    let f = write(&d, "degrees.csv", &csv);
    expect_error(
        &["id", "--model", "data/models/seed.toml", "--motion", &f],
        &["degrees.csv", "degrees"],
    );
    // The same file declared in degrees works.
    let o = recruit(&[
        "id",
        "--model",
        "data/models/seed.toml",
        "--motion",
        &f,
        "--in-degrees",
        "--out",
        d.join("ok").to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    // A NaN names its line.
    let nan = csv.replacen("0.01,5,", "0.01,NaN,", 1);
    let f = write(&d, "nan.csv", &nan);
    expect_error(
        &[
            "id",
            "--model",
            "data/models/seed.toml",
            "--motion",
            &f,
            "--in-degrees",
        ],
        &["nan.csv", ":3"],
    );
    // Time going backwards.
    let back = csv.replacen("0.02,", "0.001,", 1);
    let f = write(&d, "back.csv", &back);
    expect_error(
        &[
            "id",
            "--model",
            "data/models/seed.toml",
            "--motion",
            &f,
            "--in-degrees",
        ],
        &["back.csv"],
    );
    // A missing coordinate column.
    let missing = csv
        .replace(",ankle_angle_l", "")
        .lines()
        .map(|l| {
            l.rsplit_once(',').map_or(l.to_string(), |(a, _)| {
                if l.starts_with("time") {
                    l.to_string()
                } else {
                    a.to_string()
                }
            })
        })
        .collect::<Vec<_>>()
        .join("\n");
    let f = write(&d, "missing.csv", &missing);
    expect_error(
        &[
            "id",
            "--model",
            "data/models/seed.toml",
            "--motion",
            &f,
            "--in-degrees",
        ],
        &["ankle_angle_l"],
    );
    // A mapping to a coordinate the model lacks.
    expect_error(
        &[
            "id",
            "--model",
            "data/models/seed.toml",
            "--motion",
            "data/motion/subject01-walk.csv",
            "--map",
            "elbow_flexion=hip:1",
        ],
        &["elbow_flexion"],
    );
}
