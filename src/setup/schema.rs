//! The setup file as written: every key optional so that a setup can inherit from a `base`
//! and state only its differences. `deny_unknown_fields` everywhere: a misspelt key is an error
//! that names the key and its line.

use super::values;
use serde::Deserialize;
use std::collections::BTreeMap;

/// One setup file, before inheritance.
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct SetupFile {
    /// Another setup file (relative to this one) whose values this file overrides.
    pub base: Option<String>,
    /// A one-line description for reports.
    pub description: Option<String>,
    /// Where the input files come from, shown when one is missing (e.g. data that is not
    /// shipped with the repository).
    pub data_source: Option<String>,
    /// What model to use.
    #[serde(default)]
    pub model: ModelSection,
    /// The measured motion.
    #[serde(default)]
    pub motion: MotionSection,
    /// External loads.
    #[serde(default)]
    pub loads: LoadsSection,
    /// Time window and sampling.
    #[serde(default)]
    pub window: WindowSection,
    /// Recruitment criterion and strength.
    #[serde(default)]
    pub recruitment: RecruitmentSection,
    /// Outputs.
    #[serde(default)]
    pub output: OutputSection,
    /// How joint reactions are reported.
    #[serde(default)]
    pub reactions: ReactionsSection,
    /// The dynamic muscle model (Virtual Muscle).
    #[serde(default)]
    pub muscle_model: super::muscle_model::MuscleModelSection,
}

/// `[model]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ModelSection {
    /// Model file: recruit TOML model or OpenSim `.osim`.
    pub file: Option<String>,
    /// Muscles to keep (default: all of the model's).
    pub muscles: Option<Vec<String>>,
    /// Per muscle, the name of an alternative path defined in the model to use instead.
    pub path_alternatives: Option<BTreeMap<String, String>>,
    /// OpenSim actuator set file(s) to add (reserves, residuals).
    pub actuators: Option<Vec<String>>,
    /// Reserve actuators to add on coordinates: coordinate name → optimal force (N·m or N).
    #[serde(default, deserialize_with = "values::positive_map")]
    pub reserves: Option<BTreeMap<String, f64>>,
}

/// `[motion]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct MotionSection {
    /// Motion file: CSV (SI, radians, unless `in_degrees`), `.mot` or `.sto`.
    pub file: Option<String>,
    /// Override for files without an `inDegrees` header (CSV): rotational columns in degrees.
    pub in_degrees: Option<bool>,
    /// `none`, `butterworth` or `opensim`.
    pub filter: Option<String>,
    /// Low-pass cut-off, Hz.
    #[serde(default, deserialize_with = "values::positive")]
    pub lowpass_hz: Option<f64>,
    /// Butterworth order (total, forward and backward).
    pub filter_order: Option<usize>,
    /// Coordinates held at a value (rad or m) instead of read from the motion.
    #[serde(default, deserialize_with = "values::finite_map")]
    pub fixed: Option<BTreeMap<String, f64>>,
    /// Per coordinate, where its column is and how to convert it.
    pub columns: Option<BTreeMap<String, ColumnSpec>>,
}

/// How one coordinate is read from the motion table.
#[derive(Debug, Default, Clone, Deserialize, PartialEq)]
#[serde(deny_unknown_fields)]
pub struct ColumnSpec {
    /// Source column label (default: the coordinate's name).
    pub column: Option<String>,
    /// Multiply by this (e.g. −1 for the seed's negated angle conventions). Default 1.
    #[serde(default, deserialize_with = "values::finite")]
    pub sign: Option<f64>,
    /// Added after the sign, in the coordinate's SI unit (rad or m). Default 0.
    #[serde(default, deserialize_with = "values::finite")]
    pub offset: Option<f64>,
    /// Unit of the column: `rad`, `deg`, `m` or `mm`.
    pub unit: Option<String>,
}

/// `[loads]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct LoadsSection {
    /// A table with `grf_<r|l>_<force|point|torque>_<x|y|z>` columns (ground frame).
    pub grf: Option<String>,
    /// An OpenSim ExternalLoads `.xml` (with its data file).
    pub external_loads: Option<String>,
    /// Body of each side's foot: `{ r = "calcn_r", l = "calcn_l" }` (default from the model).
    pub feet: Option<BTreeMap<String, String>>,
    /// Ignore the loads (swing-phase analyses of one leg).
    pub none: Option<bool>,
}

/// `[window]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct WindowSection {
    /// `swing`, `stance`, `cycle` or `all`.
    pub phase: Option<String>,
    /// `right` or `left`.
    pub side: Option<String>,
    /// Explicit start time, s (instead of a phase).
    #[serde(default, deserialize_with = "values::finite")]
    pub start: Option<f64>,
    /// Explicit end time, s.
    #[serde(default, deserialize_with = "values::finite")]
    pub end: Option<f64>,
    /// Number of samples over the window (default: the motion's own frames in the window;
    /// 2 to 5000, see [`super::Samples`]).
    #[serde(default, deserialize_with = "values::samples")]
    pub samples: Option<usize>,
    /// Vertical-GRF threshold for gait events, N.
    #[serde(default, deserialize_with = "values::positive")]
    pub threshold_n: Option<f64>,
}

