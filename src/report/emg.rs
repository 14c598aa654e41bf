//! Normative EMG on/off timing in walking and its comparison with predicted muscle activity.
//!
//! The table is J. Perry's (*Gait Analysis*, 1992) as tabulated in opensim-core's
//! `get_emgTimingFromPerry.m` (`data/reference/perry_emg_timing.csv`, embedded here as
//! [`EmgTiming::perry`]): per source muscle one or more on–off intervals in percent of the gait
//! cycle from initial contact, **toe-off at 60 %**, each row tagged with the lumped muscle of
//! the seed and Gait10dof18musc models it belongs to (`soleus`, `gastroc`, `tib_ant`, `vasti`,
//! `hamstrings`, `rect_fem`, `bifemsh`, `glut_max`, `iliopsoas`) and whether it is an
//! alternative pattern.
//!
//! **Mapping onto an analysed window** ([`GaitWindow::from_perry`]): stance percentages 0–60
//! map linearly onto the window's own heel strike → toe-off, swing percentages 60–100 onto its
//! toe-off → next heel strike. A whole-cycle window with its own toe-off at τ % maps x ≤ 60 to
//! x·τ/60 and x > 60 to τ + (x − 60)·(100 − τ)/40; a swing window (toe-off → heel strike) is
//! Perry's 60–100 % stretched over 0–100 % of the window (stance parts of intervals dropped); a
//! stance window is Perry's 0–60 % over 0–100 %. Every comparison is in percent of the analysed
//! window.
//!
//! **On-sets and overlap** ([`compare_timing`]): the EMG on-set of a model muscle is the union of
//! its source muscles' primary intervals (alternative patterns are drawn but not scored). The
//! predicted on-set is where the activity, linearly interpolated between samples, exceeds a
//! threshold (an absolute activity, default [`DEFAULT_ON_THRESHOLD`] = 0.02). Over the part D of
//! the window where the activity is known (segments between two solved samples), the Jaccard
//! overlap is J = |P ∩ E ∩ D| / |(P ∪ E) ∩ D| (undefined when neither is on anywhere in D), and
//! the agreement is the share of D where predicted and EMG on/off states are equal.

use std::path::Path;

/// Perry's toe-off, percent of the gait cycle.
pub const PERRY_TOE_OFF_PERCENT: f64 = 60.0;

/// Default activity above which a muscle counts as "on": 0.02 (2 % of its strength). An absolute
/// threshold, so that solver round-off on a muscle that is never recruited (activities of 1e-9)
/// and OpenSim's `min_control` floor of 0.01 both count as off.
pub const DEFAULT_ON_THRESHOLD: f64 = 0.02;

/// A set of intervals `(start, end)`, sorted and disjoint when produced by [`union`].
pub type Intervals = Vec<(f64, f64)>;

/// The shipped table, `data/reference/perry_emg_timing.csv`.
const PERRY_CSV: &str = include_str!("../../data/reference/perry_emg_timing.csv");

/// One on–off interval of one source muscle.
#[derive(Clone, Debug, PartialEq)]
pub struct EmgInterval {
    /// The muscle as the source names it (e.g. `vastus_medialis`).
    pub source_muscle: String,
    /// The lumped model muscle it belongs to, without side suffix (e.g. `vasti`).
    pub model_muscle: String,
    /// Onset, percent of the gait cycle from initial contact.
    pub on_percent: f64,
    /// Offset, percent of the gait cycle (≥ onset).
    pub off_percent: f64,
    /// Part of an alternative pattern (not scored).
    pub alternate: bool,
}

/// A normative EMG timing table.
#[derive(Clone, Debug, PartialEq)]
pub struct EmgTiming {
    /// Where the table came from (file name), for reports.
    pub source: String,
    /// All intervals, in file order.
    pub intervals: Vec<EmgInterval>,
}

/// Errors reading an EMG timing table.
pub type EmgError = super::TableError;

