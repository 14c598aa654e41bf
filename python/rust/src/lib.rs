//! `recruit._recruit`: the Rust side of the `recruit` Python package.
//!
//! Thin on purpose: every function here reads its arguments, calls the library (with the
//! interpreter lock released, [`Python::detach`]) and hands back plain values: names as lists of
//! `str`, numbers as `bytes` holding native-endian `f64`s in row-major order, which the Python
//! side (`python/recruit/`) turns into NumPy arrays and pandas DataFrames without a copy per
//! element. Errors become `recruit.RecruitError` with the message the command line prints after
//! `error: `.

use pyo3::create_exception;
use pyo3::exceptions::PyException;
use pyo3::prelude::*;
use pyo3::types::PyBytes;
use recruit::dynamics::{ExternalLoad, Workspace, forward_kinematics, rnea};
use recruit::model::Model;
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry};
use recruit::nalgebra::DMatrix;
use recruit::pipeline::{self, SolveResult, SolveWriteOptions};
use recruit::spatial::Vec3;
use std::path::{Path, PathBuf};
use std::sync::Arc;

mod batch;
mod overrides;

create_exception!(
    recruit,
    RecruitError,
    PyException,
    "An error of recruit (a setup, model, motion or load file that cannot be used, or a run that cannot be written); the message is the one the command line prints."
);

/// The whole error chain as the command line prints it (`src/main.rs`): the error, then every
/// cause whose text the message does not already contain, joined by ": ".
pub(crate) fn chain(e: &(dyn std::error::Error + 'static)) -> String {
    let mut msg = e.to_string();
    let mut cause = e.source();
    while let Some(c) = cause {
        let text = c.to_string();
        if !msg.contains(&text) {
            msg.push_str(": ");
            msg.push_str(&text);
        }
        cause = c.source();
    }
    msg
}

pub(crate) fn py_err(e: impl std::error::Error + 'static) -> PyErr {
    RecruitError::new_err(chain(&e))
}

pub(crate) fn input_err(msg: String) -> PyErr {
    RecruitError::new_err(msg)
}

/// `f64`s as native-endian bytes.
fn to_bytes<'py>(py: Python<'py>, values: impl IntoIterator<Item = f64>) -> Bound<'py, PyBytes> {
    let v: Vec<u8> = values.into_iter().flat_map(f64::to_ne_bytes).collect();
    PyBytes::new(py, &v)
}

/// A matrix as row-major native-endian bytes.
fn matrix_bytes<'py>(py: Python<'py>, m: &DMatrix<f64>) -> Bound<'py, PyBytes> {
    let (r, c) = m.shape();
    to_bytes(py, (0..r).flat_map(|i| (0..c).map(move |j| m[(i, j)])))
}

/// Native-endian bytes as `f64`s; `what` names the argument in the message.
fn from_bytes(b: &[u8], what: &str) -> PyResult<Vec<f64>> {
    if !b.len().is_multiple_of(8) {
        return Err(input_err(format!(
            "{what}: {} bytes is not a whole number of float64 values",
            b.len()
        )));
    }
    Ok(b.chunks_exact(8)
        .map(|c| f64::from_ne_bytes(c.try_into().expect("chunks of 8")))
        .collect())
}

/// A table handed to Python: `(column names, time, values frames × columns)`.
type Table<'py> = (Vec<String>, Bound<'py, PyBytes>, Bound<'py, PyBytes>);

/// A motion table handed to Python: `(column names, time, values frames × columns,
/// in_degrees)`.
type MotionTable<'py> = (
    Vec<String>,
    Bound<'py, PyBytes>,
    Bound<'py, PyBytes>,
    Option<bool>,
);

/// A musculoskeletal model, read once and shared (immutable).
#[pyclass(frozen, name = "Model", module = "recruit._recruit")]
struct PyModel {
    model: Arc<Model>,
    warnings: Vec<String>,
}

#[pymethods]
impl PyModel {
    /// Reads a model (`.toml` or `.osim`).
    #[staticmethod]
    fn from_file(py: Python<'_>, path: PathBuf) -> PyResult<Self> {
        let (model, warnings) = py
            .detach(|| recruit::io::read_model(&path))
            .map_err(py_err)?;
        Ok(Self {
            model: Arc::new(model),
            warnings: warnings.iter().map(|w| w.to_string()).collect(),
        })
    }

    #[getter]
    fn name(&self) -> String {
        self.model.name.clone()
    }

    #[getter]
    fn coordinates(&self) -> Vec<String> {
        self.model
            .coordinates
            .iter()
            .map(|c| c.name.clone())
            .collect()
    }

    #[getter]
    fn muscles(&self) -> Vec<String> {
        self.model.muscles.iter().map(|m| m.name.clone()).collect()
    }

    #[getter]
    fn bodies(&self) -> Vec<String> {
        self.model.bodies.iter().map(|b| b.name.clone()).collect()
    }

