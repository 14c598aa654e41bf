//! `recruit feedback`: the seed's question, which feedback keeps the swing on track.

use anyhow::{Result, anyhow};
use clap::Args;
use indicatif::{ProgressBar, ProgressStyle};
use recruit::pipeline::replay::{
    FeedbackStudyOptions, parse_afferents, run_feedback_study_with, write_feedback_study,
};
use recruit::setup::StrengthChoice;
use std::path::PathBuf;
use std::process::ExitCode;

pub(super) const FEEDBACK_ABOUT: &str = "\
Proprioceptive feedback study (README section 'Proprioceptive feedback'): muscle-driven forward \
replays of the setup's window. Each muscle is a Virtual Muscle (rigid tendon at its slack \
length, the setup's fibre set, constant pennation) driven by the neural input that makes its \
activation follow the forces recruited with strength = \"virtual-muscle\" at --samples samples \
(cubic spline; the activation stages inverted at the integrator's times; overloaded frames \
counted). Homonymous reflex loops (spindle Ia power law, spindle II, Golgi tendon organ Ib) add \
to the input by u = u_ff + sum K (r(t - delay) - r_ref(t - delay))+, with delays by the most \
distal joint crossed (hip 5, knee 10, ankle 20 ms; exact through the dense-output history). Every \
combination of --afferents x --scale x --delays runs; then for each combination a log scan of \
the gain scale and a bisection of the first bracket that holds the swing within 1 degree, and \
the seed's sample counts without feedback and with the first passing combination.

The setup's strength is set to virtual-muscle for the study.

Outputs (in --out, default out/feedback-<setup name>): feedback_summary.csv (one row per run: \
afferents, scale, delays, samples, max_error_deg_<coordinate>, rms_error_deg_<coordinate>, \
time_to_1deg_s, time_to_5deg_s, feedback_share, stable, overloaded_frames, status), \
feedback.md (the written answer), feedback_angles and feedback_rates (PNG and SVG) and runs/<run>.csv (angles in degrees, muscle forces, inputs, \
afferent rates).

Example:
  recruit feedback problems/setup5.toml --out out/feedback-setup5";

/// Arguments of `recruit feedback`.
#[derive(Args, Debug)]
pub(crate) struct FeedbackArgs {
    /// Setup file (TOML), e.g. problems/setup5.toml.
    setup: PathBuf,
    /// Output folder (default out/feedback-<setup name>).
    #[arg(long)]
    out: Option<PathBuf>,
    /// Afferent combinations: none, ia, ii, ib, all, or +-joined (ia+ib).
    #[arg(long, value_delimiter = ',', default_value = "none,ia,ii,ib,ia+ib,all")]
    afferents: Vec<String>,
    /// Gain scales of the default table (each ≥ 0).
    #[arg(long, value_delimiter = ',', default_values_t = [0.0, 0.25, 0.5, 1.0])]
    scale: Vec<f64>,
    /// Delays: default (Geyer & Herr), 0 (none), or <k>x (k times the defaults).
    #[arg(long, value_delimiter = ',', default_value = "default")]
    delays: Vec<String>,
    /// Sample count of the feedforward's recruitment.
    #[arg(long, default_value_t = 51)]
    samples: usize,
    /// Step budget of each run: a run that needs more integrator steps stops there, is
    /// reported with status step-limit and counts as not stable.
    #[arg(long, default_value_t = FeedbackStudyOptions::default().max_steps)]
    max_steps: usize,
    /// Grid step (s) on which the feedforward is inverted once per sample count and then
    /// interpolated in every run (cubic Hermite); 0 inverts it at every evaluation of every
    /// run instead (exact, about 5× slower).
    #[arg(long, default_value_t = recruit::pipeline::replay::DRIVE_TABLE_STEP)]
    drive_step: f64,
}

fn delay_factor(s: &str) -> Result<f64> {
    match s {
        "default" => Ok(1.0),
        "0" => Ok(0.0),
        _ => s
            .strip_suffix('x')
            .and_then(|k| k.parse::<f64>().ok())
            .filter(|k| k.is_finite() && *k >= 0.0)
            .ok_or_else(|| {
                anyhow!("--delays: '{s}' is not default, 0 or <k>x with k ≥ 0 (e.g. 2x)")
            }),
    }
}

pub(crate) fn feedback(a: FeedbackArgs) -> Result<ExitCode> {
    let mut setup = recruit::setup::read_setup(&a.setup)?;
    if setup.strength != StrengthChoice::VirtualMuscle {
        eprintln!(
            "note: {}: strength set to virtual-muscle for the muscle-driven study",
            a.setup.display()
        );
        setup.strength = StrengthChoice::VirtualMuscle;
    }
    let afferents = a
        .afferents
        .iter()
        .map(|s| parse_afferents(s.trim()).map_err(|e| anyhow!("--afferents: {e}")))
        .collect::<Result<Vec<_>>>()?;
    let delays = a
        .delays
        .iter()
        .map(|s| Ok((s.trim().to_string(), delay_factor(s.trim())?)))
        .collect::<Result<Vec<_>>>()?;
    let opts = FeedbackStudyOptions {
        afferents,
        scales: a.scale.clone(),
        delays,
        samples: a.samples,
        max_steps: a.max_steps,
        tabulate: if a.drive_step == 0.0 {
            None
        } else if a.drive_step.is_finite() && a.drive_step > 0.0 {
            Some(a.drive_step)
        } else {
            return Err(anyhow!(
                "--drive-step: {} is not a step in seconds (> 0, e.g. 0.00025) or 0 for the exact drive",
                a.drive_step
            ));
        },
        ..FeedbackStudyOptions::default()
    };
    let bar = ProgressBar::new(0).with_style(
        ProgressStyle::with_template("{spinner} [{elapsed}] {bar:30} {pos}/{len} runs (at most)")
            .unwrap_or_else(|_| ProgressStyle::default_bar()),
    );
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/feedback-{}", setup.name)));
    let (study, files) = super::in_run_dir(&out, "recruit feedback", |dir| {
        let study = run_feedback_study_with(&setup, &opts, &bar)?;
        let files = write_feedback_study(&study, dir)?;
        Ok((study, files))
    })?;
    print!("{}", study.markdown());
    println!("wrote {} files in {}", files.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
