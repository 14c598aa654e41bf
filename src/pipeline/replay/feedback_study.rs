//! The seed's question (chapter 6): what happens when part of the feedback is turned on and
//! off, or partly on? Muscle-driven replays of a setup's window, the feedforward inverted along
//! the forces recruited at N samples (the seed's replays drifted from such forces), with
//! homonymous reflex loops of chosen afferents at a scale of the default gains and delays.
//!
//! The gain table at scale 1 ([`default_gain`], our choice, in f0.5 of neural input per imp/s
//! above the rate along the reference: a loop answers deviations only): Ia 0.01 (about 0.02 f0.5
//! per mm of stretch and 0.04–0.2 per 1–10 mm/s), II 0.005 (0.07 f0.5 per mm), Ib 0.002
//! (positive force feedback, 0.04 f0.5 for 0.1 F0 above the reference force). Delays: Geyer &
//! Herr's by the most distal joint crossed ([`crate::feedback::delays`]).
//!
//! The answer: for each afferent combination in the study's order, a log scan of the gain
//! scale; the first combination with a scale that keeps every free coordinate within 1° of the
//! measured motion, and the interval its bisection (geometric, between the last failing and the
//! first passing scan value) narrows it to. Delayed feedback need not improve monotonically
//! with gain, so this is the first bracket, not a threshold.

use super::muscle_run::{MuscleContext, MuscleDriveMode, MuscleRunOptions};
use super::*;
use crate::feedback::{AfferentKind, FeedbackSection, FeedbackSettings, ReflexEntry};
use crate::replay::ONE_DEGREE;
use crate::replay::muscle_driven::{MuscleIntegrator, MuscleReplayResult};
use indicatif::ProgressBar;

/// Scale-1 gain of a homonymous loop of `kind`, f0.5 per imp/s (see the module docs).
pub fn default_gain(kind: AfferentKind) -> f64 {
    match kind {
        AfferentKind::Ia => 0.01,
        AfferentKind::II => 0.005,
        AfferentKind::Ib => 0.002,
    }
}

/// Options of the study. Every field has a documented default.
#[derive(Clone, Debug, PartialEq)]
pub struct FeedbackStudyOptions {
    /// Afferent combinations (default none, ia, ii, ib, ia+ib, all).
    pub afferents: Vec<Vec<AfferentKind>>,
    /// Gain scales of the table (default 0, 0.25, 0.5, 1).
    pub scales: Vec<f64>,
    /// Delay settings `(label, factor on the default delays)` (default `default` = 1).
    pub delays: Vec<(String, f64)>,
    /// Sample count of the feedforward's recruitment (default 51, the seed's coarsest).
    pub samples: usize,
    /// The seed's sample counts, for the answer's last part (default 51, 151, 152, 251, 449).
    pub seed_samples: Vec<usize>,
    /// Log scan of the gain scale (default 0.1, 0.3, 1, 3, 10, 30).
    pub scan: Vec<f64>,
    /// Geometric bisection steps in the first bracket (default 4).
    pub bisection_steps: usize,
    /// Integrator (default Dopri5, rtol 1e-6, atol 1e-8).
    pub integrator: MuscleIntegrator,
    /// Step budget of one run (default 20 000): a run that needs more stops with a step-limit
    /// status and counts as not stable, so that one run cannot hold up the study.
    pub max_steps: usize,
    /// Grid step (s) on which the feedforward is tabulated once per sample count and
    /// interpolated in every run ([`super::DriveTable`]; default [`super::DRIVE_TABLE_STEP`],
    /// 0.25 ms); `None` inverts it at every evaluation of every run (about 5× slower).
    pub tabulate: Option<f64>,
}

