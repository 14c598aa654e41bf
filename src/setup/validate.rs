//! Validation of a setup file, one function per section: each checks its section's keys and
//! returns the typed value (errors name the file, section, key and value).

use super::schema::{LoadsSection, ModelSection, MotionSection, RecruitmentSection, WindowSection};
use super::{
    FilterChoice, GaitPhase, LoadsChoice, Setup, SetupError, SetupFile, Side, StrengthChoice,
    WindowChoice, criterion_from_name, invalid, muscle_model,
};
use crate::recruit::{Criterion, OverloadFallback};
use std::path::{Path, PathBuf};

/// `v` if it is a finite positive number, else an error naming `[section] key`.
fn positive(path: &Path, v: f64, section: &'static str, key: &str) -> Result<f64, SetupError> {
    if v.is_finite() && v > 0.0 {
        Ok(v)
    } else {
        Err(invalid(path, section, key, v, "must be a positive number"))
    }
}

/// The model and motion files (required) and every input file named, which must exist.
fn input_files(path: &Path, f: &SetupFile) -> Result<(PathBuf, PathBuf), SetupError> {
    let required = |v: &Option<String>, section: &'static str, key: &str| {
        v.clone().map(PathBuf::from).ok_or_else(|| {
            invalid(
                path,
                section,
                key,
                "(missing)",
                "required: give a path relative to the setup file",
            )
        })
    };
    let model_file = required(&f.model.file, "model", "file")?;
    let motion_file = required(&f.motion.file, "motion", "file")?;
    // Missing inputs are reported here, with where the data comes from.
    let mut inputs = vec![
        ("model", "file", model_file.clone()),
        ("motion", "file", motion_file.clone()),
    ];
    inputs.extend(
        f.model
            .actuators
            .iter()
            .flatten()
            .map(|a| ("model", "actuators", PathBuf::from(a))),
    );
    inputs.extend(
        f.loads
            .grf
            .iter()
            .map(|g| ("loads", "grf", PathBuf::from(g))),
    );
    inputs.extend(
        f.loads
            .external_loads
            .iter()
            .map(|g| ("loads", "external_loads", PathBuf::from(g))),
    );
    for (section, key, p) in inputs {
        if !p.is_file() {
            return Err(invalid(
                path,
                section,
                key,
                p.display(),
                match &f.data_source {
                    Some(src) => format!("file not found. {src}"),
                    None => "file not found (paths are relative to the setup file that names them)"
                        .to_string(),
                },
            ));
        }
    }
    Ok((model_file, motion_file))
}

/// `[motion]`: the filter and the column specifications.
fn motion(path: &Path, m: &MotionSection) -> Result<FilterChoice, SetupError> {
    let cutoff = m
        .lowpass_hz
        .map(|v| positive(path, v, "motion", "lowpass_hz"))
        .transpose()?;
    let filter = match m.filter.as_deref().unwrap_or(if cutoff.is_some() {
        "butterworth"
    } else {
        "none"
    }) {
        "none" => FilterChoice::None,
        "butterworth" => FilterChoice::Butterworth {
            cutoff_hz: cutoff.ok_or_else(|| {
                invalid(
                    path,
                    "motion",
                    "lowpass_hz",
                    "(missing)",
                    "filter = \"butterworth\" needs lowpass_hz",
                )
            })?,
            order: match m.filter_order.unwrap_or(4) {
                o if o >= 2 && o % 2 == 0 => o,
                o => {
                    return Err(invalid(
                        path,
                        "motion",
                        "filter_order",
                        o,
                        "must be an even number ≥ 2 (the filter runs forward and backward)",
                    ));
                }
            },
        },
        "opensim" => FilterChoice::OpenSim {
            cutoff_hz: cutoff.unwrap_or(6.0),
        },
        // The spelling summary.json prints, e.g. "butterworth lowpass_hz=6 filter_order=4".
        other => other
            .parse::<FilterChoice>()
            .map_err(|e| invalid(path, "motion", "filter", other, e.0))?,
    };
    for (coord, spec) in m.columns.iter().flatten() {
        if let Some(u) = &spec.unit
            && !["rad", "deg", "m", "mm"].contains(&u.as_str())
        {
            return Err(invalid(
                path,
                "motion.columns",
                coord,
                u,
                "unit must be rad, deg, m or mm",
            ));
        }
        if let Some(s) = spec.sign
            && !(s.is_finite() && s != 0.0)
        {
            return Err(invalid(
                path,
                "motion.columns",
                coord,
                s,
                "sign must be a non-zero number (usually 1 or -1)",
            ));
        }
    }
    Ok(filter)
}

