//! Writing the comparison's files.

use super::*;

/// Units and definitions of `comparison.csv`.
pub const COMPARISON_CSV_NOTES: [&str; 2] = [
    "recruit compare: one row per run (setup x criterion) and muscle; forces N (tension along the path, passive part included), activities dimensionless",
    "peak = the value of largest magnitude over the solved frames, mean = over the solved frames; NaN: no solved frame (run infeasible or error, see comparison.md)",
];

/// Writes `comparison.csv`, `comparison.md` and, with `plots`, the figures of
/// [`Comparison::figures`] as PNG and SVG into `dir`. Returns the files written.
pub fn write_compare_outputs(
    c: &Comparison,
    dir: &Path,
    plots: bool,
) -> Result<Vec<PathBuf>, PipelineError> {
    create_dir(dir)?;
    let mut files = Vec::new();
    super::super::output::write_texts(
        dir,
        [
            ("comparison.csv", c.to_csv()),
            ("comparison.md", c.to_markdown()),
        ],
        &mut files,
    )?;
    let columns: Vec<String> = [
        "setup",
        "criterion",
        "muscle",
        "peak_force_N",
        "mean_force_N",
        "peak_activity",
        "mean_activity",
    ]
    .map(String::from)
    .to_vec();
    let csv = dir.join("comparison.csv");
    super::super::output::write_meta(&csv, &COMPARISON_CSV_NOTES, &columns, false)?;
    files.push(csv.with_extension("meta.json"));
    if plots {
        for (stem, fig, size) in c.figures() {
            save_figure(&fig, dir, &stem, size)?;
            files.push(dir.join(format!("{stem}.png")));
            files.push(dir.join(format!("{stem}.svg")));
        }
    }
    Ok(files)
}
