//! `ForceSet` members: muscles (with their `GeometryPath`) and ideal actuators.

use super::OsimError;
use super::frames::{Frames, component_path};
use super::functions::function_in_wrapper;
use super::joints::coordinate_name;
use super::wraps::{WrapObjects, read_path_wraps};
use super::xml::{Ctx, child, set_members};
use crate::model::{
    ActuatorSpec, ActuatorSpecKind, Function, Muscle, MuscleModelKind, MuscleSpec, OmittedMuscle,
    PathPointSpec, PathPointSpecKind, PathWrapSpec,
};
use crate::spatial::Vec3;
use roxmltree::Node;

/// Muscle element names read as [`Muscle`]s.
pub(crate) const MUSCLES: &[&str] = &[
    "Millard2012EquilibriumMuscle",
    "Thelen2003Muscle",
    "DeGrooteFregly2016Muscle",
];
/// Actuator element names read as [`ActuatorSpec`]s.
pub(crate) const ACTUATORS: &[&str] = &["CoordinateActuator", "PointActuator", "TorqueActuator"];

/// Tolerance OpenSim's `ConditionalPathPoint::isActive` adds on both sides of the range.
pub(crate) const CONDITIONAL_TOLERANCE: f64 = 1e-5;

/// Names the force elements may refer to.
pub(crate) struct Names {
    pub bodies: Vec<String>,
    pub coordinates: Vec<String>,
}

impl Names {
    fn body(&self, ctx: &Ctx, node: Node, name: &str) -> Result<String, OsimError> {
        if self.bodies.iter().any(|b| b == name) {
            Ok(name.to_string())
        } else {
            Err(ctx.invalid(
                node,
                format!("unknown body '{name}' (bodies: {})", self.bodies.join(", ")),
            ))
        }
    }
    fn coordinate(&self, ctx: &Ctx, node: Node, path: &str) -> Result<String, OsimError> {
        let name = coordinate_name(path);
        if self.coordinates.iter().any(|c| c == name) {
            Ok(name.to_string())
        } else {
            Err(ctx.invalid(
                node,
                format!(
                    "unknown coordinate '{path}' (coordinates: {})",
                    self.coordinates.join(", ")
                ),
            ))
        }
    }
}

/// Whether a force is switched off (`appliesForce` false in OpenSim 4, `isDisabled` in 3).
fn disabled(ctx: &Ctx, node: Node) -> Result<bool, OsimError> {
    Ok(!ctx.bool_or(node, "appliesForce", true)? || ctx.bool_or(node, "isDisabled", false)?)
}

/// What one `ForceSet` member became.
// A muscle carries its built OpenSim curves inline (about 1 kB); one value per force element.
#[allow(clippy::large_enum_variant)]
pub(crate) enum ForceItem {
    Muscle(MuscleSpec, Vec<PathWrapSpec>),
    /// A muscle whose path cannot be represented (left out of the model, with why).
    Omitted(OmittedMuscle),
    Actuator(ActuatorSpec),
    Skipped,
}

/// Reads one member of a `ForceSet`: muscles need `frames` (their path points), actuators only
/// names.
pub(crate) fn read_force(
    ctx: &mut Ctx,
    node: Node,
    frames: Option<(&Frames, &WrapObjects)>,
    names: &Names,
) -> Result<ForceItem, OsimError> {
    let tag = node.tag_name().name();
    if disabled(ctx, node)? {
        ctx.warn(node, "skipped: the force is disabled");
        return Ok(ForceItem::Skipped);
    }
    if MUSCLES.contains(&tag) {
        let Some((frames, wraps)) = frames else {
            ctx.warn(
                node,
                "skipped: muscles are read with the model, not from an actuator file",
            );
            return Ok(ForceItem::Skipped);
        };
        return match read_muscle(ctx, node, frames, wraps, names) {
            Ok(Ok((m, w))) => Ok(ForceItem::Muscle(m, w)),
            Ok(Err(reason)) => omit(ctx, node, reason),
            // A path this reader cannot represent: inverse dynamics still works without it.
            Err(e @ OsimError::Unsupported { .. }) => omit(ctx, node, e.to_string()),
            Err(e) => Err(e),
        };
    }
    if ACTUATORS.contains(&tag) {
        return read_actuator(ctx, node, names).map(ForceItem::Actuator);
    }
    ctx.warn(
        node,
        format!(
            "ignored: force type '{tag}' is not supported (muscles: {}; actuators: {}); results exclude it",
            MUSCLES.join(", "),
            ACTUATORS.join(", ")
        ),
    );
    Ok(ForceItem::Skipped)
}

