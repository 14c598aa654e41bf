//! A setup resolved once into what a trial's analyses take: the model variant (muscle subset,
//! alternative paths, actuator files, reserves), the processed motion, the external loads, the
//! analysis window and its samples, the strength model and the balanced coordinates.
//! `recruit solve`, `compare` and `replay` all start from one [`ResolvedSetup`].

use super::PipelineError;
use super::inputs::{Loads, MotionData, load_model, motion_from_table};
use crate::io::read_actuators;
use crate::io::read_external_loads_file;
use crate::model::{ActuatorSpec, ActuatorSpecKind, Model};
use crate::motion::{
    ColumnMap, ColumnMapping, FilterSettings, OpenSimSettings, PhaseKind, Processing, Unit,
    gait_events, read_table, select_phase,
};
use crate::muscle::opensim::OpensimCurves;
use crate::muscle::strength::{
    Curves, HillCurves, MuscleParameters, PassiveElastic, StrengthModel, VirtualMuscleCurves,
};
use crate::recruit::{Criterion, RecruitSettings};
use crate::setup::{
    FilterChoice, GaitPhase, LoadsChoice, Setup, Side as SetupSide, StrengthChoice, WindowChoice,
};
use crate::trial::FrameSpec;

/// A setup with every file read and every name resolved against its model.
#[derive(Clone, Debug)]
pub struct ResolvedSetup {
    /// The setup as read.
    pub setup: Setup,
    /// Model variant (muscle subset, alternative paths, actuators and reserves).
    pub model: Model,
    /// Motion (smooth curves and frames), processed as the setup says.
    pub motion: MotionData,
    /// External loads.
    pub loads: Loads,
    /// Analysis window, s.
    pub window: (f64, f64),
    /// Sample times in the window (the motion's frames, or `[window] samples` uniform ones).
    pub times: Vec<f64>,
    /// Strength model.
    pub strength: StrengthModel,
    /// Strength parameters per model muscle.
    pub params: Vec<MuscleParameters>,
    /// Model coordinates whose equilibrium is enforced.
    pub balanced: Vec<usize>,
    /// Reader and setup warnings.
    pub warnings: Vec<String>,
}

impl ResolvedSetup {
    /// What [`crate::trial::recruitment_frame`] assembles a frame from.
    pub fn frame_spec(&self) -> FrameSpec<'_> {
        FrameSpec {
            model: &self.model,
            strength: &self.strength,
            params: &self.params,
            balanced: &self.balanced,
        }
    }

    /// The recruitment settings of the setup with `criterion`.
    pub fn recruit_settings(&self, criterion: Criterion) -> RecruitSettings {
        RecruitSettings {
            criterion,
            upper_bound: self.setup.upper_bound,
            overload: self.setup.overload,
            block_splitting: self.setup.block_splitting,
            ..RecruitSettings::default()
        }
    }
}

/// `n` uniform sample times over `window`, both ends included (`[window] samples`).
pub fn sample_times(window: (f64, f64), n: usize) -> Vec<f64> {
    (0..n)
        .map(|k| window.0 + (window.1 - window.0) * k as f64 / (n - 1) as f64)
        .collect()
}

/// Reads a setup's model, motion and loads, resolves its window, samples, strength model and
/// balanced coordinates: everything an analysis of the setup needs, once.
pub fn resolve_setup(setup: &Setup) -> Result<ResolvedSetup, PipelineError> {
    if let Some(n) = setup.samples
        && n < 2
    {
        return Err(input(format!(
            "{}: [window] samples = {n} (or --samples {n}): need at least 2 samples",
            setup.path.display()
        )));
    }
    // The model, the motion table and the ExternalLoads data are read concurrently (none needs
    // another to be read); their errors are reported in this order, as if read one by one.
    let (model, (table, loads_file)) = rayon::join(
        || setup_model(setup),
        || {
            rayon::join(
                || read_table(&setup.motion_file),
                || match &setup.loads {
                    LoadsChoice::ExternalLoads(p) => Some(read_external_loads_file(p)),
                    _ => None,
                },
            )
        },
    );
    let (model, mut warnings) = model?;
    let fixed: Vec<(String, f64)> = setup.fixed.iter().map(|(k, v)| (k.clone(), *v)).collect();
    let mapping = mapping(setup)?;
    let motion = motion_from_table(
        &model,
        table?,
        &processing(setup.filter),
        &mapping,
        &fixed,
        setup.in_degrees,
    )?;
    warnings.extend(motion.warnings.iter().cloned());
    let loads = match (&setup.loads, loads_file) {
        (LoadsChoice::None, _) => Loads::None,
        (LoadsChoice::Table(p), _) => Loads::from_table(&model, p)?,
        (LoadsChoice::ExternalLoads(_), Some(file)) => {
            Loads::from_external_loads_file(&model, file?)?
        }
        (LoadsChoice::ExternalLoads(p), None) => Loads::from_external_loads(&model, p)?,
    };
    warnings.extend(loads.warnings().iter().cloned());
    let window = window(setup, &model, &motion, &loads)?;
    let times: Vec<f64> = match setup.samples {
        Some(n) => sample_times(window, n),
        None => motion
            .frames
            .time
            .iter()
            .copied()
            .filter(|t| *t >= window.0 - 1e-9 && *t <= window.1 + 1e-9)
            .collect(),
    };
    if times.len() < 2 {
        return Err(input(format!(
            "{}: the window {:.4}..{:.4} s holds {} motion frame(s); set [window] samples",
            setup.path.display(),
            window.0,
            window.1,
            times.len()
        )));
    }
    let balanced = balanced_coordinates(setup, &model)?;
    if let StrengthChoice::OpenSim(_) = setup.strength {
        let generic: Vec<&str> = model
            .muscles
            .iter()
            .filter(|m| m.curves == OpensimCurves::None)
            .map(|m| m.name.as_str())
            .collect();
        if !generic.is_empty() {
            return Err(input(format!(
                "{}: [recruitment] strength = \"{}\" uses each muscle's OpenSim curves, and these muscles have none (not read from an .osim Millard2012EquilibriumMuscle, Thelen2003Muscle or DeGrooteFregly2016Muscle): {}; choose another strength",
                setup.path.display(),
                setup.strength,
                generic.join(", ")
            )));
        }
    }
    let params = model
        .muscles
        .iter()
        .map(MuscleParameters::from_muscle)
        .collect();
    Ok(ResolvedSetup {
        setup: setup.clone(),
        strength: strength_model(setup),
        params,
        balanced,
        model,
        motion,
        loads,
        window,
        times,
        warnings,
    })
}

