//! End-to-end inverse dynamics: the seed model against Winter's normal gait (runs on a bare
//! clone), and the OpenSim model through the full pipeline from the raw IK file against
//! OpenSim's own inverse-dynamics result.

use recruit::motion::{FilterSettings, OpenSimSettings, Processing, Side, read_table};
use recruit::pipeline::{IdOptions, MotionSource, compare_with_winter, run_inverse_dynamics};

use crate::common::cli::repo;

#[test]
fn seed_model_moments_correlate_with_winter() {
    let opts = IdOptions {
        source: MotionSource {
            model: repo("data/models/seed.toml"),
            motion: repo("data/motion/subject01-walk.csv"),
            ..Default::default()
        },
        grf: Some(repo("data/motion/subject01-walk.csv")),
        ..Default::default()
    };
    let result = run_inverse_dynamics(&opts).unwrap();
    let winter =
        recruit::report::winter::read_winter_normal(&repo("data/reference/winter_normal.csv"))
            .unwrap();
    let cmp = compare_with_winter(&result, &winter, Side::Right).unwrap();
    // The cycle found from the GRF is the documented one (heel strikes 0.6182 and 1.8522 s).
    assert!(
        (cmp.cycle.0 - 0.6182).abs() < 2e-3 && (cmp.cycle.1 - 1.8522).abs() < 2e-3,
        "{:?}",
        cmp.cycle
    );
    // OpenSim's own ID of this cycle correlates at 0.73 / 0.76 / 0.95; the seed model should
    // land near that.
    for (j, min) in cmp.joints.iter().zip([0.6, 0.6, 0.9]) {
        eprintln!(
            "{}: r = {:.3}, RMS = {:.3} N·m/kg",
            j.coordinate, j.pearson, j.rms
        );
        assert!(
            j.pearson >= min,
            "{}: Pearson r {} < {min}",
            j.coordinate,
            j.pearson
        );
        assert!(j.rms < 0.4, "{}: RMS {} N·m/kg", j.coordinate, j.rms);
    }
}

fn opensim_rms(data: &std::path::Path, processing: Processing) -> Vec<(String, f64)> {
    let d = data.join("opensim/gait10dof18musc");
    let opts = IdOptions {
        source: MotionSource {
            model: d.join("subject01.osim"),
            motion: d.join("subject01_walk_IK.mot"),
            processing,
            ..Default::default()
        },
        external_loads: Some(d.join("subject01_walk_grf.xml")),
        ..Default::default()
    };
    let result = run_inverse_dynamics(&opts).unwrap();
    let reference = read_table(d.join("subject01_walk_ID.sto")).unwrap();
    assert_eq!(
        reference.rows(),
        result.motion.frames.frames(),
        "same frames as OpenSim"
    );
    // OpenSim's frame times drift from the file's by up to ~1e-5 s (its resampling adds the
    // smallest step repeatedly); evaluate ours at exactly its times.
    // (Its first time, -5e-7 s, lies before the data and is clamped to 0.)
    let span = result.motion.smooth.span;
    let times: Vec<f64> = reference
        .time
        .iter()
        .map(|t| t.clamp(span.0, span.1))
        .collect();
    let kin = result.motion.smooth.sample(&times).unwrap();
    let loads = recruit::pipeline::loads_per_frame(&result.model, &kin, &result.loads).unwrap();
    let tau =
        recruit::trial::inverse_dynamics_trial(&result.model, &kin.q, &kin.u, &kin.udot, &loads);
    let mut out = Vec::new();
    for side in ["r", "l"] {
        for joint in ["hip_flexion", "knee_angle", "ankle_angle"] {
            let name = format!("{joint}_{side}");
            let c = result.model.coordinate_index(&name).unwrap();
            let theirs = reference.column(&format!("{name}_moment")).unwrap();
            let n = theirs.len();
            let mut ss = 0.0;
            for f in 0..n {
                ss += (tau[(f, c)] - theirs[f]).powi(2);
            }
            out.push((name, (ss / n as f64).sqrt()));
        }
    }
    out
}

#[test]
fn opensim_preset_reproduces_opensim_inverse_dynamics_from_raw_ik() {
    let data = require_data!();
    let rms = opensim_rms(
        &data,
        Processing::OpenSim(OpenSimSettings {
            cutoff_hz: Some(6.0),
            time_range: None,
        }),
    );
    for (name, r) in &rms {
        eprintln!("opensim preset: {name} RMS {r:.2e} N·m");
        assert!(
            *r < 0.1,
            "{name}: RMS {r} N·m against subject01_walk_ID.sto"
        );
    }
}

#[test]
fn default_filter_is_close_to_opensim_inverse_dynamics() {
    let data = require_data!();
    let rms = opensim_rms(
        &data,
        Processing::Filtered(FilterSettings {
            cutoff_hz: 6.0,
            ..Default::default()
        }),
    );
    for (name, r) in &rms {
        eprintln!("4th-order Butterworth: {name} RMS {r:.3} N·m");
        assert!(
            *r < 1.0,
            "{name}: RMS {r} N·m against subject01_walk_ID.sto"
        );
    }
}