    #[getter]
    fn actuators(&self) -> Vec<String> {
        self.model
            .actuators
            .iter()
            .map(|a| a.name.clone())
            .collect()
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.warnings.clone()
    }

    /// Generalized forces of `frames` states (`q`, `u`, `udot`: frames × coordinates,
    /// row-major) with `loads`: per loaded body, its name and frames × 9 values (force, point,
    /// free torque, all in ground). Returns frames × coordinates.
    fn inverse_dynamics<'py>(
        &self,
        py: Python<'py>,
        frames: usize,
        q: &[u8],
        u: &[u8],
        udot: &[u8],
        loads: Vec<(String, Vec<u8>)>,
    ) -> PyResult<Bound<'py, PyBytes>> {
        let model = &*self.model;
        let n = model.nq();
        let q = self.states(frames, q, "q")?;
        let u = self.states(frames, u, "u")?;
        let udot = self.states(frames, udot, "udot")?;
        let mut bodies = Vec::with_capacity(loads.len());
        let mut values = Vec::with_capacity(loads.len());
        for (name, b) in &loads {
            let body = model.body_index(name).ok_or_else(|| {
                input_err(format!(
                    "loads: no body '{name}' in model {} (bodies: {})",
                    model.name,
                    self.bodies().join(", ")
                ))
            })?;
            let v = from_bytes(b, &format!("loads['{name}']"))?;
            if v.len() != frames * 9 {
                return Err(input_err(format!(
                    "loads['{name}']: {} values, expected {frames} frames × 9 (force, point, torque in ground)",
                    v.len()
                )));
            }
            bodies.push(body);
            values.push(v);
        }
        let tau = py.detach(|| {
            let mut ws = Workspace::new(model);
            let mut ext: Vec<ExternalLoad> = Vec::with_capacity(bodies.len());
            let mut tau = vec![0.0; frames * n];
            for f in 0..frames {
                ext.clear();
                for (b, v) in bodies.iter().zip(&values) {
                    let x = &v[f * 9..f * 9 + 9];
                    ext.push(ExternalLoad {
                        body: *b,
                        force: Vec3::new(x[0], x[1], x[2]),
                        point: Vec3::new(x[3], x[4], x[5]),
                        torque: Vec3::new(x[6], x[7], x[8]),
                    });
                }
                let r = f * n..(f + 1) * n;
                rnea(
                    model,
                    &mut ws,
                    &q[r.clone()],
                    &u[r.clone()],
                    &udot[r.clone()],
                    &ext,
                );
                tau[r].copy_from_slice(ws.tau.as_slice());
            }
            tau
        });
        Ok(to_bytes(py, tau))
    }

    /// Musculotendon lengths (frames × muscles) and moment arms r = −∂L/∂q (frames ×
    /// coordinates × muscles) at `frames` positions `q` (frames × coordinates, row-major).
    fn paths<'py>(
        &self,
        py: Python<'py>,
        frames: usize,
        q: &[u8],
    ) -> PyResult<(Bound<'py, PyBytes>, Bound<'py, PyBytes>)> {
        let model = &*self.model;
        let q = self.states(frames, q, "q")?;
        let (n, nm) = (model.nq(), model.muscles.len());
        let (lengths, arms) = py.detach(|| {
            let mut ws = Workspace::new(model);
            let mut pw = PathWorkspace::new(model);
            let mut geo = MuscleGeometry::new(model);
            let zero = vec![0.0; n];
            let mut lengths = Vec::with_capacity(frames * nm);
            let mut arms = Vec::with_capacity(frames * n * nm);
            for f in 0..frames {
                let qf = &q[f * n..(f + 1) * n];
                forward_kinematics(model, &mut ws, qf, &zero, &zero);
                muscle_geometry(model, &ws, qf, &zero, &mut pw, &mut geo);
                lengths.extend_from_slice(&geo.lengths);
                for c in 0..n {
                    arms.extend((0..nm).map(|m| geo.moment_arms[(c, m)]));
                }
            }
            (lengths, arms)
        });
        Ok((to_bytes(py, lengths), to_bytes(py, arms)))
    }
}

impl PyModel {
    fn states(&self, frames: usize, b: &[u8], what: &str) -> PyResult<Vec<f64>> {
        let v = from_bytes(b, what)?;
        let n = self.model.nq();
        if v.len() != frames * n {
            return Err(input_err(format!(
                "{what}: {} values, expected {frames} frames × {n} coordinates of model {}",
                v.len(),
                self.model.name
            )));
        }
        Ok(v)
    }
}

/// Reads a motion table (`.mot`, `.sto` or `.csv`) as it is in the file (units unchanged):
/// `(column names, time, values, in_degrees)`.
#[pyfunction]
fn read_motion<'py>(py: Python<'py>, path: PathBuf) -> PyResult<MotionTable<'py>> {
    let t = py
        .detach(|| recruit::motion::read_table(&path))
        .map_err(py_err)?;
    let rows = t.rows();
    let data = to_bytes(py, (0..rows).flat_map(|i| t.data.iter().map(move |c| c[i])));
    Ok((
        t.names.clone(),
        to_bytes(py, t.time.iter().copied()),
        data,
        t.in_degrees,
    ))
}

