//! Loading what an analysis needs: the model, its motion and the external loads, each from the
//! formats the readers support, with the setup's conversions applied.

use super::PipelineError;
use crate::dynamics::{ExternalLoad, Workspace, forward_kinematics};
use crate::io::{ExternalLoads, ExternalLoadsFile, read_external_loads, read_model};
use crate::model::{CoordinateKind, Model};
use crate::motion::{
    ColumnMapping, GroundReactions, Kinematics, Processing, Side, SmoothKinematics,
    kinematics_from_table, read_table,
};
use std::path::{Path, PathBuf};

/// Reads a model (`.toml` or `.osim`); returns it with the reader's warnings as text.
pub fn load_model(path: &Path) -> Result<(Model, Vec<String>), PipelineError> {
    let (model, warnings) = read_model(path)?;
    Ok((model, warnings.iter().map(|w| w.to_string()).collect()))
}

/// A model and a motion as files, with how to read the motion: the input every per-frame
/// analysis starts from.
#[derive(Clone, Debug, Default)]
pub struct MotionSource {
    /// Model file (`.toml` or `.osim`).
    pub model: PathBuf,
    /// Motion file (CSV, `.mot`, `.sto`).
    pub motion: PathBuf,
    /// How raw positions become q, u, u̇; columns that carry their own speeds and
    /// accelerations are used as they are whatever this says.
    pub processing: Processing,
    /// Column mapping (sign, offset, unit, source column per coordinate).
    pub mapping: ColumnMapping,
    /// Coordinates held at a value instead of read.
    pub fixed: Vec<(String, f64)>,
    /// Declare the motion's rotational columns in degrees (for files without `inDegrees`).
    pub in_degrees: Option<bool>,
}

impl MotionSource {
    /// Reads the model and its motion; returns them with the readers' warnings.
    pub fn load(&self) -> Result<(Model, MotionData, Vec<String>), PipelineError> {
        let (model, mut warnings) = load_model(&self.model)?;
        let motion = load_motion(
            &model,
            &self.motion,
            &self.processing,
            &self.mapping,
            &self.fixed,
            self.in_degrees,
        )?;
        warnings.extend(motion.warnings.iter().cloned());
        Ok((model, motion, warnings))
    }
}

/// Motion of a model's coordinates, processed.
#[derive(Clone, Debug)]
pub struct MotionData {
    /// q, u, u̇ at the processing's frame times.
    pub frames: Kinematics,
    /// The smooth curves (for resampling at any time).
    pub smooth: SmoothKinematics,
    /// Columns ignored, coordinates fixed, ...
    pub warnings: Vec<String>,
}

/// Reads a motion file for `model`: maps its columns to coordinates (`mapping`, `fixed`),
/// converts units at the boundary and builds smooth kinematics with `processing`.
/// `in_degrees` overrides the file's own flag (for CSV, which has none).
pub fn load_motion(
    model: &Model,
    path: &Path,
    processing: &Processing,
    mapping: &ColumnMapping,
    fixed: &[(String, f64)],
    in_degrees: Option<bool>,
) -> Result<MotionData, PipelineError> {
    motion_from_table(
        model,
        read_table(path)?,
        processing,
        mapping,
        fixed,
        in_degrees,
    )
}

/// [`load_motion`] of a motion table already read (`read_table`).
pub fn motion_from_table(
    model: &Model,
    mut table: crate::motion::Table,
    processing: &Processing,
    mapping: &ColumnMapping,
    fixed: &[(String, f64)],
    in_degrees: Option<bool>,
) -> Result<MotionData, PipelineError> {
    if let Some(d) = in_degrees {
        table.in_degrees = Some(d);
    }
    let coords: Vec<(String, CoordinateKind)> = model
        .coordinates
        .iter()
        .map(|c| (c.name.clone(), c.kind))
        .collect();
    // OpenSim leaves columns of "coupled" coordinates in radians in an inDegrees file.
    let mut mapping = mapping.clone();
    if table.in_degrees == Some(true) {
        for &c in &model.coupled_motion {
            let m = mapping
                .coordinates
                .entry(model.coordinates[c].name.clone())
                .or_default();
            if m.unit.is_none() && model.coordinates[c].kind == CoordinateKind::Rotational {
                m.unit = Some(crate::motion::Unit::Rad);
            }
        }
    }
    let (frames, smooth, warnings) =
        kinematics_from_table(&table, &coords, &mapping, fixed, processing)?;
    Ok(MotionData {
        frames,
        smooth,
        warnings,
    })
}

