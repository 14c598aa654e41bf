//! One trial of a batch: its directory `<id>-<hash>` under `--out`, written through a
//! [`RunDir`] (into a temporary sibling, moved into place whole), holding the solve's outputs,
//! `trial.json` (what the summary reports), `timing.json` (wall times, the only
//! non-deterministic file) and, for a trial that finished, the done-marker [`DONE_MARKER`],
//! written last.

use super::hash::{Fnv1a, trial_hash};
use super::manifest::ManifestRow;
use crate::pipeline::{PipelineError, RUN_MARKER, RunDir, SolveWriteOptions, run_solve};
use crate::setup::read_setup_with;
use serde::{Deserialize, Serialize};
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The file that marks a finished trial (`ok` or `unsolved`); a trial directory without it
/// (a failed trial) is redone by the next run.
pub const DONE_MARKER: &str = "done";
/// What the summary reads back from a trial directory.
pub const TRIAL_FILE: &str = "trial.json";
/// Wall times of the trial.
pub const TIMING_FILE: &str = "timing.json";

/// What became of a trial.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Serialize, Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum TrialStatus {
    /// Solved (at least one frame).
    Ok,
    /// Finished by an earlier run with status `ok` (its done-marker exists): nothing was done.
    Skipped,
    /// Ran, but no frame could be solved (also on a rerun that finds it done: it is not
    /// recomputed).
    Unsolved,
    /// Could not run (bad setup or override, missing input, solver or write error).
    Failed,
}

impl TrialStatus {
    /// `ok`, `skipped`, `unsolved` or `failed`.
    pub fn label(self) -> &'static str {
        match self {
            TrialStatus::Ok => "ok",
            TrialStatus::Skipped => "skipped",
            TrialStatus::Unsolved => "unsolved",
            TrialStatus::Failed => "failed",
        }
    }

    /// Whether the trial has its results (`ok` or `skipped`).
    pub fn succeeded(self) -> bool {
        matches!(self, TrialStatus::Ok | TrialStatus::Skipped)
    }
}

/// Wall times of a trial, s (`timing.json`).
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct TrialTiming {
    /// The whole trial: reading, solving and writing.
    pub total_s: f64,
    /// Inverse dynamics and geometry.
    pub geometry_s: f64,
    /// Recruitment.
    pub recruitment_s: f64,
    /// Joint reactions.
    pub reactions_s: f64,
    /// Writing the outputs.
    pub write_s: f64,
}

/// What a trial directory's `trial.json` records (deterministic: no times, no absolute
/// paths).
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct TrialRecord {
    /// The row's id.
    pub id: String,
    /// `ok`, `unsolved` or `failed` (never `skipped`).
    pub status: TrialStatus,
    /// The `setup` cell as written in the manifest.
    pub setup: String,
    /// The overrides as `key=value`, in column order.
    pub overrides: Vec<String>,
    /// The trial hash (hex), as in the directory name.
    pub hash: String,
    /// recruit's version.
    pub recruit_version: String,
    /// Samples in the window (0 when the trial failed).
    pub frames: usize,
    /// Samples solved.
    pub frames_solved: usize,
    /// Largest muscle activity over the solved samples.
    pub max_activity: Option<f64>,
    /// The error, for a failed trial.
    pub error: Option<String>,
}

/// A trial as a batch reports it: one row of `batch_summary.csv`.
#[derive(Debug, Clone, PartialEq)]
pub struct TrialOutcome {
    /// The row's id.
    pub id: String,
    /// Directory name under `--out` (`<id>-<hash>`).
    pub dir: String,
    /// What became of it.
    pub status: TrialStatus,
    /// Samples in the window.
    pub frames: usize,
    /// Samples solved.
    pub frames_solved: usize,
    /// Largest muscle activity over the solved samples.
    pub max_activity: Option<f64>,
    /// Wall times (as recorded when the trial ran).
    pub timing: Option<TrialTiming>,
    /// The error of a failed trial.
    pub error: Option<String>,
}

impl TrialOutcome {
    fn from_record(r: TrialRecord, dir: String, timing: Option<TrialTiming>) -> Self {
        TrialOutcome {
            id: r.id,
            dir,
            status: r.status,
            frames: r.frames,
            frames_solved: r.frames_solved,
            max_activity: r.max_activity,
            timing,
            error: r.error,
        }
    }
}

fn io(path: &Path, source: std::io::Error) -> PipelineError {
    PipelineError::Io {
        path: path.display().to_string(),
        source,
    }
}

fn write_json<T: Serialize>(path: &Path, value: &T) -> Result<(), PipelineError> {
    let mut text =
        serde_json::to_string_pretty(value).map_err(|e| PipelineError::Input(e.to_string()))?;
    text.push('\n');
    std::fs::write(path, text).map_err(|e| io(path, e))
}