impl EmgTiming {
    /// Perry's table as shipped in `data/reference/perry_emg_timing.csv` (embedded at build
    /// time, so it is available wherever the program runs).
    pub fn perry() -> Self {
        // The embedded file is checked by this module's tests.
        Self::parse(PERRY_CSV, "data/reference/perry_emg_timing.csv").unwrap_or(Self {
            source: "data/reference/perry_emg_timing.csv (unreadable)".into(),
            intervals: Vec::new(),
        })
    }

    /// Reads a table with header `source_muscle,model_muscle,on_percent,off_percent,alternate`
    /// (`#` lines are comments; `alternate` is `yes` or `no`; percentages in 0–100 with
    /// onset ≤ offset).
    pub fn read(path: &Path) -> Result<Self, EmgError> {
        let text = crate::io::read_input_text(path).map_err(|source| EmgError::Io {
            what: "EMG timing table",
            path: path.display().to_string(),
            source,
        })?;
        Self::parse(&text, &path.display().to_string())
    }

    /// Parses the text of a table (see [`EmgTiming::read`]); `source` names it in errors.
    pub fn parse(text: &str, source: &str) -> Result<Self, EmgError> {
        let err = |line: usize, message: String| EmgError::Parse {
            path: source.to_string(),
            line,
            message,
        };
        let mut header_seen = false;
        let mut intervals = Vec::new();
        for (k, raw) in text.lines().enumerate() {
            let line = k + 1;
            let l = raw.trim();
            if l.is_empty() || l.starts_with('#') {
                continue;
            }
            let cells: Vec<&str> = l.split(',').map(str::trim).collect();
            if !header_seen {
                let expected = [
                    "source_muscle",
                    "model_muscle",
                    "on_percent",
                    "off_percent",
                    "alternate",
                ];
                if cells != expected {
                    return Err(err(
                        line,
                        format!("header is '{l}'; expected '{}'", expected.join(",")),
                    ));
                }
                header_seen = true;
                continue;
            }
            if cells.len() != 5 {
                return Err(err(
                    line,
                    format!(
                        "{} cells; expected 5 (source_muscle,model_muscle,on_percent,off_percent,alternate)",
                        cells.len()
                    ),
                ));
            }
            let pct = |s: &str, name: &str| -> Result<f64, EmgError> {
                let v: f64 = s.parse().map_err(|_| {
                    err(
                        line,
                        format!("{name} '{s}' is not a number (percent of the gait cycle)"),
                    )
                })?;
                if !(0.0..=100.0).contains(&v) {
                    return Err(err(line, format!("{name} {v} is outside 0..100 %")));
                }
                Ok(v)
            };
            let on = pct(cells[2], "on_percent")?;
            let off = pct(cells[3], "off_percent")?;
            if off < on {
                return Err(err(
                    line,
                    format!(
                        "off_percent {off} is before on_percent {on}; an interval that wraps past 100 % is written as two rows (…,100 and 0,…)"
                    ),
                ));
            }
            let alternate = match cells[4] {
                "yes" => true,
                "no" => false,
                other => {
                    return Err(err(
                        line,
                        format!("alternate '{other}': expected yes or no"),
                    ));
                }
            };
            intervals.push(EmgInterval {
                source_muscle: cells[0].to_string(),
                model_muscle: cells[1].to_string(),
                on_percent: on,
                off_percent: off,
                alternate,
            });
        }
        if !header_seen {
            return Err(err(0, "no header line: expected 'source_muscle,model_muscle,on_percent,off_percent,alternate'".into()));
        }
        Ok(Self {
            source: source.to_string(),
            intervals,
        })
    }

    /// The model muscle names (without side) the table covers, in file order.
    pub fn model_muscles(&self) -> Vec<String> {
        let mut out: Vec<String> = Vec::new();
        for i in &self.intervals {
            if !out.contains(&i.model_muscle) {
                out.push(i.model_muscle.clone());
            }
        }
        out
    }

