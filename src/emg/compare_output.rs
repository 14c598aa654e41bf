//! Writing a comparison: `emg_compare.csv` (one row per recruitment frame: the EMG-driven and
//! each criterion's force of every muscle), `emg_compare_summary.csv` (one row per muscle ×
//! criterion), one plot per muscle (`emg_compare_<muscle>.png/.svg`) and the `compare` entry
//! of `emg_summary.json`.

use super::compare::{Comparison, FactorSource};
use super::error::EmgError;
use crate::report::plot::{Figure, Panel, Series, render_png, render_svg};
use serde_json::json;
use std::io::Write;
use std::path::Path;

fn io(path: &Path, source: std::io::Error) -> EmgError {
    EmgError::Io {
        file: path.display().to_string(),
        source,
    }
}

/// The criterion as a column-name part: `minmax-strict` → `minmax_strict`.
fn criterion_key(c: &crate::recruit::Criterion) -> String {
    c.to_string()
        .replace([' ', '-', '='], "_")
        .replace("__", "_")
}

/// Where the factor came from, as the summary says it.
fn source_text(s: &FactorSource) -> String {
    match s {
        FactorSource::Calibration => "calibration".into(),
        FactorSource::Grid(c) => format!("grid argmin ({c})"),
        FactorSource::Uncalibrated => "[compare.factors] (uncalibrated)".into(),
    }
}

fn num(v: f64) -> String {
    if v.is_finite() {
        format!("{v}")
    } else {
        String::new()
    }
}

fn write_lines(path: &Path, lines: &[String]) -> Result<(), EmgError> {
    let mut w = std::io::BufWriter::new(std::fs::File::create(path).map_err(|e| io(path, e))?);
    for l in lines {
        writeln!(w, "{l}").map_err(|e| io(path, e))?;
    }
    w.flush().map_err(|e| io(path, e))
}

/// Writes the comparison's tables and (with `plots`) one figure per muscle into `dir`;
/// returns the file names.
pub fn write_comparison(dir: &Path, c: &Comparison, plots: bool) -> Result<Vec<String>, EmgError> {
    let keys: Vec<String> = c.criteria.iter().map(criterion_key).collect();
    let mut files = Vec::new();

    let mut header = vec!["time".to_string()];
    for m in &c.muscles {
        header.push(format!("{}_emg_N", m.muscle));
        header.extend(keys.iter().map(|k| format!("{}_{k}_N", m.muscle)));
    }
    let mut lines = vec![header.join(",")];
    for (k, t) in c.time.iter().enumerate() {
        let mut row = vec![format!("{t}")];
        for m in &c.muscles {
            row.push(num(m.emg_force[k]));
            row.extend(m.recruited.iter().map(|r| num(r[k])));
        }
        lines.push(row.join(","));
    }
    write_lines(&dir.join("emg_compare.csv"), &lines)?;
    files.push("emg_compare.csv".to_string());

    let mut lines = vec![
        "muscle,channel,factor,calibrated,factor_source,criterion,peak_emg_N,time_peak_emg_s,mean_emg_N,peak_recruited_N,time_peak_recruited_s,mean_recruited_N,rms_difference_N,pearson_r,frames"
            .to_string(),
    ];
    for m in &c.muscles {
        for (crit, s) in c.criteria.iter().zip(&m.stats) {
            lines.push(format!(
                "{},{},{},{},{},{},{},{},{},{},{},{},{},{},{}",
                m.muscle,
                m.channel,
                m.factor,
                m.calibrated(),
                source_text(&m.source),
                crit,
                num(s.peak_emg.0),
                num(s.peak_emg.1),
                num(s.mean_emg),
                num(s.peak_recruited.0),
                num(s.peak_recruited.1),
                num(s.mean_recruited),
                num(s.rms_difference),
                s.pearson_r.map_or(String::new(), num),
                s.frames
            ));
        }
    }
    write_lines(&dir.join("emg_compare_summary.csv"), &lines)?;
    files.push("emg_compare_summary.csv".to_string());

    if plots {
        const COLOURS: [(u8, u8, u8); 4] =
            [(213, 94, 0), (0, 114, 178), (204, 121, 167), (230, 159, 0)];
        for m in &c.muscles {
            let mut series = vec![
                Series::new("EMG-driven", c.time.clone(), m.emg_force.clone())
                    .colour((0, 158, 115)),
            ];
            for (i, (crit, r)) in c.criteria.iter().zip(&m.recruited).enumerate() {
                let rr = m.stats[i]
                    .pearson_r
                    .map_or("r n/a".into(), |r| format!("r = {r:.2}"));
                series.push(
                    Series::new(format!("{crit} ({rr})"), c.time.clone(), r.clone())
                        .colour(COLOURS[i % COLOURS.len()])
                        .dashed(),
                );
            }
            let title = format!(
                "{} (EMG {}, factor {}: {})",
                m.muscle,
                m.channel,
                (m.factor * 1e4).round() / 1e4,
                match &m.source {
                    FactorSource::Calibration => "calibrated".to_string(),
                    FactorSource::Grid(c) => format!("grid argmin, {c} cost"),
                    FactorSource::Uncalibrated => "uncalibrated, compare shape".to_string(),
                }
            );
            let panel = Panel {
                title: "EMG-driven vs recruited tendon force".into(),
                x_label: "time, s".into(),
                y_label: "force, N".into(),
                series,
                ..Default::default()
            };
            let fig = Figure::new(title, 1, 1, vec![panel]);
            let stem = format!("emg_compare_{}", m.muscle);
            render_png(&fig, dir.join(format!("{stem}.png")), (800, 480))?;
            render_svg(&fig, dir.join(format!("{stem}.svg")), (800, 480))?;
            files.push(format!("{stem}.png"));
            files.push(format!("{stem}.svg"));
        }
    }
    Ok(files)
}

/// The `compare` entry of `emg_summary.json`.
pub fn comparison_json(c: &Comparison) -> serde_json::Value {
    json!({
        "recruitment_setup": c.recruitment_setup.display().to_string(),
        "criteria": c.criteria.iter().map(|k| k.to_string()).collect::<Vec<_>>(),
        "frames": c.time.len(),
        "window_s": [c.time.first(), c.time.last()],
        "failed_frames": c.failed_frames,
        "solve_wall_s": c.solve_wall_s,
        "simulation_wall_s": c.simulation_wall_s,
        "muscles": c.muscles.iter().map(|m| json!({
            "muscle": m.muscle,
            "channel": m.channel,
            "factor": m.factor,
            "calibrated": m.calibrated(),
            "factor_source": source_text(&m.source),
            "criteria": c.criteria.iter().zip(&m.stats).map(|(k, s)| json!({
                "criterion": k.to_string(),
                "peak_emg_n": s.peak_emg.0, "time_peak_emg_s": s.peak_emg.1,
                "mean_emg_n": s.mean_emg,
                "peak_recruited_n": s.peak_recruited.0, "time_peak_recruited_s": s.peak_recruited.1,
                "mean_recruited_n": s.mean_recruited,
                "rms_difference_n": s.rms_difference,
                "pearson_r": s.pearson_r,
                "frames": s.frames,
            })).collect::<Vec<_>>(),
        })).collect::<Vec<_>>(),
    })
}