fn input(msg: String) -> PipelineError {
    PipelineError::Input(msg)
}

/// Builds the setup's model variant: muscle subset, alternative paths, actuator files and
/// reserves.
pub fn setup_model(setup: &Setup) -> Result<(Model, Vec<String>), PipelineError> {
    let (base, warnings) = load_model(&setup.model_file)?;
    // Recruitment needs every muscle of the file (inverse dynamics does not).
    base.require_all_muscles()?;
    let mut b = base.to_builder();
    let known: Vec<String> = b.muscles.iter().map(|m| m.muscle.name.clone()).collect();
    let ctx = setup.path.display();
    if let Some(keep) = &setup.muscles {
        for n in keep {
            if !known.contains(n) {
                return Err(input(format!(
                    "{ctx}: [model] muscles names '{n}', which {} does not have (its muscles: {})",
                    setup.model_file.display(),
                    known.join(", ")
                )));
            }
        }
        b.muscles.retain(|m| keep.contains(&m.muscle.name));
        // Keep the setup's order, so tables list muscles as the setup does.
        b.muscles
            .sort_by_key(|m| keep.iter().position(|k| k == &m.muscle.name));
    }
    for (muscle, alt) in &setup.path_alternatives {
        let spec = b.muscles.iter_mut().find(|m| &m.muscle.name == muscle).ok_or_else(|| {
            input(format!(
                "{ctx}: [model] path_alternatives names muscle '{muscle}', which is not in the setup's model (muscles: {})",
                known.join(", ")
            ))
        })?;
        let path = spec
            .alternative_paths
            .iter()
            .find(|(n, _)| n == alt)
            .map(|(_, p)| p.clone())
            .ok_or_else(|| {
                let names: Vec<&str> = spec
                    .alternative_paths
                    .iter()
                    .map(|(n, _)| n.as_str())
                    .collect();
                input(format!(
                    "{ctx}: muscle '{muscle}' has no alternative path '{alt}' (it has: {})",
                    if names.is_empty() {
                        "none".to_string()
                    } else {
                        names.join(", ")
                    }
                ))
            })?;
        spec.path = path;
    }
    let mut warnings = warnings;
    for file in &setup.actuator_files {
        let (specs, w) = read_actuators(file, &base)?;
        b.actuators.extend(specs);
        warnings.extend(w.iter().map(|w| w.to_string()));
    }
    for (coord, force) in &setup.reserves {
        if base.coordinate_index(coord).is_none() {
            return Err(input(format!(
                "{ctx}: [model] reserves names coordinate '{coord}', which the model does not have (its coordinates: {})",
                base.coordinate_names().join(", ")
            )));
        }
        b.actuators.push(ActuatorSpec {
            name: format!("{coord}_reserve"),
            optimal_force: *force,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            kind: ActuatorSpecKind::Coordinate {
                coordinate: coord.clone(),
            },
        });
    }
    Ok((b.build()?, warnings))
}

fn processing(filter: FilterChoice) -> Processing {
    match filter {
        FilterChoice::None => Processing::Unfiltered,
        FilterChoice::Butterworth { cutoff_hz, order } => Processing::Filtered(FilterSettings {
            cutoff_hz,
            order,
            ..FilterSettings::default()
        }),
        FilterChoice::OpenSim { cutoff_hz } => Processing::OpenSim(OpenSimSettings {
            cutoff_hz: Some(cutoff_hz),
            time_range: None,
        }),
    }
}