/// An `.xml` beside `data` that names it (its ExternalLoads file), if any.
fn external_loads_naming(data: &Path) -> Option<PathBuf> {
    let name = data.file_name()?.to_string_lossy().into_owned();
    let dir = data
        .parent()
        .filter(|d| !d.as_os_str().is_empty())
        .unwrap_or(Path::new("."));
    let mut found: Vec<PathBuf> = std::fs::read_dir(dir)
        .ok()?
        .filter_map(|e| e.ok().map(|e| e.path()))
        .filter(|p| p.extension().is_some_and(|e| e.eq_ignore_ascii_case("xml")))
        .filter(|p| {
            std::fs::read_to_string(p)
                .is_ok_and(|t| t.contains("ExternalLoads") && t.contains(&name))
        })
        .collect();
    found.sort();
    found.into_iter().next()
}

/// External loads of a trial, from either source.
#[derive(Clone, Debug)]
pub enum Loads {
    /// None (e.g. a swing phase of one leg).
    None,
    /// A table in recruit's `grf_<r|l>_*` convention, acting on the model's feet.
    Table {
        /// The table's loads.
        reactions: GroundReactions,
        /// Body of the right and left foot.
        feet: [Option<usize>; 2],
    },
    /// OpenSim ExternalLoads.
    External(ExternalLoads),
}

impl Loads {
    /// Reads a GRF table in recruit's convention for `model` (its feet must exist for every side
    /// the table has).
    pub fn from_table(model: &Model, path: &Path) -> Result<Self, PipelineError> {
        let ext = path
            .extension()
            .map(|e| e.to_string_lossy().to_ascii_lowercase());
        if ext.as_deref() == Some("xml") {
            return Err(PipelineError::Input(format!(
                "{}: an .xml file is an OpenSim ExternalLoads file, not a ground-reaction table: give it with --external-loads (a setup's [loads] external_loads), not --grf ([loads] grf)",
                path.display()
            )));
        }
        let table = read_table(path)?;
        let has_grf = table.names.iter().any(|n| n.starts_with("grf_"));
        if !has_grf && matches!(ext.as_deref(), Some("mot" | "sto")) {
            return Err(PipelineError::Input(format!(
                "{}: has no grf_<r|l>_<force|point|torque>_<x|y|z> columns, so it is not a table for --grf ([loads] grf); an OpenSim ground-reaction .mot is read through its ExternalLoads file: {}",
                path.display(),
                match external_loads_naming(path) {
                    Some(x) => format!("--external-loads {} ([loads] external_loads)", x.display()),
                    None => "give --external-loads <ExternalLoads.xml> ([loads] external_loads)"
                        .to_string(),
                }
            )));
        }
        let reactions = GroundReactions::from_table(&table)?;
        for (k, present) in [reactions.right.is_some(), reactions.left.is_some()]
            .iter()
            .enumerate()
        {
            if *present && model.feet[k].is_none() {
                return Err(PipelineError::Input(format!(
                    "{}: the table has grf_{}_* columns but model '{}' names no {} foot body (add `feet = {{ right = \"...\", left = \"...\" }}` to its [model] section, or a body named calcn_{} / foot_{})",
                    path.display(),
                    ["r", "l"][k],
                    model.name,
                    ["right", "left"][k],
                    ["r", "l"][k],
                    ["r", "l"][k]
                )));
            }
        }
        Ok(Loads::Table {
            reactions,
            feet: model.feet,
        })
    }

    /// Reads an OpenSim ExternalLoads `.xml` (and its data file) for `model`.
    pub fn from_external_loads(model: &Model, path: &Path) -> Result<Self, PipelineError> {
        Ok(Loads::External(read_external_loads(path, model)?))
    }

    /// The loads of an ExternalLoads file already read ([`crate::io::read_external_loads_file`]),
    /// for `model`.
    pub fn from_external_loads_file(
        model: &Model,
        file: ExternalLoadsFile,
    ) -> Result<Self, PipelineError> {
        Ok(Loads::External(file.resolve(model)?))
    }