/// Reads a trial directory's record and timing; `None` when it is not a trial directory.
pub(super) fn read_trial_dir(dir: &Path) -> Option<(TrialRecord, Option<TrialTiming>)> {
    let text = std::fs::read_to_string(dir.join(TRIAL_FILE)).ok()?;
    let record: TrialRecord = serde_json::from_str(&text).ok()?;
    let timing = std::fs::read_to_string(dir.join(TIMING_FILE))
        .ok()
        .and_then(|t| serde_json::from_str(&t).ok());
    Some((record, timing))
}

/// The outcome recorded in a trial directory (`status` as recorded).
pub(super) fn outcome_of_dir(dir: &Path) -> Option<TrialOutcome> {
    let (record, timing) = read_trial_dir(dir)?;
    let name = dir.file_name()?.to_string_lossy().into_owned();
    Some(TrialOutcome::from_record(record, name, timing))
}

/// Runs one manifest row into `out/<id>-<hash>`: skipped when that directory's done-marker
/// exists; otherwise the setup is read with the row's overrides, solved, and written (a
/// leftover of an unfinished run of the same trial is replaced). Never fails: every error
/// becomes a `failed` outcome (recorded in the trial's directory when it can be written).
pub fn run_trial(row: &ManifestRow, out: &Path) -> TrialOutcome {
    run_listed(row, out, &Listing::of(out))
}

/// The entry names of a batch folder, sorted, read once per batch (a trial looks up its own
/// leftovers and earlier versions by prefix instead of reading the folder again).
#[derive(Debug, Default)]
pub(super) struct Listing(Vec<String>);

impl Listing {
    /// The entries of `out` (none when it cannot be read).
    pub(super) fn of(out: &Path) -> Self {
        let mut v: Vec<String> = std::fs::read_dir(out)
            .map(|d| {
                d.flatten()
                    .map(|e| e.file_name().to_string_lossy().into_owned())
                    .collect()
            })
            .unwrap_or_default();
        v.sort();
        Listing(v)
    }

    fn with_prefix<'a>(&'a self, prefix: &'a str) -> impl Iterator<Item = &'a String> + 'a {
        let start = self.0.partition_point(|n| n.as_str() < prefix);
        self.0[start..]
            .iter()
            .take_while(move |n| n.starts_with(prefix))
    }
}

/// [`run_trial`] with the folder's entries read beforehand.
pub(super) fn run_listed(row: &ManifestRow, out: &Path, listing: &Listing) -> TrialOutcome {
    let start = Instant::now();
    let overrides: Vec<String> = row
        .overrides
        .iter()
        .map(|o| format!("{}={}", o.key, o.value))
        .collect();
    let mut record = TrialRecord {
        id: row.id.clone(),
        status: TrialStatus::Failed,
        setup: row.setup_cell.clone(),
        overrides,
        hash: String::new(),
        recruit_version: env!("CARGO_PKG_VERSION").to_string(),
        frames: 0,
        frames_solved: 0,
        max_activity: None,
        error: None,
    };
    // The setup and its hash; a row that cannot be read is named by a hash of its cells.
    let setup = if row.setup_cell.is_empty() {
        Err("the setup cell is empty: give a setup file, relative to the manifest".to_string())
    } else {
        read_setup_with(&row.setup, &row.overrides).map_err(|e| e.to_string())
    };
    let setup = setup.and_then(|s| {
        trial_hash(&s)
            .map(|h| (s, h))
            .map_err(|(p, e)| format!("{}: cannot read input file: {e}", p.display()))
    });
    let (setup, hash) = match setup {
        Ok((s, h)) => (Some(s), h),
        Err(e) => {
            record.error = Some(e);
            let mut h = Fnv1a::default();
            h.field(b"recruit unreadable row v1");
            h.field(record.recruit_version.as_bytes());
            h.field(record.setup.as_bytes());
            for o in &record.overrides {
                h.field(o.as_bytes());
            }
            (None, h.finish())
        }
    };
    record.hash = format!("{hash:016x}");
    let name = format!("{}-{}", row.id, record.hash);
    let dir = out.join(&name);
    let failed =
        |record: TrialRecord, timing| TrialOutcome::from_record(record, name.clone(), timing);
    if dir.join(DONE_MARKER).is_file() {
        return match outcome_of_dir(&dir) {
            // Done earlier; an unsolved trial stays unsolved (it would be again).
            Some(o) => TrialOutcome {
                status: match o.status {
                    TrialStatus::Unsolved => TrialStatus::Unsolved,
                    _ => TrialStatus::Skipped,
                },
                ..o
            },
            None => {
                record.error = Some(format!(
                    "{}: has a done-marker but no readable {TRIAL_FILE}; delete the folder to redo the trial",
                    dir.display()
                ));
                failed(record, None)
            }
        };
    }
    match write_trial(
        &dir,
        &name,
        out,
        listing,
        setup.as_ref(),
        &mut record,
        start,
    ) {
        Ok(timing) => {
            // Only once this version is in place: earlier versions go.
            remove_superseded(out, listing, &row.id, &name);
            TrialOutcome::from_record(record.clone(), name.clone(), Some(timing))
        }
        Err(e) => {
            // Not even the failure could be written: report it anyway.
            record.status = TrialStatus::Failed;
            record.error = Some(match record.error.take() {
                Some(first) => format!("{first}; and writing the trial folder failed: {e}"),
                None => e.to_string(),
            });
            failed(record.clone(), None)
        }
    }
}

