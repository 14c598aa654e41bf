//! Writing a run: `emg_grid_<cost>.csv` (one row per combination), a cost image per cost
//! (`emg_cost_<cost>.png/.svg`), the best curves against the target (`emg_best_curves.png/.svg`),
//! the calibration's curves (`emg_calibration.png/.svg`), the comparison with the recruitment
//! (`--compare`, [`super::compare_output`]) and `emg_summary.json`, all directly in the output
//! folder.

use super::compare_output::{comparison_json, write_comparison};
use super::cost::Cost;
use super::error::EmgError;
use super::heatmap::{HeatMap, render_heatmap};
use super::pipeline::{EmgRun, Prepared};
use super::setup::EmgSetup;
use super::tables::Target;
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

/// Writes every output of `run` into `dir` (created if needed); returns the file names.
pub fn write_outputs(
    dir: &Path,
    setup: &EmgSetup,
    prepared: &Prepared,
    run: &EmgRun,
    model_description: &str,
    plots: bool,
) -> Result<Vec<String>, EmgError> {
    std::fs::create_dir_all(dir).map_err(|e| io(dir, e))?;
    let mut files = Vec::new();
    let g = &run.grid;
    let [a0, a1] = &g.axes;
    let unit = prepared.main.target.unit();
    for cost in Cost::ALL {
        let c = cost.number() - 1;
        let name = format!("emg_grid_{}.csv", cost.name());
        let path = dir.join(&name);
        let mut w =
            std::io::BufWriter::new(std::fs::File::create(&path).map_err(|e| io(&path, e))?);
        writeln!(w, "{},{},{}", a0.name, a1.name, cost.name()).map_err(|e| io(&path, e))?;
        for i in 0..a0.count {
            for j in 0..a1.count {
                writeln!(
                    w,
                    "{},{},{}",
                    fmt_factor(a0.value(i)),
                    fmt_factor(a1.value(j)),
                    g.costs[i * a1.count + j][c]
                )
                .map_err(|e| io(&path, e))?;
            }
        }
        w.flush().map_err(|e| io(&path, e))?;
        files.push(name);
        if plots {
            let map = HeatMap {
                title: format!(
                    "({}) {} cost, min at {} = {}, {} = {}",
                    cost.number(),
                    cost.name(),
                    a0.name,
                    fmt_factor(g.best_factors(cost)[0]),
                    a1.name,
                    fmt_factor(g.best_factors(cost)[1])
                ),
                x_label: format!("{} factor ({})", a1.name, a1.muscles.join(" + ")),
                y_label: format!("{} factor ({})", a0.name, a0.muscles.join(" + ")),
                x: (0..a1.count).map(|j| a1.value(j)).collect(),
                y: (0..a0.count).map(|i| a0.value(i)).collect(),
                values: g.costs.iter().map(|k| cost.objective(k[c])).collect(),
                mark: g.argmin[c],
                value_label: if cost == Cost::Mean {
                    format!("|mean e|, {unit}")
                } else {
                    cost.unit(unit)
                },
            };
            let stem = format!("emg_cost_{}", cost.name());
            render_heatmap(
                &map,
                &dir.join(format!("{stem}.png")),
                &dir.join(format!("{stem}.svg")),
                (1000, 420),
            )?;
            files.push(format!("{stem}.png"));
            files.push(format!("{stem}.svg"));
        }
    }
    if plots {
        let t = &prepared.main.target.time;
        let panels: Vec<Panel> = Cost::ALL
            .iter()
            .map(|&cost| {
                let c = cost.number() - 1;
                let f = g.best_factors(cost);
                Panel {
                    title: format!(
                        "({}) {}: {} = {}, {} = {}",
                        cost.number(),
                        cost.name(),
                        a0.name,
                        fmt_factor(f[0]),
                        a1.name,
                        fmt_factor(f[1])
                    ),
                    x_label: "time, s".into(),
                    y_label: unit.to_string(),
                    series: vec![
                        target_series(&prepared.main.target).colour((0, 114, 178)),
                        Series::new("predicted", t.clone(), g.best_curves[c].clone())
                            .colour((0, 158, 115)),
                        Series::new(a0.name.clone(), t.clone(), g.best_parts[c][0].clone())
                            .colour((213, 94, 0))
                            .dashed(),
                        Series::new(a1.name.clone(), t.clone(), g.best_parts[c][1].clone())
                            .colour((204, 121, 167))
                            .dashed(),
                    ],
                    ..Default::default()
                }
            })
            .collect();
        let fig = Figure::new(
            format!("{}: best predicted curve per cost function", setup.name),
            3,
            2,
            panels,
        );
        render_png(&fig, dir.join("emg_best_curves.png"), (1200, 1100))?;
        render_svg(&fig, dir.join("emg_best_curves.svg"), (1200, 1100))?;
        files.push("emg_best_curves.png".into());
        files.push("emg_best_curves.svg".into());
        if let Some(cal) = &run.calibration {
            let mut panels = vec![Panel {
                title: format!(
                    "calibration window {:.2}–{:.2} s (R² = {:.3})",
                    prepared.main.window.0, prepared.main.window.1, cal.result.fit.r2
                ),
                x_label: "time, s".into(),
                y_label: unit.to_string(),
                series: vec![
                    target_series(&prepared.main.target),
                    Series::new("calibrated", t.clone(), cal.result.curve.clone()),
                ],
                ..Default::default()
            }];
            if let (Some((curve, fit)), Some(h)) = (&cal.holdout, &prepared.holdout) {
                panels.push(Panel {
                    title: format!(
                        "held out {:.2}–{:.2} s (R² = {:.3}, NRMSE = {:.3})",
                        h.window.0, h.window.1, fit.r2, fit.nrmse
                    ),
                    x_label: "time, s".into(),
                    y_label: unit.to_string(),
                    series: vec![
                        target_series(&h.target),
                        Series::new("calibrated", h.target.time.clone(), curve.clone()),
                    ],
                    ..Default::default()
                });
            }
            let n = panels.len();
            let fig = Figure::new(format!("{}: calibration", setup.name), 1, n, panels);
            render_png(&fig, dir.join("emg_calibration.png"), (600 * n as u32, 420))?;
            render_svg(&fig, dir.join("emg_calibration.svg"), (600 * n as u32, 420))?;
            files.push("emg_calibration.png".into());
            files.push("emg_calibration.svg".into());
        }
    }
    if let Some(c) = &run.comparison {
        files.extend(write_comparison(dir, c, plots)?);
    }
    let summary = summary_json(setup, prepared, run, model_description);
    let path = dir.join("emg_summary.json");
    std::fs::write(
        &path,
        serde_json::to_string_pretty(&summary).unwrap() + "\n",
    )
    .map_err(|e| io(&path, e))?;
    files.push("emg_summary.json".into());
    Ok(files)
}

