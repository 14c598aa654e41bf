//! `batch_summary.csv`: one row per trial directory found in one or more `--out` folders,
//! sorted by id (then directory), so the summary does not depend on thread count, shard or
//! the order trials finished in.

use super::BatchError;
use super::trial::{DONE_MARKER, TrialOutcome, TrialStatus, outcome_of_dir};
use std::path::Path;

/// Name of the summary file in `--out`.
pub const SUMMARY_FILE: &str = "batch_summary.csv";

/// The columns of `batch_summary.csv`.
pub const SUMMARY_COLUMNS: [&str; 10] = [
    "id",
    "status",
    "frames_solved",
    "frames",
    "max_activity",
    "time_total_s",
    "time_recruitment_s",
    "time_write_s",
    "error",
    "dir",
];

/// The trials of one or more batch folders.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct BatchSummary {
    /// One per trial directory, sorted by id, then directory name.
    pub trials: Vec<TrialOutcome>,
}

impl BatchSummary {
    /// Whether every trial has its results (`ok` or `skipped`).
    pub fn all_succeeded(&self) -> bool {
        self.trials.iter().all(|t| t.status.succeeded())
    }

    /// Number of trials with `status`.
    pub fn count(&self, status: TrialStatus) -> usize {
        self.trials.iter().filter(|t| t.status == status).count()
    }

    /// Replaces (or adds) the rows of `outcomes` (this run's trials, with their `skipped`
    /// status), matched by directory, and sorts.
    pub fn update(&mut self, outcomes: &[TrialOutcome]) {
        for o in outcomes {
            match self.trials.iter_mut().find(|t| t.dir == o.dir) {
                Some(t) => *t = o.clone(),
                None => self.trials.push(o.clone()),
            }
        }
        self.sort();
    }

    fn sort(&mut self) {
        self.trials
            .sort_by(|a, b| a.id.cmp(&b.id).then_with(|| a.dir.cmp(&b.dir)));
    }

    /// The summary as CSV text (header [`SUMMARY_COLUMNS`]; empty cells for missing values).
    pub fn to_csv(&self) -> String {
        let mut w = csv::Writer::from_writer(Vec::new());
        let num = |v: Option<f64>| v.map_or(String::new(), |x| x.to_string());
        // Writing to memory cannot fail.
        let _ = w.write_record(SUMMARY_COLUMNS);
        for t in &self.trials {
            let timing = t.timing.as_ref();
            let _ = w.write_record([
                t.id.clone(),
                t.status.label().to_string(),
                t.frames_solved.to_string(),
                t.frames.to_string(),
                num(t.max_activity),
                num(timing.map(|x| x.total_s)),
                num(timing.map(|x| x.recruitment_s)),
                num(timing.map(|x| x.write_s)),
                t.error.clone().unwrap_or_default(),
                t.dir.clone(),
            ]);
        }
        String::from_utf8(w.into_inner().unwrap_or_default()).unwrap_or_default()
    }

    /// Writes [`BatchSummary::to_csv`] to `path` (through a temporary file renamed into place,
    /// so a reader never sees half a summary).
    pub fn write(&self, path: &Path) -> Result<(), BatchError> {
        let tmp = path.with_extension(format!("csv.tmp-{}", std::process::id()));
        let io = |p: &Path, source| BatchError::Io {
            path: p.display().to_string(),
            source,
        };
        std::fs::write(&tmp, self.to_csv()).map_err(|e| io(&tmp, e))?;
        std::fs::rename(&tmp, path).map_err(|e| io(path, e))
    }
}

/// Reads every trial directory in `dirs` (each a batch `--out`), with the status each
/// recorded (`ok`, `unsolved`, `failed`). A directory that holds no trials is not an error.
pub fn collect_summary(dirs: &[&Path]) -> Result<BatchSummary, BatchError> {
    let mut s = BatchSummary::default();
    for d in dirs {
        let entries = std::fs::read_dir(d).map_err(|source| BatchError::Io {
            path: d.display().to_string(),
            source,
        })?;
        for e in entries.flatten() {
            let p = e.path();
            if e.file_name().to_string_lossy().starts_with('.') || !p.is_dir() {
                continue;
            }
            if let Some(mut o) = outcome_of_dir(&p) {
                // A directory with ok in its record but no done-marker was not finished.
                if o.status != TrialStatus::Failed && !p.join(DONE_MARKER).is_file() {
                    o.status = TrialStatus::Failed;
                    o.error = Some(format!("{}: no done-marker: unfinished", p.display()));
                }
                s.trials.push(o);
            }
        }
    }
    s.sort();
    Ok(s)
}

/// `recruit batch --merge`: the summary of every trial directory in `dirs`, written to
/// `out/batch_summary.csv` when `out` is given.
pub fn merge_summaries(dirs: &[&Path], out: Option<&Path>) -> Result<BatchSummary, BatchError> {
    for d in dirs {
        if !d.is_dir() {
            return Err(BatchError::Out {
                path: d.display().to_string(),
                message: "not a folder: --merge takes batch output folders".into(),
            });
        }
    }
    let s = collect_summary(dirs)?;
    if let Some(out) = out {
        std::fs::create_dir_all(out).map_err(|source| BatchError::Io {
            path: out.display().to_string(),
            source,
        })?;
        s.write(&out.join(SUMMARY_FILE))?;
    }
    Ok(s)
}