/// `[loads]`: a GRF table, OpenSim ExternalLoads or none, and the feet keys.
fn loads(path: &Path, l: &LoadsSection) -> Result<LoadsChoice, SetupError> {
    let loads = match (&l.grf, &l.external_loads, l.none.unwrap_or(false)) {
        (_, _, true) => LoadsChoice::None,
        (Some(_), Some(_), _) => {
            return Err(invalid(
                path,
                "loads",
                "grf",
                "(and external_loads)",
                "give either grf or external_loads, not both",
            ));
        }
        (Some(g), None, _) => LoadsChoice::Table(g.into()),
        (None, Some(x), _) => LoadsChoice::ExternalLoads(x.into()),
        (None, None, _) => LoadsChoice::None,
    };
    for side in l.feet.iter().flatten().map(|(k, _)| k) {
        if side != "r" && side != "l" {
            return Err(invalid(path, "loads", "feet", side, "keys are r and l"));
        }
    }
    Ok(loads)
}

/// `[window]`: a gait phase, start/end times or the whole motion, and the sample count.
fn window(path: &Path, w: &WindowSection) -> Result<WindowChoice, SetupError> {
    let threshold_n = positive(path, w.threshold_n.unwrap_or(20.0), "window", "threshold_n")?;
    // Checked whatever the window: a misspelt side is an error even where it is not used.
    let side = match w.side.as_deref().unwrap_or("right") {
        "right" | "r" => Side::Right,
        "left" | "l" => Side::Left,
        other => {
            return Err(invalid(
                path,
                "window",
                "side",
                other,
                "expected right or left",
            ));
        }
    };
    let window = match (&w.phase, w.start, w.end) {
        (Some(_), Some(_), _) | (Some(_), _, Some(_)) => {
            return Err(invalid(
                path,
                "window",
                "phase",
                "(with start/end)",
                "give a phase or start/end times, not both",
            ));
        }
        (Some(p), None, None) => {
            let phase = match p.as_str() {
                "swing" => GaitPhase::Swing,
                "stance" => GaitPhase::Stance,
                "cycle" => GaitPhase::Cycle,
                "all" => GaitPhase::Cycle,
                other => {
                    return Err(invalid(
                        path,
                        "window",
                        "phase",
                        other,
                        "expected swing, stance, cycle or all",
                    ));
                }
            };
            if p == "all" {
                WindowChoice::All
            } else {
                WindowChoice::Phase {
                    phase,
                    side,
                    threshold_n,
                }
            }
        }
        (None, Some(s), Some(e)) => {
            if !(s.is_finite() && e.is_finite() && e > s) {
                return Err(invalid(
                    path,
                    "window",
                    "end",
                    e,
                    format!("must be after start = {s}"),
                ));
            }
            WindowChoice::Times { start: s, end: e }
        }
        (None, Some(_), None) | (None, None, Some(_)) => {
            return Err(invalid(
                path,
                "window",
                "start",
                "(one of start/end)",
                "give both start and end",
            ));
        }
        (None, None, None) => WindowChoice::All,
    };
    if let Some(n) = w.samples
        && n < 2
    {
        return Err(invalid(
            path,
            "window",
            "samples",
            n,
            "need at least 2 samples",
        ));
    }
    Ok(window)
}

/// What `[recruitment]` resolves to.
struct Recruitment {
    criterion: Criterion,
    strength: StrengthChoice,
    passive: Option<f64>,
    overload: OverloadFallback,
}

/// `[recruitment]`: criterion and its parameters, strength, passive element, overload scope and
/// which coordinates to balance.
fn recruitment(path: &Path, r: &RecruitmentSection) -> Result<Recruitment, SetupError> {
    let criterion = criterion_from_name(
        r.criterion.as_deref().unwrap_or("polynomial"),
        r.power,
        r.linear_weight,
        r.eps1,
        r.eps2,
    )
    .map_err(|m| {
        invalid(
            path,
            "recruitment",
            "criterion",
            r.criterion.as_deref().unwrap_or("polynomial"),
            m,
        )
    })?;
    let strength_name = r.strength.as_deref().unwrap_or("constant");
    let strength: StrengthChoice =
        strength_name
            .parse()
            .map_err(|e: crate::recruit::names::NameError| {
                invalid(path, "recruitment", "strength", strength_name, e.0)
            })?;
    let passive = match (r.passive.unwrap_or(false), r.passive_l_max) {
        (false, _) => None,
        (true, Some(l)) if l.is_finite() && l > 1.0 => Some(l),
        (true, Some(l)) => {
            return Err(invalid(
                path,
                "recruitment",
                "passive_l_max",
                l,
                "must be a number > 1 (in optimal fibre lengths)",
            ));
        }
        (true, None) => {
            return Err(invalid(
                path,
                "recruitment",
                "passive",
                true,
                "passive = true needs passive_l_max (Virtual Muscle's L_max in Lo; the seed's Table B.1 does not give it)",
            ));
        }
    };
    if passive.is_some() && strength == StrengthChoice::Constant {
        return Err(invalid(
            path,
            "recruitment",
            "passive",
            true,
            "the passive element needs a fibre-length model: set strength = \"virtual-muscle\" or \"hill\"",
        ));
    }
    if passive.is_some() && matches!(strength, StrengthChoice::OpenSim(_)) {
        return Err(invalid(
            path,
            "recruitment",
            "passive",
            true,
            "strength = \"opensim\" has no passive force (as OpenSim's Static Optimization): set passive = false, or strength = \"virtual-muscle\" or \"hill\" for the seed's passive element",
        ));
    }
    if r.coordinates.is_some() && r.exclude_coordinates.is_some() {
        return Err(invalid(
            path,
            "recruitment",
            "coordinates",
            "(with exclude_coordinates)",
            "give the coordinates to balance or those to exclude, not both",
        ));
    }
    let o = r.overload.as_deref().unwrap_or("block");
    let overload = o.parse().map_err(|e: crate::recruit::names::NameError| {
        invalid(path, "recruitment", "overload", o, e.0)
    })?;
    Ok(Recruitment {
        criterion,
        strength,
        passive,
        overload,
    })
}

