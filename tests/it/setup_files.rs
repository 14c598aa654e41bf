//! Setup files as users write them: the shipped setups solve, and mistakes give errors that
//! name the file, the line or key, and the fix.

use recruit::pipeline::run_solve;
use recruit::setup::{SetupError, read_setup};
use std::path::{Path, PathBuf};

use crate::common::cli::repo;

#[test]
fn seed_setups_solve_on_a_bare_clone() {
    for n in [1, 3, 4, 5] {
        let setup = read_setup(&repo(&format!("problems/setup{n}.toml"))).unwrap();
        assert_eq!(setup.samples, Some(51));
        let r = run_solve(&setup).unwrap();
        let s = r.summary();
        assert_eq!(s.frames_failed, 0, "setup {n}: {:?}", s.warnings);
        // The swing found by the gait-event detector: right toe-off 1.4087 s to heel strike
        // 1.8522 s (shared/data/README.md), within the 60 Hz data's resolution.
        assert!(
            (s.window.0 - 1.4087).abs() < 5e-3 && (s.window.1 - 1.8522).abs() < 5e-3,
            "{:?}",
            s.window
        );
        // Equilibrium on every frame, and the Newton–Euler check of the applied forces.
        assert!(
            s.max_equilibrium_residual < 1e-6 * s.max_generalized_force,
            "setup {n}: residual {}",
            s.max_equilibrium_residual
        );
        assert!(
            s.max_newton_euler_residual < 1e-6 * s.max_generalized_force,
            "setup {n}: NE residual {}",
            s.max_newton_euler_residual
        );
        // Muscle counts of the seed's setups.
        assert_eq!(r.model.muscles.len(), [0, 6, 6, 7, 9, 9][n]);
    }
}

#[test]
fn setup2_is_infeasible_on_this_trial_and_says_so() {
    // With the gastrocnemius on the shank no muscle flexes the knee without extending the hip
    // or flexes the hip without extending the knee, while swing asks for hip flexion and knee
    // flexion together: every frame is reported as unsolvable (not a crash).
    let setup = read_setup(&repo("problems/setup2.toml")).unwrap();
    let r = run_solve(&setup).unwrap();
    let s = r.summary();
    assert!(s.frames_failed > 0);
    // One line for the whole run (issue 14), not one per frame.
    let lines: Vec<_> = s
        .warnings
        .iter()
        .filter(|w| w.contains("could not be solved"))
        .collect();
    assert_eq!(lines.len(), 1, "{:?}", s.warnings);
    assert!(
        lines[0].contains(&format!("{} of ", s.frames_failed)),
        "{:?}",
        lines[0]
    );
    assert!(r.muscle_forces.row(0).iter().all(|v| v.is_nan()));
}

#[test]
fn opensim_walk_setup_solves_every_frame() {
    let _data = require_data!();
    let setup = read_setup(&repo("problems/gait10dof18musc-walk.toml")).unwrap();
    let r = run_solve(&setup).unwrap();
    let s = r.summary();
    assert_eq!(s.samples, 151);
    assert_eq!(s.frames_failed, 0);
    assert!(s.max_equilibrium_residual < 1e-6 * s.max_generalized_force);
    // Its knee muscles run over moving path points: the applied forces must still reproduce
    // R·f exactly through Newton–Euler.
    assert!(r.model.muscles.iter().any(|m| {
        m.path
            .iter()
            .any(|p| matches!(p.kind, recruit::model::PathPointKind::Moving { .. }))
    }));
    assert!(
        s.max_newton_euler_residual < 1e-6 * s.max_generalized_force,
        "NE residual {}",
        s.max_newton_euler_residual
    );
    let swing = read_setup(&repo("problems/gait10dof18musc-swing.toml")).unwrap();
    let r = run_solve(&swing).unwrap();
    assert_eq!(r.summary().frames_failed, 0);
}

/// A fresh scratch folder for one of these tests.
fn scratch(name: &str) -> PathBuf {
    crate::common::cli::scratch("setup", name)
}

fn setup_text(extra_recruitment: &str) -> String {
    format!(
        "[model]\nfile = \"{m}\"\nmuscles = [\"soleus_r\", \"tib_ant_r\", \"gastroc_r\", \"vasti_r\", \"hamstrings_r\", \"rect_fem_r\"]\n[motion]\nfile = \"{w}\"\n[loads]\ngrf = \"{w}\"\n[window]\nphase = \"swing\"\nsamples = 11\n[recruitment]\ncoordinates = [\"hip_flexion_r\", \"knee_angle_r\", \"ankle_angle_r\"]\n{extra_recruitment}\n",
        m = repo("data/models/seed.toml").display(),
        w = repo("data/motion/subject01-walk.csv").display()
    )
}