impl Default for FeedbackStudyOptions {
    fn default() -> Self {
        use AfferentKind::*;
        Self {
            afferents: vec![
                vec![],
                vec![Ia],
                vec![II],
                vec![Ib],
                vec![Ia, Ib],
                vec![Ia, II, Ib],
            ],
            scales: vec![0.0, 0.25, 0.5, 1.0],
            delays: vec![("default".into(), 1.0)],
            samples: 51,
            seed_samples: vec![51, 151, 152, 251, 449],
            scan: vec![0.1, 0.3, 1.0, 3.0, 10.0, 30.0],
            bisection_steps: 4,
            integrator: MuscleIntegrator::Dopri5 {
                rtol: 1e-6,
                atol: 1e-8,
            },
            max_steps: 20_000,
            tabulate: Some(super::DRIVE_TABLE_STEP),
        }
    }
}

/// The label of an afferent combination: `none`, `ia`, `ia+ib`, ….
pub fn afferents_label(a: &[AfferentKind]) -> String {
    if a.is_empty() {
        return "none".into();
    }
    if a.len() == 3 {
        return "all".into();
    }
    a.iter().map(|k| k.name()).collect::<Vec<_>>().join("+")
}

/// Parses `none`, `all`, or `+`-joined afferent names.
pub fn parse_afferents(s: &str) -> Result<Vec<AfferentKind>, String> {
    match s {
        "none" => Ok(vec![]),
        "all" => Ok(AfferentKind::ALL.to_vec()),
        _ => s
            .split('+')
            .map(|n| {
                AfferentKind::from_name(n.trim()).ok_or_else(|| {
                    format!("afferent '{n}' is not one of ia, ii, ib (or none, all)")
                })
            })
            .collect(),
    }
}

/// The feedforward of one sample count: tabulated, or the forces to invert at every
/// evaluation.
enum StudyDrive {
    Table(super::DriveTable),
    Exact(SampledForces),
}

/// One run of the study.
#[derive(Clone, Debug)]
pub struct StudyRun {
    /// Afferent combination label.
    pub afferents: String,
    /// Gain scale.
    pub scale: f64,
    /// Delay label.
    pub delays: String,
    /// Feedforward sample count.
    pub samples: usize,
    /// The replay, or why it failed.
    pub result: Result<MuscleReplayResult, String>,
}

impl StudyRun {
    /// Largest joint-angle error, rad (the divergence bound or ∞ when it did not complete).
    pub fn max_error(&self) -> f64 {
        match &self.result {
            Ok(r) if r.replay.status.completed() => r.replay.metrics.max,
            _ => f64::INFINITY,
        }
    }
    /// Whether the swing stayed within 1°.
    pub fn within_1deg(&self) -> bool {
        self.max_error() <= ONE_DEGREE
    }
}

/// The answer for one afferent combination.
#[derive(Clone, Debug)]
pub struct ScaleAnswer {
    /// Afferent combination label.
    pub afferents: String,
    /// The scan: (scale, max error rad).
    pub scan: Vec<(f64, f64)>,
    /// The bracket after bisection `(failing, passing)`, when the scan found a passing scale.
    pub interval: Option<(f64, f64)>,
}

/// The study's outcome.
#[derive(Clone, Debug)]
pub struct FeedbackStudy {
    /// Setup name.
    pub setup_name: String,
    /// Free coordinates.
    pub free_names: Vec<String>,
    /// Muscles, model order.
    pub muscle_names: Vec<String>,
    /// The grid of runs (afferents × scales × delays at the study's sample count).
    pub runs: Vec<StudyRun>,
    /// Per afferent combination (not `none`), its scan and bracket.
    pub answers: Vec<ScaleAnswer>,
    /// The scan's and bisection's runs.
    pub scan_runs: Vec<StudyRun>,
    /// The seed's sample counts: without feedback, and with the first passing combination at
    /// the passing end of its interval.
    pub seed_runs: Vec<StudyRun>,
    /// Options used.
    pub options: FeedbackStudyOptions,
    /// Wall time, s.
    pub wall_s: f64,
}

/// The homonymous gain table of every muscle for every afferent at scale 1.
pub fn default_table(model: &Model) -> FeedbackSection {
    let mut reflex = Vec::new();
    for m in &model.muscles {
        for kind in AfferentKind::ALL {
            reflex.push(ReflexEntry {
                to: m.name.clone(),
                from: None,
                afferent: kind.name().into(),
                gain: default_gain(kind),
                offset: None,
            });
        }
    }
    FeedbackSection {
        reflex: Some(reflex),
        ..FeedbackSection::default()
    }
}

