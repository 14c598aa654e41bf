//! Writing a solved setup: tables (CSV and `.sto`), `summary.json` and plots.

use super::PipelineError;
use super::output::{create_dir, save_figures, write_meta};
use super::solve::SolveResult;
use super::solve_plots::{MuscleQuantity, PlotMuscles, muscle_figures};
use super::table_text::{Cells, TableText};
use crate::report::{Figure, Panel, Series};
use nalgebra::DMatrix;
use serde::Serialize;
use std::path::{Path, PathBuf};

/// Peak and mean of one muscle or actuator over the trial.
#[derive(Clone, Debug, Serialize)]
pub struct Peak {
    /// Name.
    pub name: String,
    /// Largest value (N, N·m or activity).
    pub peak_force: f64,
    /// Mean value.
    pub mean_force: f64,
    /// Largest activity.
    pub peak_activity: f64,
    /// Mean activity.
    pub mean_activity: f64,
}

/// The content of `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct Summary {
    /// Setup file.
    pub setup: String,
    /// Setup description.
    pub description: String,
    /// Model name and file.
    pub model: String,
    /// Criterion, as a setup or `--criterion` accepts it (e.g. `polynomial power=3`).
    pub criterion: String,
    /// Scope of the overload fallback (`block` or `frame`, as `[recruitment] overload`).
    pub overload: String,
    /// Upper activity bound on.
    pub upper_bound: bool,
    /// Strength model (`constant`, `virtual-muscle` or `hill`, as `[recruitment] strength`).
    pub strength: String,
    /// Filter of the motion, as `[motion] filter` with its keys (e.g. `butterworth
    /// lowpass_hz=6 filter_order=4`).
    pub filter: String,
    /// How joint reactions are reported, as `[reactions]` states it: `on` (`child` or
    /// `parent`), `in` (`child`, `parent` or `ground`), `include_actuators`.
    pub reactions: ReactionsSummary,
    /// Analysis window, s.
    pub window: (f64, f64),
    /// Number of samples.
    pub samples: usize,
    /// Coordinates balanced.
    pub balanced_coordinates: Vec<String>,
    /// Per muscle.
    pub muscles: Vec<Peak>,
    /// Per actuator.
    pub actuators: Vec<Peak>,
    /// Frames solved / failed / overloaded.
    pub frames_solved: usize,
    /// Frames whose solve failed.
    pub frames_failed: usize,
    /// Frames solved without the upper bound.
    pub frames_overloaded: usize,
    /// Count of frames per solve status (`closed-form`, `fast-path`, `solved`,
    /// `almost-solved`).
    pub status_counts: Vec<(String, usize)>,
    /// The frames that could not be solved, each with its time and reason.
    pub frames_unsolved: Vec<UnsolvedFrame>,
    /// Interior-point iterations: mean and max per frame.
    pub iterations_mean: f64,
    /// Max iterations in a frame.
    pub iterations_max: u32,
    /// Largest ‖C x − τ‖∞ over solved frames.
    pub max_equilibrium_residual: f64,
    /// Largest Newton–Euler check residual (applied forces vs τ).
    pub max_newton_euler_residual: f64,
    /// Largest |τ| on the balanced coordinates.
    pub max_generalized_force: f64,
    /// Wall times, s.
    pub time_total_s: f64,
    /// Inverse dynamics, geometry and strength.
    pub time_geometry_s: f64,
    /// Recruitment.
    pub time_recruitment_s: f64,
    /// Joint reactions.
    pub time_reactions_s: f64,
    /// Recruitment time per frame, µs.
    pub recruitment_us_per_frame: f64,
    /// Warnings.
    pub warnings: Vec<String>,
}

/// `[reactions]` in `summary.json`.
#[derive(Clone, Debug, Serialize)]
pub struct ReactionsSummary {
    /// Body the reactions act on.
    pub on: String,
    /// Frame they are expressed in.
    #[serde(rename = "in")]
    pub expressed_in: String,
    /// Actuator and moving-path-point generalized forces included.
    pub include_actuators: bool,
}