    /// The table's entry for a model muscle: `name` itself or `name` without a side suffix
    /// (`_r`, `_l`). `None` when the table has no row for it.
    pub fn lookup(&self, muscle: &str) -> Option<String> {
        let base = muscle
            .strip_suffix("_r")
            .or_else(|| muscle.strip_suffix("_l"))
            .unwrap_or(muscle);
        [muscle, base]
            .into_iter()
            .find(|n| self.intervals.iter().any(|i| i.model_muscle == *n))
            .map(str::to_string)
    }

    /// The on-set of a model muscle (table name, see [`EmgTiming::lookup`]) in Perry's percent
    /// of the gait cycle: the union of its primary intervals (`alternate = false`) or of its
    /// alternative ones.
    pub fn on_set(&self, model_muscle: &str, alternate: bool) -> Vec<(f64, f64)> {
        union(
            &self
                .intervals
                .iter()
                .filter(|i| i.model_muscle == model_muscle && i.alternate == alternate)
                .map(|i| (i.on_percent, i.off_percent))
                .collect::<Vec<_>>(),
        )
    }
}

/// The part of the gait cycle an analysis window covers, for mapping Perry's percentages onto
/// it.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum GaitWindow {
    /// Heel strike → next heel strike, with this cycle's own toe-off at `toe_off_percent` of
    /// the window.
    Cycle {
        /// Toe-off, percent of the window (0 < τ < 100).
        toe_off_percent: f64,
    },
    /// Heel strike → toe-off (Perry's 0–60 %).
    Stance,
    /// Toe-off → next heel strike (Perry's 60–100 %).
    Swing,
}

impl GaitWindow {
    /// Perry's stretch of the cycle the window covers, percent.
    pub fn perry_range(&self) -> (f64, f64) {
        match self {
            GaitWindow::Cycle { .. } => (0.0, 100.0),
            GaitWindow::Stance => (0.0, PERRY_TOE_OFF_PERCENT),
            GaitWindow::Swing => (PERRY_TOE_OFF_PERCENT, 100.0),
        }
    }

    /// Maps a percentage of Perry's cycle (toe-off at 60 %) to a percentage of this window:
    /// stance (0–60) onto the window's heel strike → toe-off, swing (60–100) onto its toe-off →
    /// heel strike. Values outside [`GaitWindow::perry_range`] are clamped to the window's ends.
    pub fn from_perry(&self, x: f64) -> f64 {
        let to = PERRY_TOE_OFF_PERCENT;
        match *self {
            GaitWindow::Cycle { toe_off_percent: t } => {
                let x = x.clamp(0.0, 100.0);
                if x <= to {
                    x * t / to
                } else {
                    t + (x - to) * (100.0 - t) / (100.0 - to)
                }
            }
            GaitWindow::Stance => x.clamp(0.0, to) / to * 100.0,
            GaitWindow::Swing => (x.clamp(to, 100.0) - to) / (100.0 - to) * 100.0,
        }
    }

    /// Perry intervals mapped onto the window (percent of the window); the parts outside the
    /// window's stretch of the cycle are dropped.
    pub fn map_intervals(&self, perry: &[(f64, f64)]) -> Vec<(f64, f64)> {
        let (lo, hi) = self.perry_range();
        union(
            &perry
                .iter()
                .filter_map(|&(a, b)| {
                    let (a, b) = (a.max(lo), b.min(hi));
                    (b > a).then(|| (self.from_perry(a), self.from_perry(b)))
                })
                .collect::<Vec<_>>(),
        )
    }
}

/// Sorted, disjoint union of intervals (empty ones dropped, touching ones merged).
pub fn union(intervals: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut v: Vec<(f64, f64)> = intervals
        .iter()
        .copied()
        .filter(|(a, b)| a.is_finite() && b.is_finite() && b > a)
        .collect();
    v.sort_by(|x, y| x.0.total_cmp(&y.0));
    let mut out: Vec<(f64, f64)> = Vec::with_capacity(v.len());
    for (a, b) in v {
        match out.last_mut() {
            Some(last) if a <= last.1 => last.1 = last.1.max(b),
            _ => out.push((a, b)),
        }
    }
    out
}

