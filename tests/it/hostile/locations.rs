//! Errors name the file (and line, or the option) where the value was written, and quote at
//! most a short excerpt of it (class 7).

use crate::common::cli::{recruit, repo, scratch, text};
use std::path::Path;

fn fails(args: &[&str]) -> String {
    let o = recruit(args);
    let t = text(&o);
    assert_eq!(o.status.code(), Some(2), "{args:?}: {t}");
    assert!(!t.contains("panicked"), "{t}");
    t
}

fn solve(setup: &Path) -> String {
    let out = setup.with_extension("out");
    fails(&[
        "solve",
        setup.to_str().unwrap(),
        "--no-plots",
        "--out",
        out.to_str().unwrap(),
    ])
}

fn line_of(text: &str, needle: &str) -> usize {
    text.lines().position(|l| l.contains(needle)).unwrap() + 1
}

/// `base = ""` used to report "problems/: Is a directory" without naming the setup.
#[test]
fn empty_base_names_the_setup() {
    let dir = scratch("hostile", "loc-base");
    let p = dir.join("empty-base.toml");
    std::fs::write(&p, "base = \"\"\n").unwrap();
    let t = solve(&p);
    assert!(t.contains("empty-base.toml") && t.contains("base"), "{t}");
}

/// A value written in a base setup is blamed on the base file and its line, not on the child
/// (`[motion] lowpass_hz = 0` in the walk, read through the swing setup); `[window] end = inf`
/// is a non-finite number at its line, not "must be after start"; a reserve of zero strength
/// names the file and line.
#[test]
fn values_are_blamed_on_the_file_and_line_that_wrote_them() {
    let dir = scratch("hostile", "loc-values");
    let problems = repo("problems");
    // A base with a bad value, and a child that inherits it.
    let base = std::fs::read_to_string(problems.join("setup1.toml")).unwrap();
    let base = base.replace("base = \"", &format!("base = \"{}/", problems.display()));
    let bad_base = format!("{base}\n[motion]\nlowpass_hz = 0\n");
    std::fs::write(dir.join("bad-base.toml"), &bad_base).unwrap();
    std::fs::write(dir.join("child.toml"), "base = \"bad-base.toml\"\n").unwrap();
    let t = solve(&dir.join("child.toml"));
    let line = line_of(&bad_base, "lowpass_hz = 0");
    assert!(t.contains(&format!("bad-base.toml:{line}")), "{t}");
    assert!(!t.contains("child.toml"), "blames the child: {t}");
    // end = inf.
    let p = dir.join("end-inf.toml");
    let s = format!(
        "[model]\nfile = \"{0}/data/models/seed.toml\"\n[motion]\nfile = \"{0}/data/motion/subject01-walk.csv\"\n[window]\nstart = 1.0\nend = inf\n",
        repo("").display()
    );
    std::fs::write(&p, &s).unwrap();
    let t = solve(&p);
    assert!(t.contains("end-inf.toml:7") && t.contains("finite"), "{t}");
    // A reserve of zero strength.
    let p = dir.join("reserve0.toml");
    let s = format!(
        "base = \"{}/setup1.toml\"\n[model]\nreserves = {{ hip_flexion_r = 0 }}\n",
        problems.display()
    );
    std::fs::write(&p, &s).unwrap();
    let t = solve(&p);
    assert!(
        t.contains("reserve0.toml:3") && t.contains("positive"),
        "{t}"
    );
}

/// A reserve actuator of zero strength in an OpenSim actuator set names the file and line.
#[test]
fn zero_optimal_force_in_an_actuator_set_is_located() {
    let data = require_data!();
    let src = data.join("opensim/gait10dof18musc/gait10dof_Reserve_Actuators.xml");
    let xml = std::fs::read_to_string(&src).unwrap();
    let first = xml.find("<optimal_force>").unwrap();
    let end = xml[first..].find("</optimal_force>").unwrap() + first;
    let bad = format!("{}<optimal_force>0{}", &xml[..first], &xml[end..]);
    let line = bad[..first].matches('\n').count() + 1;
    let dir = scratch("hostile", "loc-act");
    std::fs::write(dir.join("reserves.xml"), &bad).unwrap();
    let (model, _) =
        recruit::io::read_osim(data.join("opensim/gait10dof18musc/subject01.osim")).unwrap();
    let e = recruit::io::read_actuators(dir.join("reserves.xml"), &model)
        .expect_err("optimal_force = 0 is refused")
        .to_string();
    assert!(
        e.contains(&format!("reserves.xml:{line}:")) && e.contains("optimal_force"),
        "{e}"
    );
}

