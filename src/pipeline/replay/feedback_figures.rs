//! The feedback study's figures: joint angles of representative runs against the measured
//! motion, and the afferent rates of the run with every loop on.

use super::feedback_study::{FeedbackStudy, StudyRun};
use crate::report::{Figure, Panel, Series};

/// The grid's run of each afferent combination at the largest table scale (scale 1 by
/// default), and the run without feedback; completed runs only.
fn representative_runs(study: &FeedbackStudy) -> Vec<&StudyRun> {
    let top = study.options.scales.iter().copied().fold(0.0, f64::max);
    let mut out: Vec<&StudyRun> = Vec::new();
    for r in &study.runs {
        let wanted = if r.afferents == "none" {
            r.scale == 0.0 || study.options.scales.iter().all(|&s| s != 0.0)
        } else {
            r.scale == top
        };
        let done = matches!(&r.result, Ok(res) if !res.replay.times.is_empty());
        if wanted && done && !out.iter().any(|o| o.afferents == r.afferents) {
            out.push(r);
        }
    }
    out
}

fn label(r: &StudyRun) -> String {
    if r.afferents == "none" {
        "no feedback".into()
    } else {
        format!("{} ×{}", r.afferents, r.scale)
    }
}

/// `feedback_angles`: one panel per free coordinate, the measured angle and each
/// representative run's (degrees).
pub fn angle_figure(study: &FeedbackStudy) -> Option<Figure> {
    let runs = representative_runs(study);
    let first = runs.first()?.result.as_ref().ok()?;
    let panels = study
        .free_names
        .iter()
        .enumerate()
        .map(|(k, name)| {
            let mut series = vec![
                Series::new(
                    "measured",
                    first.replay.times.clone(),
                    (0..first.replay.times.len())
                        .map(|i| first.replay.q_ref[(i, k)].to_degrees())
                        .collect(),
                )
                .colour((0, 0, 0)),
            ];
            for r in &runs {
                let res = r.result.as_ref().expect("completed runs only");
                let mut s = Series::new(
                    label(r),
                    res.replay.times.clone(),
                    (0..res.replay.times.len())
                        .map(|i| res.replay.q[(i, k)].to_degrees())
                        .collect(),
                );
                if r.afferents != "none" {
                    s = s.dashed();
                }
                series.push(s);
            }
            Panel {
                title: name.clone(),
                x_label: "time, s".into(),
                y_label: "angle, °".into(),
                series,
                ..Panel::default()
            }
        })
        .collect::<Vec<_>>();
    let n = panels.len();
    Some(Figure::new(
        format!(
            "{}: muscle-driven replays, feedforward from N = {} samples",
            study.setup_name, study.options.samples
        ),
        n,
        1,
        panels,
    ))
}

/// `feedback_rates`: the afferent rates (imp/s) of the grid's run with the most loops at the
/// largest scale, one panel per afferent, one curve per muscle.
pub fn rate_figure(study: &FeedbackStudy) -> Option<Figure> {
    let top = study.options.scales.iter().copied().fold(0.0, f64::max);
    let run = study
        .runs
        .iter()
        .filter(|r| r.scale == top)
        .filter_map(|r| r.result.as_ref().ok().map(|res| (r, res)))
        .max_by_key(|(_, res)| res.channel_names.len())?;
    let (r, res) = run;
    if res.channel_names.is_empty() || res.replay.times.is_empty() {
        return None;
    }
    let mut kinds: Vec<String> = Vec::new();
    for c in &res.channel_names {
        let kind = c.rsplit(':').next().unwrap_or(c).to_string();
        if !kinds.contains(&kind) {
            kinds.push(kind);
        }
    }
    let panels = kinds
        .iter()
        .map(|kind| {
            let series = res
                .channel_names
                .iter()
                .enumerate()
                .filter(|(_, c)| c.rsplit(':').next() == Some(kind.as_str()))
                .map(|(j, c)| {
                    Series::new(
                        c.split(':').next().unwrap_or(c),
                        res.replay.times.clone(),
                        (0..res.replay.times.len())
                            .map(|i| res.rates[(i, j)])
                            .collect(),
                    )
                })
                .collect();
            Panel {
                title: format!("{kind} afferents"),
                x_label: "time, s".into(),
                y_label: "rate, imp/s".into(),
                series,
                ..Panel::default()
            }
        })
        .collect::<Vec<_>>();
    let n = panels.len();
    Some(Figure::new(
        format!("{}: afferent rates, {}", study.setup_name, label(r)),
        n,
        1,
        panels,
    ))
}