/// Intersection of two interval sets (each a sorted disjoint union).
pub fn intersection(x: &[(f64, f64)], y: &[(f64, f64)]) -> Vec<(f64, f64)> {
    let mut out = Vec::new();
    let (mut i, mut j) = (0, 0);
    while i < x.len() && j < y.len() {
        let a = x[i].0.max(y[j].0);
        let b = x[i].1.min(y[j].1);
        if b > a {
            out.push((a, b));
        }
        if x[i].1 < y[j].1 {
            i += 1;
        } else {
            j += 1;
        }
    }
    out
}

/// Total length of an interval set.
pub fn measure(x: &[(f64, f64)]) -> f64 {
    // A fold from +0 (an empty f64 sum is −0, which would print as "-0 %").
    union(x).iter().fold(0.0, |m, (a, b)| m + (b - a))
}

/// Where a sampled signal is above `threshold`, and where it is known.
///
/// `x` are increasing abscissae, `y` the samples; between consecutive samples the signal is
/// linear, so the crossings are interpolated. A segment with a non-finite end is unknown.
/// Returns `(on, domain)`: the set where y > threshold, and the set of known segments.
pub fn above(x: &[f64], y: &[f64], threshold: f64) -> (Intervals, Intervals) {
    let mut on = Vec::new();
    let mut domain = Vec::new();
    let n = x.len().min(y.len());
    for k in 0..n.saturating_sub(1) {
        let (x0, x1, y0, y1) = (x[k], x[k + 1], y[k], y[k + 1]);
        if !(x0.is_finite() && x1.is_finite() && y0.is_finite() && y1.is_finite()) || x1 <= x0 {
            continue;
        }
        domain.push((x0, x1));
        let (u0, u1) = (y0 > threshold, y1 > threshold);
        let cross = || x0 + (threshold - y0) / (y1 - y0) * (x1 - x0);
        match (u0, u1) {
            (true, true) => on.push((x0, x1)),
            (true, false) => on.push((x0, cross())),
            (false, true) => on.push((cross(), x1)),
            (false, false) => {}
        }
    }
    (union(&on), union(&domain))
}

/// How predicted activity timing agrees with EMG on-sets, over the known part of a window.
#[derive(Clone, Debug, PartialEq)]
pub struct TimingOverlap {
    /// Jaccard overlap |P ∩ E| / |P ∪ E| within the known domain, 0–1; NaN when neither is on.
    pub jaccard: f64,
    /// Share of the known domain where predicted and EMG on/off states agree, 0–1 (NaN when
    /// nothing is known).
    pub agreement: f64,
    /// Predicted on-time, percent of the window (within the known domain).
    pub predicted_on_percent: f64,
    /// EMG on-time, percent of the window (within the known domain).
    pub emg_on_percent: f64,
    /// The predicted on-set, percent of the window.
    pub predicted_on: Vec<(f64, f64)>,
}

