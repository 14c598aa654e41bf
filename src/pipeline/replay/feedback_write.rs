//! Writing the feedback study: `feedback_summary.csv` (one row per run), per-run traces and
//! afferent rates under `runs/`, the written answer `feedback.md`, and the figures
//! `feedback_angles` and `feedback_rates` (PNG and SVG).

use super::feedback_study::{FeedbackStudy, StudyRun};
use super::write::io_err;
use super::*;
use crate::replay::ONE_DEGREE;

fn fmt_opt(v: Option<f64>) -> String {
    v.map(|x| format!("{x:.4}")).unwrap_or_default()
}

/// A run's result cells in `feedback.md`'s tables: max error (°), time to 1° (s), feedback
/// share, overloaded frames and status; only the status (the error) for a failed run.
fn result_cells(r: &StudyRun) -> [String; 5] {
    match &r.result {
        Ok(res) => [
            format!("{:.3}", res.replay.metrics.max.to_degrees()),
            fmt_opt(
                res.replay
                    .metrics
                    .time_to_1deg
                    .map(|t| t - res.replay.window.0),
            ),
            format!("{:.3}", res.feedback_share),
            res.overloaded_frames().to_string(),
            res.replay.status.describe(),
        ],
        Err(e) => [
            String::new(),
            String::new(),
            String::new(),
            String::new(),
            e.clone(),
        ],
    }
}

/// A Markdown table's header row and separator.
fn table_head(s: &mut String, columns: &[&str]) {
    let _ = writeln!(s, "| {} |", columns.join(" | "));
    let _ = writeln!(s, "|{}", "---|".repeat(columns.len()));
}

fn run_label(r: &StudyRun) -> String {
    format!("{}_x{}_{}_N{}", r.afferents, r.scale, r.delays, r.samples)
}

impl FeedbackStudy {
    /// Every run: the grid, the scan and bisection, the seed's sample counts (each once).
    pub fn all_runs(&self) -> Vec<&StudyRun> {
        let mut seen = std::collections::HashSet::new();
        self.runs
            .iter()
            .chain(&self.scan_runs)
            .chain(&self.seed_runs)
            .filter(|r| seen.insert(run_label(r)))
            .collect()
    }

    /// Columns of `feedback_summary.csv`.
    pub fn summary_columns(&self) -> Vec<String> {
        let mut c: Vec<String> = ["afferents", "scale", "delays", "samples"]
            .iter()
            .map(|s| s.to_string())
            .collect();
        for n in &self.free_names {
            c.push(format!("max_error_deg_{n}"));
        }
        for n in &self.free_names {
            c.push(format!("rms_error_deg_{n}"));
        }
        for s in [
            "time_to_1deg_s",
            "time_to_5deg_s",
            "feedback_share",
            "stable",
            "overloaded_frames",
            "status",
        ] {
            c.push(s.into());
        }
        c
    }

    /// Rows of `feedback_summary.csv` (degrees; times from the window start).
    pub fn summary_rows(&self) -> Vec<Vec<String>> {
        let nf = self.free_names.len();
        self.all_runs()
            .into_iter()
            .map(|r| {
                let mut row = vec![
                    r.afferents.clone(),
                    format!("{}", r.scale),
                    r.delays.clone(),
                    r.samples.to_string(),
                ];
                match &r.result {
                    Ok(res) => {
                        let m = &res.replay.metrics;
                        let t0 = res.replay.window.0;
                        row.extend(
                            m.max_per_coordinate
                                .iter()
                                .map(|v| format!("{:.6}", v.to_degrees())),
                        );
                        row.extend(
                            m.rms_per_coordinate
                                .iter()
                                .map(|v| format!("{:.6}", v.to_degrees())),
                        );
                        row.push(fmt_opt(m.time_to_1deg.map(|t| t - t0)));
                        row.push(fmt_opt(m.time_to_5deg.map(|t| t - t0)));
                        row.push(format!("{:.6}", res.feedback_share));
                        row.push(res.replay.status.completed().to_string());
                        row.push(res.overloaded_frames().to_string());
                        row.push(res.replay.status.describe());
                    }
                    Err(e) => {
                        row.extend(std::iter::repeat_n(String::new(), 2 * nf + 2));
                        row.push(String::new());
                        row.push("false".into());
                        row.push(String::new());
                        row.push(format!("failed: {e}"));
                    }
                }
                row
            })
            .collect()
    }

