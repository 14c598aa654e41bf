//! Command-line arguments (clap) and their conversion into library options.

mod batch;
mod compare;
mod emg;
mod feedback;
mod muscle;

use anyhow::{Context, Result, bail};
use clap::{Args, Parser, Subcommand, ValueEnum};
use recruit::motion::{
    ColumnMap, ColumnMapping, FilterSettings, OpenSimSettings, Processing, Side, Unit,
};
use recruit::pipeline;
use recruit::setup::{SampleCount, SweepCount};
use std::path::{Path, PathBuf};
use std::process::ExitCode;

mod replay;

/// Exit code of `recruit solve` when no frame could be solved (the outputs are written, with
/// NaN rows and the reasons in summary.json).
pub const EXIT_NOTHING_SOLVED: u8 = 3;

/// Runs `body` (the computation and the writing, into the folder it is given) in a fresh run
/// folder for `out`, checked before anything is computed, and moves the run into place at the
/// end ([`pipeline::RunDir`]). On failure the previous results stay as they were, and it says
/// so. Returns `body`'s value and the files written, named as they are once in place.
pub(crate) fn in_run_dir<T>(
    out: &Path,
    command: &str,
    body: impl FnOnce(&Path) -> Result<(T, Vec<PathBuf>)>,
) -> Result<(T, Vec<PathBuf>)> {
    let run = pipeline::RunDir::prepare(out, command)?;
    match body(run.path()) {
        Ok((value, files)) => {
            let files: Vec<PathBuf> = files.iter().map(|f| run.final_path(f)).collect();
            run.finish()?;
            Ok((value, files))
        }
        Err(e) => {
            eprintln!("{}", run.untouched_note());
            Err(e)
        }
    }
}

const ABOUT: &str = "Musculoskeletal inverse dynamics of human gait: joint moments, muscle geometry, \
AnyBody-style muscle recruitment and forward-replay checks.";

const LONG_ABOUT: &str = "\
recruit computes what a measured walking motion asks of the body: generalized forces (joint \
moments) by inverse dynamics, musculotendon lengths and moment arms, and how muscles share the \
load.

Conventions (everywhere, in and out): SI units with angles in radians inside; OpenSim's names and \
signs (x forward, y up, z right; hip_flexion > 0 flexion, knee_angle < 0 flexion, ankle_angle > 0 \
dorsiflexion; a positive generalized force acts to increase its coordinate; moment arm \
r = -dL/dq). Degrees appear only at file boundaries: OpenSim .mot/.sto files say so in their \
header (inDegrees=yes); CSV files are SI unless you declare --in-degrees.

