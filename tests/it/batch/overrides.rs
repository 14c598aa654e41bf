//! Setup overrides: each form, read and validated as the same key in a file, errors that name
//! the option and the key, and a child setup that replaces an inherited phase with times.

use crate::common::cli::{recruit, repo, scratch, text};
use recruit::setup::{
    GaitPhase, LoadsChoice, Override, SetupError, Side, WindowChoice, read_setup, read_setup_with,
};

fn setup5() -> std::path::PathBuf {
    repo("problems/setup5.toml")
}

fn with(overrides: &[(&str, &str, &str)]) -> Result<recruit::setup::Setup, SetupError> {
    let o: Vec<Override> = overrides
        .iter()
        .map(|(k, v, origin)| Override::new(*k, *v, *origin))
        .collect();
    read_setup_with(&setup5(), &o)
}

#[test]
fn each_override_form_sets_its_key() {
    let base = read_setup(&setup5()).unwrap();
    assert!(matches!(base.window, WindowChoice::Phase { .. }));
    // Files: model, motion, loads (absolute paths here; relative ones are relative to the
    // override's base folder).
    let model = repo("data/models/seed.toml");
    let motion = repo("data/motion/subject01-walk.csv");
    let s = with(&[
        ("model.file", model.to_str().unwrap(), "--model"),
        ("motion.file", motion.to_str().unwrap(), "--motion"),
        ("loads.grf", motion.to_str().unwrap(), "--grf"),
    ])
    .unwrap();
    assert_eq!(s.model_file, model);
    assert_eq!(s.motion_file, motion);
    assert_eq!(s.loads, LoadsChoice::Table(motion.clone()));
    // --external-loads replaces the setup's grf table (the file need only exist to validate).
    let dir = scratch("overrides", "xml");
    let xml = dir.join("loads.xml");
    std::fs::write(&xml, "<OpenSimDocument/>").unwrap();
    let s = with(&[(
        "loads.external_loads",
        xml.to_str().unwrap(),
        "--external-loads",
    )])
    .unwrap();
    assert_eq!(s.loads, LoadsChoice::ExternalLoads(xml.clone()));
    // A relative path is taken relative to the override's base folder.
    let mut o = Override::new("loads.external_loads", "loads.xml", "trials.csv:2");
    o.base_dir = Some(dir.clone());
    let s = read_setup_with(&setup5(), &[o]).unwrap();
    assert_eq!(s.loads, LoadsChoice::ExternalLoads(xml));
    // --window start:end replaces the phase; --phase and --side set theirs.
    let s = with(&[
        ("window.start", "0.5", "--window"),
        ("window.end", "0.9", "--window"),
    ])
    .unwrap();
    assert_eq!(
        s.window,
        WindowChoice::Times {
            start: 0.5,
            end: 0.9
        }
    );
    let s = with(&[
        ("window.phase", "stance", "--phase"),
        ("window.side", "left", "--side"),
    ])
    .unwrap();
    assert!(matches!(
        s.window,
        WindowChoice::Phase {
            phase: GaitPhase::Stance,
            side: Side::Left,
            ..
        }
    ));
    // --set: any key, typed as in the file; bare words are strings; a later one wins.
    let s = with(&[
        ("recruitment.criterion", "linear", "--set"),
        ("window.samples", "21", "--set"),
        ("recruitment.upper_bound", "false", "--set"),
        ("motion.columns.knee_angle_r.sign", "-1", "--set"),
        ("window.samples", "31", "--set"),
    ])
    .unwrap();
    assert_eq!(s.criterion, recruit::recruit::Criterion::Linear);
    assert_eq!(s.samples, Some(31));
    assert!(!s.upper_bound);
    assert_eq!(s.columns["knee_angle_r"].sign, Some(-1.0));
    // Keys the setup does not override keep the file's values.
    assert_eq!(s.muscles, base.muscles);
}