/// Removes what an unfinished earlier run of this trial left (its temporary siblings, a
/// failed attempt's directory), so the new run moves into place in one rename.
fn clear_leftovers(
    dir: &Path,
    name: &str,
    out: &Path,
    listing: &Listing,
) -> Result<(), PipelineError> {
    let tmp_prefix = format!(".{name}.recruit-");
    for n in listing.with_prefix(&tmp_prefix) {
        let p = out.join(n);
        if p.exists() {
            std::fs::remove_dir_all(&p).map_err(|e| io(&p, e))?;
        }
    }
    if dir.exists() {
        if !dir.join(RUN_MARKER).is_file() {
            return Err(PipelineError::Input(format!(
                "{}: exists and is not a recruit trial folder (no {RUN_MARKER}); move it away",
                dir.display()
            )));
        }
        std::fs::remove_dir_all(dir).map_err(|e| io(dir, e))?;
    }
    Ok(())
}

/// Solves (when the setup could be read) and writes the trial directory; fills `record`.
fn write_trial(
    dir: &Path,
    name: &str,
    out: &Path,
    listing: &Listing,
    setup: Option<&crate::setup::Setup>,
    record: &mut TrialRecord,
    start: Instant,
) -> Result<TrialTiming, PipelineError> {
    clear_leftovers(dir, name, out, listing)?;
    let run = RunDir::prepare(dir, "recruit batch")?;
    let tmp = run.path().to_path_buf();
    let mut timing = TrialTiming::default();
    let mut finished = false;
    if let Some(setup) = setup {
        match run_solve(setup) {
            Ok(mut result) => {
                [
                    _,
                    timing.geometry_s,
                    timing.recruitment_s,
                    timing.reactions_s,
                ] = result.timing;
                // Times go to timing.json only, so every other output is deterministic.
                result.timing = [0.0; 4];
                for f in &mut result.frames {
                    f.solve_time = 0.0;
                }
                let t = Instant::now();
                let options = SolveWriteOptions {
                    plots: setup.plots,
                    sto: setup.sto,
                    ..SolveWriteOptions::default()
                };
                crate::pipeline::write_solve_outputs_with(&result, &tmp, &options)?;
                timing.write_s = t.elapsed().as_secs_f64();
                let solved: Vec<f64> = result
                    .frames
                    .iter()
                    .filter(|f| f.status.is_some())
                    .map(|f| f.max_activity)
                    .filter(|a| a.is_finite())
                    .collect();
                record.frames = result.frames.len();
                record.frames_solved = result.frames.iter().filter(|f| f.status.is_some()).count();
                record.max_activity = solved.iter().copied().reduce(f64::max);
                record.status = if record.frames_solved == 0 {
                    TrialStatus::Unsolved
                } else {
                    TrialStatus::Ok
                };
                record.error = None;
                finished = true;
            }
            Err(e) => record.error = Some(e.to_string()),
        }
    }
    timing.total_s = start.elapsed().as_secs_f64();
    write_json(&tmp.join(TRIAL_FILE), record)?;
    write_json(&tmp.join(TIMING_FILE), &timing)?;
    if finished {
        let done = tmp.join(DONE_MARKER);
        std::fs::write(&done, "finished\n").map_err(|e| io(&done, e))?;
    }
    run.finish()?;
    Ok(timing)
}

/// Removes the directories of earlier versions of row `id` (another hash: its setup, inputs or
/// overrides changed), so `--out` holds one result per id.
fn remove_superseded(out: &Path, listing: &Listing, id: &str, keep: &str) {
    let prefix = format!("{id}-");
    for n in listing.with_prefix(&prefix) {
        if n == keep {
            continue;
        }
        let p: PathBuf = out.join(n);
        let ours = p.join(RUN_MARKER).is_file();
        if ours && read_trial_dir(&p).is_some_and(|(r, _)| r.id == id) {
            let _ = std::fs::remove_dir_all(&p);
        }
    }
}
