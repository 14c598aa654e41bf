//! Setup files: one TOML file says what to analyse (model, motion, loads, time window) and how
//! (filter, recruitment criterion, strength model, outputs). A setup may name a `base` setup
//! and state only its differences; paths are relative to the file that states them.
//!
//! Reading validates everything into a [`Setup`] with absolute paths and typed choices, so the
//! analysis code never sees strings; unknown keys and bad values are errors naming the file,
//! line and key.

mod count;
pub mod muscle_model;
mod names;
mod overrides;
mod schema;
mod validate;
mod values;

pub use count::{Count, CountError, CountKind, SampleCount, Samples, SweepCount, SweepPoints};
pub use overrides::{Override, read_setup_with};
pub use schema::{ColumnSpec, SetupFile};
pub use values::{MAX_MAGNITUDE, check as check_value};

use crate::recruit::Criterion;
use std::collections::BTreeMap;
use std::path::{Path, PathBuf};

/// Errors reading a setup.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum SetupError {
    /// The file could not be read.
    #[error("{path}: cannot read setup file: {source}")]
    Io {
        /// File.
        path: String,
        /// Cause.
        source: std::io::Error,
    },
    /// TOML syntax error, unknown key or wrong type.
    #[error("{path}:{line}:{column}: {message}")]
    Syntax {
        /// File.
        path: String,
        /// 1-based line.
        line: usize,
        /// 1-based column.
        column: usize,
        /// The parser's message (names the key).
        message: String,
    },
    /// A value is not allowed.
    #[error("{path}: [{section}] {key} = {value}: {message}")]
    Invalid {
        /// File that set the value (or the setup that lacks it).
        path: String,
        /// Section.
        section: &'static str,
        /// Key.
        key: String,
        /// The value as written.
        value: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// An override (`--set`, `--model`, a manifest cell) names an unknown key, has a value that
    /// does not fit its key, or makes the setup invalid.
    #[error("{origin}: {key} = {value}: {message}")]
    Override {
        /// Where the override was given (the option, or the manifest file, line and column).
        origin: String,
        /// The key in dotted form.
        key: String,
        /// The value as given.
        value: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// `base` files refer to each other in a loop.
    #[error("{path}: setup inheritance loop through base = '{base}'")]
    BaseLoop {
        /// File.
        path: String,
        /// The base that closes the loop.
        base: String,
    },
}

/// The filter applied to raw motion before differentiation.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum FilterChoice {
    /// No filtering (the motion is already smooth, or carries its own speeds and accelerations).
    None,
    /// Zero-lag Butterworth low-pass.
    Butterworth {
        /// Cut-off, Hz.
        cutoff_hz: f64,
        /// Total order (both passes).
        order: usize,
    },
    /// OpenSim's inverse-dynamics tool preset.
    OpenSim {
        /// Cut-off, Hz.
        cutoff_hz: f64,
    },
}

/// Which part of the trial to analyse.
#[derive(Debug, Clone, Copy, PartialEq)]
pub enum WindowChoice {
    /// The whole motion.
    All,
    /// Between two times, s.
    Times {
        /// Start, s.
        start: f64,
        /// End, s.
        end: f64,
    },
    /// A gait phase found by the gait-event detector.
    Phase {
        /// Swing, stance or cycle.
        phase: GaitPhase,
        /// Right or left foot.
        side: Side,
        /// Vertical-GRF threshold, N.
        threshold_n: f64,
    },
}

/// Gait phases a window can select.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum GaitPhase {
    /// Toe-off to the next heel strike of the same foot.
    Swing,
    /// Heel strike to the next toe-off.
    Stance,
    /// Heel strike to the next heel strike.
    Cycle,
}

/// Body side.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum Side {
    /// Right (`_r`, GRF prefix `grf_r_`).
    Right,
    /// Left (`_l`, GRF prefix `grf_l_`).
    Left,
}

