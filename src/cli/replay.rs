//! `recruit replay`: the forward-replay sweep of a setup.

use anyhow::{Result, anyhow};
use clap::Args;
use recruit::pipeline::replay::{
    FeedbackMode, ForceMode, ReplayOptions, run_replay_sweep, write_replay_outputs,
};
use recruit::replay::Derivatives;
use recruit::setup::SampleCount;
use std::path::PathBuf;
use std::process::ExitCode;

pub(super) const REPLAY_ABOUT: &str = "\
Forward replay checker (README section 'Forward replay: why the seed's replay drifted'): does the model walk the measured motion when driven by \
the recruited muscle forces? For each sample count N the setup's recruitment is re-solved at N \
uniform samples over its window; the forces are interpolated (hold, linear, cubic) and replayed \
by forward dynamics (adaptive Dormand-Prince 5(4), atol = 1e-2 rtol) with the free coordinates \
(default the setup's balanced coordinates, e.g. the swing leg's hip, knee and ankle) integrated \
and every other coordinate prescribed from the measured motion, from the measured initial \
state. `continuous` re-solves the recruitment at the integrator's own times (kinematics from the \
motion spline) and ignores N. Every combination of --samples x --interp x --rtol x --feedback x \
--derivatives x --criterion runs, in parallel, with a progress bar on stderr. A replay that leaves \
30 degrees is reported as diverged at that time; sample counts whose recruitment fails are \
skipped with a message.

Seed conditions: --derivatives fd computes speeds and accelerations at the samples by finite \
differences of the sampled angles (as the seed did) before inverse dynamics and recruitment; \
--criterion minmax is the one-shot (non-unique) min/max LP against the setup's minmax-strict.

Diagnosis of one run: the worst open-loop run with sampled forces (the largest \
max_error_deg_<coordinate> over the rotational free coordinates; among --diagnose-samples N \
when given), or the run named by --diagnose-run <label> (its label as in trajectories/<label>.sto, \
e.g. N151_linear_rtol1e-9_none_spline_minmax-strict): integrator check at tol/100, exact \
inverse-dynamics torque baseline, growth rate of the linearised replay with its predicted \
divergence time, a 1e-6 perturbation test, between-sample equilibrium residuals per \
interpolation, counterfactuals (continuous-time recruitment; spline derivatives when fd; \
min/max strict when minmax) and the verdict; then the smallest PD gain scale (CMC gains kp = \
100, kv = 20 times the scale, bisection) holding the whole window within 1 degree, with the \
feedback's share of the total joint moment.

Outputs (in --out, default out/replay-<setup name>): replay_summary.csv (one row per run: \
samples, interp, rtol, feedback, derivatives, criterion, rms_error_deg_<coordinate> and \
max_error_deg_<coordinate> for rotational coordinates (degrees), rms_error_m_<coordinate> and \
max_error_m_<coordinate> for translational ones (metres), time_to_1deg_s, time_to_5deg_s (from the window start; empty if \
never), steps, rejected_steps, evaluations, wall_s, status, stop_time_s, pd_scale, \
feedback_share, message), diagnosis.json (same units, times from the window start), diagnosis.md (README-ready drift table, verdict, PD \
cure, timings), trajectories/<run>.sto (runs at the tightest rtol; q, u, q_ref, error per free \
coordinate, radians) and plots replay_angles, replay_error_time (log axis with the predicted \
e^(lambda t)), replay_error_samples (PNG and SVG).

Example:
  recruit replay problems/setup5.toml --samples 51,151,152,251,449 --interp hold,linear,cubic,continuous --rtol 1e-6,1e-9";