#[test]
fn unknown_keys_and_wrong_values_name_the_option_and_the_key() {
    let cases: [(&str, &str, &[&str]); 6] = [
        (
            "window.foo",
            "1",
            &["--set", "window.foo", "unknown field `foo`"],
        ),
        (
            "windw.side",
            "left",
            &["--set", "windw.side", "unknown field `windw`"],
        ),
        (
            "window.samples",
            "many",
            &["--set", "window.samples", "many", "invalid type"],
        ),
        (
            "recruitment.upper_bound",
            "maybe",
            &["--set", "expected a boolean"],
        ),
        // Checked as in the file: a single value wrong on its own ...
        (
            "motion.lowpass_hz",
            "-3",
            &["--set", "motion.lowpass_hz", "must be positive"],
        ),
        // ... and the merged setup (names the setup it overrides).
        (
            "window.side",
            "up",
            &[
                "--set",
                "window.side",
                "expected right or left",
                "setup5.toml",
            ],
        ),
    ];
    for (k, v, want) in cases {
        let e = with(&[(k, v, "--set")]).unwrap_err().to_string();
        for w in want {
            assert!(e.contains(w), "{k}={v}: {e:?} lacks {w:?}");
        }
    }
    let e = Override::parse_assignment("nokey", "--set")
        .unwrap_err()
        .to_string();
    assert!(e.contains("KEY=VALUE"), "{e}");
    let e = with(&[("base", "x.toml", "--set")])
        .unwrap_err()
        .to_string();
    assert!(e.contains("base cannot be overridden"), "{e}");
    let e = with(&[("model.file", "nothere.osim", "--model")])
        .unwrap_err()
        .to_string();
    assert!(e.starts_with("--model: model.file = nothere.osim"), "{e}");
}

#[test]
fn a_child_setup_replaces_an_inherited_phase_with_times() {
    let dir = scratch("overrides", "child");
    let base = repo("problems/seed-swing-base.toml");
    let child = dir.join("child.toml");
    std::fs::write(
        &child,
        format!(
            "base = {:?}\n[window]\nstart = 0.6\nend = 1.0\n",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let s = read_setup(&child).unwrap();
    assert_eq!(
        s.window,
        WindowChoice::Times {
            start: 0.6,
            end: 1.0
        }
    );
    // And back: a grandchild's phase replaces the inherited times.
    let grand = dir.join("grand.toml");
    std::fs::write(
        &grand,
        "base = \"child.toml\"\n[window]\nphase = \"stance\"\n",
    )
    .unwrap();
    assert!(matches!(
        read_setup(&grand).unwrap().window,
        WindowChoice::Phase {
            phase: GaitPhase::Stance,
            ..
        }
    ));
    // In one file both are still an error.
    let both = dir.join("both.toml");
    std::fs::write(
        &both,
        format!(
            "base = {:?}\n[window]\nphase = \"swing\"\nstart = 0.6\nend = 1.0\n",
            base.to_str().unwrap()
        ),
    )
    .unwrap();
    let e = read_setup(&both).unwrap_err().to_string();
    assert!(e.contains("not both"), "{e}");
}

#[test]
fn solve_takes_the_overrides_on_its_command_line() {
    let dir = scratch("overrides", "cli");
    let out = dir.join("out");
    let o = recruit(&[
        "solve",
        "problems/setup5.toml",
        "--out",
        out.to_str().unwrap(),
        "--window",
        "0.5:0.9",
        "--set",
        "window.samples=11",
        "--set",
        "recruitment.criterion=linear",
        "--no-plots",
    ]);
    assert!(o.status.success(), "{}", text(&o));
    let summary: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("summary.json")).unwrap()).unwrap();
    assert_eq!(summary["samples"], 11);
    assert_eq!(summary["window"][0], 0.5);
    assert_eq!(summary["window"][1], 0.9);
    assert_eq!(summary["criterion"], "linear");
    // Errors name the option and key, and nothing is written.
    for (args, want) in [
        (
            &["--window", "0.9"][..],
            "--window '0.9': expected START:END",
        ),
        (
            &["--window", "0.9:0.5"][..],
            "--window: window.end = 0.5: must be after start",
        ),
        (
            &["--set", "window.bogus=1"][..],
            "--set: window.bogus = 1: unknown field",
        ),
        (&["--side", "middle"][..], "--side: window.side = middle"),
    ] {
        let mut a = vec![
            "solve",
            "problems/setup5.toml",
            "--out",
            "/nonexistent/never",
        ];
        a.extend_from_slice(args);
        let o = recruit(&a);
        assert_eq!(o.status.code(), Some(2), "{args:?}: {}", text(&o));
        assert!(text(&o).contains(want), "{args:?}: {}", text(&o));
    }
}

/// A misspelt side is refused even where the window does not use it (phase `all`, or times):
/// it used to be accepted silently there.
#[test]
fn a_misspelt_side_is_refused_whatever_the_window() {
    for phase in [("window.phase", "all"), ("window.phase", "swing")] {
        let e = with(&[
            (phase.0, phase.1, "--phase"),
            ("window.side", "middle", "--set"),
        ])
        .unwrap_err()
        .to_string();
        assert!(
            e.contains("side") && e.contains("middle") && e.contains("right or left"),
            "{phase:?}: {e}"
        );
    }
}