fn write(dir: &Path, name: &str, text: &str) -> PathBuf {
    let p = dir.join(name);
    std::fs::write(&p, text).unwrap();
    p
}

#[test]
fn setup_mistakes_name_file_line_and_key() {
    let d = scratch("errors");
    // A good one first.
    let ok = write(&d, "ok.toml", &setup_text("criterion = \"poly3\""));
    run_solve(&read_setup(&ok).unwrap()).unwrap();
    // Unknown key: file, line and the key.
    let text = setup_text("criterion = \"poly3\"\ncriterium = \"linear\"");
    let line = text
        .lines()
        .position(|l| l.starts_with("criterium"))
        .unwrap()
        + 1;
    let p = write(&d, "unknown_key.toml", &text);
    match read_setup(&p) {
        Err(e @ SetupError::Syntax { .. }) => {
            let m = e.to_string();
            assert!(
                m.contains("unknown_key.toml")
                    && m.contains(&format!(":{line}:"))
                    && m.contains("criterium"),
                "{m}"
            );
        }
        other => panic!("expected a syntax error, got {other:?}"),
    }
    // Bad criterion parameters.
    for (extra, needle) in [
        ("criterion = \"polynomial\"\npower = 1.0", "power"),
        ("criterion = \"poly0.5\"", "power"),
        ("criterion = \"minmax-aux\"\neps1 = -0.1", "eps1"),
        ("criterion = \"best\"", "unknown criterion"),
    ] {
        let p = write(&d, "bad_param.toml", &setup_text(extra));
        let m = read_setup(&p).unwrap_err().to_string();
        assert!(
            m.contains("bad_param.toml") && m.contains(needle),
            "{extra}: {m}"
        );
    }
    // Unknown muscle: names it and lists the model's.
    let p = write(
        &d,
        "muscle.toml",
        &setup_text("").replace("\"soleus_r\"", "\"solues_r\""),
    );
    let m = run_solve(&read_setup(&p).unwrap()).unwrap_err().to_string();
    assert!(
        m.contains("solues_r") && m.contains("soleus_r") && m.contains("muscle.toml"),
        "{m}"
    );
    // Missing file.
    let p = write(
        &d,
        "missing.toml",
        &setup_text("").replace("seed.toml", "seeds.toml"),
    );
    let m = read_setup(&p).unwrap_err().to_string();
    assert!(m.contains("seeds.toml") && m.contains("not found"), "{m}");
    // A phase that the data does not contain: a force table in which the right foot never
    // leaves the ground has no toe-off, so no swing.
    let mut grf = String::from(
        "time,grf_r_force_x,grf_r_force_y,grf_r_force_z,grf_r_point_x,grf_r_point_y,grf_r_point_z,grf_r_torque_x,grf_r_torque_y,grf_r_torque_z\n",
    );
    for k in 0..200 {
        grf.push_str(&format!(
            "{},0,700,0,0.3,0,0.1,0,0,0\n",
            0.45 + k as f64 * 0.008
        ));
    }
    let g = write(&d, "stance_only.csv", &grf);
    let text = setup_text("").replace(
        &format!(
            "grf = \"{}\"",
            repo("data/motion/subject01-walk.csv").display()
        ),
        &format!("grf = \"{}\"", g.display()),
    );
    let p = write(&d, "no_toe_off.toml", &text);
    let m = run_solve(&read_setup(&p).unwrap()).unwrap_err().to_string();
    assert!(
        m.contains("no_toe_off.toml")
            && m.contains("no right swing")
            && m.contains("stance_only.csv"),
        "{m}"
    );
    // Unknown coordinate to balance.
    let p = write(
        &d,
        "coord.toml",
        &setup_text("").replace("\"knee_angle_r\"", "\"knee_r\""),
    );
    let m = run_solve(&read_setup(&p).unwrap()).unwrap_err().to_string();
    assert!(m.contains("knee_r") && m.contains("knee_angle_r"), "{m}");
}

#[test]
fn near_infeasible_bounded_frames_are_overloads_not_failures() {
    // Setup 3 at heel strike: with a <= 1 the p = 5 problem has no solution (the unbounded
    // min/max optimum is 1.17), but Clarabel's power-cone solve reports InsufficientProgress
    // rather than PrimalInfeasible there. The solver proves the overload from the min/max
    // optimum and falls back instead of failing the frame.
    let setup = read_setup(&repo("problems/setup3.toml")).unwrap();
    let r = recruit::pipeline::run_solve_with(
        &setup,
        recruit::recruit::Criterion::Polynomial { power: 5.0 },
    )
    .unwrap();
    let s = r.summary();
    assert_eq!(s.frames_failed, 0, "{:?}", s.warnings);
    let last = r.frames.last().unwrap();
    assert!(last.overloaded && last.max_activity > 1.0, "{last:?}");
}