    /// The written answer.
    pub fn markdown(&self) -> String {
        let mut s = String::new();
        let o = &self.options;
        let _ = writeln!(s, "# Proprioceptive feedback on {}\n", self.setup_name);
        let _ = writeln!(
            s,
            "Muscle-driven replays (Virtual Muscles, rigid tendon) of the window, free coordinates {}; the feedforward inverted along the forces recruited at N = {} samples (cubic spline); homonymous reflex loops at a scale of the default gain table (Ia 0.01, II 0.005, Ib 0.002 f0.5 per imp/s above the rate along the reference), Geyer & Herr delays. {} runs in {:.1} s.\n",
            self.free_names.join(", "),
            o.samples,
            self.all_runs().len(),
            self.wall_s
        );
        let _ = writeln!(s, "## The grid\n");
        table_head(
            &mut s,
            &[
                "afferents",
                "scale",
                "delays",
                "max error (°)",
                "time to 1° (s)",
                "feedback share",
                "overloaded frames",
                "status",
            ],
        );
        for r in &self.runs {
            let [err, t1, share, ov, st] = result_cells(r);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {err} | {t1} | {share} | {ov} | {st} |",
                r.afferents, r.scale, r.delays
            );
        }
        let _ = writeln!(
            s,
            "\n## Log scan of the gain scale, then bisection of the first bracket\n"
        );
        table_head(
            &mut s,
            &[
                "afferents",
                "scan: scale → max error (°)",
                "first bracket (fails, holds 1°)",
            ],
        );
        for a in &self.answers {
            let scan: Vec<String> = a
                .scan
                .iter()
                .map(|(k, e)| {
                    if e.is_finite() {
                        format!("{k}→{:.2}", e.to_degrees())
                    } else {
                        format!("{k}→diverged")
                    }
                })
                .collect();
            let iv = a
                .interval
                .map(|(lo, hi)| format!("({lo:.4}, {hi:.4}]"))
                .unwrap_or_else(|| "none within 1°".into());
            let _ = writeln!(s, "| {} | {} | {iv} |", a.afferents, scan.join(", "));
        }
        let _ = writeln!(s, "\n## The answer\n");
        match self.answers.iter().find(|a| a.interval.is_some()) {
            Some(a) => {
                let (lo, hi) = a.interval.expect("found");
                let _ = writeln!(
                    s,
                    "The first combination (in the order {}) that keeps the swing within 1° is **{}**, with its smallest gain scale in ({lo:.4}, {hi:.4}] (at {hi:.4} it holds, at {lo:.4} it does not). Delayed feedback need not improve monotonically with the gain: this is the first bracket of the scan, not a threshold.",
                    o.afferents
                        .iter()
                        .map(|a| super::feedback_study::afferents_label(a))
                        .collect::<Vec<_>>()
                        .join(", "),
                    a.afferents
                );
            }
            None => {
                let _ = writeln!(
                    s,
                    "No combination keeps the swing within 1° at the scanned scales ({:?}).",
                    o.scan
                );
            }
        }
        let _ = writeln!(s, "\n## The seed's sample counts\n");
        table_head(
            &mut s,
            &[
                "N",
                "afferents",
                "scale",
                "max error (°)",
                "time to 1° (s)",
                "overloaded frames",
                "status",
            ],
        );
        for r in &self.seed_runs {
            let [err, t1, _, ov, st] = result_cells(r);
            let _ = writeln!(
                s,
                "| {} | {} | {} | {err} | {t1} | {ov} | {st} |",
                r.samples, r.afferents, r.scale
            );
        }
        let within = self
            .seed_runs
            .iter()
            .filter(|r| r.afferents == "none" && r.max_error() <= ONE_DEGREE)
            .count();
        let _ = writeln!(
            s,
            "\nWithout feedback {within} of {} sample counts stay within 1°.",
            o.seed_samples.len()
        );
        s
    }
}