/// A solved setup (what `recruit solve` computes before it writes).
#[pyclass(frozen, name = "SolveResult", module = "recruit._recruit")]
struct PySolveResult {
    result: Arc<SolveResult>,
}

#[pymethods]
impl PySolveResult {
    /// One of the tables `recruit solve` writes (`muscle_forces`, `activities`, `actuators`,
    /// `generalized_forces`, `reactions`, `recruitment`), or the kinematics at the samples (`q`,
    /// `u`, `udot`), with the same values.
    fn table<'py>(&self, py: Python<'py>, name: &str) -> PyResult<Table<'py>> {
        let r = &*self.result;
        let muscles = || r.model.muscles.iter().map(|m| m.name.clone()).collect();
        let coords = || r.model.coordinates.iter().map(|c| c.name.clone()).collect();
        let diagnostics;
        let (names, m): (Vec<String>, &DMatrix<f64>) = match name {
            "muscle_forces" => (muscles(), &r.muscle_forces),
            "activities" => (muscles(), &r.activities),
            "actuators" => (
                r.model.actuators.iter().map(|a| a.name.clone()).collect(),
                &r.actuators,
            ),
            "generalized_forces" => (coords(), &r.tau),
            "reactions" => (r.reaction_names(), &r.reactions),
            "recruitment" => {
                diagnostics = r.diagnostics();
                (diagnostics.0, &diagnostics.1)
            }
            "q" => (coords(), &r.kinematics.q),
            "u" => (coords(), &r.kinematics.u),
            "udot" => (coords(), &r.kinematics.udot),
            _ => {
                return Err(input_err(format!(
                    "no table '{name}' (muscle_forces, activities, actuators, generalized_forces, reactions, recruitment, q, u, udot)"
                )));
            }
        };
        Ok((
            names,
            to_bytes(py, r.kinematics.time.iter().copied()),
            matrix_bytes(py, m),
        ))
    }

    /// `summary.json`, as the command line writes it.
    fn summary_json(&self) -> PyResult<String> {
        serde_json::to_string_pretty(&self.result.summary())
            .map_err(|e| input_err(format!("summary: {e}")))
    }

    #[getter]
    fn warnings(&self) -> Vec<String> {
        self.result.warnings.clone()
    }

    #[getter]
    fn name(&self) -> String {
        self.result.setup.name.clone()
    }

    /// Writes the run into `out` as `recruit solve --out` does (a run folder, replaced as a
    /// whole; plots and `.sto` copies as the setup says unless given); returns the files.
    #[pyo3(signature = (out, plots=None, sto=None))]
    fn write(
        &self,
        py: Python<'_>,
        out: PathBuf,
        plots: Option<bool>,
        sto: Option<bool>,
    ) -> PyResult<Vec<PathBuf>> {
        let r = &*self.result;
        let options = SolveWriteOptions {
            plots: plots.unwrap_or(r.setup.plots),
            sto: sto.unwrap_or(r.setup.sto),
            ..SolveWriteOptions::default()
        };
        py.detach(|| write_run(r, &out, &options)).map_err(py_err)
    }
}

fn write_run(
    r: &SolveResult,
    out: &Path,
    options: &SolveWriteOptions,
) -> Result<Vec<PathBuf>, pipeline::PipelineError> {
    let run = pipeline::RunDir::prepare(out, "recruit.solve (Python)")?;
    let files = pipeline::write_solve_outputs_with(r, run.path(), options)?;
    let files = files.iter().map(|f| run.final_path(f)).collect();
    run.finish()?;
    Ok(files)
}

/// Reads a setup, applies `overrides` (dotted setup keys → values, see `overrides.rs`) and
/// solves it.
#[pyfunction]
#[pyo3(signature = (setup, overrides=Vec::new()))]
fn solve(
    py: Python<'_>,
    setup: PathBuf,
    overrides: Vec<(String, String)>,
) -> PyResult<PySolveResult> {
    let result = py.detach(|| -> PyResult<SolveResult> {
        let setup = overrides::read_setup_with(&setup, &overrides)?;
        pipeline::run_solve(&setup).map_err(py_err)
    })?;
    Ok(PySolveResult {
        result: Arc::new(result),
    })
}

/// recruit's version (the crate's).
#[pyfunction]
fn version() -> &'static str {
    env!("CARGO_PKG_VERSION")
}

#[pymodule]
fn _recruit(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add("RecruitError", m.py().get_type::<RecruitError>())?;
    m.add_class::<PyModel>()?;
    m.add_class::<PySolveResult>()?;
    m.add_function(wrap_pyfunction!(read_motion, m)?)?;
    m.add_function(wrap_pyfunction!(solve, m)?)?;
    m.add_function(wrap_pyfunction!(version, m)?)?;
    overrides::register(m)?;
    batch::register(m)?;
    Ok(())
}
