//! `recruit emg`: the EMG-driven scaling-factor grid and calibration of a setup.

use anyhow::Result;
use clap::Args;
use recruit::emg::{
    prepare, read_emg_setup, run_comparison, run_emg, virtual_muscle_model, write_outputs,
};
use std::path::PathBuf;
use std::process::ExitCode;

pub(super) const EMG_ABOUT: &str = "\
EMG-driven muscle forces (seed section 5.1): measured EMG (CSV or OpenSim .sto/.mot; raw or \
envelopes: high-pass, full-wave rectification, low-pass envelope, clipping of negative samples, \
normalisation, electromechanical delay, resampling onto a 1 kHz analysis time base) drives \
Virtual Muscles with the MTU length and speed from tables; each channel may drive several \
muscles. The grid scales the EMG of two muscles (or groups, e.g. gastrocnemius = gaslat_r + \
gasmed_r) over the setup's ranges; each muscle is simulated once per factor value and every \
combination's predicted curve is the sum. Each is scored against the target (the Achilles \
force implied by the ID ankle moment, or the moment) with the seed's six cost functions: mean, \
absolute, squared, band, simple band, simple area (b = 25 N, w = 10 ms). --calibrate fits the \
factors (and optionally strength, tendon slack, CEINMS neural parameters) by a bounded \
Nelder-Mead search from factors = 1 and reports the fit on the held-out window.

--compare sets the EMG-driven force of every muscle mapped in [emg.channels] beside the \
recruitment's: it solves the recruitment setup of [compare] setup (path relative to the EMG \
setup, e.g. \"rajagopal-walk.toml\") over the EMG setup's [window], once per criterion of \
[compare] criteria (default [\"minmax-strict\", \"quadratic\"]: min/max strict and the sum of \
squared activities), simulates each muscle with its EMG factor on the 1 kHz base and reads it \
at the recruitment's frame times. Factors: the calibration's with --calibrate, else the grid \
argmin of [compare] factors_cost (default the calibration measure's cost, squared). Muscles \
outside the grid axes were fitted to nothing: they take [compare.factors] <CHANNEL> (default \
1.0) and are marked calibrated = false; for them compare the shape and timing (Pearson r, time \
of peak), not the magnitude.

Outputs (directly in --out, default the setup's [output] dir): emg_grid_<cost>.csv (factor, \
factor, cost per combination) for the six costs, emg_cost_<cost>.png/.svg (cost images, minimum \
marked), emg_best_curves.png/.svg (best predicted curve per cost against the target), \
emg_calibration.png/.svg (with --calibrate) and emg_summary.json (argmins, costs, counts, wall \
times, held-out R^2 and normalised RMSE). With --compare also emg_compare.csv (per frame: time, \
<muscle>_emg_N and <muscle>_<criterion>_N), emg_compare_summary.csv (per muscle and criterion: \
factor, calibrated, peak and mean forces, times of peak, RMS difference, Pearson r), \
emg_compare_<muscle>.png/.svg and a \"compare\" entry in emg_summary.json.

Example:
  recruit emg problems/rajagopal-emg-ankle.toml --out out/emg --calibrate
  recruit emg problems/rajagopal-emg-ankle.toml --out out/emg --compare";

/// Arguments of `recruit emg`.
#[derive(Args, Debug)]
pub(crate) struct EmgArgs {
    /// Setup file (TOML), e.g. problems/rajagopal-emg-ankle.toml.
    setup: PathBuf,
    /// Output folder (default: the setup's [output] dir, else out/<setup name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Also calibrate (bounded Nelder-Mead from factors = 1) and check on the held-out window.
    #[arg(long)]
    calibrate: bool,
    /// Also compare every EMG-driven muscle's force with the recruitment of [compare] setup
    /// over the same window (one table row and one plot per muscle and criterion).
    #[arg(long)]
    compare: bool,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
}

/// `f(a_i, b_i)` for each pair, joined by `, `.
fn pairs<A, B>(a: &[A], b: &[B], f: impl Fn(&A, &B) -> String) -> String {
    a.iter()
        .zip(b)
        .map(|(x, y)| f(x, y))
        .collect::<Vec<_>>()
        .join(", ")
}

/// Runs `recruit emg`.
pub(crate) fn emg(a: EmgArgs) -> Result<ExitCode> {
    let setup = read_emg_setup(&a.setup)?;
    if a.compare {
        setup
            .compare
            .recruitment_setup(&setup.path.display().to_string())?;
    }
    let model = virtual_muscle_model(&setup)?;
    let prepared = prepare(&setup)?;
    for w in &prepared.emg.warnings {
        eprintln!("warning: {w}");
    }
    let mut run = run_emg(&setup, &prepared, model.as_ref(), a.calibrate)?;
    if a.compare {
        run.comparison = Some(run_comparison(&setup, &prepared, &run, model.as_ref())?);
    }
    let out = a
        .out
        .clone()
        .or_else(|| setup.out_dir.clone())
        .unwrap_or_else(|| PathBuf::from("out").join(&setup.name));
    let files = write_outputs(
        &out,
        &setup,
        &prepared,
        &run,
        &model.describe(),
        !a.no_plots,
    )?;
    let g = &run.grid;
    println!(
        "{}: {} x {} grid = {} curves from {} muscle simulations in {:.2} s",
        setup.name, g.axes[0].count, g.axes[1].count, g.curves, g.simulations, run.grid_wall_s
    );
    for c in recruit::emg::Cost::ALL {
        let f = g.best_factors(c);
        println!(
            "  ({}) {:<11} min {:>12.4} at {} = {:.1}, {} = {:.1}",
            c.number(),
            c.name(),
            g.best_value(c),
            g.axes[0].name,
            f[0],
            g.axes[1].name,
            f[1]
        );
    }
    if let Some(cal) = &run.calibration {
        let r = &cal.result;
        println!(
            "  calibration: {} in {} curves ({:.2} s): objective {:.4}",
            pairs(&r.names, &r.values, |n, v| format!("{n} = {v:.4}")),
            r.curves,
            cal.wall_s,
            r.objective
        );
        if let Some((_, h)) = &cal.holdout {
            println!(
                "  held out: R2 = {:.3}, NRMSE = {:.3}, RMSE = {:.1}",
                h.r2, h.nrmse, h.rmse
            );
        }
    }
    if let Some(c) = &run.comparison {
        println!(
            "  compare: {} muscles x {} frames against {} ({}; simulations {:.2} s)",
            c.muscles.len(),
            c.time.len(),
            c.recruitment_setup.display(),
            pairs(&c.criteria, &c.solve_wall_s, |k, w| format!("{k} {w:.2} s")),
            c.simulation_wall_s
        );
        for m in &c.muscles {
            let per = pairs(&c.criteria, &m.stats, |k, s| {
                format!(
                    "{k} peak {:.0} N r = {}",
                    s.peak_recruited.0,
                    s.pearson_r.map_or("n/a".into(), |r| format!("{r:.2}"))
                )
            });
            println!(
                "    {:<10} {:<4} factor {:>6.3}{} EMG-driven peak {:>6.0} N; {}",
                m.muscle,
                m.channel,
                m.factor,
                if m.calibrated() { " " } else { "*" },
                m.stats[0].peak_emg.0,
                per
            );
        }
        println!("    (* factor not calibrated: compare shape and timing, not magnitude)");
    }
    println!("  wrote {} files to {}", files.len(), out.display());
    Ok(ExitCode::SUCCESS)
}
