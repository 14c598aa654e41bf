//! ExternalLoads data files: an empty table (class 1), non-finite cells (class 4), columns in
//! another order than x, y, z (class 5).

use super::{loads_copy, set_cell};
use crate::common;
use crate::common::cli::{recruit, recruit_id};
use recruit::io::{read_external_loads, read_osim};

fn model(data: &std::path::Path) -> recruit::model::Model {
    read_osim(data.join("opensim/gait10dof18musc/subject01.osim"))
        .unwrap()
        .0
}

/// Class 1: labels, `nRows=0` and no rows used to panic (index out of bounds) when the loads
/// were evaluated; now the reader refuses it, naming the data file.
#[test]
fn empty_external_loads_table_is_a_located_error() {
    let data = require_data!();
    let xml = loads_copy(&data, "el-empty", |mot| {
        let head = mot.split("endheader").next().unwrap();
        let labels = mot.lines().find(|l| l.starts_with("time")).unwrap();
        format!(
            "{}endheader\n{labels}\n",
            head.replace("nRows=1501", "nRows=0")
        )
    });
    let e = read_external_loads(&xml, &model(&data))
        .expect_err("an ExternalLoads data file without rows is refused")
        .to_string();
    assert!(e.contains("grf.mot") && e.contains("no data rows"), "{e}");
    // And through the CLI: a located error, exit 1, never a panic (101).
    let o = recruit(&[
        "id",
        "--model",
        data.join("opensim/gait10dof18musc/subject01.osim")
            .to_str()
            .unwrap(),
        "--motion",
        data.join("opensim/gait10dof18musc/subject01_walk_IK.mot")
            .to_str()
            .unwrap(),
        "--external-loads",
        xml.to_str().unwrap(),
        "--out",
        xml.parent().unwrap().join("out").to_str().unwrap(),
        "--no-plots",
    ]);
    let t = common::cli::text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("grf.mot") && !t.contains("panicked"), "{t}");
}

/// Class 4: one NaN, inf or 400-digit number in an ExternalLoads `.mot` cell was accepted and
/// spread NaN over every frame of the trial; now it is an error naming file, line and column.
#[test]
fn non_finite_external_loads_cell_is_a_located_error() {
    let data = require_data!();
    let m = model(&data);
    let huge = format!("1{}", "0".repeat(400));
    for (k, bad) in ["NaN", "inf", "-Infinity", huge.as_str()]
        .into_iter()
        .enumerate()
    {
        // Data row 100 (file line 108), column 2 = ground_force_vy.
        let xml = loads_copy(&data, &format!("el-nan{k}"), |mot| {
            set_cell(mot, 100, 2, bad)
        });
        let e = read_external_loads(&xml, &m)
            .err()
            .unwrap_or_else(|| panic!("cell {bad} is refused"))
            .to_string();
        assert!(
            e.contains("grf.mot:108") && e.contains("ground_force_vy"),
            "{bad}: {e}"
        );
    }
}

/// Class 4 again, at the option where the value enters: `--fix pelvis_tx=-1e308` used to exit 0
/// with NaN in 9 of 10 columns. A fixed value outside the coordinate's range is refused.
#[test]
fn absurd_fixed_coordinate_is_refused() {
    let o = recruit_id(&[
        "--fix",
        "pelvis_tx=-1e308",
        "--out",
        common::cli::scratch("hostile", "fix").to_str().unwrap(),
        "--no-plots",
    ]);
    let t = common::cli::text(&o);
    assert_eq!(o.status.code(), Some(2), "{t}");
    assert!(t.contains("--fix") && t.contains("pelvis_tx"), "{t}");
}

/// Class 5: the force, point and torque columns are matched by their `x`, `y`, `z` suffix, not
/// by position, so a file whose columns come in another order (labels moved with them) gives
/// the same loads; a set whose suffixes are not exactly x, y, z is refused, naming the columns.
#[test]
fn external_loads_columns_match_by_suffix() {
    let data = require_data!();
    let m = model(&data);
    let good = read_external_loads(
        data.join("opensim/gait10dof18musc/subject01_walk_grf.xml"),
        &m,
    )
    .unwrap();
    // Swap the columns ground_force_vx (1) and ground_force_vz (3), labels included.
    let swap = |mot: &str| {
        mot.lines()
            .map(|l| {
                let mut c: Vec<&str> = l.split('\t').collect();
                if c.len() > 3 {
                    c.swap(1, 3);
                }
                c.join("\t")
            })
            .collect::<Vec<_>>()
            .join("\n")
            + "\n"
    };
    let xml = loads_copy(&data, "el-swap", swap);
    let swapped = read_external_loads(&xml, &m).unwrap();
    let ws = recruit::dynamics::Workspace::new(&m);
    let mut a = vec![
        recruit::dynamics::ExternalLoad {
            body: 0,
            force: Default::default(),
            point: Default::default(),
            torque: Default::default(),
        };
        good.len()
    ];
    let mut b = a.clone();
    for t in [0.1, 0.55, 1.2] {
        good.evaluate(t, &ws, &mut a);
        swapped.evaluate(t, &ws, &mut b);
        for (x, y) in a.iter().zip(&b) {
            assert_eq!(x.force, y.force, "t = {t}");
            assert_eq!(x.point, y.point, "t = {t}");
            assert_eq!(x.torque, y.torque, "t = {t}");
        }
    }
    // A set with a suffix that is not x, y or z.
    let xml = loads_copy(&data, "el-suffix", |mot| {
        mot.replacen("\tground_force_vz\t", "\tground_force_vw\t", 1)
    });
    let e = read_external_loads(&xml, &m)
        .expect_err("refused")
        .to_string();
    assert!(
        e.contains("ground_force_vw") && e.contains("x, y, z"),
        "{e}"
    );
}
