//! The comparison's figures.

use super::*;

impl Comparison {
    /// The comparison's figures: (a) muscle forces with setups overlaid, one figure per
    /// criterion, when there are several setups; (b) criteria overlaid, one figure per setup,
    /// when there are several criteria; (c) activities against normative EMG on-sets, one
    /// figure per setup with a gait-phase window. Returns `(file stem, figure, size)`.
    pub fn figures(&self) -> Vec<(String, Figure, (u32, u32))> {
        let mut out = Vec::new();
        let grid = |n: usize| {
            let cols = if n > 4 { 3 } else { n.clamp(1, 2) };
            (n.div_ceil(cols), cols)
        };
        let same_phase = self
            .setups
            .iter()
            .all(|cs| cs.phase == self.setups[0].phase);
        // Panels are narrow: the axis says "% of right swing", the figure title carries the
        // phase's definition ("toe-off → heel strike").
        let x_label = |phase: &str| format!("% of {}", phase.split(" (").next().unwrap_or(phase));
        let phase_note = |phase: &str| match phase.split_once(" (") {
            Some((name, def)) => format!("; {name}: {}", def.trim_end_matches(')')),
            None => String::new(),
        };
        let muscles = self.muscles();
        let force_series = |r: &CompareRun, m: &str, label: String, rgb| -> Option<Series> {
            let res = r.result.as_ref()?;
            let i = res.model.muscles.iter().position(|x| x.name == m)?;
            Some(
                Series::new(
                    label,
                    r.percent(self.setups[r.setup].window),
                    res.muscle_forces.column(i).iter().copied().collect(),
                )
                .colour(rgb),
            )
        };
        // A figure of force panels, one per muscle, each overlaying `series_of(muscle)`.
        let force_figure = |stem: String,
                            title: String,
                            muscles: &[String],
                            x_label: String,
                            series_of: &dyn Fn(&str) -> Vec<Series>| {
            let panels: Vec<Panel> = muscles
                .iter()
                .map(|m| Panel {
                    title: m.clone(),
                    x_label: x_label.clone(),
                    y_label: "force (N)".into(),
                    series: series_of(m),
                    ..Default::default()
                })
                .map(note_unrecruited)
                .collect();
            let (rows, cols) = grid(panels.len());
            (
                stem,
                Figure::new(title, rows, cols, panels),
                (440 * cols as u32, 300 * rows as u32 + 40),
            )
        };
        // (a) setups overlaid.
        if self.setups.len() > 1 {
            for crit in self.criteria() {
                let runs: Vec<&CompareRun> = self
                    .runs
                    .iter()
                    .filter(|r| r.criterion.label == crit)
                    .collect();
                if runs.len() < 2 {
                    continue;
                }
                let xl = if same_phase {
                    x_label(&self.setups[0].phase)
                } else {
                    "% of each setup's window".into()
                };
                out.push(force_figure(
                    format!("forces_by_setup_{}", file_stem(&crit)),
                    format!(
                        "Muscle forces by setup, criterion {crit}{}",
                        if same_phase {
                            phase_note(&self.setups[0].phase)
                        } else {
                            String::new()
                        }
                    ),
                    &muscles,
                    xl,
                    &|m| {
                        runs.iter()
                            .filter_map(|r| {
                                force_series(
                                    r,
                                    m,
                                    self.setups[r.setup].name.clone(),
                                    PALETTE[r.setup % PALETTE.len()],
                                )
                            })
                            .collect()
                    },
                ));
            }
        }
        let criteria = self.criteria();
        for (k, cs) in self.setups.iter().enumerate() {
            let runs: Vec<&CompareRun> = self.runs.iter().filter(|r| r.setup == k).collect();
            let own: Vec<String> = runs
                .iter()
                .filter_map(|r| r.result.as_ref())
                .next()
                .map(|r| r.model.muscles.iter().map(|m| m.name.clone()).collect())
                .unwrap_or_default();
            let colour_of = |r: &CompareRun| {
                let c = criteria
                    .iter()
                    .position(|c| c == &r.criterion.label)
                    .unwrap_or(0);
                PALETTE[c % PALETTE.len()]
            };
            // (b) criteria overlaid.
            if runs.len() > 1 && !own.is_empty() {
                out.push(force_figure(
                    format!("forces_{}", file_stem(&cs.name)),
                    format!(
                        "{}: muscle forces by criterion{}",
                        cs.name,
                        phase_note(&cs.phase)
                    ),
                    &own,
                    x_label(&cs.phase),
                    &|m| {
                        runs.iter()
                            .filter_map(|r| {
                                force_series(r, m, r.criterion.label.clone(), colour_of(r))
                            })
                            .collect()
                    },
                ));
            }
            // (c) activity against normative EMG.
            let (Some(table), Some(gw)) = (&self.emg, cs.gait_window) else {
                continue;
            };
            let emg_muscles: Vec<(String, String)> = own
                .iter()
                .filter_map(|m| table.lookup(m).map(|e| (m.clone(), e)))
                .collect();
            if emg_muscles.is_empty() {
                continue;
            }
            let panels: Vec<Panel> = emg_muscles
                .iter()
                .map(|(m, e)| {
                    let mut series = Vec::new();
                    for r in &runs {
                        let Some(res) = &r.result else { continue };
                        let Some(i) = res.model.muscles.iter().position(|x| &x.name == m) else {
                            continue;
                        };
                        let j = r
                            .emg
                            .iter()
                            .find(|t| &t.muscle == m)
                            .map_or(f64::NAN, |t| t.overlap.jaccard);
                        let label = if j.is_finite() {
                            format!("{}: J {:.0} %", r.criterion.label, j * 100.0)
                        } else {
                            format!("{}: J n/a", r.criterion.label)
                        };
                        series.push(
                            Series::new(
                                label,
                                r.percent(cs.window),
                                res.activities.column(i).iter().copied().collect(),
                            )
                            .colour(colour_of(r)),
                        );
                    }
                    let mut bands: Vec<Band> = gw
                        .map_intervals(&table.on_set(e, false))
                        .into_iter()
                        .map(|(x0, x1)| Band {
                            label: "EMG on (Perry)".into(),
                            x0,
                            x1,
                            row: 0,
                        })
                        .collect();
                    bands.extend(gw.map_intervals(&table.on_set(e, true)).into_iter().map(
                        |(x0, x1)| Band {
                            label: "EMG on, alternative pattern".into(),
                            x0,
                            x1,
                            row: 1,
                        },
                    ));
                    // An empty strip still shows where EMG is off: an invisible zero-width band
                    // is not drawable, so state it in the title instead.
                    let title = if bands.iter().all(|b| b.row != 0) {
                        format!("{m} (EMG off in this window)")
                    } else {
                        m.clone()
                    };
                    Panel {
                        title,
                        x_label: x_label(&cs.phase),
                        y_label: "activity".into(),
                        series,
                        bands,
                        h_lines: vec![RefLine::new(
                            self.on_threshold,
                            format!("on: a > {}", self.on_threshold),
                        )],
                        v_lines: match gw {
                            GaitWindow::Cycle { toe_off_percent } => {
                                vec![RefLine::new(toe_off_percent, "toe-off")]
                            }
                            _ => Vec::new(),
                        },
                        ..Default::default()
                    }
                })
                .collect();
            let (rows, cols) = grid(panels.len());
            out.push((
                format!("emg_{}", file_stem(&cs.name)),
                Figure::new(
                    format!(
                        "{}: activity against normative EMG timing (bars below the curves){}",
                        cs.name,
                        phase_note(&cs.phase)
                    ),
                    rows,
                    cols,
                    panels,
                ),
                (440 * cols as u32, 320 * rows as u32 + 40),
            ));
        }
        out
    }
}
