//! The EMG setup file (`recruit emg <setup>`, e.g. `problems/rajagopal-emg-ankle.toml`): which
//! EMG, muscles, target, windows, grid and calibration. Paths are relative to the file; unknown
//! keys and bad values are errors naming the file (and line, or setting).
//!
//! The `[muscle_model]` section is the Virtual Muscle's own (`crate::setup::muscle_model`) and is
//! handed to it unchanged.

use super::calibrate::{CalibrationSettings, FitMeasure};
use super::compare::CompareSettings;
use super::cost::{Cost, CostSettings};
use super::error::EmgError;
use super::filter::Pass;
use super::grid::FactorAxis;
use super::model::NeuralModel;
use super::neural::NeuralActivation;
use super::processing::{EmgProcessing, Normalisation, Stage};
use super::recording::ChannelMap;
use super::tables::TargetKind;
use serde::Deserialize;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FileSchema {
    description: Option<String>,
    data_source: Option<String>,
    emg: EmgSchema,
    muscles: MusclesSchema,
    target: TargetSchema,
    window: WindowSchema,
    holdout: Option<WindowSchema>,
    grid: GridSchema,
    #[serde(default)]
    cost: CostSchema,
    #[serde(default)]
    neural: NeuralSchema,
    #[serde(default)]
    calibrate: CalibrateSchema,
    muscle_model: Option<toml::Table>,
    #[serde(default)]
    compare: CompareSchema,
    output: Option<OutputSchema>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct EmgSchema {
    file: String,
    stage: Option<Stage>,
    highpass: Option<bool>,
    highpass_hz: Option<f64>,
    bandpass_upper_hz: Option<f64>,
    pass_order: Option<usize>,
    envelope_hz: Option<f64>,
    pass: Option<Pass>,
    normalisation: Option<String>,
    mvc: Option<BTreeMap<String, f64>>,
    delay_s: Option<f64>,
    /// Read as a table (sorted by key without toml's `preserve_order`); put back in the
    /// written order by [`channel_order`].
    channels: toml::Table,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct MusclesSchema {
    parameters: String,
    lengths: String,
    moment_arms: String,
    lowpass_hz: Option<f64>,
    lowpass: Option<bool>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct TargetSchema {
    kind: Option<TargetKind>,
    generalized_forces: String,
    coordinate: String,
    reference_muscle: String,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct WindowSchema {
    start: f64,
    end: f64,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct GridSchema {
    factor: Vec<FactorSchema>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct FactorSchema {
    name: String,
    muscles: Vec<String>,
    start: Option<f64>,
    step: f64,
    count: usize,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CostSchema {
    band_n: Option<f64>,
    window_s: Option<f64>,
    rate_hz: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct NeuralSchema {
    kind: Option<String>,
    c1: Option<f64>,
    c2: Option<f64>,
    shape: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CalibrateSchema {
    measure: Option<String>,
    strength: Option<bool>,
    tendon_slack: Option<bool>,
    neural: Option<bool>,
    max_curves: Option<usize>,
    initial_step: Option<f64>,
}

#[derive(Deserialize, Default)]
#[serde(deny_unknown_fields)]
struct CompareSchema {
    setup: Option<String>,
    criteria: Option<Vec<String>>,
    factors_cost: Option<String>,
    factors: Option<BTreeMap<String, f64>>,
}

#[derive(Deserialize)]
#[serde(deny_unknown_fields)]
struct OutputSchema {
    dir: Option<String>,
}

/// A validated EMG setup with absolute paths.
#[derive(Clone, Debug)]
pub struct EmgSetup {
    /// The setup file.
    pub path: PathBuf,
    /// Its stem, e.g. `rajagopal-emg-ankle`.
    pub name: String,
    /// Free text.
    pub description: String,
    /// The EMG recording.
    pub emg_file: PathBuf,
    /// The EMG chain.
    pub processing: EmgProcessing,
    /// Channel → muscles.
    pub channels: ChannelMap,
    /// Muscle parameter CSV.
    pub parameters: PathBuf,
    /// MTU length table.
    pub lengths: PathBuf,
    /// Moment-arm table about the target coordinate.
    pub moment_arms: PathBuf,
    /// Low-pass of the lengths before differentiation, Hz. Default 6 Hz.
    pub lengths_lowpass_hz: Option<f64>,
    /// Force (default) or moment target.
    pub target_kind: TargetKind,
    /// The inverse-dynamics table.
    pub generalized_forces: PathBuf,
    /// Target coordinate, e.g. `ankle_angle_r`.
    pub coordinate: String,
    /// Muscle whose moment arm turns the moment into a force, e.g. `soleus_r`.
    pub reference_muscle: String,
    /// Analysis (grid and calibration) window, s.
    pub window: (f64, f64),
    /// Held-out window for the calibration, s.
    pub holdout: Option<(f64, f64)>,
    /// Cost settings.
    pub costs: CostSettings,
    /// The two grid axes.
    pub axes: [FactorAxis; 2],
    /// EMG → neural input.
    pub neural: NeuralModel,
    /// Calibration settings.
    pub calibration: CalibrationSettings,
    /// `--compare`'s settings (`[compare]`).
    pub compare: CompareSettings,
    /// The Virtual Muscle's `[muscle_model]` section, as written.
    pub muscle_model: Option<toml::Table>,
    /// Output folder from `[output] dir`.
    pub out_dir: Option<PathBuf>,
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

/// Order of the keys of the `[emg.channels]` table as written in `text`.
fn channel_order(text: &str, keys: &[String]) -> Vec<String> {
    let start = text.find("[emg.channels]").map_or(0, |i| i + 14);
    let mut found: Vec<(usize, String)> = keys
        .iter()
        .map(|k| {
            let pos = text[start..]
                .lines()
                .scan(start, |off, l| {
                    let here = *off;
                    *off += l.len() + 1;
                    Some((here, l))
                })
                .find(|(_, l)| {
                    let t = l.trim_start();
                    t.strip_prefix(k.as_str())
                        .is_some_and(|r| r.trim_start().starts_with('='))
                })
                .map_or(usize::MAX, |(o, _)| o);
            (pos, k.clone())
        })
        .collect();
    found.sort();
    found.into_iter().map(|(_, k)| k).collect()
}

/// The `[compare]` section: criteria parsed with the recruitment's spellings, the grid cost
/// that gives the factors (default: the calibration measure's), per-channel factors for the
/// muscles outside the grid (channels of `[emg.channels]`, values ≥ 0).
fn compare_settings(
    c: &CompareSchema,
    calibration: &CalibrationSettings,
    channels: &ChannelMap,
    bad: &dyn Fn(&str, &dyn std::fmt::Display, &str) -> EmgError,
    abs: &dyn Fn(&str) -> PathBuf,
) -> Result<CompareSettings, EmgError> {
    let mut out = CompareSettings {
        setup: c.setup.as_deref().map(abs),
        factors_cost: match calibration.measure {
            FitMeasure::Cost(k) => k,
            FitMeasure::Nrmse => Cost::Squared,
        },
        ..Default::default()
    };
    if let Some(list) = &c.criteria {
        if list.is_empty() {
            return Err(bad(
                "compare.criteria",
                &"[]",
                "name at least one recruitment criterion, e.g. [\"min_max_strict\", \"quadratic\"]",
            ));
        }
        out.criteria = list
            .iter()
            .map(|s| {
                s.parse()
                    .map_err(|e: crate::recruit::names::NameError| bad("compare.criteria", s, &e.0))
            })
            .collect::<Result<_, _>>()?;
    }
    if let Some(k) = &c.factors_cost {
        out.factors_cost = Cost::from_name(k).ok_or_else(|| {
            bad(
                "compare.factors_cost",
                k,
                "choose one of the six cost names: mean, absolute, squared, band, simple-band, simple-area",
            )
        })?;
    }
    for (ch, &v) in c.factors.iter().flatten() {
        if !channels.entries.iter().any(|(c, _)| c == ch) {
            return Err(bad(
                &format!("compare.factors.{ch}"),
                &v,
                "not a channel of [emg.channels]",
            ));
        }
        if !(v >= 0.0 && v.is_finite()) {
            return Err(bad(
                &format!("compare.factors.{ch}"),
                &v,
                "an EMG factor must be ≥ 0",
            ));
        }
        out.factors.insert(ch.clone(), v);
    }
    Ok(out)
}

/// Reads and validates an EMG setup.
pub fn read_emg_setup(path: &Path) -> Result<EmgSetup, EmgError> {
    let file = path.display().to_string();
    let text = std::fs::read_to_string(path).map_err(|source| EmgError::Io {
        file: file.clone(),
        source,
    })?;
    let raw: FileSchema = toml::from_str(&text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(&text, s.start));
        EmgError::setting(
            &format!("{file}:{line}:{column}"),
            "(syntax)",
            "",
            e.message().to_string(),
        )
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    let abs = |p: &str| {
        let p = Path::new(p);
        if p.is_relative() {
            dir.join(p)
        } else {
            p.to_path_buf()
        }
    };
    let bad = |setting: &str, value: &dyn std::fmt::Display, msg: &str| {
        EmgError::setting(&file, setting, value, msg)
    };

    // [emg]
    let d = EmgProcessing::default();
    let e = &raw.emg;
    let normalisation = match e.normalisation.as_deref().unwrap_or("peak") {
        "peak" => Normalisation::Peak,
        "none" => Normalisation::None,
        "mvc" => Normalisation::Mvc(e.mvc.clone().ok_or_else(|| {
            bad(
                "emg.mvc",
                &"(missing)",
                "normalisation = \"mvc\" needs an [emg.mvc] table: one value per channel",
            )
        })?),
        other => {
            return Err(bad(
                "emg.normalisation",
                &other,
                "choose \"peak\" (default), \"mvc\" or \"none\"",
            ));
        }
    };
    let processing = EmgProcessing {
        stage: e.stage.unwrap_or(d.stage),
        highpass_hz: if e.highpass.unwrap_or(true) {
            Some(e.highpass_hz.unwrap_or(30.0))
        } else {
            None
        },
        bandpass_upper_hz: e.bandpass_upper_hz,
        pass_order: e.pass_order.unwrap_or(d.pass_order),
        envelope_hz: e.envelope_hz.unwrap_or(d.envelope_hz),
        pass: e.pass.unwrap_or(d.pass),
        normalisation,
        delay_s: e.delay_s.unwrap_or(d.delay_s),
    };
    let keys: Vec<String> = e.channels.keys().cloned().collect();
    let mut channels = ChannelMap::default();
    for ch in channel_order(&text, &keys) {
        let v = &e.channels[&ch];
        let muscles = v
            .as_array()
            .and_then(|a| {
                a.iter()
                    .map(|m| m.as_str().map(String::from))
                    .collect::<Option<Vec<_>>>()
            })
            .ok_or_else(|| {
                bad(
                    &format!("emg.channels.{ch}"),
                    v,
                    "give a list of muscle names, e.g. [\"gaslat_r\", \"gasmed_r\"]",
                )
            })?;
        channels.entries.push((ch, muscles));
    }
    if channels.entries.is_empty() {
        return Err(bad(
            "emg.channels",
            &"{}",
            "map at least one EMG channel to muscles, e.g. SOL = [\"soleus_r\"]",
        ));
    }

    // [muscles]
    let lengths_lowpass_hz = if raw.muscles.lowpass.unwrap_or(true) {
        Some(raw.muscles.lowpass_hz.unwrap_or(6.0))
    } else {
        None
    };

    // windows
    let win = |w: &WindowSchema, name: &str| -> Result<(f64, f64), EmgError> {
        if !(w.start.is_finite() && w.end.is_finite() && w.end > w.start) {
            return Err(bad(
                &format!("{name}.end"),
                &w.end,
                &format!("must be after {name}.start = {}", w.start),
            ));
        }
        Ok((w.start, w.end))
    };
    let window = win(&raw.window, "window")?;
    let holdout = raw
        .holdout
        .as_ref()
        .map(|w| win(w, "holdout"))
        .transpose()?;

    // [cost]
    let cd = CostSettings::default();
    let costs = CostSettings {
        band_n: raw.cost.band_n.unwrap_or(cd.band_n),
        window_s: raw.cost.window_s.unwrap_or(cd.window_s),
        rate_hz: raw.cost.rate_hz.unwrap_or(cd.rate_hz),
    };
    for (k, v) in [
        ("cost.band_n", costs.band_n),
        ("cost.window_s", costs.window_s),
        ("cost.rate_hz", costs.rate_hz),
    ] {
        if !(v > 0.0 && v.is_finite()) {
            return Err(bad(k, &v, "must be positive"));
        }
    }

    // [grid]
    if raw.grid.factor.len() != 2 {
        return Err(bad(
            "grid.factor",
            &raw.grid.factor.len(),
            "the grid takes exactly two [[grid.factor]] axes (a group of muscles counts as one)",
        ));
    }
    let axes: Vec<FactorAxis> = raw
        .grid
        .factor
        .iter()
        .map(|f| FactorAxis {
            name: f.name.clone(),
            muscles: f.muscles.clone(),
            start: f.start.unwrap_or(0.0),
            step: f.step,
            count: f.count,
        })
        .collect();
    for (i, a) in axes.iter().enumerate() {
        a.validate(&file, &format!("grid.factor[{i}]"))?;
        for m in &a.muscles {
            if channels.channel_of(m).is_none() {
                return Err(bad(
                    &format!("grid.factor[{i}].muscles"),
                    m,
                    "this muscle has no EMG: map a channel to it in [emg.channels]",
                ));
            }
        }
    }
    let axes = [axes[0].clone(), axes[1].clone()];

    // [neural]
    let nd = NeuralActivation::default();
    let neural = match raw.neural.kind.as_deref().unwrap_or("linear") {
        "linear" => NeuralModel::Linear,
        "ceinms" => {
            let na = NeuralActivation {
                c1: raw.neural.c1.unwrap_or(nd.c1),
                c2: raw.neural.c2.unwrap_or(nd.c2),
                shape: raw.neural.shape.unwrap_or(nd.shape),
                delay_samples: 0,
            };
            na.validate(&file)?;
            NeuralModel::Ceinms(na)
        }
        other => {
            return Err(bad(
                "neural.kind",
                &other,
                "choose \"linear\" (the seed's frequency = factor × EMG, default) or \"ceinms\"",
            ));
        }
    };

    // [calibrate]
    let mut calibration = CalibrationSettings::default();
    let c = &raw.calibrate;
    if let Some(m) = &c.measure {
        calibration.measure = match m.as_str() {
            "nrmse" => FitMeasure::Nrmse,
            s => FitMeasure::Cost(Cost::from_name(s).ok_or_else(|| {
                bad(
                    "calibrate.measure",
                    &s,
                    "choose absolute, squared (default) or nrmse (or any cost name)",
                )
            })?),
        };
    }
    calibration.strength = c.strength.unwrap_or(false);
    calibration.tendon_slack = c.tendon_slack.unwrap_or(false);
    calibration.neural = c.neural.unwrap_or(false);
    if let Some(n) = c.max_curves {
        if n < 3 {
            return Err(bad("calibrate.max_curves", &n, "at least 3 evaluations"));
        }
        calibration.optimiser.max_evaluations = n;
    }
    if let Some(s) = c.initial_step {
        if !(s > 0.0 && s <= 1.0) {
            return Err(bad(
                "calibrate.initial_step",
                &s,
                "a fraction of each range in (0, 1]",
            ));
        }
        calibration.optimiser.initial_step = s;
    }

    let compare = compare_settings(&raw.compare, &calibration, &channels, &bad, &abs)?;

    let _ = raw.data_source;
    Ok(EmgSetup {
        path: path.to_path_buf(),
        name: path
            .file_stem()
            .map_or("emg".into(), |s| s.to_string_lossy().into_owned()),
        description: raw.description.unwrap_or_default(),
        emg_file: abs(&e.file),
        processing,
        channels,
        parameters: abs(&raw.muscles.parameters),
        lengths: abs(&raw.muscles.lengths),
        moment_arms: abs(&raw.muscles.moment_arms),
        lengths_lowpass_hz,
        target_kind: raw.target.kind.unwrap_or_default(),
        generalized_forces: abs(&raw.target.generalized_forces),
        coordinate: raw.target.coordinate,
        reference_muscle: raw.target.reference_muscle,
        window,
        holdout,
        costs,
        axes,
        neural,
        calibration,
        compare,
        muscle_model: raw.muscle_model,
        out_dir: raw.output.and_then(|o| o.dir).map(|d| abs(&d)),
    })
}