/// A frame that could not be solved.
#[derive(Clone, Debug, Serialize)]
pub struct UnsolvedFrame {
    /// Frame index among the samples.
    pub frame: usize,
    /// Time, s.
    pub time: f64,
    /// Why (the solver's diagnosis and what to try).
    pub reason: String,
}

fn peaks(
    names: &[String],
    forces: &DMatrix<f64>,
    activities: Option<&DMatrix<f64>>,
    strengths: &[f64],
) -> Vec<Peak> {
    names
        .iter()
        .enumerate()
        .map(|(j, n)| {
            let col: Vec<f64> = forces
                .column(j)
                .iter()
                .copied()
                .filter(|v| v.is_finite())
                .collect();
            let act: Vec<f64> = match activities {
                Some(a) => a
                    .column(j)
                    .iter()
                    .copied()
                    .filter(|v| v.is_finite())
                    .collect(),
                None => col.iter().map(|v| v / strengths[j]).collect(),
            };
            let mean = |v: &[f64]| {
                if v.is_empty() {
                    f64::NAN
                } else {
                    v.iter().sum::<f64>() / v.len() as f64
                }
            };
            let peak = |v: &[f64]| {
                v.iter().fold(f64::NAN, |m, x| {
                    if m.is_nan() || x.abs() > m.abs() {
                        *x
                    } else {
                        m
                    }
                })
            };
            Peak {
                name: n.clone(),
                peak_force: peak(&col),
                mean_force: mean(&col),
                peak_activity: peak(&act),
                mean_activity: mean(&act),
            }
        })
        .collect()
}

impl SolveResult {
    /// The run's summary.
    pub fn summary(&self) -> Summary {
        let muscles: Vec<String> = self.model.muscles.iter().map(|m| m.name.clone()).collect();
        let actuators: Vec<String> = self
            .model
            .actuators
            .iter()
            .map(|a| a.name.clone())
            .collect();
        let opt: Vec<f64> = self
            .model
            .actuators
            .iter()
            .map(|a| a.optimal_force)
            .collect();
        let solved: Vec<_> = self.frames.iter().filter(|f| f.status.is_some()).collect();
        let mut counts: std::collections::BTreeMap<String, usize> = Default::default();
        for f in &solved {
            *counts
                .entry(f.status.map_or_else(String::new, |s| s.to_string()))
                .or_default() += 1;
        }
        let nf = self.frames.len().max(1);
        let max_tau = self
            .balanced
            .iter()
            .flat_map(|&c| {
                self.tau
                    .column(c)
                    .iter()
                    .map(|v| v.abs())
                    .collect::<Vec<_>>()
            })
            .fold(0.0, f64::max);
        Summary {
            setup: self.setup.path.display().to_string(),
            description: self.setup.description.clone(),
            model: format!("{} ({})", self.model.name, self.setup.model_file.display()),
            criterion: self.criterion().to_string(),
            overload: self.setup.overload.to_string(),
            upper_bound: self.setup.upper_bound,
            strength: self.setup.strength.to_string(),
            filter: self.setup.filter.to_string(),
            reactions: ReactionsSummary {
                on: self.setup.reactions.on.to_string(),
                expressed_in: self.setup.reactions.expressed_in.to_string(),
                include_actuators: self.setup.reactions.include_actuators,
            },
            window: (
                self.kinematics.time[0],
                self.kinematics.time[self.kinematics.frames() - 1],
            ),
            samples: self.kinematics.frames(),
            balanced_coordinates: self
                .balanced
                .iter()
                .map(|&c| self.model.coordinates[c].name.clone())
                .collect(),
            muscles: peaks(&muscles, &self.muscle_forces, Some(&self.activities), &[]),
            actuators: peaks(&actuators, &self.actuators, None, &opt),
            frames_solved: solved.len(),
            frames_failed: self.frames.len() - solved.len(),
            frames_overloaded: self.frames.iter().filter(|f| f.overloaded).count(),
            status_counts: counts.into_iter().collect(),
            frames_unsolved: self
                .frames
                .iter()
                .enumerate()
                .filter_map(|(k, f)| {
                    f.error.as_ref().map(|e| UnsolvedFrame {
                        frame: k,
                        time: self.kinematics.time[k],
                        reason: e.clone(),
                    })
                })
                .collect(),
            iterations_mean: solved.iter().map(|f| f.iterations as f64).sum::<f64>()
                / solved.len().max(1) as f64,
            iterations_max: solved.iter().map(|f| f.iterations).max().unwrap_or(0),
            max_equilibrium_residual: solved.iter().map(|f| f.residual).fold(0.0, f64::max),
            max_newton_euler_residual: self.newton_euler_residual,
            max_generalized_force: max_tau,
            time_total_s: self.timing[0],
            time_geometry_s: self.timing[1],
            time_recruitment_s: self.timing[2],
            time_reactions_s: self.timing[3],
            recruitment_us_per_frame: self.timing[2] / nf as f64 * 1e6,
            warnings: self.warnings.clone(),
        }
    }