#[allow(clippy::too_many_arguments)]
fn run_with(
    ctx: &MuscleContext,
    table: &FeedbackSettings,
    drive: &StudyDrive,
    samples: usize,
    afferents: &[AfferentKind],
    scale: f64,
    delays: &(String, f64),
    study: &FeedbackStudyOptions,
    progress: &ProgressBar,
) -> StudyRun {
    let feedback = (!afferents.is_empty() && scale > 0.0)
        .then(|| table.restricted(afferents, scale, delays.1));
    let opts = MuscleRunOptions {
        drive: MuscleDriveMode::Sampled(samples),
        integrator: study.integrator,
        feedback,
        free: None,
        max_steps: study.max_steps,
        tabulate: None,
    };
    let result = match drive {
        StudyDrive::Table(t) => ctx.run_with_table(&opts, t),
        StudyDrive::Exact(f) => ctx.run(&opts, Some(f)),
    };
    let run = StudyRun {
        afferents: afferents_label(afferents),
        scale,
        delays: delays.0.clone(),
        samples,
        result: result.map_err(|e| e.to_string()),
    };
    progress.inc(1);
    run
}

/// The most runs a study of `opts` makes: the table, every combination's scan and bisection,
/// and the seed's sample counts with and without the first passing combination.
pub fn planned_runs(opts: &FeedbackStudyOptions) -> usize {
    let combos = opts.afferents.iter().filter(|a| !a.is_empty()).count();
    opts.afferents.len() * opts.scales.len() * opts.delays.len()
        + combos * (opts.scan.len() + opts.bisection_steps)
        + 2 * opts.seed_samples.len()
}

/// Runs the study on `setup` (`strength = "virtual-muscle"`) without progress output.
pub fn run_feedback_study(
    setup: &Setup,
    opts: &FeedbackStudyOptions,
) -> Result<FeedbackStudy, PipelineError> {
    run_feedback_study_with(setup, opts, &ProgressBar::hidden())
}

