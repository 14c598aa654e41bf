//! `strength = "opensim"` against OpenSim 4.6: the muscles' own curves and their
//! `calcInextensibleTendonActiveFiberForce` (`data/reference/opensim_strength/`, in the
//! repository, so these always run), and Σa² recruitment against Static Optimization with
//! `use_muscle_physiology = true` (`data/reference/opensim_so_physiology/`, needs
//! `../shared/data` for the models, loads and kinematics).

mod curves;
mod so_gait10dof;
mod so_rajagopal;

use std::path::PathBuf;

/// A folder of `data/reference`.
pub fn reference(name: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/reference")
        .join(name)
}

/// Rows of a CSV whose first column is text (a muscle name), the rest numbers or text.
pub fn read_rows(path: &std::path::Path) -> Vec<Vec<String>> {
    let mut r = csv::ReaderBuilder::new()
        .comment(Some(b'#'))
        .from_path(path)
        .unwrap();
    r.records()
        .map(|rec| rec.unwrap().iter().map(|v| v.trim().to_string()).collect())
        .collect()
}
