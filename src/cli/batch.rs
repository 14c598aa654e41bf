//! `recruit batch`: many trials from a manifest, resumable, shardable over a job array.

use anyhow::{Result, bail};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use recruit::batch::{
    BatchSettings, BatchSummary, SUMMARY_FILE, Shard, TrialStatus, merge_summaries, read_manifest,
    run_batch,
};
use std::path::PathBuf;
use std::process::ExitCode;

pub(crate) const BATCH_ABOUT: &str = "\
Runs many trials from a manifest CSV: columns id and setup (a setup file, relative to the \
manifest), then any setup key in dotted form (model.file, motion.file, loads.grf, \
loads.external_loads, window.phase, window.side, window.start, window.end, \
recruitment.criterion, output.plots, ...), whose non-empty cells override that key for the row \
(read and validated as in the setup file; paths relative to the manifest).

Each trial goes to --out/<id>-<hash>, the hash covering the resolved setup (bases and \
overrides, not [output]), the contents of every input file and recruit's version. A trial's \
folder is written next to its place and moved there whole, with the done-marker 'done' \
inside; a rerun skips trials whose folder is done (status skipped) and redoes the others, so a \
killed run loses nothing that was finished. A failing trial (including an invalid override) is \
recorded as failed and does not stop the others. Wall times go to each trial's timing.json \
(summary.json and recruitment.csv carry 0), so every other output is deterministic.

At the end batch_summary.csv in --out is rewritten from every trial folder there: id, status \
(ok, skipped, unsolved: ran but no frame solved, failed), frames_solved, frames, max_activity, \
time_total_s, time_recruitment_s, time_write_s, error, dir. --shard K/N runs rows K, K+N, \
K+2N, ... (a Slurm array --array=0-(N-1) with --shard $SLURM_ARRAY_TASK_ID/N covers the \
manifest); --merge DIR... writes the summary of several batch folders.

Exit status: 0 every trial of the run ok or skipped; 1 some trial failed or was unsolved (the \
others are written; see batch_summary.csv); 2 error (bad manifest or --out; nothing run).";

#[derive(Args, Debug)]
pub(crate) struct BatchArgs {
    /// Manifest CSV (id,setup,<setup keys>...).
    #[arg(required_unless_present = "merge", conflicts_with = "merge")]
    manifest: Option<PathBuf>,
    /// Output folder: trial folders and batch_summary.csv (for --merge: where the merged
    /// batch_summary.csv goes; without it the summary is printed).
    #[arg(long, value_name = "DIR", required_unless_present = "merge")]
    out: Option<PathBuf>,
    /// Trials at once (default: one per core). Results do not depend on it.
    #[arg(long, value_name = "N")]
    jobs: Option<usize>,
    /// Run shard K of N: rows K, K+N, K+2N, ... (0 ≤ K < N).
    #[arg(long, value_name = "K/N", conflicts_with = "merge")]
    shard: Option<Shard>,
    /// Merge the summaries of these batch folders instead of running trials.
    #[arg(long, value_name = "DIR", num_args = 1..)]
    merge: Vec<PathBuf>,
}

/// Reports the failures (stderr) and the counts (stdout, or stderr when stdout carries the
/// summary itself).
fn report(
    summary: &BatchSummary,
    run: &[recruit::batch::TrialOutcome],
    counts_to_stderr: bool,
) -> ExitCode {
    for t in run.iter().filter(|t| !t.status.succeeded()) {
        eprintln!(
            "{} {}: {}",
            t.status.label(),
            t.id,
            t.error.as_deref().unwrap_or("no frame could be solved")
        );
    }
    let count = |s| run.iter().filter(|t| t.status == s).count();
    let line = format!(
        "{} trials: {} ok, {} skipped, {} unsolved, {} failed ({} in the summary)",
        run.len(),
        count(TrialStatus::Ok),
        count(TrialStatus::Skipped),
        count(TrialStatus::Unsolved),
        count(TrialStatus::Failed),
        summary.trials.len()
    );
    if counts_to_stderr {
        eprintln!("{line}");
    } else {
        println!("{line}");
    }
    if run.iter().all(|t| t.status.succeeded()) {
        ExitCode::SUCCESS
    } else {
        ExitCode::FAILURE
    }
}

pub(crate) fn run(a: BatchArgs) -> Result<ExitCode> {
    if !a.merge.is_empty() {
        let dirs: Vec<&std::path::Path> = a.merge.iter().map(PathBuf::as_path).collect();
        let s = merge_summaries(&dirs, a.out.as_deref())?;
        match &a.out {
            Some(out) => println!("wrote {}", out.join(SUMMARY_FILE).display()),
            None => print!("{}", s.to_csv()),
        }
        return Ok(report(&s, &s.trials, a.out.is_none()));
    }
    let (Some(manifest), Some(out)) = (&a.manifest, &a.out) else {
        bail!("give a manifest and --out (or --merge DIR...)");
    };
    let manifest = read_manifest(manifest)?;
    let settings = BatchSettings {
        out: out.clone(),
        jobs: a.jobs,
        shard: a.shard.unwrap_or_default(),
    };
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{spinner} [{elapsed}] {bar:30} {pos}/{len} trials")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let run = run_batch(&manifest, &settings, &bar)?;
    println!("wrote {}", out.join(SUMMARY_FILE).display());
    Ok(report(&run.summary, &run.trials, false))
}