fn omit(ctx: &mut Ctx, node: Node, reason: String) -> Result<ForceItem, OsimError> {
    let name = ctx.name(node)?.to_string();
    ctx.warn(
        node,
        format!("muscle left out of the model (inverse dynamics does not need it; recruitment will refuse the model): {reason}"),
    );
    Ok(ForceItem::Omitted(OmittedMuscle { name, reason }))
}

fn read_actuator(ctx: &Ctx, node: Node, names: &Names) -> Result<ActuatorSpec, OsimError> {
    let name = ctx.name(node)?.to_string();
    let optimal_force = ctx.f64_or(node, "optimal_force", 1.0)?;
    if !(optimal_force.is_finite() && optimal_force > 0.0) {
        let at = super::xml::child(node, "optimal_force").unwrap_or(node);
        return Err(ctx.invalid(
            at,
            format!("optimal_force = {optimal_force} must be a positive number (N or N·m per unit control)"),
        ));
    }
    let min_control = ctx.limit_or(node, "min_control", f64::NEG_INFINITY)?;
    let max_control = ctx.limit_or(node, "max_control", f64::INFINITY)?;
    if !(min_control <= max_control) {
        return Err(ctx.invalid(
            node,
            format!("min_control {min_control} exceeds max_control {max_control}"),
        ));
    }
    let body_prop = |tag: &str| -> Result<String, OsimError> {
        let (n, t) = ctx.required_text(node, tag)?;
        // OpenSim 4 writes a body name here too; accept a path's last segment.
        names.body(ctx, n, super::frames::last_segment(t))
    };
    let kind = match node.tag_name().name() {
        "CoordinateActuator" => {
            let (n, t) = ctx.required_text(node, "coordinate")?;
            ActuatorSpecKind::Coordinate {
                coordinate: names.coordinate(ctx, n, t)?,
            }
        }
        "PointActuator" => ActuatorSpecKind::Point {
            body: body_prop("body")?,
            point: ctx.vec3_or(node, "point", Vec3::zeros())?,
            point_is_global: ctx.bool_or(node, "point_is_global", false)?,
            direction: nonzero(
                ctx,
                node,
                "direction",
                ctx.vec3_or(node, "direction", Vec3::x())?,
            )?,
            force_is_global: ctx.bool_or(node, "force_is_global", false)?,
        },
        _ => ActuatorSpecKind::Torque {
            body_a: body_prop("bodyA")?,
            body_b: body_prop("bodyB")?,
            axis: nonzero(ctx, node, "axis", ctx.vec3_or(node, "axis", Vec3::z())?)?,
            torque_is_global: ctx.bool_or(node, "torque_is_global", true)?,
        },
    };
    Ok(ActuatorSpec {
        name,
        optimal_force,
        min_control,
        max_control,
        kind,
    })
}

fn nonzero(ctx: &Ctx, node: Node, tag: &str, v: Vec3) -> Result<Vec3, OsimError> {
    if v.norm() > 0.0 && v.iter().all(|c| c.is_finite()) {
        Ok(v)
    } else {
        Err(ctx.invalid(node, format!("<{tag}> must be a finite non-zero vector")))
    }
}