/// Strength model choice for recruitment.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub enum StrengthChoice {
    /// N = F0 (AnyBody's simple muscle; OpenSim SO without muscle physiology).
    Constant,
    /// Rigid tendon with the seed's Virtual Muscle force–length–velocity curves.
    VirtualMuscle,
    /// Rigid tendon with the simple Hill curves (seed eqs. 3.2–3.3).
    Hill,
    /// Each muscle's own OpenSim curves, rigid tendon, no passive force (OpenSim SO with
    /// `use_muscle_physiology = true`): `opensim`, or `opensim-as-released` for OpenSim 4.6's
    /// pennation slips ([`crate::muscle::opensim::OpensimConvention`]).
    OpenSim(crate::muscle::opensim::OpensimConvention),
}

/// Where the external loads come from.
#[derive(Debug, Clone, PartialEq)]
pub enum LoadsChoice {
    /// No external loads.
    None,
    /// A table in recruit's GRF column convention.
    Table(PathBuf),
    /// An OpenSim ExternalLoads `.xml`.
    ExternalLoads(PathBuf),
}

/// A validated setup.
#[derive(Debug, Clone, PartialEq)]
pub struct Setup {
    /// The setup file itself.
    pub path: PathBuf,
    /// Setup name (file stem).
    pub name: String,
    /// Description.
    pub description: String,
    /// Where the inputs come from (for messages about missing files).
    pub data_source: Option<String>,
    /// Model file.
    pub model_file: PathBuf,
    /// Muscles kept (`None`: all).
    pub muscles: Option<Vec<String>>,
    /// Alternative paths per muscle.
    pub path_alternatives: BTreeMap<String, String>,
    /// OpenSim actuator files to add.
    pub actuator_files: Vec<PathBuf>,
    /// Reserves to add: coordinate → optimal force.
    pub reserves: BTreeMap<String, f64>,
    /// Motion file.
    pub motion_file: PathBuf,
    /// Declared degrees for files without a header flag.
    pub in_degrees: Option<bool>,
    /// Filter.
    pub filter: FilterChoice,
    /// Fixed coordinates.
    pub fixed: BTreeMap<String, f64>,
    /// Column mapping.
    pub columns: BTreeMap<String, ColumnSpec>,
    /// External loads.
    pub loads: LoadsChoice,
    /// Foot body per side (`r`, `l`).
    pub feet: BTreeMap<String, String>,
    /// Time window.
    pub window: WindowChoice,
    /// Samples over the window (`None`: the motion's own frames).
    pub samples: Option<usize>,
    /// Criterion.
    pub criterion: Criterion,
    /// Upper activity bound.
    pub upper_bound: bool,
    /// Scope of the overload fallback.
    pub overload: crate::recruit::OverloadFallback,
    /// Strength model.
    pub strength: StrengthChoice,
    /// Passive fibre force as a known force, with Virtual Muscle's L_max (Lo).
    pub passive: Option<f64>,
    /// Coordinates balanced (`None`: all but `exclude_coordinates`).
    pub coordinates: Option<Vec<String>>,
    /// Coordinates excluded from equilibrium.
    pub exclude_coordinates: Vec<String>,
    /// Block splitting.
    pub block_splitting: bool,
    /// Output folder.
    pub output_dir: PathBuf,
    /// Plots on.
    pub plots: bool,
    /// `.sto` copies on.
    pub sto: bool,
    /// The dynamic muscle model (`[muscle_model]`).
    pub muscle_model: muscle_model::MuscleModelSettings,
    /// How joint reactions are reported (`[reactions]`).
    pub reactions: crate::trial::ReactionSettings,
}

/// Parses a criterion name as used in setups and on the command line: `linear`, `quadratic`,
/// `polynomial` (with `power`), `polyP` (e.g. `poly3`, `poly2.5`), `minmax-strict`,
/// `minmax-aux` (with `eps1`, `eps2`), `minmax` (one-shot). Parameters are validated.
pub fn criterion_from_name(
    name: &str,
    power: Option<f64>,
    linear_weight: Option<f64>,
    eps1: Option<f64>,
    eps2: Option<f64>,
) -> Result<Criterion, String> {
    let mut c: Criterion = name
        .parse()
        .map_err(|e: crate::recruit::names::NameError| e.0)?;
    match &mut c {
        Criterion::Quadratic { linear_weight: w } => *w = linear_weight.unwrap_or(*w),
        Criterion::Polynomial { power: p } => *p = power.unwrap_or(*p),
        Criterion::MinMaxAux { eps1: e1, eps2: e2 } => {
            *e1 = eps1.unwrap_or(*e1);
            *e2 = eps2.unwrap_or(*e2);
        }
        _ => {}
    }
    c.validate().map_err(|e| e.to_string())?;
    Ok(c)
}