    /// What the reader accepted but the user should know (e.g. ExternalLoads columns not in
    /// x, y, z order).
    pub fn warnings(&self) -> &[String] {
        match self {
            Loads::External(x) => &x.warnings,
            _ => &[],
        }
    }

    /// Number of loads evaluated per frame.
    pub fn count(&self) -> usize {
        match self {
            Loads::None => 0,
            Loads::Table { reactions, .. } => {
                usize::from(reactions.right.is_some()) + usize::from(reactions.left.is_some())
            }
            Loads::External(x) => x.len(),
        }
    }

    /// The loads at time `t` into `out` (cleared first). `ws` must hold forward kinematics at
    /// the frame's configuration when loads are expressed in bodies.
    pub fn at(
        &self,
        t: f64,
        ws: &Workspace,
        out: &mut Vec<ExternalLoad>,
    ) -> Result<(), PipelineError> {
        out.clear();
        match self {
            Loads::None => {}
            Loads::Table { reactions, feet } => {
                for (k, side) in [Side::Right, Side::Left].into_iter().enumerate() {
                    let present = if k == 0 {
                        reactions.right.is_some()
                    } else {
                        reactions.left.is_some()
                    };
                    if !present {
                        continue;
                    }
                    let s = reactions.at(side, t)?;
                    out.push(ExternalLoad {
                        body: feet[k].expect("checked in from_table"),
                        force: s.force,
                        point: s.point,
                        torque: s.torque,
                    });
                }
            }
            Loads::External(x) => {
                out.resize(
                    x.len(),
                    ExternalLoad {
                        body: 0,
                        force: Default::default(),
                        point: Default::default(),
                        torque: Default::default(),
                    },
                );
                x.evaluate(t, ws, out);
            }
        }
        Ok(())
    }

    /// Vertical (ground y) force of one foot against time, for gait events: `(time, Fy)`.
    pub fn vertical_force(&self, model: &Model, side: Side) -> Option<(Vec<f64>, Vec<f64>)> {
        let k = if side == Side::Right { 0 } else { 1 };
        match self {
            Loads::None => None,
            Loads::Table { reactions, .. } => {
                let s = if k == 0 {
                    reactions.right.as_ref()
                } else {
                    reactions.left.as_ref()
                }?;
                Some((
                    reactions.time.clone(),
                    s.force.iter().map(|f| f.y).collect(),
                ))
            }
            Loads::External(x) => {
                let foot = model.feet[k]?;
                let i = x.forces.iter().position(|f| f.body == foot)?;
                if !x.all_in_ground() {
                    return None;
                }
                let ws = Workspace::new(model);
                let mut out = Vec::new();
                let times = x.data.time.clone();
                let mut fy = Vec::with_capacity(times.len());
                for &t in &times {
                    self.at(t, &ws, &mut out).ok()?;
                    fy.push(out[i].force.y);
                }
                Some((times, fy))
            }
        }
    }

    /// Source file, for messages.
    pub fn source(&self) -> String {
        match self {
            Loads::None => "(no loads)".into(),
            Loads::Table { reactions, .. } => reactions.source.clone(),
            Loads::External(x) => x.data.source.clone(),
        }
    }
}

/// The loads of every frame of `kinematics` (one vector per frame). Runs forward kinematics per
/// frame only when the loads need it.
pub fn loads_per_frame(
    model: &Model,
    kinematics: &Kinematics,
    loads: &Loads,
) -> Result<Vec<Vec<ExternalLoad>>, PipelineError> {
    let mut ws = Workspace::new(model);
    let n = model.nv();
    let mut out = Vec::with_capacity(kinematics.frames());
    let mut buf = Vec::new();
    let zeros = vec![0.0; n];
    let needs_kinematics = matches!(loads, Loads::External(x) if !x.all_in_ground());
    let mut q = vec![0.0; n];
    for (f, &t) in kinematics.time.iter().enumerate() {
        if needs_kinematics {
            q.iter_mut()
                .enumerate()
                .for_each(|(c, v)| *v = kinematics.q[(f, c)]);
            forward_kinematics(model, &mut ws, &q, &zeros, &zeros);
        }
        loads.at(t, &ws, &mut buf)?;
        out.push(buf.clone());
    }
    Ok(out)
}