fn read_muscle(
    ctx: &mut Ctx,
    node: Node,
    frames: &Frames,
    wraps: &WrapObjects,
    names: &Names,
) -> Result<Result<(MuscleSpec, Vec<PathWrapSpec>), String>, OsimError> {
    let tag = node.tag_name().name();
    let name = ctx.name(node)?.to_string();
    let model_kind = match tag {
        "Millard2012EquilibriumMuscle" => MuscleModelKind::Millard2012,
        "Thelen2003Muscle" => MuscleModelKind::Thelen2003,
        _ => MuscleModelKind::DeGrooteFregly2016,
    };
    // Muscle::constructProperties sets controls to [0, 1]; Millard2012 and Thelen2003 then set
    // min_control to their *default* minimum_activation (0.01) in their constructors, so a file
    // that omits min_control gets 0.01 whatever minimum_activation it gives.
    let default_min = match model_kind {
        MuscleModelKind::Millard2012 | MuscleModelKind::Thelen2003 => 0.01,
        _ => 0.0,
    };
    let min_control = ctx.limit_or(node, "min_control", default_min)?;
    let max_control = ctx.limit_or(node, "max_control", 1.0)?;
    if model_kind == MuscleModelKind::Millard2012 {
        // Millard2012EquilibriumMuscle::extendFinalizeFromProperties refuses min_control below
        // minimum_activation (clamped to [0, 1] for the damped model).
        let mut min_act = ctx.f64_or(node, "minimum_activation", 0.01)?;
        let damped = ctx.f64_or(node, "fiber_damping", 0.1)? >= 0.001;
        let rigid = ctx.bool_or(node, "ignore_tendon_compliance", false)?;
        if damped || rigid {
            min_act = min_act.clamp(0.0, 1.0);
        }
        if min_control < min_act {
            return Err(ctx.invalid(
                node,
                format!("min_control {min_control} is below minimum_activation {min_act}, which OpenSim rejects: raise min_control"),
            ));
        }
    }
    let muscle = Muscle {
        name: name.clone(),
        path: Vec::new(),
        max_isometric_force: ctx.f64_or(node, "max_isometric_force", 1000.0)?,
        optimal_fiber_length: ctx.f64_or(node, "optimal_fiber_length", 0.1)?,
        tendon_slack_length: ctx.f64_or(node, "tendon_slack_length", 0.2)?,
        pennation_angle: ctx.f64_or(node, "pennation_angle_at_optimal", 0.0)?,
        max_contraction_velocity: ctx.f64_or(node, "max_contraction_velocity", 10.0)?,
        min_control,
        max_control,
        model_kind,
        curves: super::muscle_curves::read_muscle_curves(ctx, node, model_kind)?,
        alternative_paths: Vec::new(),
    };
    let path_node = child(node, "GeometryPath")
        .ok_or_else(|| ctx.invalid(node, "missing <GeometryPath>: a muscle needs a path"))?;
    let points_node = child(path_node, "PathPointSet")
        .ok_or_else(|| ctx.invalid(path_node, "missing <PathPointSet>"))?;
    let mut path = Vec::new();
    for p in set_members(points_node) {
        if let Some(pp) = read_path_point(ctx, p, frames, names)? {
            path.push(pp);
        }
    }
    if path.len() < 2 {
        return Err(ctx.invalid(
            points_node,
            format!(
                "muscle '{name}' has {} path point(s); it needs an origin and an insertion",
                path.len()
            ),
        ));
    }
    let path_wraps = match read_path_wraps(ctx, path_node, &name, path.len(), wraps)? {
        Ok(w) => w,
        Err(reason) => return Ok(Err(reason)),
    };
    Ok(Ok((
        MuscleSpec {
            muscle,
            path,
            alternative_paths: Vec::new(),
        },
        path_wraps,
    )))
}