/// Runs the study, advancing `progress` by one per finished run (its length is set here to
/// [`planned_runs`], an upper bound: bisection stops when no bracket is found).
pub fn run_feedback_study_with(
    setup: &Setup,
    opts: &FeedbackStudyOptions,
    progress: &ProgressBar,
) -> Result<FeedbackStudy, PipelineError> {
    let start = Instant::now();
    if opts.max_steps == 0 {
        return Err(input(
            "feedback: max_steps = 0: a run needs a positive step budget (default 20 000)".into(),
        ));
    }
    progress.set_length(planned_runs(opts) as u64);
    for &s in opts.scales.iter().chain(&opts.scan) {
        if !(s.is_finite() && s >= 0.0) {
            return Err(input(format!(
                "feedback: gain scale {s} must be finite and ≥ 0"
            )));
        }
    }
    for (label, d) in &opts.delays {
        if !(d.is_finite() && *d >= 0.0) {
            return Err(input(format!(
                "feedback: delays '{label}' = {d}: a delay factor must be finite and ≥ 0"
            )));
        }
    }
    let ctx = MuscleContext::new(setup, None)?;
    let table = ctx.feedback(&default_table(ctx.model()))?;
    let mut counts: Vec<usize> = opts.seed_samples.clone();
    counts.push(opts.samples);
    counts.sort_unstable();
    counts.dedup();
    // The feedforward of each sample count, tabulated once (it does not depend on the
    // feedback) unless `tabulate` is None.
    let drives: HashMap<usize, StudyDrive> = counts
        .par_iter()
        .map(|&n| {
            let f = ctx.sampled_forces(n)?;
            let drive = match opts.tabulate {
                Some(h) => {
                    let o = MuscleRunOptions {
                        drive: MuscleDriveMode::Sampled(n),
                        tabulate: Some(h),
                        ..MuscleRunOptions::default()
                    };
                    StudyDrive::Table(ctx.drive_table(&o, Some(&f))?)
                }
                None => StudyDrive::Exact(f),
            };
            Ok((n, drive))
        })
        .collect::<Result<_, PipelineError>>()?;
    let f_study = &drives[&opts.samples];
    let default_delay = opts
        .delays
        .iter()
        .find(|d| d.1 == 1.0)
        .cloned()
        .unwrap_or(("default".into(), 1.0));
    // The grid.
    let mut grid = Vec::new();
    for a in &opts.afferents {
        for &s in &opts.scales {
            for d in &opts.delays {
                grid.push((a.clone(), s, d.clone()));
            }
        }
    }
    let runs: Vec<StudyRun> = grid
        .par_iter()
        .map(|(a, s, d)| {
            run_with(
                &ctx,
                &table,
                f_study,
                opts.samples,
                a,
                *s,
                d,
                opts,
                progress,
            )
        })
        .collect();
    // Log scan of every combination with feedback, then bisection of the first bracket.
    let combos: Vec<&Vec<AfferentKind>> = opts.afferents.iter().filter(|a| !a.is_empty()).collect();
    let scans: Vec<Vec<StudyRun>> = combos
        .par_iter()
        .map(|a| {
            opts.scan
                .par_iter()
                .map(|&s| {
                    run_with(
                        &ctx,
                        &table,
                        f_study,
                        opts.samples,
                        a,
                        s,
                        &default_delay,
                        opts,
                        progress,
                    )
                })
                .collect()
        })
        .collect();
    let searched: Vec<(ScaleAnswer, Vec<StudyRun>)> = combos
        .par_iter()
        .zip(scans.into_par_iter())
        .map(|(a, scan)| {
            let pts: Vec<(f64, f64)> = scan.iter().map(|r| (r.scale, r.max_error())).collect();
            let first = scan.iter().position(StudyRun::within_1deg);
            let mut tried = Vec::new();
            let interval = first.map(|k| {
                let mut hi = scan[k].scale;
                let mut lo = if k > 0 { scan[k - 1].scale } else { 0.0 };
                for _ in 0..opts.bisection_steps {
                    let mid = if lo > 0.0 { (lo * hi).sqrt() } else { 0.5 * hi };
                    let r = run_with(
                        &ctx,
                        &table,
                        f_study,
                        opts.samples,
                        a,
                        mid,
                        &default_delay,
                        opts,
                        progress,
                    );
                    if r.within_1deg() {
                        hi = mid;
                    } else {
                        lo = mid;
                    }
                    tried.push(r);
                }
                (lo, hi)
            });
            let mut all = scan;
            all.extend(tried);
            (
                ScaleAnswer {
                    afferents: afferents_label(a),
                    scan: pts,
                    interval,
                },
                all,
            )
        })
        .collect();
    let mut answers = Vec::new();
    let mut scan_runs = Vec::new();
    for (a, r) in searched {
        answers.push(a);
        scan_runs.extend(r);
    }
    // The seed's sample counts.
    let best = answers
        .iter()
        .zip(&combos)
        .find(|(a, _)| a.interval.is_some());
    let mut seed_specs: Vec<(Vec<AfferentKind>, f64, usize)> = Vec::new();
    for &n in &opts.seed_samples {
        seed_specs.push((vec![], 0.0, n));
        if let Some((ans, combo)) = best {
            seed_specs.push(((*combo).clone(), ans.interval.expect("found").1, n));
        }
    }
    let seed_runs: Vec<StudyRun> = seed_specs
        .par_iter()
        .map(|(a, s, n)| {
            run_with(
                &ctx,
                &table,
                &drives[n],
                *n,
                a,
                *s,
                &default_delay,
                opts,
                progress,
            )
        })
        .collect();
    progress.finish_and_clear();
    Ok(FeedbackStudy {
        setup_name: setup.name.clone(),
        free_names: ctx.free_names().to_vec(),
        muscle_names: ctx.model().muscles.iter().map(|m| m.name.clone()).collect(),
        runs,
        answers,
        scan_runs,
        seed_runs,
        options: opts.clone(),
        wall_s: start.elapsed().as_secs_f64(),
    })
}