/// Arguments of `recruit replay`.
#[derive(Args, Debug)]
pub(crate) struct ReplayArgs {
    /// Setup file (TOML), e.g. problems/setup5.toml.
    setup: PathBuf,
    /// Force sample counts (each 2 to 5000, at most 5000 in all).
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "51,151,152,251,449",
        allow_negative_numbers = true
    )]
    samples: Vec<SampleCount>,
    /// Interpolations of the sampled forces: hold, linear, cubic, continuous.
    #[arg(
        long,
        value_delimiter = ',',
        default_value = "hold,linear,cubic,continuous"
    )]
    interp: Vec<String>,
    /// Relative tolerances of the integrator (each > 0).
    #[arg(long, value_delimiter = ',', default_values_t = [1e-6, 1e-9], allow_hyphen_values = true)]
    rtol: Vec<f64>,
    /// Feedback: none, pd (CMC gains x the smallest scale holding 1°, or --pd-scale), spindle.
    #[arg(long, value_delimiter = ',', default_value = "none")]
    feedback: Vec<String>,
    /// Derivatives at the samples: spline (consistent) or fd (finite differences, as the seed).
    #[arg(long, value_delimiter = ',', default_value = "spline")]
    derivatives: Vec<String>,
    /// Criteria (default the setup's), e.g. minmax-strict,minmax.
    #[arg(long, value_delimiter = ',')]
    criterion: Vec<String>,
    /// Free coordinates (default the setup's balanced coordinates).
    #[arg(long, value_delimiter = ',')]
    free: Vec<String>,
    /// Fixed PD gain scale for --feedback pd (default: the smallest that holds 1°).
    #[arg(long, value_name = "S")]
    pd_scale: Option<f64>,
    /// Spindle feedback: length gain, velocity gain (s), delay (s).
    #[arg(long, value_delimiter = ',', num_args = 3, default_values_t = [0.2, 0.02, 0.0])]
    spindle: Vec<f64>,
    /// Diagnose the worst open-loop run among those with N samples (default: among all).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    diagnose_samples: Option<SampleCount>,
    /// Diagnose this run (its label, as in trajectories/<label>.sto) instead of the worst one.
    #[arg(long, value_name = "LABEL")]
    diagnose_run: Option<String>,
    /// With --derivatives fd, start from the seed's initial state (finite-difference speeds at the
    /// first sample) instead of the measured state.
    #[arg(long)]
    seed_initial_state: bool,
    /// Skip the diagnosis and the PD search.
    #[arg(long)]
    no_diagnosis: bool,
    /// Output folder (default out/replay-<setup name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
    #[command(flatten)]
    overrides: super::OverrideArgs,
}

/// Runs `recruit replay`.
pub(super) fn replay(a: ReplayArgs) -> Result<ExitCode> {
    let setup = recruit::setup::read_setup_with(&a.setup, &a.overrides.overrides()?)?;
    let forces = a
        .interp
        .iter()
        .map(|s| ForceMode::from_name(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| anyhow!("--interp: {e}"))?;
    let feedback = a
        .feedback
        .iter()
        .map(|s| FeedbackMode::from_name(s))
        .collect::<Result<Vec<_>, _>>()
        .map_err(|e| anyhow!("--feedback: {e}"))?;
    let mut derivatives = Vec::new();
    for d in &a.derivatives {
        derivatives.push(
            d.parse::<Derivatives>()
                .map_err(|e| anyhow!("--derivatives: {e}"))?,
        );
    }
    let mut criteria = Vec::new();
    for c in &a.criterion {
        let crit = recruit::setup::criterion_from_name(c, None, None, None, None)
            .map_err(|m| anyhow!("--criterion: {m}"))?;
        criteria.push((c.trim().to_string(), crit));
    }
    let opts = ReplayOptions {
        samples: a.samples.iter().map(|n| n.get()).collect(),
        forces,
        rtols: a.rtol.clone(),
        feedback,
        derivatives,
        criteria,
        free: (!a.free.is_empty()).then(|| a.free.clone()),
        pd_scale: a.pd_scale,
        spindle: (a.spindle[0], a.spindle[1], a.spindle[2]),
        diagnose_samples: a.diagnose_samples.map(SampleCount::get),
        diagnose_run: a.diagnose_run.clone(),
        seed_initial_state: a.seed_initial_state,
        diagnose: !a.no_diagnosis,
        progress: true,
        ..ReplayOptions::default()
    };
    let out = a
        .out
        .clone()
        .unwrap_or_else(|| PathBuf::from(format!("out/replay-{}", setup.name)));
    let (result, files) = super::in_run_dir(&out, "recruit replay", |dir| {
        let result = run_replay_sweep(&setup, &opts)?;
        for m in &result.messages {
            eprintln!("warning: {m}");
        }
        let files = write_replay_outputs(&result, dir, !a.no_plots)?;
        Ok((result, files))
    })?;
    println!(
        "{}: {} replays of {} over {:.4}-{:.4} s (free: {}) in {:.2} s",
        setup.name,
        result.runs.len(),
        result.model_name,
        result.window.0,
        result.window.1,
        result.free_names.join(", "),
        result.timing[0]
    );
    print!("{}", result.drift_table());
    match &result.diagnosis {
        Some(Ok(d)) => {
            println!(
                "verdict: {} ({}): {}",
                d.diagnosis.verdict.cause.name(),
                d.diagnosis.verdict.rule,
                d.diagnosis.verdict.explanation
            );
            match &d.pd_cure {
                Ok(p) => println!(
                    "PD cure: scale {:.4} (kp {:.2}, kv {:.2}) holds {:.3}°, feedback share {:.4}",
                    p.scale,
                    p.kp * p.scale,
                    p.kv * p.scale,
                    p.max_error_deg,
                    p.joint_share
                ),
                Err(e) => println!("PD cure: none found: {e}"),
            }
        }
        Some(Err(e)) => println!("no diagnosis: {e}"),
        None => {}
    }
    println!("wrote {} files in {}", files.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