/// `[model]`: reserve strengths must be positive.
fn model(path: &Path, m: &ModelSection) -> Result<(), SetupError> {
    for (c, v) in m.reserves.iter().flatten() {
        positive(path, *v, "model", &format!("reserves.{c}"))?;
    }
    Ok(())
}

/// `[reactions]`: `on` and `in` are names of the joint's bodies by role.
fn reactions(
    path: &Path,
    r: &super::schema::ReactionsSection,
) -> Result<crate::trial::ReactionSettings, SetupError> {
    let mut out = crate::trial::ReactionSettings::default();
    if let Some(v) = &r.on {
        out.on = v.parse().map_err(|e: crate::recruit::names::NameError| {
            invalid(path, "reactions", "on", format!("{v:?}"), e.0)
        })?;
    }
    if let Some(v) = &r.expressed_in {
        out.expressed_in = v.parse().map_err(|e: crate::recruit::names::NameError| {
            invalid(path, "reactions", "in", format!("{v:?}"), e.0)
        })?;
    }
    out.include_actuators = r.include_actuators.unwrap_or(false);
    Ok(out)
}

/// Checks a parsed setup file section by section into a [`Setup`].
pub(super) fn validate(path: &Path, f: SetupFile) -> Result<Setup, SetupError> {
    let name = path
        .file_stem()
        .map_or("setup".into(), |s| s.to_string_lossy().into_owned());
    let (model_file, motion_file) = input_files(path, &f)?;
    let filter = motion(path, &f.motion)?;
    let loads = loads(path, &f.loads)?;
    let window = window(path, &f.window)?;
    let rec = recruitment(path, &f.recruitment)?;
    model(path, &f.model)?;
    let r = &f.recruitment;
    let output_dir = f
        .output
        .dir
        .clone()
        .map(PathBuf::from)
        .unwrap_or_else(|| PathBuf::from("out").join(&name));
    Ok(Setup {
        path: path.to_path_buf(),
        description: f.description.clone().unwrap_or_default(),
        data_source: f.data_source.clone(),
        name,
        model_file,
        muscles: f.model.muscles.clone(),
        path_alternatives: f.model.path_alternatives.clone().unwrap_or_default(),
        actuator_files: f
            .model
            .actuators
            .iter()
            .flatten()
            .map(PathBuf::from)
            .collect(),
        reserves: f.model.reserves.clone().unwrap_or_default(),
        motion_file,
        in_degrees: f.motion.in_degrees,
        filter,
        fixed: f.motion.fixed.clone().unwrap_or_default(),
        columns: f.motion.columns.clone().unwrap_or_default(),
        loads,
        feet: f.loads.feet.clone().unwrap_or_default(),
        window,
        samples: f.window.samples,
        criterion: rec.criterion,
        upper_bound: r.upper_bound.unwrap_or(true),
        overload: rec.overload,
        strength: rec.strength,
        passive: rec.passive,
        coordinates: r.coordinates.clone(),
        exclude_coordinates: r.exclude_coordinates.clone().unwrap_or_default(),
        block_splitting: r.block_splitting.unwrap_or(true),
        output_dir,
        plots: f.output.plots.unwrap_or(true),
        sto: f.output.sto.unwrap_or(true),
        muscle_model: muscle_model::validate(path, &f.muscle_model)?,
        reactions: reactions(path, &f.reactions)?,
    })
}