fn mapping(setup: &Setup) -> Result<ColumnMapping, PipelineError> {
    let mut m = ColumnMapping::default();
    for (coord, spec) in &setup.columns {
        m.coordinates.insert(
            coord.clone(),
            ColumnMap {
                column: spec.column.clone(),
                sign: spec.sign.unwrap_or(1.0),
                offset: spec.offset.unwrap_or(0.0),
                unit: match spec.unit.as_deref() {
                    None => None,
                    Some("rad") => Some(Unit::Rad),
                    Some("deg") => Some(Unit::Deg),
                    Some("m") => Some(Unit::M),
                    Some("mm") => Some(Unit::Mm),
                    Some(u) => {
                        return Err(input(format!(
                            "{}: unit '{u}' for {coord}",
                            setup.path.display()
                        )));
                    }
                },
            },
        );
    }
    Ok(m)
}

/// The analysis window of a setup, s: the whole motion, given times, or a gait phase found from
/// the loads.
fn window(
    setup: &Setup,
    model: &Model,
    motion: &MotionData,
    loads: &Loads,
) -> Result<(f64, f64), PipelineError> {
    let span = motion.smooth.span;
    Ok(match setup.window {
        WindowChoice::All => (
            motion.frames.time[0],
            motion.frames.time[motion.frames.frames() - 1],
        ),
        WindowChoice::Times { start, end } => {
            if start < span.0 - 1e-9 || end > span.1 + 1e-9 {
                return Err(input(format!(
                    "{}: [window] {start}..{end} s lies outside the motion ({}..{} s in {})",
                    setup.path.display(),
                    span.0,
                    span.1,
                    setup.motion_file.display()
                )));
            }
            (start, end)
        }
        WindowChoice::Phase {
            phase,
            side,
            threshold_n,
        } => {
            let side = match side {
                SetupSide::Right => crate::motion::Side::Right,
                SetupSide::Left => crate::motion::Side::Left,
            };
            let (t, fy) = loads.vertical_force(model, side).ok_or_else(|| {
                input(format!(
                    "{}: [window] phase = {:?} needs the {} foot's vertical ground reaction to find gait events: give [loads] grf or external_loads",
                    setup.path.display(),
                    phase,
                    side.name()
                ))
            })?;
            let events = gait_events(&t, &fy, side, threshold_n);
            let kind = match phase {
                GaitPhase::Swing => PhaseKind::Swing,
                GaitPhase::Stance => PhaseKind::Stance,
                GaitPhase::Cycle => PhaseKind::Cycle,
            };
            let p = select_phase(&events, side, kind, 0, &loads.source())
                .map_err(|e| input(format!("{}: [window] {e}", setup.path.display())))?;
            if p.start < span.0 - 1e-9 || p.end > span.1 + 1e-9 {
                return Err(input(format!(
                    "{}: the {} {:?} phase ({:.4}..{:.4} s) is not inside the motion ({:.4}..{:.4} s)",
                    setup.path.display(),
                    side.name(),
                    phase,
                    p.start,
                    p.end,
                    span.0,
                    span.1
                )));
            }
            (p.start, p.end)
        }
    })
}

/// The strength model a setup asks for.
pub fn strength_model(setup: &Setup) -> StrengthModel {
    let passive = setup.passive.map(PassiveElastic::seed);
    match setup.strength {
        StrengthChoice::Constant => StrengthModel::Constant,
        StrengthChoice::VirtualMuscle => StrengthModel::RigidTendon {
            curves: Curves::VirtualMuscle(VirtualMuscleCurves::default()),
            passive,
        },
        StrengthChoice::Hill => StrengthModel::RigidTendon {
            curves: Curves::Hill(HillCurves::default()),
            passive,
        },
        StrengthChoice::OpenSim(convention) => StrengthModel::OpenSim { convention },
    }
}

/// Which coordinates a setup balances.
pub fn balanced_coordinates(setup: &Setup, model: &Model) -> Result<Vec<usize>, PipelineError> {
    let lookup = |n: &String, key: &str| {
        model.coordinate_index(n).ok_or_else(|| {
            input(format!(
                "{}: [recruitment] {key} names '{n}', which the model does not have (its coordinates: {})",
                setup.path.display(),
                model.coordinate_names().join(", ")
            ))
        })
    };
    let balanced: Vec<usize> = if let Some(list) = &setup.coordinates {
        list.iter()
            .map(|n| lookup(n, "coordinates"))
            .collect::<Result<_, _>>()?
    } else {
        let excluded: Vec<usize> = setup
            .exclude_coordinates
            .iter()
            .map(|n| lookup(n, "exclude_coordinates"))
            .collect::<Result<_, _>>()?;
        // Locked and coupled-dependent coordinates are not balanced (as OpenSim SO).
        model
            .independent_coordinates()
            .into_iter()
            .filter(|c| !excluded.contains(c))
            .collect()
    };
    if balanced.is_empty() {
        return Err(input(format!(
            "{}: the setup balances no coordinate ([recruitment] coordinates is empty or exclude_coordinates names them all): nothing to recruit; name the coordinates whose generalized forces the muscles must produce",
            setup.path.display()
        )));
    }
    Ok(balanced)
}
