//! OpenSim 4.x `.osim` model reader (and OpenSim 3/4 actuator `ForceSet` files), matching
//! OpenSim 4.6's interpretation of every element it accepts.
//!
//! # Supported
//!
//! * `Ground`, `BodySet/Body` (`mass`, `mass_center`, `inertia` as `Ixx Iyy Izz Ixy Ixz Iyz`
//!   about the mass centre), `gravity`.
//! * `PhysicalOffsetFrame` anywhere in the model (`socket_parent`, `translation`, `orientation`
//!   as body-fixed X-Y-Z angles), chained offsets; socket paths absolute, relative, or bare
//!   unique names.
//! * `JointSet`: `PinJoint` (rotation about the joint frames' z), `WeldJoint`, `SliderJoint`
//!   (translation along x), `PlanarJoint` (rotation about z, translations along x, y) and
//!   `CustomJoint` with a `SpatialTransform` of six `TransformAxis` (`coordinates`, `axis`,
//!   function): `R = R₁R₂R₃` about the axes (as given, in F), `p = Σ fₖ tₖ` in F, exactly as
//!   Simbody's `MobilizedBody::FunctionBased`. Coordinates are ordered by first appearance in
//!   the transform, as OpenSim does (#3191). Coordinates: `default_value`, `range`, `locked`,
//!   `clamped`; the motion type follows OpenSim's rule (a slope-±1 `LinearFunction` on a
//!   rotation or translation axis), coupled coordinates give a warning.
//! * Functions: `Constant`, `LinearFunction`, `SimmSpline`, `NaturalCubicSpline`,
//!   `PiecewiseLinearFunction`, `PolynomialFunction`, `MultiplierFunction`.
//! * `ForceSet`: `Millard2012EquilibriumMuscle`, `Thelen2003Muscle`,
//!   `DeGrooteFregly2016Muscle` (parameters and OpenSim's control-bound defaults) with a
//!   `GeometryPath` of `PathPoint`, `ConditionalPathPoint` (range widened by OpenSim's 1e-5
//!   activity tolerance) and `MovingPathPoint` (all components driven by one coordinate;
//!   components without one are their function at 0; `location` ignored, as OpenSim does);
//!   `CoordinateActuator`, `PointActuator`, `TorqueActuator`.
//!
//! * `UniversalJoint`, `GimbalJoint`, `BallJoint`, `FreeJoint` (Ball
//!   and Free take the Euler-angle rates as speeds, with a warning).
//! * `ConstraintSet`: `CoordinateCouplerConstraint` with one independent coordinate.
//! * `WrapObjectSet` (bodies and ground): `WrapCylinder`, `WrapSphere`; `PathWrapSet` with
//!   `range` (methods are irrelevant for these two surfaces).
//!
//! # Not supported
//!
//! Errors: other joint types, other function types, transform axes of several coordinates,
//! other constraint types, OpenSim 3 model files (`Version` < 40000; re-save them in OpenSim
//! 4). A muscle whose path cannot be represented (it wraps over a `WrapEllipsoid` or
//! `WrapTorus`, or uses an unsupported path point) is left out of the model with a warning and
//! recorded in [`Model::omitted_muscles`](crate::model::Model::omitted_muscles), so inverse
//! dynamics still runs. Warnings (and ignored): other force types, disabled forces, markers,
//! contact geometry, controllers, probes, components, prescribed coordinate motion.
//!
//! Note for path evaluation: OpenSim clamps a `MovingPathPoint`'s coordinate to the
//! coordinate's range before evaluating its location (not its derivative).

mod constraints;
mod forces;
mod frames;
mod functions;
mod joints;
mod muscle_curves;
mod wraps;
mod xml;

use crate::model::{ActuatorSpec, Body, Model, ModelBuilder, ModelError};
use crate::spatial::{Mat3, Vec3};
use forces::{ForceItem, Names, read_force};
use frames::Frames;
use roxmltree::Document;
use std::path::Path;
pub(crate) use xml::Ctx;
use xml::{child, describe, set_members};

/// A component that was skipped or approximated, with where it is in the file.
#[derive(Clone, Debug, PartialEq)]
pub struct Warning {
    /// File it was found in.
    pub file: String,
    /// 1-based line.
    pub line: u32,
    /// 1-based column.
    pub column: u32,
    /// The element, e.g. `<Marker name="RASI">`.
    pub element: String,
    /// What was done and why.
    pub message: String,
}

impl std::fmt::Display for Warning {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        write!(
            f,
            "{}:{}:{}: {}: {}",
            self.file, self.line, self.column, self.element, self.message
        )
    }
}