/// `--lowpass 1e-9` used to end in "invalid setting spline data = knot 0: (-1.25, NaN)"; it is
/// a cut-off below what the filter can design, named as the option.
#[test]
fn absurd_cutoff_names_the_option() {
    let data = require_data!();
    let g = data.join("opensim/gait10dof18musc");
    let out = scratch("hostile", "loc-lowpass");
    let t = fails(&[
        "id",
        "--model",
        g.join("subject01.osim").to_str().unwrap(),
        "--motion",
        g.join("subject01_walk_IK.mot").to_str().unwrap(),
        "--lowpass",
        "1e-9",
        "--out",
        out.to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(t.contains("--lowpass") && !t.contains("NaN"), "{t}");
}

/// A 4 MB input line is quoted as a short excerpt, not echoed whole.
#[test]
fn a_huge_cell_is_quoted_as_an_excerpt() {
    let dir = scratch("hostile", "loc-huge");
    let csv = std::fs::read_to_string(repo("data/motion/subject01-walk.csv")).unwrap();
    let mut lines: Vec<String> = csv.lines().map(String::from).collect();
    let row = lines
        .iter()
        .position(|l| l.starts_with(|c: char| c.is_ascii_digit()))
        .unwrap()
        + 5;
    let mut cells: Vec<String> = lines[row].split(',').map(String::from).collect();
    cells[2] = "x".repeat(4 << 20);
    lines[row] = cells.join(",");
    let p = dir.join("huge.csv");
    std::fs::write(&p, lines.join("\n")).unwrap();
    let t = fails(&[
        "id",
        "--model",
        "data/models/seed.toml",
        "--motion",
        p.to_str().unwrap(),
        "--out",
        dir.join("out").to_str().unwrap(),
        "--no-plots",
    ]);
    assert!(t.len() < 2000, "{} bytes of error", t.len());
    assert!(
        t.contains(&format!("huge.csv:{}", row + 1)),
        "{}",
        &t[..t.len().min(500)]
    );
}

/// The long CLI fuzz run found a Winter table with one replaced cell giving NaN in
/// `winter_comparison.md` without a warning. The table's entry now refuses a percentage that
/// does not increase (the comparison interpolates over it) and absurd magnitudes, naming the
/// line and column.
#[test]
fn winter_table_cells_are_validated_where_they_enter() {
    let src = std::fs::read_to_string(repo("data/reference/winter_normal.csv")).unwrap();
    let dir = scratch("hostile", "loc-winter");
    for (what, from, to, needle) in [
        (
            "repeated percentage",
            "\n3,4.00,",
            "\n3,2.00,",
            "column 2 (% gait cycle)",
        ),
        (
            "absurd magnitude",
            "\n3,4.00,",
            "\n3,4e300,",
            "column 2 is not a number",
        ),
    ] {
        assert!(src.contains(from), "{what}: the shipped table changed");
        let bad = src.replacen(from, to, 1);
        let line = bad[..bad.find(to).unwrap() + 1].matches('\n').count() + 1;
        let p = dir.join("winter.csv");
        std::fs::write(&p, &bad).unwrap();
        let e = recruit::report::winter::read_winter_normal(&p)
            .expect_err(what)
            .to_string();
        assert!(
            e.contains(&format!("winter.csv:{line}:")) && e.contains(needle),
            "{what}: {e}"
        );
    }
}

/// Found by the long fuzz run (`fuzz_model_toml_long`: "Ok value with NaN in field 'com'", and
/// after that fix "… in field 'location'"): a part's centre of mass of 1e308 m is finite, but the
/// parts' combined centre Σ m c / Σ m overflows. Derived body values and path-point locations
/// are checked where they enter the model builder.
#[test]
fn a_part_mass_that_overflows_the_combined_body_is_refused() {
    let root = env!("CARGO_MANIFEST_DIR");
    let text = std::fs::read_to_string(format!("{root}/data/models/seed.toml")).unwrap();
    let huge = text.replacen(
        "com = [-0.0323916, 0.34551, 0.0]",
        "com = [-0.0323916, 1e308, 0.0]",
        1,
    );
    assert_ne!(huge, text, "the torso part's com is in the seed model");
    let e = recruit::io::model_toml::parse_model_toml(&huge, "seed-huge.toml")
        .unwrap_err()
        .to_string();
    assert!(
        e.contains("seed-huge.toml") && e.contains("body 'hat'") && e.contains("not finite"),
        "{e}"
    );
}
