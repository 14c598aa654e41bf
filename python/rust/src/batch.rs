//! Batches: the library's manifest, trials and summary ([`recruit::batch`]), exposed so that
//! Python can run a whole batch here (threads) or hand each row to an executor's workers
//! ([`run_row`]) and collect the summary afterwards ([`finish_batch`]) exactly as
//! [`recruit::batch::run_batch`] does.

use crate::{input_err, py_err};
use indicatif::ProgressBar;
use pyo3::prelude::*;
use recruit::batch::{
    self, BatchSettings, Shard, TrialOutcome, TrialStatus, TrialTiming, read_manifest,
};
use std::path::{Path, PathBuf};

/// A trial's outcome as Python sees it: `(id, dir, status, frames, frames_solved,
/// max_activity, timing (total, geometry, recruitment, reactions, write s), error)`.
type Outcome = (
    String,
    String,
    String,
    usize,
    usize,
    Option<f64>,
    Option<[f64; 5]>,
    Option<String>,
);

fn to_py(o: TrialOutcome) -> Outcome {
    let t = o.timing.map(|t| {
        [
            t.total_s,
            t.geometry_s,
            t.recruitment_s,
            t.reactions_s,
            t.write_s,
        ]
    });
    (
        o.id,
        o.dir,
        o.status.label().to_string(),
        o.frames,
        o.frames_solved,
        o.max_activity,
        t,
        o.error,
    )
}

fn from_py(o: Outcome) -> PyResult<TrialOutcome> {
    let (id, dir, status, frames, frames_solved, max_activity, timing, error) = o;
    let status = match status.as_str() {
        "ok" => TrialStatus::Ok,
        "skipped" => TrialStatus::Skipped,
        "unsolved" => TrialStatus::Unsolved,
        "failed" => TrialStatus::Failed,
        other => return Err(input_err(format!("trial {id}: unknown status '{other}'"))),
    };
    Ok(TrialOutcome {
        id,
        dir,
        status,
        frames,
        frames_solved,
        max_activity,
        timing: timing.map(|t| TrialTiming {
            total_s: t[0],
            geometry_s: t[1],
            recruitment_s: t[2],
            reactions_s: t[3],
            write_s: t[4],
        }),
        error,
    })
}

fn shard(s: Option<&str>) -> PyResult<Shard> {
    match s {
        None => Ok(Shard::default()),
        Some(s) => s
            .parse()
            .map_err(|e: String| input_err(format!("shard {e}"))),
    }
}

/// Runs a whole batch here, `jobs` trials at a time (threads; `None`: one per core), as
/// `recruit batch`: returns `batch_summary.csv`'s text and whether every trial of this run
/// succeeded.
#[pyfunction]
#[pyo3(signature = (manifest, out, jobs=None, shard=None))]
fn run_batch(
    py: Python<'_>,
    manifest: PathBuf,
    out: PathBuf,
    jobs: Option<usize>,
    shard: Option<String>,
) -> PyResult<(String, bool)> {
    let settings = BatchSettings {
        out,
        jobs,
        shard: self::shard(shard.as_deref())?,
    };
    py.detach(|| {
        let m = read_manifest(&manifest)?;
        batch::run_batch(&m, &settings, &ProgressBar::hidden())
    })
    .map(|run| (run.summary.to_csv(), run.all_succeeded()))
    .map_err(py_err)
}

/// The rows of `manifest` this shard runs: `(index, id)`; checks and creates the batch
/// folder `out` (before any trial is handed out).
#[pyfunction]
#[pyo3(signature = (manifest, out, shard=None))]
fn batch_rows(
    py: Python<'_>,
    manifest: PathBuf,
    out: PathBuf,
    shard: Option<String>,
) -> PyResult<Vec<(usize, String)>> {
    let shard = self::shard(shard.as_deref())?;
    py.detach(|| {
        let m = read_manifest(&manifest)?;
        batch::prepare_out(&out)?;
        Ok(m.shard(shard)
            .iter()
            .map(|r| (r.index, r.id.clone()))
            .collect())
    })
    .map_err(|e: batch::BatchError| py_err(e))
}

/// Runs row `index` of `manifest` into `out` ([`recruit::batch::run_trial`]): what an
/// executor's worker calls. Never raises for the trial's own failure (its status says it).
#[pyfunction]
fn run_row(py: Python<'_>, manifest: PathBuf, index: usize, out: PathBuf) -> PyResult<Outcome> {
    py.detach(|| -> PyResult<Outcome> {
        let m = read_manifest(&manifest).map_err(py_err)?;
        let row = m.rows.iter().find(|r| r.index == index).ok_or_else(|| {
            input_err(format!(
                "{}: no row {index} (it has {})",
                manifest.display(),
                m.rows.len()
            ))
        })?;
        Ok(to_py(batch::run_trial(row, &out)))
    })
}

/// After the rows of a run: rewrites `out/batch_summary.csv` from every trial directory in
/// `out` with this run's `outcomes` (their `skipped` statuses) as `recruit batch` does, and
/// returns its text.
#[pyfunction]
fn finish_batch(py: Python<'_>, out: PathBuf, outcomes: Vec<Outcome>) -> PyResult<String> {
    let outcomes: Vec<TrialOutcome> = outcomes.into_iter().map(from_py).collect::<PyResult<_>>()?;
    py.detach(|| {
        let mut s = batch::collect_summary(&[out.as_path()])?;
        s.update(&outcomes);
        s.write(&out.join(batch::SUMMARY_FILE))?;
        Ok(s.to_csv())
    })
    .map_err(|e: batch::BatchError| py_err(e))
}

/// `recruit batch --merge`: the summary of every trial directory in `dirs` (written to
/// `out/batch_summary.csv` when `out` is given), as CSV text.
#[pyfunction]
#[pyo3(signature = (dirs, out=None))]
fn merge_summaries(py: Python<'_>, dirs: Vec<PathBuf>, out: Option<PathBuf>) -> PyResult<String> {
    py.detach(|| {
        let d: Vec<&Path> = dirs.iter().map(PathBuf::as_path).collect();
        batch::merge_summaries(&d, out.as_deref()).map(|s| s.to_csv())
    })
    .map_err(py_err)
}

pub(crate) fn register(m: &Bound<'_, PyModule>) -> PyResult<()> {
    m.add_function(wrap_pyfunction!(run_batch, m)?)?;
    m.add_function(wrap_pyfunction!(batch_rows, m)?)?;
    m.add_function(wrap_pyfunction!(run_row, m)?)?;
    m.add_function(wrap_pyfunction!(finish_batch, m)?)?;
    m.add_function(wrap_pyfunction!(merge_summaries, m)?)?;
    m.add("SUMMARY_COLUMNS", batch::SUMMARY_COLUMNS.to_vec())?;
    m.add("SUMMARY_FILE", batch::SUMMARY_FILE)?;
    m.add("DONE_MARKER", batch::DONE_MARKER)?;
    Ok(())
}