/// Errors reading OpenSim files.
#[derive(Debug, thiserror::Error)]
#[non_exhaustive]
pub enum OsimError {
    /// The file could not be read.
    #[error("{file}: cannot read: {source}")]
    Io {
        /// File.
        file: String,
        /// Cause.
        source: std::io::Error,
    },
    /// The file is not well-formed XML.
    #[error("{file}:{line}:{column}: malformed XML: {message}")]
    Xml {
        /// File.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// Parser message.
        message: String,
    },
    /// An element has a bad, missing or dangling value.
    #[error("{file}:{line}:{column}: {element}: {message}")]
    Invalid {
        /// File.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The element.
        element: String,
        /// What is wrong and how to fix it.
        message: String,
    },
    /// An element this reader cannot represent faithfully.
    #[error("{file}:{line}:{column}: {element}: unsupported: {message}")]
    Unsupported {
        /// File.
        file: String,
        /// 1-based line.
        line: u32,
        /// 1-based column.
        column: u32,
        /// The element.
        element: String,
        /// What is unsupported and what to do instead.
        message: String,
    },
    /// A `.mot`/`.sto` data file is malformed (the motion reader's error: it names file, line
    /// and column).
    #[error(transparent)]
    Data(Box<crate::motion::MotionError>),
    /// The elements were read but do not form a valid model.
    #[error("{file}: {source}")]
    Model {
        /// File.
        file: String,
        /// Cause.
        source: ModelError,
    },
}

pub(crate) fn read_text(path: &Path) -> Result<String, OsimError> {
    crate::io::read_input_text(path).map_err(|source| OsimError::Io {
        file: path.display().to_string(),
        source,
    })
}

pub(crate) fn parse_document<'i>(text: &'i str, file: &str) -> Result<Document<'i>, OsimError> {
    Document::parse(text).map_err(|e| {
        let p = e.pos();
        OsimError::Xml {
            file: file.to_string(),
            line: p.row,
            column: p.col,
            message: e.to_string(),
        }
    })
}

/// Reads an OpenSim 4 `.osim` model: the model and the list of what was ignored.
pub fn read_osim(path: impl AsRef<Path>) -> Result<(Model, Vec<Warning>), OsimError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_osim(&text, &path.display().to_string())
}

/// Parses `.osim` text; `file` names it in errors and warnings.
pub fn parse_osim(text: &str, file: &str) -> Result<(Model, Vec<Warning>), OsimError> {
    let builder_and_warnings = parse_osim_builder(text, file)?;
    let (builder, warnings) = builder_and_warnings;
    let model = builder.build().map_err(|source| OsimError::Model {
        file: file.to_string(),
        source,
    })?;
    Ok((model, warnings))
}

/// Parses `.osim` text into a [`ModelBuilder`] (to edit before building).
pub fn parse_osim_builder(
    text: &str,
    file: &str,
) -> Result<(ModelBuilder, Vec<Warning>), OsimError> {
    let doc = parse_document(text, file)?;
    let mut ctx = Ctx::new(file, &doc);
    let root = doc.root_element();
    if root.tag_name().name() != "OpenSimDocument" {
        return Err(ctx.invalid(root, "not an OpenSim document (expected <OpenSimDocument>)"));
    }
    if let Some(v) = root.attribute("Version") {
        match v.trim().parse::<u32>() {
            Ok(v) if v < 40000 => {
                return Err(ctx.unsupported(
                    root,
                    format!("OpenSim 3 model format (Version {v}); open and save it in OpenSim 4 to convert it"),
                ));
            }
            Ok(_) => {}
            Err(_) => return Err(ctx.invalid(root, format!("Version '{v}' is not a number"))),
        }
    }
    let model = child(root, "Model").ok_or_else(|| ctx.invalid(root, "missing <Model>"))?;
    let name = model.attribute("name").unwrap_or("model").to_string();
    let mut builder = ModelBuilder::new(name);
    if let Some(g) = ctx.vec3(model, "gravity")? {
        builder.gravity = g;
    }

    // Bodies.
    let bodyset = child(model, "BodySet").ok_or_else(|| ctx.invalid(model, "missing <BodySet>"))?;
    let mut wrap_objects = wraps::WrapObjects::default();
    for b in set_members(bodyset) {
        if b.tag_name().name() != "Body" {
            ctx.warn(b, "ignored: not a <Body>");
            continue;
        }
        let bname = ctx.name(b)?.to_string();
        if bname == "ground" {
            return Err(ctx.invalid(b, "a body may not be called 'ground'"));
        }
        let mass = ctx.f64_or(b, "mass", 0.0)?;
        if !(mass >= 0.0) || !mass.is_finite() {
            return Err(ctx.invalid(b, format!("mass {mass} kg must be finite and non-negative")));
        }
        let com = ctx.vec3_or(b, "mass_center", Vec3::zeros())?;
        let [ixx, iyy, izz, ixy, ixz, iyz] = ctx.array::<6>(b, "inertia")?.unwrap_or([0.0; 6]);
        let inertia = Mat3::new(ixx, ixy, ixz, ixy, iyy, iyz, ixz, iyz, izz);
        wraps::read_wrap_objects(&mut ctx, b, &bname, &mut wrap_objects)?;
        builder.bodies.push(Body {
            name: bname,
            mass,
            com,
            inertia,
        });
    }
    if let Some(g) = child(model, "Ground") {
        wraps::read_wrap_objects(&mut ctx, g, "ground", &mut wrap_objects)?;
    }
    let body_names: Vec<String> = builder.bodies.iter().map(|b| b.name.clone()).collect();
    let frames = Frames::collect(&ctx, model, &body_names)?;

    // Joints.
    let jointset =
        child(model, "JointSet").ok_or_else(|| ctx.invalid(model, "missing <JointSet>"))?;
    (builder.joints, builder.coupled_motion) = joints::read_joints(&mut ctx, jointset, &frames)?;

    // Forces.
    let mut names = Names {
        bodies: std::iter::once("ground".to_string())
            .chain(body_names)
            .collect(),
        coordinates: builder
            .joints
            .iter()
            .flat_map(|j| j.coordinates.iter().map(|c| c.name.clone()))
            .collect(),
    };
    names.coordinates.sort();
    if let Some(fs) = child(model, "ForceSet") {
        for f in set_members(fs) {
            match read_force(&mut ctx, f, Some((&frames, &wrap_objects)), &names)? {
                ForceItem::Muscle(m, w) => {
                    builder.muscles.push(m);
                    builder.path_wraps.extend(w);
                }
                ForceItem::Omitted(m) => builder.omitted_muscles.push(m),
                ForceItem::Actuator(a) => builder.actuators.push(a),
                ForceItem::Skipped => {}
            }
        }
    }
    builder.couplers = constraints::read_constraints(&mut ctx, model)?;
    builder.wrap_objects = wrap_objects.objects;
    for (set, what) in [
        ("MarkerSet", "marker ignored"),
        ("ContactGeometrySet", "contact geometry ignored"),
        ("ControllerSet", "controller ignored"),
        ("ProbeSet", "probe ignored"),
        ("ComponentSet", "component ignored"),
    ] {
        warn_nonempty(&mut ctx, model, set, what);
    }
    Ok((builder, ctx.warnings))
}

