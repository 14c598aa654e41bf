//! `recruit compare`: setups × criteria side by side.

use anyhow::{Result, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use recruit::pipeline::compare::{
    CompareOptions, RunStatus, parse_criteria, run_compare, write_compare_outputs,
};
use recruit::report::emg::{DEFAULT_ON_THRESHOLD, EmgTiming};
use std::path::PathBuf;
use std::process::ExitCode;

/// Long help of `recruit compare`.
pub const LONG_ABOUT: &str = "\
Solves every setup with every criterion (in parallel; a progress bar on stderr) and compares \
the runs: peak and mean muscle forces and activities, the largest activity, the mean over frames \
of the sum of squared activities, co-contraction indices at the knee and ankle, the share of the \
joint moments carried by reserves and residuals, peak hip, knee and ankle reaction forces, \
overloaded and failed frames, solve times, and how the predicted activity timing overlaps \
normative EMG on/off intervals (Perry 1992, toe-off at 60 %, mapped onto the setup's own \
heel strike, toe-off and heel strike). Without --criteria each setup runs with its own \
criterion. A setup whose frames cannot be solved (e.g. the seed's setup 2 on the shipped \
trial) appears as infeasible with NaN numbers; it does not stop the comparison.

Outputs (in --out, default out/compare): comparison.csv (one row per setup, criterion and \
muscle: setup, criterion, muscle, peak_force_N, mean_force_N, peak_activity, mean_activity), \
comparison.md (the run table, muscle forces, EMG timing overlaps, and the exact definitions of \
every number), and plots as PNG and SVG: forces_by_setup_<criterion> (setups overlaid, one panel \
per muscle, x in % of the phase), forces_<setup> (criteria overlaid, with several criteria), \
emg_<setup> (activities over normative EMG bars, for gait-phase windows).

Example:
  recruit compare problems/setup1.toml problems/setup3.toml problems/setup5.toml \\
      --criteria minmax-strict,poly3,linear --out out/compare";

/// Arguments of `recruit compare`.
#[derive(Args, Debug)]
pub struct CompareArgs {
    /// Setup files (TOML), e.g. problems/setup1.toml problems/setup3.toml.
    #[arg(required = true, value_name = "SETUP")]
    setups: Vec<PathBuf>,
    /// Criteria to run on every setup, separated by commas: linear, quadratic, poly<P> with
    /// P > 1 (e.g. poly2, poly3, poly5), minmax-strict, minmax-aux, minmax. Default: each
    /// setup's own criterion.
    #[arg(long, value_name = "LIST", value_delimiter = ',')]
    criteria: Option<Vec<String>>,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/compare")]
    out: PathBuf,
    /// Normative EMG timing table (CSV: source_muscle, model_muscle, on_percent, off_percent,
    /// alternate). Default: Perry's, as shipped in data/reference/perry_emg_timing.csv.
    #[arg(long, value_name = "FILE", conflicts_with = "no_emg")]
    emg: Option<PathBuf>,
    /// Skip the EMG timing comparison.
    #[arg(long)]
    no_emg: bool,
    /// Activity above which a muscle counts as on in the EMG comparison.
    #[arg(long, value_name = "A", default_value_t = DEFAULT_ON_THRESHOLD)]
    on_threshold: f64,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
    #[command(flatten)]
    overrides: super::OverrideArgs,
}

/// Runs `recruit compare`.
pub fn run(a: CompareArgs) -> Result<ExitCode> {
    let criteria = a
        .criteria
        .as_deref()
        .map(parse_criteria)
        .transpose()
        .map_err(|e| anyhow!("--criteria: {e}"))?;
    // Fail before reading anything when the threshold is out of range.
    CompareOptions {
        on_threshold: a.on_threshold,
        emg: None,
        criteria: None,
    }
    .validate()?;
    let emg = match (&a.emg, a.no_emg) {
        (_, true) => None,
        (Some(p), false) => Some(EmgTiming::read(p)?),
        (None, false) => Some(EmgTiming::perry()),
    };
    // The same overrides on every setup.
    let overrides = a.overrides.overrides()?;
    let setups = a
        .setups
        .iter()
        .map(|p| recruit::setup::read_setup_with(p, &overrides))
        .collect::<Result<Vec<_>, _>>()?;
    let options = CompareOptions {
        criteria,
        emg,
        on_threshold: a.on_threshold,
    };
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{spinner} [{elapsed}] {bar:30} {pos}/{len} runs")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let (cmp, files) = super::in_run_dir(&a.out, "recruit compare", |dir| {
        let cmp = run_compare(&setups, &options, &bar)?;
        let files = write_compare_outputs(&cmp, dir, !a.no_plots)?;
        Ok((cmp, files))
    })?;
    println!(
        "{} runs ({} setups × {} criteria):",
        cmp.runs.len(),
        cmp.setups.len(),
        cmp.criteria().len()
    );
    let mut errors = 0;
    for r in &cmp.runs {
        let m = &r.metrics;
        println!(
            "  {:<14} {:<14} {:<20} max a {:>6.3}  mean Σa² {:>7.3}  CCI knee {:>5.3} ankle {:>5.3}  {:.3} s",
            cmp.setups[r.setup].name,
            r.criterion.label,
            r.status.label(),
            m.max_activity,
            m.mean_sum_sq_activity,
            m.cci_knee,
            m.cci_ankle,
            m.time_s
        );
        if let RunStatus::Error(e) = &r.status {
            eprintln!(
                "error: {} × {}: {e}",
                cmp.setups[r.setup].name, r.criterion.label
            );
            errors += 1;
        }
    }
    for f in &files {
        println!("wrote {}", f.display());
    }
    if errors > 0 {
        eprintln!(
            "{errors} run(s) could not be set up (see above); the other runs are in the outputs"
        );
        return Ok(ExitCode::FAILURE);
    }
    Ok(ExitCode::SUCCESS)
}