    /// The criterion the run used.
    pub fn criterion(&self) -> crate::recruit::Criterion {
        self.criterion_used
    }

    /// The per-frame solver diagnostics as `recruitment.csv` holds them: column names
    /// (`max_activity`, `overloaded` (0 or 1), `objective`, `iterations`, `residual`,
    /// `solve_time_us`) and the table, frames × columns (NaN rows for unsolved frames).
    pub fn diagnostics(&self) -> (Vec<String>, DMatrix<f64>) {
        let names: Vec<String> = [
            "max_activity",
            "overloaded",
            "objective",
            "iterations",
            "residual",
            "solve_time_us",
        ]
        .iter()
        .map(|s| s.to_string())
        .collect();
        let table = DMatrix::from_fn(self.frames.len(), names.len(), |f, k| {
            let x = &self.frames[f];
            match k {
                0 => x.max_activity,
                1 => f64::from(u8::from(x.overloaded)),
                2 => x.objective,
                3 => f64::from(x.iterations),
                4 => x.residual,
                _ => x.solve_time * 1e6,
            }
        });
        (names, table)
    }
}

/// How [`write_solve_outputs_with`] writes a run.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub struct SolveWriteOptions {
    /// Write the figures (PNG and SVG). Default `true`.
    pub plots: bool,
    /// Write `.sto` copies of the tables. Default `true`.
    pub sto: bool,
    /// Which muscles the per-muscle figures show. Default all, paged.
    pub plot_muscles: PlotMuscles,
}

impl Default for SolveWriteOptions {
    fn default() -> Self {
        Self {
            plots: true,
            sto: true,
            plot_muscles: PlotMuscles::All,
        }
    }
}

/// [`write_solve_outputs_with`] with every muscle plotted.
pub fn write_solve_outputs(
    r: &SolveResult,
    dir: &Path,
    plots: bool,
    sto: bool,
) -> Result<Vec<PathBuf>, PipelineError> {
    write_solve_outputs_with(
        r,
        dir,
        &SolveWriteOptions {
            plots,
            sto,
            ..SolveWriteOptions::default()
        },
    )
}

/// Writes `muscle_forces.csv`, `activities.csv`, `actuators.csv`, `reactions.csv`,
/// `recruitment.csv` (per-frame solver diagnostics), `generalized_forces.csv` (each with its
/// `.meta.json`) and, with `sto`, `.sto` copies; `forces.sto` (muscles and actuators, as
/// OpenSim's Static Optimization force file); `summary.json`; and with `plots` the figures
/// `muscle_forces`, `activities` (paged: `_2`, `_3`, … beyond 18 muscles) and `reactions` as PNG
/// and SVG, rendered in parallel with the tables. Returns the files.
pub fn write_solve_outputs_with(
    r: &SolveResult,
    dir: &Path,
    options: &SolveWriteOptions,
) -> Result<Vec<PathBuf>, PipelineError> {
    create_dir(dir)?;
    let figures = if options.plots {
        solve_figures(r, options.plot_muscles)
    } else {
        Vec::new()
    };
    let (tables, pngs) = rayon::join(
        || write_solve_tables(r, dir, options.sto),
        || save_figures(&figures, dir),
    );
    let mut files = tables?;
    for png in pngs? {
        files.push(png.with_extension("svg"));
        files.push(png);
    }
    Ok(files)
}

