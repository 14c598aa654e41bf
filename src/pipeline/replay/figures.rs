//! The sweep's figures: replayed vs measured angles, error against time (with the predicted
//! growth), error against the sample count.

use super::*;

impl SweepResult {
    pub(super) fn figures(&self) -> Vec<(String, Figure, (u32, u32))> {
        let mut out = Vec::new();
        let t0 = self.window.0;
        let rtol = self
            .runs
            .iter()
            .map(|r| r.spec.rtol)
            .fold(f64::INFINITY, f64::min);
        let first_crit = self.runs.first().map(|r| r.spec.criterion.clone());
        let first_deriv = self.runs.iter().map(|r| r.spec.derivatives).find(|d| {
            self.runs
                .iter()
                .any(|r| r.spec.derivatives == *d && r.spec.samples.is_some())
        });
        let chosen = |r: &&RunOutcome| {
            r.spec.rtol == rtol
                && r.spec.feedback == FeedbackMode::None
                && Some(&r.spec.criterion) == first_crit.as_ref()
                && (r.spec.samples.is_none() || Some(r.spec.derivatives) == first_deriv)
                && matches!(
                    r.spec.forces,
                    ForceMode::Continuous | ForceMode::Sampled(Interpolation::Linear)
                )
        };
        let picked: Vec<&RunOutcome> = self.runs.iter().filter(chosen).collect();
        let label = |r: &RunOutcome| match r.spec.samples {
            Some(n) => format!("N = {n}"),
            None => "continuous".into(),
        };
        // 1. Replayed vs measured angles.
        let mut panels = Vec::new();
        for (k, name) in self.free_names.iter().enumerate() {
            let mut series = vec![
                Series::new(
                    "measured",
                    self.measured.0.iter().map(|t| t - t0).collect(),
                    self.measured.1[k]
                        .iter()
                        .map(|v| self.in_unit(k, *v))
                        .collect(),
                )
                .colour((0, 0, 0)),
            ];
            for r in &picked {
                if let Ok(res) = &r.result {
                    series.push(Series::new(
                        label(r),
                        res.times.iter().map(|t| t - t0).collect(),
                        res.q
                            .column(k)
                            .iter()
                            .map(|v| self.in_unit(k, *v))
                            .collect(),
                    ));
                }
            }
            panels.push(Panel {
                title: name.clone(),
                x_label: "time from window start (s)".into(),
                y_label: if self.free_rotational[k] {
                    "angle (°)".into()
                } else {
                    "position (m)".into()
                },
                series,
                ..Panel::default()
            });
        }
        let nfree = panels.len().max(1);
        out.push((
            "replay_angles".into(),
            Figure::new(
                format!(
                    "{}: replayed (linear interpolation, rtol {rtol:e}, open loop) vs measured",
                    self.setup_name
                ),
                nfree,
                1,
                panels,
            ),
            (1000, 320 * nfree as u32),
        ));
        // 2. Error vs time, log axis, with the predicted e^{λt}.
        let mut series = Vec::new();
        for r in &picked {
            if let Ok(res) = &r.result {
                // Joint angles only: translations (m) are not mixed with rotations.
                let rotational: Vec<usize> = (0..res.q.ncols())
                    .filter(|&k| self.free_rotational[k])
                    .collect();
                if rotational.is_empty() {
                    continue;
                }
                let e: Vec<f64> = (0..res.times.len())
                    .map(|i| {
                        rotational
                            .iter()
                            .map(|&k| (res.q[(i, k)] - res.q_ref[(i, k)]).abs())
                            .fold(0.0, f64::max)
                            .to_degrees()
                    })
                    .collect();
                series.push(Series::new(
                    label(r),
                    res.times.iter().map(|t| t - t0).collect(),
                    e,
                ));
            }
        }
        let mut title = "max joint-angle error".to_string();
        if let Some(Ok(d)) = &self.diagnosis {
            let lambda = d.diagnosis.growth_exponent;
            let eps = d.diagnosis.epsilon;
            let t1 = self.window.1 - t0;
            let ts: Vec<f64> = (0..=100).map(|i| t1 * i as f64 / 100.0).collect();
            series.push(
                Series::new(
                    format!("ε·e^(λt), ε = {eps:.0e} rad, λ = {lambda:.2} 1/s"),
                    ts.clone(),
                    ts.iter()
                        .map(|t| (eps * (lambda * t).exp()).to_degrees())
                        .collect(),
                )
                .dashed()
                .colour((0, 0, 0)),
            );
            let _ = write!(title, " (diagnosis: {})", d.diagnosis.verdict.cause.name());
        }
        out.push((
            "replay_error_time".into(),
            Figure::new(
                format!("{}: {title}", self.setup_name),
                1,
                1,
                vec![Panel {
                    title: format!("linear interpolation, rtol {rtol:e}, open loop"),
                    x_label: "time from window start (s)".into(),
                    y_label: "max |error| over the free joint angles (°)".into(),
                    series,
                    log_y: true,
                    h_lines: vec![RefLine::new(1.0, "1°"), RefLine::new(5.0, "5°")],
                    ..Panel::default()
                }],
            ),
            (1000, 600),
        ));
        // 3. Error vs sample count per interpolation.
        let mut series = Vec::new();
        let mut h_lines = vec![RefLine::new(1.0, "1°")];
        for interp in Interpolation::ALL {
            let mut pts: Vec<(f64, f64)> = self
                .runs
                .iter()
                .filter(|r| {
                    r.spec.forces == ForceMode::Sampled(interp)
                        && r.spec.rtol == rtol
                        && r.spec.feedback == FeedbackMode::None
                        && Some(&r.spec.criterion) == first_crit.as_ref()
                        && Some(r.spec.derivatives) == first_deriv
                })
                .filter_map(|r| {
                    let res = r.result.as_ref().ok()?;
                    Some((r.spec.samples? as f64, self.saturated_error_deg(res)))
                })
                .collect();
            if pts.is_empty() {
                continue;
            }
            pts.sort_by(|a, b| a.0.total_cmp(&b.0));
            let mut s = Series::new(
                interp.name(),
                pts.iter().map(|p| p.0).collect(),
                pts.iter().map(|p| p.1).collect(),
            );
            s.style.markers = true;
            series.push(s);
        }
        if let Some(c) = picked
            .iter()
            .find(|r| r.spec.forces == ForceMode::Continuous)
            && let Ok(res) = &c.result
        {
            h_lines.push(RefLine::new(self.saturated_error_deg(res), "continuous"));
        }
        out.push((
            "replay_error_samples".into(),
            Figure::new(
                format!(
                    "{}: largest error over the window vs force samples",
                    self.setup_name
                ),
                1,
                1,
                vec![Panel {
                    title: format!("rtol {rtol:e}, open loop; 30° = diverged"),
                    x_label: "force samples N".into(),
                    y_label: "max |error| (°)".into(),
                    series,
                    log_y: true,
                    h_lines,
                    ..Panel::default()
                }],
            ),
            (900, 600),
        ));
        out
    }
}
