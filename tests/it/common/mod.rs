//! Shared helpers for integration tests.
#![allow(dead_code)]

pub mod alloc;
pub mod cli;
pub mod kinematics;
pub mod models;
pub mod opensim_oracles;
pub mod random_model;

use std::path::PathBuf;

/// The reference data folder `../shared/data` beside the repository, if present.
///
/// When it is absent the calling test prints why and returns early (a user's fresh clone has no
/// such folder), unless `RECRUIT_REQUIRE_DATA=1` is set, as `.ci/run` does: then its absence
/// fails the test.
pub fn shared_data() -> Option<PathBuf> {
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../shared/data");
    if root.is_dir() {
        return Some(root);
    }
    if std::env::var("RECRUIT_REQUIRE_DATA").as_deref() == Ok("1") {
        panic!(
            "RECRUIT_REQUIRE_DATA=1 but {} does not exist: the OpenSim reference data must be beside the repository",
            root.display()
        );
    }
    eprintln!(
        "skipped: {} not found (OpenSim reference data; see README 'Reference data')",
        root.display()
    );
    None
}

/// Path inside the shared data folder, or return from the test if it is absent.
#[macro_export]
macro_rules! require_data {
    () => {
        match $crate::common::shared_data() {
            Some(p) => p,
            None => return,
        }
    };
}

/// A numeric CSV oracle (header and rows), read with the csv crate directly rather than the
/// library's own reader, so reference files are parsed independently of the code under test.
pub fn read_numeric_csv(path: &std::path::Path) -> (Vec<String>, Vec<Vec<f64>>) {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .unwrap();
    let header = r.headers().unwrap().iter().map(String::from).collect();
    let rows = r
        .records()
        .map(|rec| {
            rec.unwrap()
                .iter()
                .map(|v| v.trim().parse::<f64>().unwrap())
                .collect()
        })
        .collect();
    (header, rows)
}