/// One warning for a non-empty set `set` under `node`, naming its members.
fn warn_nonempty(ctx: &mut Ctx, node: roxmltree::Node, set: &str, what: &str) {
    if let Some(s) = child(node, set) {
        let members = set_members(s);
        if let Some(first) = members.first() {
            let listed: Vec<String> = members.iter().take(5).map(|m| describe(*m)).collect();
            let more = if members.len() > 5 {
                format!(", ... ({} in all)", members.len())
            } else {
                String::new()
            };
            ctx.warn(*first, format!("{what}: {}{more}", listed.join(", ")));
        }
    }
}

/// Reads an actuator `ForceSet` file (OpenSim 3 or 4 format, e.g. a reserve-actuator file) for
/// `model`: `CoordinateActuator`, `PointActuator` (`<body>`), `TorqueActuator`
/// (`<bodyA>`, `<bodyB>`). Add them with `model.to_builder()`, push, `build()`.
pub fn read_actuators(
    path: impl AsRef<Path>,
    model: &Model,
) -> Result<(Vec<ActuatorSpec>, Vec<Warning>), OsimError> {
    let path = path.as_ref();
    let text = read_text(path)?;
    parse_actuators(&text, &path.display().to_string(), model)
}

/// Parses actuator `ForceSet` text; see [`read_actuators`].
pub fn parse_actuators(
    text: &str,
    file: &str,
    model: &Model,
) -> Result<(Vec<ActuatorSpec>, Vec<Warning>), OsimError> {
    let doc = parse_document(text, file)?;
    let mut ctx = Ctx::new(file, &doc);
    let root = doc.root_element();
    let set = if root.tag_name().name() == "ForceSet" {
        root
    } else {
        child(root, "ForceSet").ok_or_else(|| ctx.invalid(root, "missing <ForceSet>"))?
    };
    let names = Names {
        bodies: model.bodies.iter().map(|b| b.name.clone()).collect(),
        coordinates: model.coordinates.iter().map(|c| c.name.clone()).collect(),
    };
    let mut out = Vec::new();
    for f in set_members(set) {
        if let ForceItem::Actuator(a) = read_force(&mut ctx, f, None, &names)? {
            if model.actuator_index(&a.name).is_some()
                || out.iter().any(|o: &ActuatorSpec| o.name == a.name)
            {
                return Err(ctx.invalid(f, format!("actuator '{}' is already defined", a.name)));
            }
            out.push(a);
        }
    }
    Ok((out, ctx.warnings))
}

/// A reading context for sibling readers (external loads).
pub(crate) fn xml_ctx<'a, 'i>(file: &str, doc: &'a Document<'i>) -> Ctx<'a, 'i> {
    Ctx::new(file, doc)
}
