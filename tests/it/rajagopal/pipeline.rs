//! The whole pipeline on the Rajagopal walk as a user runs it: `recruit id` from the raw IK file
//! with OpenSim's 6 Hz filter against OpenSim 4.6's ID tool at 6 Hz, and `recruit solve
//! problems/rajagopal-walk.toml` end to end.
use super::folder;
use crate::common::cli::{recruit, repo, scratch, text};
use crate::common::read_numeric_csv;

#[test]
fn id_from_the_ik_file_with_opensims_6_hz_filter_matches_the_id_tool_within_0_1_n_m_rms() {
    let Some(dir) = folder() else { return };
    let out = scratch("rajagopal", "id6");
    let p = |f: &str| dir.join(f).to_string_lossy().into_owned();
    let o = recruit(&[
        "id",
        "--model",
        &p("subject_scaled_walk.osim"),
        "--motion",
        &p("ik_output_walk.mot"),
        "--external-loads",
        &p("grf_walk.xml"),
        "--lowpass",
        "6",
        "--filter",
        "opensim",
        "--out",
        out.to_str().unwrap(),
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let (oh, orows) = read_numeric_csv(&dir.join("reference/id_opensim_lp6.csv"));
    let (rh, rrows) = read_numeric_csv(&out.join("generalized_forces.csv"));
    let mut report = Vec::new();
    let mut worst = 0.0f64;
    for (i, name) in oh.iter().enumerate().skip(1) {
        let j = rh.iter().position(|h| h == name).unwrap();
        let mut sum = 0.0;
        for row in &orows {
            let r = rrows
                .iter()
                .find(|r| (r[0] - row[0]).abs() < 1e-6)
                .expect("recruit's output has the oracle's frame");
            sum += (r[j] - row[i]).powi(2);
        }
        let rms = (sum / orows.len() as f64).sqrt();
        worst = worst.max(rms);
        report.push(format!("{name}: {rms:.3e}"));
    }
    eprintln!(
        "RMS vs OpenSim ID at 6 Hz ({} frames), worst {worst:.3e}:\n{}",
        orows.len(),
        report.join("\n")
    );
    assert!(worst < 0.1, "{}", report.join("\n"));
}

#[test]
fn solve_rajagopal_walk_runs_end_to_end() {
    let Some(_) = folder() else { return };
    let out = scratch("rajagopal", "walk");
    let o = recruit(&[
        "solve",
        repo("problems/rajagopal-walk.toml").to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
    ]);
    let t = text(&o);
    assert!(o.status.success(), "{t}");
    assert!(
        t.contains("solved 136 / failed 0 / overloaded 0 frames"),
        "{t}"
    );
    let (h, rows) = read_numeric_csv(&out.join("muscle_forces.csv"));
    assert_eq!(rows.len(), 136);
    assert_eq!(h.len(), 81, "time + 80 muscles");
}