/// The figures of a run: `(stem, figure, size)`.
pub fn solve_figures(r: &SolveResult, which: PlotMuscles) -> Vec<(String, Figure, (u32, u32))> {
    let time = &r.kinematics.time;
    let muscles: Vec<String> = r.model.muscles.iter().map(|m| m.name.clone()).collect();
    let overloaded: Vec<bool> = r.frames.iter().map(|f| f.overloaded).collect();
    let mut out = Vec::new();
    for (stem, m, q) in [
        ("muscle_forces", &r.muscle_forces, MuscleQuantity::Force),
        ("activities", &r.activities, MuscleQuantity::Activity),
    ] {
        out.extend(muscle_figures(
            &format!("{} — {}", r.setup.name, stem.replace('_', " ")),
            stem,
            &muscles,
            time,
            m,
            &r.muscle_forces,
            q,
            &overloaded,
            which,
        ));
    }
    let mags = r.reaction_magnitudes();
    let series: Vec<Series> = r
        .reaction_joints
        .iter()
        .enumerate()
        .filter(|(_, j)| r.model.joints[**j].parent != 0)
        .map(|(k, j)| {
            Series::new(
                r.model.joints[*j].name.clone(),
                time.clone(),
                mags.column(k).iter().copied().collect(),
            )
        })
        .collect();
    if !series.is_empty() {
        let fig = Figure::new(
            format!("{} — joint reaction forces", r.setup.name),
            1,
            1,
            vec![Panel {
                title: match r.setup.reactions.on {
                    crate::trial::ReactionBody::Child => {
                        "resultant joint reaction force (parent on child)".into()
                    }
                    crate::trial::ReactionBody::Parent => {
                        "resultant joint reaction force (child on parent)".into()
                    }
                },
                x_label: "time (s)".into(),
                y_label: "force (N)".into(),
                series,
                ..Default::default()
            }],
        );
        out.push(("reactions".to_string(), fig, (1000, 440)));
    }
    out
}