/// Writes the study into `dir`: `feedback_summary.csv`, `feedback.md`, `runs/<run>.csv`
/// (time, per free coordinate the replayed and measured angle in degrees, per muscle force N,
/// target force N, input f0.5, then the afferent rates imp/s).
pub fn write_feedback_study(
    study: &FeedbackStudy,
    dir: &Path,
) -> Result<Vec<PathBuf>, PipelineError> {
    crate::pipeline::create_dir(dir)?;
    let mut files = Vec::new();
    let path = dir.join("feedback_summary.csv");
    {
        let mut w = csv::Writer::from_path(&path).map_err(|e| io_err(&path, e))?;
        w.write_record(study.summary_columns())
            .map_err(|e| io_err(&path, e))?;
        for row in study.summary_rows() {
            w.write_record(&row).map_err(|e| io_err(&path, e))?;
        }
        w.flush().map_err(|e| io_err(&path, e))?;
    }
    files.push(path);
    let md = dir.join("feedback.md");
    std::fs::write(&md, study.markdown()).map_err(|source| PipelineError::Io {
        path: md.display().to_string(),
        source,
    })?;
    files.push(md);
    let rdir = dir.join("runs");
    crate::pipeline::create_dir(&rdir)?;
    for r in study.all_runs() {
        let Ok(res) = &r.result else { continue };
        let p = rdir.join(format!("{}.csv", run_label(r)));
        let mut w = csv::Writer::from_path(&p).map_err(|e| io_err(&p, e))?;
        let mut head = vec!["time".to_string()];
        for n in &study.free_names {
            head.push(format!("{n}_deg"));
            head.push(format!("{n}_measured_deg"));
        }
        let nm = res.force.ncols();
        for name in study.muscle_names.iter().take(nm) {
            head.push(format!("{name}_force_N"));
            head.push(format!("{name}_target_force_N"));
            head.push(format!("{name}_input"));
        }
        for c in &res.channel_names {
            head.push(format!("rate_{c}"));
        }
        w.write_record(&head).map_err(|e| io_err(&p, e))?;
        for (i, t) in res.replay.times.iter().enumerate() {
            let mut row = vec![format!("{t:.6}")];
            for k in 0..study.free_names.len() {
                row.push(format!("{:.6}", res.replay.q[(i, k)].to_degrees()));
                row.push(format!("{:.6}", res.replay.q_ref[(i, k)].to_degrees()));
            }
            for m in 0..nm {
                row.push(format!("{:.6}", res.force[(i, m)]));
                row.push(format!("{:.6}", res.target_force[(i, m)]));
                row.push(format!("{:.6}", res.input[(i, m)]));
            }
            for c in 0..res.channel_names.len() {
                row.push(format!("{:.4}", res.rates[(i, c)]));
            }
            w.write_record(&row).map_err(|e| io_err(&p, e))?;
        }
        w.flush().map_err(|e| io_err(&p, e))?;
        files.push(p);
    }
    let mut figures = Vec::new();
    if let Some(f) = super::feedback_figures::angle_figure(study) {
        let h = 80 + 260 * f.panels.len() as u32;
        figures.push(("feedback_angles".to_string(), f, (1000, h)));
    }
    if let Some(f) = super::feedback_figures::rate_figure(study) {
        let h = 80 + 260 * f.panels.len() as u32;
        figures.push(("feedback_rates".to_string(), f, (1000, h)));
    }
    files.extend(crate::pipeline::save_figures(&figures, dir)?);
    Ok(files)
}