/// The target's curve as a plot series labelled `target`.
fn target_series(target: &Target) -> Series {
    Series::new("target", target.time.clone(), target.cost.values.clone())
}

/// Factor values printed on the 0.1 lattice without round-off noise.
fn fmt_factor(v: f64) -> String {
    let r = (v * 1e9).round() / 1e9;
    format!("{r}")
}

fn summary_json(
    setup: &EmgSetup,
    prepared: &Prepared,
    run: &EmgRun,
    model_description: &str,
) -> serde_json::Value {
    let g = &run.grid;
    let costs: Vec<serde_json::Value> = Cost::ALL
        .iter()
        .map(|&c| {
            let f = g.best_factors(c);
            json!({
                "number": c.number(),
                "name": c.name(),
                "argmin": { g.axes[0].name.clone(): f[0], g.axes[1].name.clone(): f[1] },
                "cost": g.best_value(c),
                "combinations_within_1_percent": g.near_minimum(c, 0.01),
                "combinations_within_10_percent": g.near_minimum(c, 0.10),
            })
        })
        .collect();
    let calibration = run.calibration.as_ref().map(|cal| {
        let r = &cal.result;
        json!({
            "measure": format!("{:?}", setup.calibration.measure),
            "parameters": r.names.iter().zip(&r.values).map(|(n, v)| json!({"name": n, "value": v})).collect::<Vec<_>>(),
            "objective": r.objective,
            "curves": r.curves,
            "simulations": r.simulations,
            "converged": r.converged,
            "wall_s": cal.wall_s,
            "calibration_window": { "r2": r.fit.r2, "nrmse": r.fit.nrmse, "rmse": r.fit.rmse,
                "costs": Cost::ALL.iter().map(|c| (c.name().to_string(), json!(r.fit.costs[c.number()-1]))).collect::<serde_json::Map<_,_>>() },
            "holdout": cal.holdout.as_ref().zip(prepared.holdout.as_ref()).map(|((_, h), w)| json!({
                "window_s": [w.window.0, w.window.1],
                "coordinate": setup.coordinate,
                "r2": h.r2, "nrmse": h.nrmse, "rmse": h.rmse,
                "costs": Cost::ALL.iter().map(|c| (c.name().to_string(), json!(h.costs[c.number()-1]))).collect::<serde_json::Map<_,_>>(),
            })),
        })
    });
    json!({
        "setup": setup.path.display().to_string(),
        "description": setup.description,
        "muscle_model": model_description,
        "neural": format!("{:?}", setup.neural),
        "target": {
            "kind": setup.target_kind,
            "unit": prepared.main.target.unit(),
            "coordinate": setup.coordinate,
            "reference_muscle": setup.reference_muscle,
            "generalized_forces": setup.generalized_forces.display().to_string(),
        },
        "window_s": [setup.window.0, setup.window.1],
        "rate_hz": setup.costs.rate_hz,
        "samples": prepared.main.target.time.len(),
        "band": setup.costs.band_n,
        "area_window_s": setup.costs.window_s,
        "emg": {
            "file": setup.emg_file.display().to_string(),
            "stage": setup.processing.stage,
            "delay_s": setup.processing.delay_s,
            "warnings": prepared.emg.warnings,
        },
        "grid": {
            "axes": g.axes,
            "curves": g.curves,
            "muscle_simulations": g.simulations,
            "wall_s": run.grid_wall_s,
            "threads": rayon::current_num_threads(),
            "costs": costs,
        },
        "calibration": calibration,
        "compare": run.comparison.as_ref().map(comparison_json),
    })
}