/// `[recruitment]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct RecruitmentSection {
    /// `linear`, `quadratic`, `polynomial`, `minmax-strict`, `minmax-aux` or `minmax`, or a
    /// short form `poly3`.
    pub criterion: Option<String>,
    /// Polynomial power p > 1.
    #[serde(default, deserialize_with = "values::finite")]
    pub power: Option<f64>,
    /// Linear term weight of the quadratic criterion.
    #[serde(default, deserialize_with = "values::finite")]
    pub linear_weight: Option<f64>,
    /// Min/max aux: weight of Σa.
    #[serde(default, deserialize_with = "values::finite")]
    pub eps1: Option<f64>,
    /// Min/max aux: weight of Σa².
    #[serde(default, deserialize_with = "values::finite")]
    pub eps2: Option<f64>,
    /// Upper activity bound a ≤ 1 for muscles.
    pub upper_bound: Option<bool>,
    /// Scope of the overload fallback: `block` (only the infeasible independent block falls
    /// back to min/max; default) or `frame` (the whole frame, as AnyBody).
    pub overload: Option<String>,
    /// `constant` (F0), `virtual-muscle` or `hill` (rigid-tendon force–length–velocity), or
    /// `opensim` / `opensim-as-released` (each muscle's own OpenSim curves).
    pub strength: Option<String>,
    /// Add passive fibre force as a known force (with the force–length–velocity strengths).
    pub passive: Option<bool>,
    /// Virtual Muscle's L_max (fibre length at maximal anatomical length, in Lo) for the
    /// passive element (seed eq. 4.13); required with `passive = true`.
    #[serde(default, deserialize_with = "values::positive")]
    pub passive_l_max: Option<f64>,
    /// Coordinates on which equilibrium is enforced (default: all except `exclude_coordinates`).
    pub coordinates: Option<Vec<String>>,
    /// Coordinates on which equilibrium is not enforced.
    pub exclude_coordinates: Option<Vec<String>>,
    /// Split frames into independent blocks.
    pub block_splitting: Option<bool>,
}

/// `[output]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct OutputSection {
    /// Output folder (relative to the current directory when given on the command line,
    /// relative to the setup file here).
    pub dir: Option<String>,
    /// Write PNG and SVG plots.
    pub plots: Option<bool>,
    /// Also write OpenSim `.sto` copies of the CSV tables.
    pub sto: Option<bool>,
}

/// `[reactions]`
#[derive(Debug, Default, Clone, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct ReactionsSection {
    /// Body the reaction acts on: `child` (default) or `parent`.
    pub on: Option<String>,
    /// Frame the reaction is expressed in: `child` (default), `parent` or `ground`.
    #[serde(rename = "in")]
    pub expressed_in: Option<String>,
    /// Keep the generalized forces of coordinate actuators and moving path points in the
    /// reaction, as OpenSim's JointReaction does (default false).
    pub include_actuators: Option<bool>,
}

macro_rules! merge_fields {
    ($child:expr, $base:expr, $($f:ident),*) => {
        $( if $child.$f.is_none() { $child.$f = $base.$f.clone(); } )*
    };
}

impl SetupFile {
    /// Fills every key this file leaves unset from `base`. Tables (maps) are merged key by key,
    /// this file winning. Keys that exclude each other are replaced as a group: a file that
    /// gives `[window] start`/`end` replaces an inherited `phase` (and a `phase` replaces
    /// inherited times); `[loads] grf`, `external_loads` and `none` replace each other.
    pub fn inherit(&mut self, base: &SetupFile) {
        let (times, phase) = (
            self.window.start.is_some() || self.window.end.is_some(),
            self.window.phase.is_some(),
        );
        let (grf, xml, none) = (
            self.loads.grf.is_some(),
            self.loads.external_loads.is_some(),
            self.loads.none == Some(true),
        );
        merge_fields!(self, base, description, data_source);
        merge_fields!(self.model, base.model, file, muscles, actuators);
        merge_map(
            &mut self.model.path_alternatives,
            &base.model.path_alternatives,
        );
        merge_map(&mut self.model.reserves, &base.model.reserves);
        merge_fields!(
            self.motion,
            base.motion,
            file,
            in_degrees,
            filter,
            lowpass_hz,
            filter_order
        );
        merge_map(&mut self.motion.fixed, &base.motion.fixed);
        merge_map(&mut self.motion.columns, &base.motion.columns);
        merge_fields!(self.loads, base.loads, grf, external_loads, none);
        merge_map(&mut self.loads.feet, &base.loads.feet);
        merge_fields!(
            self.window,
            base.window,
            phase,
            side,
            start,
            end,
            samples,
            threshold_n
        );
        merge_fields!(
            self.recruitment,
            base.recruitment,
            criterion,
            power,
            linear_weight,
            eps1,
            eps2,
            upper_bound,
            overload,
            strength,
            passive,
            passive_l_max,
            coordinates,
            exclude_coordinates,
            block_splitting
        );
        merge_fields!(self.output, base.output, dir, plots, sto);
        merge_fields!(
            self.reactions,
            base.reactions,
            on,
            expressed_in,
            include_actuators
        );
        self.muscle_model.inherit(&base.muscle_model);
        if times && !phase {
            self.window.phase = None;
        }
        if phase && !times {
            self.window.start = None;
            self.window.end = None;
        }
        if grf || xml || none {
            let keep = |own: bool, v: &mut Option<String>| {
                if !own {
                    *v = None;
                }
            };
            keep(grf, &mut self.loads.grf);
            keep(xml, &mut self.loads.external_loads);
            if !none {
                self.loads.none = None;
            }
        }
    }
}

fn merge_map<V: Clone>(
    child: &mut Option<BTreeMap<String, V>>,
    base: &Option<BTreeMap<String, V>>,
) {
    if let Some(b) = base {
        let c = child.get_or_insert_with(BTreeMap::new);
        for (k, v) in b {
            c.entry(k.clone()).or_insert_with(|| v.clone());
        }
    }
}
