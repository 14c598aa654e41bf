//! Many trials: a manifest (one row per trial: a setup file and its overrides), run in
//! parallel into one folder, each trial in its own content-addressed directory
//! `<id>-<hash>`, so a rerun skips what is finished and redoes what is not, and a job array
//! (`--shard K/N`) can split the manifest over processes or cluster nodes.
//!
//! ```no_run
//! use recruit::batch::{BatchSettings, read_manifest, run_batch};
//! let manifest = read_manifest("trials.csv".as_ref())?;
//! let run = run_batch(&manifest, &BatchSettings::new("out/batch"), &indicatif::ProgressBar::hidden())?;
//! println!("{} of {} trials succeeded", run.trials.iter().filter(|t| t.status.succeeded()).count(), run.trials.len());
//! # Ok::<(), recruit::batch::BatchError>(())
//! ```
//!
//! Per trial (see [`run_trial`]): the directory holds the solve's outputs (with their timing
//! fields zeroed), `trial.json`, `timing.json` and, when it finished, the done-marker `done`,
//! written last; the directory is written next to its place and moved there whole
//! ([`crate::pipeline::RunDir`]). A failing trial (an invalid override, a missing file, a
//! solver error) is recorded as `failed` and does not stop the others. `batch_summary.csv` is
//! rewritten at the end of every run from every trial directory in `--out`
//! ([`collect_summary`]).

mod hash;
mod manifest;
mod summary;
mod trial;

pub use hash::{Fnv1a, input_files, trial_hash};
pub use manifest::{Manifest, ManifestRow, Shard, read_manifest};
pub use summary::{BatchSummary, SUMMARY_COLUMNS, SUMMARY_FILE, collect_summary, merge_summaries};
pub use trial::{
    DONE_MARKER, TIMING_FILE, TRIAL_FILE, TrialOutcome, TrialRecord, TrialStatus, TrialTiming,
    run_trial,
};

use indicatif::{ParallelProgressIterator, ProgressBar};
use rayon::prelude::*;
use std::path::{Path, PathBuf};

/// Marks a batch output folder (so a folder of someone else's files is never taken as one).
pub const BATCH_MARKER: &str = ".recruit-batch";

/// Errors of a batch as a whole (a trial's own errors are in its [`TrialOutcome`]).
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum BatchError {
    /// The manifest is malformed.
    #[error("{path}:{line}: {message}")]
    Manifest {
        /// Manifest file.
        path: String,
        /// 1-based line.
        line: usize,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// An output folder cannot be used.
    #[error("{path}: {message}")]
    Out {
        /// Folder.
        path: String,
        /// Why.
        message: String,
    },
    /// Settings out of range.
    #[error("{0}")]
    Settings(String),
    /// Reading or writing a file.
    #[error("{path}: {source}")]
    Io {
        /// File or folder.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
}

/// How a batch runs.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchSettings {
    /// Output folder: trial directories and `batch_summary.csv`. Created when missing; an
    /// existing one must be empty or an earlier batch's (it carries [`BATCH_MARKER`]).
    pub out: PathBuf,
    /// Trials run at once (threads); `None`: one per core. Results do not depend on it.
    pub jobs: Option<usize>,
    /// The rows this process runs. Default: all (`0/1`).
    pub shard: Shard,
}

impl BatchSettings {
    /// All rows into `out`, one thread per core.
    pub fn new(out: impl Into<PathBuf>) -> Self {
        BatchSettings {
            out: out.into(),
            jobs: None,
            shard: Shard::default(),
        }
    }

    /// Checks the settings.
    pub fn validate(&self) -> Result<(), BatchError> {
        if self.jobs == Some(0) {
            return Err(BatchError::Settings(
                "--jobs 0: need at least one job".into(),
            ));
        }
        if self.shard.count == 0 || self.shard.index >= self.shard.count {
            return Err(BatchError::Settings(format!(
                "--shard {}/{}: need 0 ≤ K < N",
                self.shard.index, self.shard.count
            )));
        }
        Ok(())
    }
}

/// What [`run_batch`] did.
#[derive(Debug, Clone, PartialEq)]
pub struct BatchRun {
    /// This run's trials (the shard's rows), in manifest order.
    pub trials: Vec<TrialOutcome>,
    /// Every trial in `--out` (also other shards' and earlier runs'), as written to
    /// `batch_summary.csv`.
    pub summary: BatchSummary,
}

impl BatchRun {
    /// Whether every trial of this run succeeded (`ok` or `skipped`).
    pub fn all_succeeded(&self) -> bool {
        self.trials.iter().all(|t| t.status.succeeded())
    }
}

/// Creates the batch folder `out`, or checks that an existing one is empty or a batch's.
pub fn prepare_out(out: &Path) -> Result<(), BatchError> {
    let err = |message: String| BatchError::Out {
        path: out.display().to_string(),
        message,
    };
    let io = |source| BatchError::Io {
        path: out.display().to_string(),
        source,
    };
    if out.exists() {
        if !out.is_dir() {
            return Err(err("is a file, not a folder".into()));
        }
        if !out.join(BATCH_MARKER).is_file() && std::fs::read_dir(out).map_err(io)?.next().is_some()
        {
            return Err(err(format!(
                "the folder is not empty and is not a recruit batch folder (no {BATCH_MARKER}): give a new or empty folder"
            )));
        }
    }
    std::fs::create_dir_all(out).map_err(io)?;
    let marker = out.join(BATCH_MARKER);
    if !marker.is_file() {
        std::fs::write(
            &marker,
            "# recruit batch folder: trial directories <id>-<hash> and batch_summary.csv\n",
        )
        .map_err(|source| BatchError::Io {
            path: marker.display().to_string(),
            source,
        })?;
    }
    Ok(())
}

/// Runs the rows of `settings.shard` of `manifest` into `settings.out` ([`run_trial`] each,
/// `settings.jobs` at a time), advancing `progress` by one per trial (its length is set here;
/// pass [`ProgressBar::hidden`] for none), then rewrites `batch_summary.csv` from every trial
/// directory there. Errors only for the batch as a whole (settings, `--out`, the summary);
/// failing trials are in [`BatchRun::trials`].
pub fn run_batch(
    manifest: &Manifest,
    settings: &BatchSettings,
    progress: &ProgressBar,
) -> Result<BatchRun, BatchError> {
    settings.validate()?;
    prepare_out(&settings.out)?;
    let rows = manifest.shard(settings.shard);
    progress.set_length(rows.len() as u64);
    let mut pool = rayon::ThreadPoolBuilder::new();
    if let Some(n) = settings.jobs {
        pool = pool.num_threads(n);
    }
    let pool = pool.build().map_err(|e| {
        BatchError::Settings(format!("cannot start {:?} threads: {e}", settings.jobs))
    })?;
    let out = settings.out.as_path();
    let listing = trial::Listing::of(out);
    let trials: Vec<TrialOutcome> = pool.install(|| {
        rows.par_iter()
            .progress_with(progress.clone())
            .map(|r| trial::run_listed(r, out, &listing))
            .collect()
    });
    progress.finish_and_clear();
    let mut summary = collect_summary(&[out])?;
    summary.update(&trials);
    summary.write(&out.join(SUMMARY_FILE))?;
    Ok(BatchRun { trials, summary })
}
