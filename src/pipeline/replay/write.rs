//! Writing the sweep's files.

use super::*;

pub(super) fn io_err(path: &Path, e: impl std::fmt::Display) -> PipelineError {
    PipelineError::Io {
        path: path.display().to_string(),
        source: std::io::Error::other(e.to_string()),
    }
}

/// Writes `replay_summary.csv`, `diagnosis.json`, `diagnosis.md`, one trajectory `.sto` per run
/// at the tightest tolerance (`trajectories/<label>.sto`, radians) and, with `plots`, the
/// figures (PNG + SVG). Returns the files written.
pub fn write_replay_outputs(
    result: &SweepResult,
    dir: &Path,
    plots: bool,
) -> Result<Vec<PathBuf>, PipelineError> {
    crate::pipeline::create_dir(dir)?;
    let mut files = Vec::new();
    let path = dir.join("replay_summary.csv");
    {
        let mut w = csv::Writer::from_path(&path).map_err(|e| io_err(&path, e))?;
        w.write_record(result.summary_columns())
            .map_err(|e| io_err(&path, e))?;
        for row in result.summary_rows() {
            w.write_record(&row).map_err(|e| io_err(&path, e))?;
        }
        w.flush().map_err(|e| io_err(&path, e))?;
    }
    files.push(path);
    crate::pipeline::output::write_texts(
        dir,
        [
            ("diagnosis.json", result.diagnosis_json()),
            ("diagnosis.md", result.diagnosis_markdown()),
        ],
        &mut files,
    )?;
    let rtol = result
        .runs
        .iter()
        .map(|r| r.spec.rtol)
        .fold(f64::INFINITY, f64::min);
    let tdir = dir.join("trajectories");
    crate::pipeline::create_dir(&tdir)?;
    for r in &result.runs {
        if r.spec.rtol != rtol {
            continue;
        }
        if let Ok(res) = &r.result {
            let p = tdir.join(format!("{}.sto", r.spec.label()));
            crate::motion::write_table(&p, &res.to_table(&r.spec.label()))?;
            files.push(p);
        }
    }
    if plots {
        for (stem, fig, size) in result.figures() {
            crate::pipeline::save_figure(&fig, dir, &stem, size)?;
            files.push(dir.join(format!("{stem}.png")));
            files.push(dir.join(format!("{stem}.svg")));
        }
    }
    Ok(files)
}