Inputs: models as recruit TOML (data/models/seed.toml) or OpenSim .osim; motion as CSV \
(columns time, then <coordinate> or <coordinate>_q/_u/_udot) or OpenSim .mot/.sto; ground \
reactions as a table with columns grf_<r|l>_<force|point|torque>_<x|y|z> in the ground frame \
(--grf; r acts on the model's right foot) or an OpenSim ExternalLoads .xml (--external-loads).

Outputs: every command writes one run folder (--out). It is written next to its final place \
and moved there at the end, so a failed run leaves the previous results untouched; the folder \
carries a .recruit-run marker, and a rerun into a marked folder replaces that run entirely. \
Any other non-empty folder is refused (recruit never deletes files it did not write). CSV \
tables have one header line and no comments (pandas.read_csv reads them as they are); their \
units and conventions are in <table>.meta.json beside them.

Exit status: 0 success; 1 compare: some runs could not be set up, batch: some trial failed or \
was unsolved; 2 error (nothing written); 3 solve: no frame could be solved (the outputs are \
written, with NaN rows).

Examples:
  recruit id --model data/models/seed.toml --motion data/motion/subject01-walk.csv \\
             --grf data/motion/subject01-walk.csv --compare-winter data/reference/winter_normal.csv --out out/id
  recruit paths --model data/models/seed.toml --motion data/motion/subject01-walk.csv --out out/paths";

#[derive(Parser, Debug)]
#[command(name = "recruit", version, about = ABOUT, long_about = LONG_ABOUT)]
struct Cli {
    #[command(subcommand)]
    command: Command,
}

#[derive(Subcommand, Debug)]
enum Command {
    /// Inverse dynamics: generalized forces (joint moments) at every frame of a motion.
    #[command(long_about = ID_ABOUT)]
    Id(IdArgs),
    /// Muscle geometry: musculotendon lengths and moment arms over a motion and over each joint's range.
    #[command(long_about = PATHS_ABOUT)]
    Paths(PathsArgs),
    /// Muscle recruitment for a setup file: muscle forces, activities, actuators and joint reactions.
    #[command(long_about = SOLVE_ABOUT)]
    Solve(SolveArgs),
    /// Compare setups and recruitment criteria: every setup × criterion, tables, plots and timing against normative EMG.
    #[command(long_about = compare::LONG_ABOUT)]
    Compare(compare::CompareArgs),
    /// Forward replay checker: replays the recruited muscle forces by forward dynamics over a sweep of sample counts, interpolations, tolerances and feedback, and diagnoses the drift.
    #[command(long_about = replay::REPLAY_ABOUT)]
    Replay(replay::ReplayArgs),
    /// Many trials from a manifest CSV (setup and overrides per row), resumable, in parallel and shardable over a job array.
    #[command(long_about = batch::BATCH_ABOUT)]
    Batch(batch::BatchArgs),
    /// EMG-driven muscle forces: the seed's scaling-factor grid with six cost functions, and a calibration.
    #[command(long_about = emg::EMG_ABOUT)]
    Emg(emg::EmgArgs),
    /// Virtual Muscle experiments on one muscle: force-frequency-length, force-velocity, passive, tendon, step response, sag and yield.
    #[command(long_about = muscle::MUSCLE_ABOUT)]
    Muscle(muscle::MuscleArgs),
    /// Proprioceptive feedback study: muscle-driven replays with reflex loops on, off and partly on; which keep the swing within 1°.
    #[command(long_about = feedback::FEEDBACK_ABOUT)]
    Feedback(feedback::FeedbackArgs),
}

const SOLVE_ABOUT: &str = "\
Solves a setup file (see problems/*.toml and the README): inverse dynamics over the setup's \
window (a gait phase found from the ground reactions, or explicit times), resampled to its \
sample count; at every sample the generalized forces are distributed over the muscles and \
recruited actuators by the setup's criterion (Clarabel conic programs: linear, quadratic, \
polynomial, min/max strict, min/max aux), honouring activity bounds (a frame that cannot be \
solved with a <= 1 is solved by min/max without the bound and marked overloaded); then joint \
reactions follow from Newton-Euler with the recruited tensions applied along the muscle paths.

Outputs (in --out, default the setup's [output] dir, else out/<setup name>): muscle_forces.csv \
(N), activities.csv, actuators.csv (N m or N), reactions.csv (per joint fx fy fz mx my mz: force \
of the parent on the child in the child's axes, moment about the joint centre), \
recruitment.csv (per-frame max activity, overload flag, objective, iterations, residual, \
solve time), generalized_forces.csv, the same as OpenSim .sto, summary.json (criterion, \
settings, per-muscle peaks, timing, solver statistics) and plots (muscle_forces, activities, \
reactions as PNG and SVG). Every table has column time first.";

#[derive(Args, Debug)]
struct SolveArgs {
    /// Setup file (TOML), e.g. problems/setup5.toml.
    setup: PathBuf,
    /// Output folder (default: the setup's [output] dir, else out/<setup name>).
    #[arg(long, value_name = "DIR")]
    out: Option<PathBuf>,
    /// Override the setup's criterion, spelt as summary.json prints it: linear, quadratic
    /// [linear_weight=W], polynomial [power=P] (or polyP, e.g. poly3), minmax-strict, minmax-aux
    /// [eps1=E1 eps2=E2], minmax. Quote names with parameters: --criterion "polynomial power=2.5".
    #[arg(long, value_name = "NAME")]
    criterion: Option<recruit::recruit::Criterion>,
    /// Override the setup's sample count (2 to 5000).
    #[arg(long, value_name = "N", allow_negative_numbers = true)]
    samples: Option<SampleCount>,
    #[command(flatten)]
    overrides: OverrideArgs,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
    /// Muscles in the per-muscle plots: `all` (18 panels per PNG: muscle_forces.png,
    /// muscle_forces_2.png, …) or `top:N`, the N of largest peak force.
    #[arg(long, value_name = "all|top:N", default_value = "all")]
    plot_muscles: pipeline::PlotMuscles,
}

/// Setup keys set on the command line (applied on top of the setup file and its bases, read
/// and validated as the same keys in the file).
#[derive(Args, Debug, Default)]
pub(crate) struct OverrideArgs {
    /// Override [model] file (relative to the current folder).
    #[arg(long, value_name = "FILE")]
    model: Option<PathBuf>,
    /// Override [motion] file (relative to the current folder).
    #[arg(long, value_name = "FILE")]
    motion: Option<PathBuf>,
    /// Override [loads] grf: a table with grf_<r|l>_* columns (replaces the setup's loads).
    #[arg(long, value_name = "FILE", conflicts_with = "external_loads")]
    grf: Option<PathBuf>,
    /// Override [loads] external_loads: an OpenSim ExternalLoads .xml (replaces the setup's
    /// loads).
    #[arg(long, value_name = "FILE")]
    external_loads: Option<PathBuf>,
    /// Override the window with explicit times, s (replaces the setup's phase).
    #[arg(long, value_name = "START:END", allow_hyphen_values = true)]
    window: Option<String>,
    /// Override [window] phase: swing, stance, cycle or all (replaces the setup's times).
    #[arg(long, value_name = "PHASE", conflicts_with = "window")]
    phase: Option<String>,
    /// Override [window] side: right or left.
    #[arg(long, value_name = "SIDE")]
    side: Option<String>,
    /// Override [recruitment] strength: constant, virtual-muscle, hill, opensim (each muscle's
    /// own OpenSim curves, rigid tendon, as OpenSim SO with use_muscle_physiology) or
    /// opensim-as-released (the same with OpenSim 4.6's pennation slips).
    #[arg(long, value_name = "NAME")]
    strength: Option<String>,
    /// Override any setup key in dotted form, e.g. --set recruitment.criterion=linear,
    /// --set window.samples=101, --set motion.columns.knee_angle_r.sign=-1. The value is read
    /// as in the file (TOML; bare words are strings). Repeatable; applied after the options
    /// above.
    #[arg(long = "set", value_name = "KEY=VALUE")]
    set: Vec<String>,
}

impl OverrideArgs {
    /// The overrides, in the order they apply.
    pub(crate) fn overrides(&self) -> Result<Vec<recruit::setup::Override>> {
        use recruit::setup::Override;
        let path = |p: &Path| p.to_string_lossy().into_owned();
        let mut v = Vec::new();
        let files = [
            (&self.model, "model.file", "--model"),
            (&self.motion, "motion.file", "--motion"),
            (&self.grf, "loads.grf", "--grf"),
            (
                &self.external_loads,
                "loads.external_loads",
                "--external-loads",
            ),
        ];
        for (value, key, option) in files {
            if let Some(f) = value {
                // A path is a string whatever it looks like (a file named 2024 stays a name).
                let quoted = toml::Value::String(path(f)).to_string();
                v.push(Override::new(key, quoted, option));
            }
        }
        if let Some(w) = &self.window {
            let (s, e) = w.split_once(':').with_context(|| {
                format!("--window '{w}': expected START:END in seconds, e.g. 0.5:1.2")
            })?;
            v.push(Override::new("window.start", s.trim(), "--window"));
            v.push(Override::new("window.end", e.trim(), "--window"));
        }
        if let Some(p) = &self.phase {
            v.push(Override::new("window.phase", p.clone(), "--phase"));
        }
        if let Some(s) = &self.side {
            v.push(Override::new("window.side", s.clone(), "--side"));
        }
        if let Some(s) = &self.strength {
            let quoted = toml::Value::String(s.clone()).to_string();
            v.push(Override::new("recruitment.strength", quoted, "--strength"));
        }
        for a in &self.set {
            v.push(Override::parse_assignment(a, "--set")?);
        }
        Ok(v)
    }
}

const ID_ABOUT: &str = "\
Inverse dynamics of a whole motion: tau = M(q) qdd + b(q, qd) - J^T f_ext for every coordinate, \
by recursive Newton-Euler with the ground reactions applied at the centre of pressure.

Kinematics: if the motion carries speeds and accelerations (<coord>_q/_u/_udot columns, or \
OpenSim states paths .../value, .../speed) they are used as they are. Otherwise positions are \
low-pass filtered with --lowpass (zero-lag Butterworth, or OpenSim's inverse-dynamics tool \
exactly with --filter opensim) and q, u, udot are taken from one quintic spline, so they are \
consistent. Without --lowpass the positions are not filtered (as OpenSim with cut-off -1).

Outputs (in --out, default out/id): generalized_forces.csv and .sto (time, then one column per \
coordinate: N m for rotations, N for translations, OpenSim signs), kinematics.csv (the q, u, udot \
used), joint_moments.png/.svg; with --compare-winter also winter_comparison.csv/.md/.png/.svg \
(moments per kg over the first whole gait cycle of --side against Winter's normal gait, with \
Pearson r and RMS difference per joint).";

const PATHS_ABOUT: &str = "\
Musculotendon lengths and moment arms r = -dL/dq (analytic, from the point Jacobians) at every \
frame of a motion, and swept over each crossed joint's range with the other coordinates at their \
defaults: the seed report's moment-arm verification (its Figures 4.11-4.13) as a command.

Outputs (in --out, default out/paths): mtu_length.csv (m), moment_arm_<coordinate>.csv (m) for \
every coordinate a muscle crosses, moment_arm_sweep_<coordinate>.csv (first column the \
coordinate in degrees), moment_arms.png/.svg (moment arm in cm against joint angle in degrees).";

#[derive(Args, Debug)]
struct MotionArgs {
    /// Model: recruit TOML (e.g. data/models/seed.toml) or OpenSim .osim.
    #[arg(long, value_name = "FILE")]
    model: PathBuf,
    /// Motion: CSV or OpenSim .mot/.sto.
    #[arg(long, value_name = "FILE")]
    motion: PathBuf,
    /// Low-pass cut-off for raw positions, Hz (e.g. 6). Without it positions are not filtered.
    #[arg(long, value_name = "HZ")]
    lowpass: Option<f64>,
    /// Filter used with --lowpass: a 4th-order zero-lag Butterworth (2nd order each way, odd
    /// padding), or OpenSim's inverse-dynamics tool exactly (3rd order each way, OpenSim's
    /// padding and quintic spline).
    #[arg(long, value_enum, default_value_t = FilterKind::Butterworth)]
    filter: FilterKind,
    /// Declare the motion's angle columns as degrees (for CSV; .mot/.sto say so in their header).
    #[arg(long)]
    in_degrees: bool,
    /// Map a coordinate to a column with sign, offset and unit, e.g.
    /// `knee_angle_r=knee:-1:0:deg` (coordinate=column[:sign[:offset(SI)[:unit]]]). Repeatable.
    #[arg(long = "map", value_name = "COORD=COLUMN[:SIGN[:OFFSET[:UNIT]]]")]
    map: Vec<String>,
    /// Hold a coordinate at a value (rad or m) instead of reading it, e.g. `lumbar_extension=0`.
    /// Repeatable.
    #[arg(long = "fix", value_name = "COORD=VALUE")]
    fix: Vec<String>,
}

#[derive(Copy, Clone, Debug, ValueEnum)]
enum FilterKind {
    Butterworth,
    Opensim,
}

#[derive(Args, Debug)]
struct IdArgs {
    #[command(flatten)]
    motion: MotionArgs,
    /// Ground reactions as a table with grf_<r|l>_<force|point|torque>_<x|y|z> columns (ground
    /// frame; r acts on the model's right foot). May be the motion file itself.
    #[arg(long, value_name = "FILE", conflicts_with = "external_loads")]
    grf: Option<PathBuf>,
    /// Ground reactions as an OpenSim ExternalLoads .xml (with its data file).
    #[arg(long, value_name = "FILE")]
    external_loads: Option<PathBuf>,
    /// Compare hip, knee and ankle moments over a gait cycle with Winter's normal gait table
    /// (e.g. data/reference/winter_normal.csv).
    #[arg(long, value_name = "FILE")]
    compare_winter: Option<PathBuf>,
    /// Side whose gait cycle is compared with Winter.
    #[arg(long, value_enum, default_value_t = SideArg::Right)]
    side: SideArg,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/id")]
    out: PathBuf,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
}

#[derive(Copy, Clone, Debug, ValueEnum)]
enum SideArg {
    Right,
    Left,
}

#[derive(Args, Debug)]
struct PathsArgs {
    #[command(flatten)]
    motion: MotionArgs,
    /// Output folder.
    #[arg(long, value_name = "DIR", default_value = "out/paths")]
    out: PathBuf,
    /// Points per joint-range sweep (2 to 100000).
    #[arg(long, default_value = "61", allow_negative_numbers = true)]
    sweep_points: SweepCount,
    /// Do not write plots.
    #[arg(long)]
    no_plots: bool,
}

/// Parses `argv` and runs the command.
pub fn run() -> Result<ExitCode> {
    let cli = Cli::parse();
    match cli.command {
        Command::Id(a) => id(a),
        Command::Paths(a) => paths(a),
        Command::Solve(a) => solve(a),
        Command::Compare(a) => compare::run(a),
        Command::Replay(a) => replay::replay(a),
        Command::Batch(a) => batch::run(a),
        Command::Emg(a) => emg::emg(a),
        Command::Muscle(a) => muscle::run(a),
        Command::Feedback(a) => feedback::feedback(a),
    }
}

fn motion_options(a: &MotionArgs) -> Result<pipeline::MotionSource> {
    let processing = match (a.lowpass, a.filter) {
        (None, _) => Processing::Unfiltered,
        (Some(hz), FilterKind::Butterworth) => Processing::Filtered(FilterSettings {
            cutoff_hz: hz,
            ..FilterSettings::default()
        }),
        (Some(hz), FilterKind::Opensim) => Processing::OpenSim(OpenSimSettings {
            cutoff_hz: Some(hz),
            time_range: None,
        }),
    };
    let mut mapping = ColumnMapping::default();
    for m in &a.map {
        let (coord, rest) = m.split_once('=').with_context(|| {
            format!("--map '{m}': expected COORD=COLUMN[:SIGN[:OFFSET[:UNIT]]]")
        })?;
        let parts: Vec<&str> = rest.split(':').collect();
        let mut map = ColumnMap {
            column: Some(parts[0].to_string()).filter(|c| !c.is_empty()),
            ..ColumnMap::default()
        };
        if let Some(s) = parts.get(1) {
            map.sign = s
                .parse()
                .with_context(|| format!("--map '{m}': sign '{s}' is not a number"))?;
        }
        if let Some(o) = parts.get(2) {
            map.offset = o.parse().with_context(|| {
                format!("--map '{m}': offset '{o}' is not a number (SI: rad or m)")
            })?;
        }
        if let Some(u) = parts.get(3) {
            map.unit = Some(match *u {
                "rad" => Unit::Rad,
                "deg" => Unit::Deg,
                "m" => Unit::M,
                "mm" => Unit::Mm,
                other => bail!("--map '{m}': unit '{other}' is not one of rad, deg, m, mm"),
            });
        }
        mapping.coordinates.insert(coord.to_string(), map);
    }
    let mut fixed = Vec::new();
    for f in &a.fix {
        let (c, v) = f
            .split_once('=')
            .with_context(|| format!("--fix '{f}': expected COORD=VALUE"))?;
        let v: f64 = v
            .parse()
            .with_context(|| format!("--fix '{f}': '{v}' is not a number (rad or m)"))?;
        let v =
            recruit::setup::check_value(v, false).map_err(|m| anyhow::anyhow!("--fix {c}: {m}"))?;
        fixed.push((c.to_string(), v));
    }
    Ok(pipeline::MotionSource {
        model: a.model.clone(),
        motion: a.motion.clone(),
        processing,
        mapping,
        fixed,
        in_degrees: a.in_degrees.then_some(true),
    })
}

fn print_warnings(warnings: &[String]) {
    for w in warnings {
        eprintln!("warning: {w}");
    }
}

fn print_files(files: &[PathBuf]) {
    for f in files {
        println!("wrote {}", f.display());
    }
}

fn id(a: IdArgs) -> Result<ExitCode> {
    let m = motion_options(&a.motion)?;
    let opts = pipeline::IdOptions {
        source: m,
        grf: a.grf.clone(),
        external_loads: a.external_loads.clone(),
    };
    let side = match a.side {
        SideArg::Right => Side::Right,
        SideArg::Left => Side::Left,
    };
    // Every input is read before anything is computed or written: a bad Winter table is an
    // error before the inverse dynamics, not after its tables.
    let winter = a
        .compare_winter
        .as_deref()
        .map(recruit::report::winter::read_winter_normal)
        .transpose()?;
    let ((result, cmp), files) = in_run_dir(&a.out, "recruit id", |dir| {
        let result = pipeline::run_inverse_dynamics(&opts)?;
        print_warnings(&result.warnings);
        let mut files = pipeline::write_id_outputs(&result, dir, !a.no_plots)?;
        let cmp = match &winter {
            Some(winter) => {
                let cmp = pipeline::compare_with_winter(&result, winter, side)?;
                files.extend(cmp.write(dir, &result.model.name, !a.no_plots)?);
                Some(cmp)
            }
            None => None,
        };
        Ok(((result, cmp), files))
    })?;
    println!(
        "inverse dynamics: {} frames, {} coordinates of model '{}'",
        result.motion.frames.frames(),
        result.model.nv(),
        result.model.name
    );
    if let Some(cmp) = &cmp {
        println!(
            "against Winter ({} gait cycle {:.3}-{:.3} s, {:.1} kg):",
            side.name(),
            cmp.cycle.0,
            cmp.cycle.1,
            cmp.mass
        );
        for j in &cmp.joints {
            println!(
                "  {:<16} Pearson r {:6.3}   RMS {:.3} N·m/kg",
                j.coordinate, j.pearson, j.rms
            );
        }
    }
    print_files(&files);
    Ok(ExitCode::SUCCESS)
}

fn paths(a: PathsArgs) -> Result<ExitCode> {
    let m = motion_options(&a.motion)?;
    let opts = pipeline::PathsOptions {
        source: m,
        sweep_points: a.sweep_points.get(),
    };
    let (result, files) = in_run_dir(&a.out, "recruit paths", |dir| {
        let result = pipeline::run_paths(&opts)?;
        print_warnings(&result.warnings);
        let files = pipeline::write_paths_outputs(&result, dir, !a.no_plots)?;
        Ok((result, files))
    })?;
    println!(
        "muscle geometry: {} muscles over {} frames; {} coordinates crossed",
        result.model.muscles.len(),
        result.motion.frames.frames(),
        result.crossed.len()
    );
    print_files(&files);
    Ok(ExitCode::SUCCESS)
}

fn solve(a: SolveArgs) -> Result<ExitCode> {
    let mut setup = recruit::setup::read_setup_with(&a.setup, &a.overrides.overrides()?)?;
    if let Some(c) = a.criterion {
        setup.criterion = c;
    }
    if let Some(n) = a.samples {
        setup.samples = Some(n.get());
    }
    let out = a.out.clone().unwrap_or_else(|| setup.output_dir.clone());
    let ((result, s), files) = in_run_dir(&out, "recruit solve", |dir| {
        let result = pipeline::run_solve(&setup)?;
        print_warnings(&result.warnings);
        let options = pipeline::SolveWriteOptions {
            plots: setup.plots && !a.no_plots,
            sto: setup.sto,
            plot_muscles: a.plot_muscles,
        };
        // The summary printed below is computed while the files are written.
        let (files, summary) = rayon::join(
            || pipeline::write_solve_outputs_with(&result, dir, &options),
            || result.summary(),
        );
        Ok(((result, summary), files?))
    })?;
    // One write to stdout for the whole report.
    use std::fmt::Write as _;
    let mut text = String::new();
    let _ = writeln!(
        text,
        "{}: {} samples {:.4}-{:.4} s, criterion {}, {} muscles + {} actuators",
        setup.name,
        s.samples,
        s.window.0,
        s.window.1,
        s.criterion,
        result.model.muscles.len(),
        result.model.actuators.len()
    );
    let _ = writeln!(
        text,
        "  solved {} / failed {} / overloaded {} frames; max residual {:.1e}; recruitment {:.0} µs per frame",
        s.frames_solved,
        s.frames_failed,
        s.frames_overloaded,
        s.max_equilibrium_residual,
        s.recruitment_us_per_frame
    );
    for m in &s.muscles {
        let _ = writeln!(
            text,
            "  {:<14} peak {:8.1} N  mean {:7.1} N  peak activity {:.3}",
            m.name, m.peak_force, m.mean_force, m.peak_activity
        );
    }
    for f in &files {
        let _ = writeln!(text, "wrote {}", f.display());
    }
    print!("{text}");
    if s.frames_solved == 0 {
        eprintln!(
            "error: no frame could be solved (exit status {EXIT_NOTHING_SOLVED}); the reasons are above and in summary.json"
        );
        return Ok(ExitCode::from(EXIT_NOTHING_SOLVED));
    }
    Ok(ExitCode::SUCCESS)
}
