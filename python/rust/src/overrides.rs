//! Setup overrides from Python keyword arguments, until the library reads them itself: the two
//! the command line takes today (`--criterion`, `--samples`), by their setup keys.

use crate::{input_err, py_err};
use pyo3::prelude::*;
use recruit::recruit::Criterion;
use recruit::setup::{SampleCount, Setup, read_setup};
use std::path::Path;

/// Reads `path` and applies `overrides` (`recruitment.criterion` or `criterion`, spelt as
/// `--criterion`; `window.samples` or `samples`, as `--samples`).
pub(crate) fn read_setup_with(path: &Path, overrides: &[(String, String)]) -> PyResult<Setup> {
    let mut setup = read_setup(path).map_err(py_err)?;
    for (key, value) in overrides {
        match key.as_str() {
            "criterion" | "recruitment.criterion" => {
                setup.criterion = value
                    .parse::<Criterion>()
                    .map_err(|e| input_err(format!("{}: override {key}: {e}", path.display())))?;
            }
            "samples" | "window.samples" => {
                let n: i128 = value.trim().parse().map_err(|_| {
                    input_err(format!(
                        "{}: override {key}: '{value}' is not a whole number",
                        path.display()
                    ))
                })?;
                let n = SampleCount::new(n)
                    .map_err(|e| input_err(format!("{}: override {key}: {e}", path.display())))?;
                setup.samples = Some(n.get());
            }
            _ => {
                return Err(input_err(format!(
                    "{}: override {key}: not a key this build can override (criterion, samples)",
                    path.display()
                )));
            }
        }
    }
    Ok(setup)
}

pub(crate) fn register(_m: &Bound<'_, PyModule>) -> PyResult<()> {
    Ok(())
}