fn read_path_point(
    ctx: &mut Ctx,
    p: Node,
    frames: &Frames,
    names: &Names,
) -> Result<Option<PathPointSpec>, OsimError> {
    let tag = p.tag_name().name();
    if !matches!(
        tag,
        "PathPoint" | "ConditionalPathPoint" | "MovingPathPoint"
    ) {
        return Err(ctx.unsupported(p, format!("path point type '{tag}' is not supported (PathPoint, ConditionalPathPoint, MovingPathPoint)")));
    }
    let name = ctx.name(p)?.to_string();
    let path = component_path(p);
    let frame = if let Some((n, t)) = ctx
        .text(p, "socket_parent_frame")
        .filter(|(_, t)| !t.is_empty())
    {
        frames.resolve(ctx, &path, t, n)?
    } else if let Some((n, t)) = ctx.text(p, "body").filter(|(_, t)| !t.is_empty()) {
        frames.resolve(ctx, &path, &format!("/bodyset/{t}"), n)?
    } else {
        return Err(ctx.invalid(
            p,
            "missing <socket_parent_frame>: the body the point is fixed on",
        ));
    };
    let location = ctx.vec3_or(p, "location", Vec3::zeros())?;
    let coordinate_socket =
        |ctx: &Ctx, socket: &str, old: &str| -> Result<Option<String>, OsimError> {
            match ctx.text(p, socket).or_else(|| ctx.text(p, old)) {
                Some((n, t)) if !t.is_empty() => names.coordinate(ctx, n, t).map(Some),
                _ => Ok(None),
            }
        };
    let kind = match tag {
        "PathPoint" => PathPointSpecKind::Fixed,
        "ConditionalPathPoint" => {
            let Some(coordinate) = coordinate_socket(ctx, "socket_coordinate", "coordinate")?
            else {
                ctx.warn(p, "dropped: a ConditionalPathPoint without a coordinate is never active in OpenSim");
                return Ok(None);
            };
            let [lo, hi] = ctx.range(p, "range")?.unwrap_or([0.0, 0.0]);
            PathPointSpecKind::Conditional {
                coordinate,
                range: (lo - CONDITIONAL_TOLERANCE, hi + CONDITIONAL_TOLERANCE),
            }
        }
        _ => {
            let mut coords = Vec::new();
            let mut functions = Vec::new();
            for axis in ["x", "y", "z"] {
                coords.push(coordinate_socket(
                    ctx,
                    &format!("socket_{axis}_coordinate"),
                    &format!("{axis}_coordinate"),
                )?);
                let f = match child(p, &format!("{axis}_location")) {
                    Some(w) => function_in_wrapper(ctx, w)?.unwrap_or(Function::Constant(0.0)),
                    None => Function::Constant(0.0),
                };
                functions.push(f);
            }
            // MovingPathPoint::extendConnectToModel: all three components must depend on the
            // same coordinate (or none).
            if !(coords[0] == coords[1] && coords[1] == coords[2]) {
                return Err(ctx.invalid(
                    p,
                    format!("x, y and z must depend on the same coordinate (found {coords:?}), as OpenSim requires"),
                ));
            }
            if !frame.is_body_frame() {
                return Err(ctx.unsupported(
                    p,
                    "a MovingPathPoint on an offset frame is not supported: attach it to a body",
                ));
            }
            // Components without a coordinate are their function at 0 (OpenSim ignores
            // <location> of a MovingPathPoint).
            let mut location = Vec3::zeros();
            for k in 0..3 {
                location[k] = functions[k].evaluate(0.0).value;
            }
            match &coords[0] {
                None => {
                    ctx.warn(p, "a MovingPathPoint without coordinates is fixed at its functions' values at 0");
                    return Ok(Some(PathPointSpec {
                        name,
                        body: frame.body,
                        location,
                        kind: PathPointSpecKind::Fixed,
                    }));
                }
                Some(c) => {
                    let [fx, fy, fz]: [Function; 3] = functions.try_into().expect("three");
                    return Ok(Some(PathPointSpec {
                        name,
                        body: frame.body,
                        location,
                        kind: PathPointSpecKind::Moving {
                            components: [
                                Some((c.clone(), fx)),
                                Some((c.clone(), fy)),
                                Some((c.clone(), fz)),
                            ],
                        },
                    }));
                }
            }
        }
    };
    Ok(Some(PathPointSpec {
        name,
        body: frame.body.clone(),
        location: frame.point_in_body(&location),
        kind,
    }))
}