/// Compares a predicted activity (`x` in percent of the window, `activity` per sample) with an
/// EMG on-set already mapped onto the window (see the module docs for the definitions).
pub fn compare_timing(
    x: &[f64],
    activity: &[f64],
    threshold: f64,
    emg_on: &[(f64, f64)],
) -> TimingOverlap {
    let (p, d) = above(x, activity, threshold);
    let e = intersection(&union(emg_on), &d);
    let known = measure(&d);
    let inter = measure(&intersection(&p, &e));
    let (mp, me) = (measure(&p), measure(&e));
    let uni = measure(&[p.as_slice(), e.as_slice()].concat());
    let jaccard = if uni > 1e-12 * known.max(1.0) {
        inter / uni
    } else {
        f64::NAN
    };
    let agreement = if known > 0.0 {
        ((known - uni + inter) / known).clamp(0.0, 1.0)
    } else {
        f64::NAN
    };
    let span = |v: f64| {
        let w = x.last().copied().unwrap_or(0.0) - x.first().copied().unwrap_or(0.0);
        if w > 0.0 { v / w * 100.0 } else { f64::NAN }
    };
    TimingOverlap {
        jaccard,
        agreement,
        predicted_on_percent: span(mp),
        emg_on_percent: span(me),
        predicted_on: p,
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn embedded_perry_table_parses() {
        let t = EmgTiming::parse(PERRY_CSV, "perry").unwrap();
        // 30 rows below the header, over the nine lumped muscles of the seed model.
        assert_eq!(t.intervals.len(), 30);
        assert_eq!(t.model_muscles().len(), 9);
        assert_eq!(EmgTiming::perry().intervals, t.intervals);
        // vasti: union of the three vasti's primary intervals.
        assert_eq!(t.on_set("vasti", false), vec![(0.0, 20.0), (87.0, 100.0)]);
        assert_eq!(t.lookup("tib_ant_r").as_deref(), Some("tib_ant"));
        assert_eq!(t.lookup("adductor_r"), None);
    }

    #[test]
    fn bad_tables_name_the_line() {
        let e = EmgTiming::parse(
            "# c\nsource_muscle,model_muscle,on_percent,off_percent,alternate\na,b,10,5,no\n",
            "f.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("f.csv:3") && e.contains("before"), "{e}");
        let e = EmgTiming::parse("x,y\n", "f.csv").unwrap_err().to_string();
        assert!(e.contains("f.csv:1") && e.contains("header"), "{e}");
        let e = EmgTiming::parse(
            "source_muscle,model_muscle,on_percent,off_percent,alternate\na,b,10,120,no\n",
            "f.csv",
        )
        .unwrap_err()
        .to_string();
        assert!(e.contains("f.csv:2") && e.contains("0..100"), "{e}");
    }

    #[test]
    fn interval_algebra() {
        assert_eq!(
            union(&[(5.0, 7.0), (0.0, 2.0), (1.0, 3.0), (3.0, 4.0), (9.0, 9.0)]),
            vec![(0.0, 4.0), (5.0, 7.0)]
        );
        assert_eq!(
            intersection(&[(0.0, 4.0), (5.0, 7.0)], &[(3.0, 6.0)]),
            vec![(3.0, 4.0), (5.0, 6.0)]
        );
        assert_eq!(measure(&[(0.0, 4.0), (5.0, 7.0)]), 6.0);
    }

    #[test]
    fn threshold_crossings_are_interpolated() {
        let x = [0.0, 10.0, 20.0, 30.0];
        let y = [0.0, 1.0, 1.0, 0.0];
        let (on, d) = above(&x, &y, 0.25);
        assert_eq!(d, vec![(0.0, 30.0)]);
        assert_eq!(on.len(), 1);
        assert!((on[0].0 - 2.5).abs() < 1e-12 && (on[0].1 - 27.5).abs() < 1e-12);
        // A NaN sample removes both adjacent segments from the domain.
        let (_, d) = above(&x, &[0.0, f64::NAN, 1.0, 0.0], 0.25);
        assert_eq!(d, vec![(20.0, 30.0)]);
    }

    #[test]
    fn jaccard_and_agreement_closed_form() {
        // Predicted on 0..50 (step at the sample grid), EMG on 25..75 over a 0..100 window:
        // J = 25 / 75, agreement = (100 - 50) / 100.
        let x: Vec<f64> = (0..=100).map(f64::from).collect();
        let a: Vec<f64> = x
            .iter()
            .map(|&v| if v <= 50.0 { 1.0 } else { 0.0 })
            .collect();
        let o = compare_timing(&x, &a, 0.5, &[(25.0, 75.0)]);
        // The crossing between samples 50 and 51 is at 50.5.
        let (p, i, u) = (50.5, 25.5, 75.0);
        assert!((o.jaccard - i / u).abs() < 1e-12, "{o:?}");
        assert!((o.agreement - (100.0 - (u - i)) / 100.0).abs() < 1e-12);
        assert!((o.predicted_on_percent - p).abs() < 1e-12);
        // Off everywhere against no EMG: J undefined, full agreement.
        let o = compare_timing(&x, &vec![0.0; x.len()], 0.5, &[]);
        assert!(o.jaccard.is_nan() && (o.agreement - 1.0).abs() < 1e-15);
    }
}
