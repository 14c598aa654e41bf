//! `[reactions]` setup keys: defaults reproduce the reactions `recruit solve` has always written,
//! the choices relate to each other as rigid-body statics says, and bad names are errors that
//! name the key and the accepted spellings.

use crate::common::cli::repo;
use recruit::pipeline::{SolveResult, run_solve};
use recruit::setup::{Override, read_setup, read_setup_with};
use recruit::spatial::Vec3;
use recruit::trial::{ReactionBody, ReactionFrame, ReactionSettings};

fn solve(overrides: &[(&str, &str)]) -> SolveResult {
    let o: Vec<Override> = overrides
        .iter()
        .map(|(k, v)| Override::new(*k, *v, "--set"))
        .collect();
    let setup = read_setup_with(&repo("problems/setup5.toml"), &o).unwrap();
    run_solve(&setup).unwrap()
}

fn force(r: &SolveResult, f: usize, k: usize) -> Vec3 {
    Vec3::new(
        r.reactions[(f, 6 * k)],
        r.reactions[(f, 6 * k + 1)],
        r.reactions[(f, 6 * k + 2)],
    )
}

#[test]
fn defaults_are_on_child_in_child_without_actuators() {
    let setup = read_setup(&repo("problems/setup5.toml")).unwrap();
    assert_eq!(setup.reactions, ReactionSettings::default());
    assert_eq!(setup.reactions.on, ReactionBody::Child);
    assert_eq!(setup.reactions.expressed_in, ReactionFrame::Child);
    assert!(!setup.reactions.include_actuators);
    // Stating the defaults changes nothing, names included.
    let plain = solve(&[]);
    let stated = solve(&[
        ("reactions.on", "child"),
        ("reactions.in", "child"),
        ("reactions.include_actuators", "false"),
    ]);
    assert_eq!(plain.reaction_names(), stated.reaction_names());
    assert_eq!(plain.reactions, stated.reactions);
    assert!(plain.reaction_names().iter().all(|n| !n.contains("_on_")));
    let s = plain.summary();
    assert_eq!(
        (s.reactions.on.as_str(), s.reactions.expressed_in.as_str()),
        ("child", "child")
    );
}

#[test]
fn on_parent_is_minus_on_child_and_frames_rotate_the_same_vector() {
    let cc = solve(&[]);
    let cg = solve(&[("reactions.in", "ground")]);
    let pg = solve(&[("reactions.on", "parent"), ("reactions.in", "ground")]);
    let pp = solve(&[("reactions.on", "parent"), ("reactions.in", "parent")]);
    let names = pg.reaction_names();
    assert!(
        names
            .iter()
            .any(|n| n.starts_with("knee_r_on_") && n.contains("_in_ground_")),
        "{names:?}"
    );
    let scale = cc.reactions.amax();
    for f in 0..cc.reactions.nrows() {
        for k in 0..cc.reaction_joints.len() {
            let (a, b, c, d) = (
                force(&cc, f, k),
                force(&cg, f, k),
                force(&pg, f, k),
                force(&pp, f, k),
            );
            // Newton's third law in ground.
            assert!((b + c).amax() < 1e-12 * scale, "frame {f} joint {k}");
            // A rotation keeps the magnitude.
            for v in [b, c, d] {
                assert!((v.norm() - a.norm()).abs() < 1e-12 * scale);
            }
        }
    }
}

#[test]
fn other_choices_write_opensims_columns_with_the_point() {
    let r = solve(&[("reactions.on", "parent"), ("reactions.in", "ground")]);
    let out = std::env::temp_dir().join(format!("recruit-reactions-{}", std::process::id()));
    let _ = std::fs::remove_dir_all(&out);
    recruit::pipeline::write_solve_outputs(&r, &out, false, true).unwrap();
    let text = std::fs::read_to_string(out.join("reactions.csv")).unwrap();
    let header: Vec<&str> = text.lines().next().unwrap().split(',').collect();
    let k = header
        .iter()
        .position(|h| h.starts_with("knee_r_on_") && h.ends_with("_in_ground_fx"))
        .unwrap_or_else(|| panic!("{header:?}"));
    let root = header[k].trim_end_matches("_fx");
    let tail: Vec<String> = ["fy", "fz", "mx", "my", "mz", "px", "py", "pz"]
        .iter()
        .map(|c| format!("{root}_{c}"))
        .collect();
    assert_eq!(&header[k + 1..k + 9], tail.as_slice());
    // The point is the knee centre on the femur (its parent-side joint frame), in ground.
    let row: Vec<f64> = text
        .lines()
        .nth(1)
        .unwrap()
        .split(',')
        .map(|v| v.parse().unwrap())
        .collect();
    let j = r
        .reaction_joints
        .iter()
        .position(|&j| r.model.joints[j].name == "knee_r")
        .unwrap();
    for c in 0..3 {
        assert_eq!(row[k + 6 + c], r.reaction_points[(0, 3 * j + c)]);
    }
    let s = std::fs::read_to_string(out.join("summary.json")).unwrap();
    assert!(s.contains("\"in\": \"ground\""), "{s}");
    std::fs::remove_dir_all(&out).unwrap();
}

#[test]
fn bad_reaction_names_are_errors_naming_the_key() {
    for (key, value, accepted) in [
        ("reactions.on", "femur", "child, parent"),
        ("reactions.in", "world", "child, parent, ground"),
    ] {
        let o = [Override::new(key, value, "--set")];
        let e = read_setup_with(&repo("problems/setup5.toml"), &o)
            .unwrap_err()
            .to_string();
        assert!(e.contains(key) && e.contains(accepted), "{e}");
    }
    let o = [Override::new("reactions.frame", "child", "--set")];
    let e = read_setup_with(&repo("problems/setup5.toml"), &o)
        .unwrap_err()
        .to_string();
    assert!(e.contains("frame"), "{e}");
}
