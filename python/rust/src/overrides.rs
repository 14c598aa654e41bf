//! Setup overrides from Python keyword arguments: `criterion` and `samples` as the command
//! line's `--criterion` and `--samples`, every other key (dotted) as `--set KEY=VALUE`, read by
//! the library ([`recruit::setup::read_setup_with`]) exactly as the same key in a setup file.

use crate::{input_err, py_err};
use pyo3::prelude::*;
use recruit::recruit::Criterion;
use recruit::setup::{Override, SampleCount, Setup};
use std::path::Path;

/// Where a Python override was given, in messages (the command line says `--set`).
pub(crate) const ORIGIN: &str = "recruit.solve";

/// Reads `path` with `overrides` (dotted key, value as TOML or a bare string) applied.
pub(crate) fn read_setup_with(path: &Path, overrides: &[(String, String)]) -> PyResult<Setup> {
    let mut layer = Vec::new();
    let (mut criterion, mut samples) = (None, None);
    for (key, value) in overrides {
        match key.as_str() {
            "criterion" => {
                criterion = Some(value.parse::<Criterion>().map_err(|e| {
                    input_err(format!(
                        "{}: {ORIGIN}: criterion = {value}: {e}",
                        path.display()
                    ))
                })?);
            }
            "samples" => {
                let n = value
                    .trim()
                    .parse::<i128>()
                    .map_err(|_| format!("'{value}' is not a whole number"))
                    .and_then(|n| SampleCount::new(n).map_err(|e| e.to_string()))
                    .map_err(|e| {
                        input_err(format!(
                            "{}: {ORIGIN}: samples = {value}: {e}",
                            path.display()
                        ))
                    })?;
                samples = Some(n.get());
            }
            _ => layer.push(Override::new(key.clone(), value.clone(), ORIGIN)),
        }
    }
    let mut setup = recruit::setup::read_setup_with(path, &layer).map_err(py_err)?;
    // As `recruit solve --criterion/--samples`: after the file and the other overrides.
    if let Some(c) = criterion {
        setup.criterion = c;
    }
    if let Some(n) = samples {
        setup.samples = Some(n);
    }
    Ok(setup)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("OVERRIDE_ORIGIN", ORIGIN)?;
    Ok(())
}