fn line_col(text: &str, offset: usize) -> (usize, usize) {
    let before = &text[..offset.min(text.len())];
    let line = before.matches('\n').count() + 1;
    let column = before.rsplit('\n').next().map_or(0, |l| l.chars().count()) + 1;
    (line, column)
}

fn resolve(dir: &Path, p: &mut Option<String>) {
    if let Some(s) = p {
        let path = Path::new(s.as_str());
        if path.is_relative() {
            *s = dir.join(path).to_string_lossy().into_owned();
        }
    }
}

/// Reads one file (no inheritance), with its paths made absolute.
fn read_one(path: &Path) -> Result<SetupFile, SetupError> {
    let p = path.display().to_string();
    let text = crate::io::read_input_text(path).map_err(|source| SetupError::Io {
        path: p.clone(),
        source,
    })?;
    let mut file: SetupFile = toml::from_str(&text).map_err(|e| {
        let (line, column) = e.span().map_or((0, 0), |s| line_col(&text, s.start));
        SetupError::Syntax {
            path: p.clone(),
            line,
            column,
            message: e.message().to_string(),
        }
    })?;
    let dir = path.parent().unwrap_or(Path::new("."));
    resolve(dir, &mut file.model.file);
    resolve(dir, &mut file.motion.file);
    resolve(dir, &mut file.loads.grf);
    resolve(dir, &mut file.loads.external_loads);
    resolve(dir, &mut file.output.dir);
    if let Some(list) = &mut file.model.actuators {
        for a in list.iter_mut() {
            let mut o = Some(a.clone());
            resolve(dir, &mut o);
            *a = o.unwrap_or_default();
        }
    }
    Ok(file)
}

/// Reads a setup file, follows its `base` chain, and validates the result.
pub fn read_setup(path: &Path) -> Result<Setup, SetupError> {
    validate::validate(path, read_merged(path)?)
}

/// Reads a setup file and follows its `base` chain: every key the file or one of its bases
/// sets, the nearest winning, paths absolute. Not yet validated.
fn read_merged(path: &Path) -> Result<SetupFile, SetupError> {
    let mut file = read_one(path)?;
    let mut seen = vec![std::fs::canonicalize(path).unwrap_or_else(|_| path.to_path_buf())];
    let mut base = file.base.clone();
    let mut current = path.to_path_buf();
    while let Some(b) = base {
        let dir = current.parent().unwrap_or(Path::new(".")).to_path_buf();
        let bpath = dir.join(&b);
        if b.trim().is_empty() || !bpath.is_file() {
            return Err(invalid(
                &current,
                "top level",
                "base",
                format!("{b:?}"),
                format!(
                    "{} is not a setup file (base names another setup file, relative to this one)",
                    bpath.display()
                ),
            ));
        }
        let canon = std::fs::canonicalize(&bpath).map_err(|source| SetupError::Io {
            path: format!("{} (base of {})", bpath.display(), current.display()),
            source,
        })?;
        if seen.contains(&canon) {
            return Err(SetupError::BaseLoop {
                path: current.display().to_string(),
                base: b,
            });
        }
        seen.push(canon);
        let parent = read_one(&bpath)?;
        file.inherit(&parent);
        base = parent.base.clone();
        current = bpath;
    }
    Ok(file)
}

fn invalid(
    path: &Path,
    section: &'static str,
    key: &str,
    value: impl std::fmt::Display,
    message: impl Into<String>,
) -> SetupError {
    SetupError::Invalid {
        path: path.display().to_string(),
        section,
        key: key.to_string(),
        value: value.to_string(),
        message: message.into(),
    }
}