/// The tables and `summary.json` of a run. Each matrix is formatted once ([`Cells`]), for
/// its CSV, its `.sto` and `forces.sto`, in parallel, and the files are written in parallel;
/// the list of files (and the first error, if any) is in the order of the list below.
fn write_solve_tables(
    r: &SolveResult,
    dir: &Path,
    sto: bool,
) -> Result<Vec<PathBuf>, PipelineError> {
    use rayon::prelude::*;
    let time = &r.kinematics.time;
    let muscles: Vec<String> = r.model.muscles.iter().map(|m| m.name.clone()).collect();
    let acts: Vec<String> = r.model.actuators.iter().map(|a| a.name.clone()).collect();
    let coords: Vec<String> = r.model.coordinates.iter().map(|c| c.name.clone()).collect();
    let mut all = muscles.clone();
    all.extend(acts.iter().cloned());
    // With settings other than the defaults the reactions are written as OpenSim's
    // JointReaction writes them: per joint fx..mz then the point px, py, pz.
    let with_points = r.reaction_table_with_points();
    let (rn, reactions) = match &with_points {
        Some((names, m)) => (names.clone(), m),
        None => (r.reaction_names(), &r.reactions),
    };
    let reactions_description = r.setup.reactions.describe();
    let (diag_names, diag) = r.diagnostics();
    let criterion = format!(
        "criterion {}, setup {}",
        r.criterion(),
        r.setup.path.display()
    );
    // The matrices, formatted in parallel: muscle forces, activities, actuators, generalized
    // forces, reactions, diagnostics.
    let matrices = [
        &r.muscle_forces,
        &r.activities,
        &r.actuators,
        &r.tau,
        reactions,
        &diag,
    ];
    let (time_cells, cells) = rayon::join(
        || Cells::of_column(time),
        || {
            matrices
                .par_iter()
                .map(|m| Cells::of_matrix(m))
                .collect::<Vec<_>>()
        },
    );
    let table = |labels, parts: &[usize]| TableText {
        time: (time, &time_cells),
        labels,
        parts: parts.iter().map(|&k| (matrices[k], &cells[k])).collect(),
    };
    enum Job<'a> {
        /// CSV (and its `.meta.json` with these comments).
        Csv(TableText<'a>, Vec<&'a str>),
        /// `.sto` with this name.
        Sto(TableText<'a>, String),
        Summary,
    }
    // (file, what to write), in the order the files are listed.
    let mut jobs: Vec<(PathBuf, Job)> = Vec::new();
    let tables: [(&str, &[String], usize, Vec<&str>); 4] = [
        (
            "muscle_forces",
            &muscles,
            0,
            vec![
                "muscle tensions along their paths, N (active a*N plus any passive force)",
                &criterion,
            ],
        ),
        (
            "activities",
            &muscles,
            1,
            vec![
                "muscle activities a = (tension - passive) / strength (dimensionless; > 1 only in overloaded frames)",
                &criterion,
            ],
        ),
        (
            "actuators",
            &acts,
            2,
            vec![
                "recruited actuator outputs (reserves N m or N, residuals N or N m), OpenSim signs",
                &criterion,
            ],
        ),
        (
            "generalized_forces",
            &coords,
            3,
            vec!["inverse-dynamics generalized forces at the samples, N m or N, OpenSim signs"],
        ),
    ];
    for (stem, names, k, comments) in tables {
        jobs.push((
            dir.join(format!("{stem}.csv")),
            Job::Csv(table(names, &[k]), comments),
        ));
        if sto {
            jobs.push((
                dir.join(format!("{stem}.sto")),
                Job::Sto(table(names, &[k]), format!("recruit {stem}")),
            ));
        }
    }
    // One force file as OpenSim's Static Optimization writes it (`_StaticOptimization_force.sto`):
    // muscles then actuators, so JointReaction and AnalyzeTool read a recruit result directly.
    jobs.push((
        dir.join("forces.sto"),
        Job::Sto(table(&all, &[0, 2]), "Static Optimization (recruit)".into()),
    ));
    jobs.push((
        dir.join("reactions.csv"),
        Job::Csv(table(&rn, &[4]), vec![&reactions_description]),
    ));
    if sto {
        jobs.push((
            dir.join("reactions.sto"),
            Job::Sto(table(&rn, &[4]), "recruit reactions".into()),
        ));
    }
    jobs.push((
        dir.join("recruitment.csv"),
        Job::Csv(
            table(&diag_names, &[5]),
            vec![
                "per-frame solver diagnostics: residual = max |C x - tau| over balanced coordinates (N m or N); rows of frames that could not be solved hold not-a-number values (see summary.json frames_unsolved)",
            ],
        ),
    ));
    jobs.push((dir.join("summary.json"), Job::Summary));
    let done: Vec<Result<(), PipelineError>> = jobs
        .par_iter()
        .map(|(p, job)| match job {
            Job::Csv(t, comments) => {
                t.write_csv(p)?;
                if !comments.is_empty() {
                    write_meta(p, comments, t.labels, true)?;
                }
                Ok(())
            }
            Job::Sto(t, name) => t.write_sto(p, name),
            Job::Summary => {
                let json = serde_json::to_string_pretty(&r.summary())
                    .map_err(|e| PipelineError::Input(e.to_string()))?;
                std::fs::write(p, json).map_err(|source| PipelineError::Io {
                    path: p.display().to_string(),
                    source,
                })
            }
        })
        .collect();
    done.into_iter().collect::<Result<Vec<()>, _>>()?;
    Ok(jobs.into_iter().map(|(p, _)| p).collect())
}
