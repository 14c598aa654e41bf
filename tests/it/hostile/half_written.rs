//! Half-written runs (class 6): inputs are validated before any computation, so a bad option
//! or input table fails before the first output file is written.

use crate::common::cli::{recruit, recruit_id, repo, scratch, text};

fn written(dir: &std::path::Path) -> Vec<String> {
    std::fs::read_dir(dir)
        .map(|d| {
            d.flatten()
                .map(|e| e.file_name().to_string_lossy().into_owned())
                .collect()
        })
        .unwrap_or_default()
}

/// `--criterion poly1e308` is an invalid power (refused with its limit), not a write error
/// after ten tables.
#[test]
fn absurd_power_is_refused_before_any_output() {
    let out = scratch("hostile", "hw-poly").join("run");
    let o = recruit(&[
        "solve",
        "problems/setup5.toml",
        "--criterion",
        "poly1e308",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let t = text(&o);
    assert!(matches!(o.status.code(), Some(2)), "{t}");
    assert!(
        t.contains("--criterion") && t.contains("power") && t.contains("100"),
        "{t}"
    );
    assert!(written(&out).is_empty(), "wrote {:?}", written(&out));
}

/// A bad `--compare-winter` table is read before the inverse dynamics runs: nothing written.
#[test]
fn bad_winter_table_is_refused_before_any_output() {
    let dir = scratch("hostile", "hw-winter");
    let winter = std::fs::read_to_string(repo("data/reference/winter_normal.csv")).unwrap();
    let bad = dir.join("winter.csv");
    let mangled = winter.replacen("\n5,8.00,,,17.3,", "\n5,8.00,,,abc,", 1);
    assert_ne!(mangled, winter);
    std::fs::write(&bad, mangled).unwrap();
    let out = dir.join("run");
    let o = recruit_id(&[
        "--compare-winter",
        bad.to_str().unwrap(),
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("winter.csv"), "{t}");
    assert!(written(&out).is_empty(), "wrote {:?}", written(&out));
}

/// A failure after some tables are written (the Winter comparison finds no left gait cycle in
/// the shipped trial, after the inverse-dynamics tables) leaves nothing new: a fresh output
/// folder is not created, an earlier run's folder keeps its files byte for byte, and no
/// temporary sibling is left behind (atomic run folders).
#[test]
fn a_run_failing_midway_leaves_nothing_new() {
    let dir = scratch("hostile", "hw-atomic");
    let out = dir.join("run");
    let id = |side: &str| {
        recruit_id(&[
            "--compare-winter",
            "data/reference/winter_normal.csv",
            "--side",
            side,
            "--out",
            out.to_str().unwrap(),
            "--no-plots",
        ])
    };
    let o = id("left");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    assert!(text(&o).contains("no left gait cycle"), "{}", text(&o));
    assert!(
        !out.exists(),
        "a failed run created {}: {:?}",
        out.display(),
        written(&out)
    );
    assert_eq!(written(&dir), Vec::<String>::new(), "left behind");
    // An earlier run stays as it was.
    let o = id("right");
    assert!(o.status.success(), "{}", text(&o));
    let before: Vec<(String, Vec<u8>)> = {
        let mut v: Vec<_> = written(&out)
            .into_iter()
            .map(|f| (f.clone(), std::fs::read(out.join(&f)).unwrap_or_default()))
            .collect();
        v.sort();
        v
    };
    assert!(before.iter().any(|(f, _)| f == "generalized_forces.csv"));
    let o = id("left");
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let mut after: Vec<(String, Vec<u8>)> = written(&out)
        .into_iter()
        .map(|f| (f.clone(), std::fs::read(out.join(&f)).unwrap_or_default()))
        .collect();
    after.sort();
    assert!(before == after, "the earlier run changed");
    assert_eq!(written(&dir), vec!["run".to_string()], "left behind");
}
