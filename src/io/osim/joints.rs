//! `JointSet` → [`JointSpec`]s: PinJoint, WeldJoint, SliderJoint, PlanarJoint, UniversalJoint,
//! GimbalJoint, BallJoint, FreeJoint and CustomJoint (OpenSim's `SpatialTransform`, passed to
//! Simbody's `MobilizedBody::FunctionBased`).
//!
//! The fixed-structure joints are lowered to the same spatial transform, following the Simbody
//! mobilizers OpenSim builds for them: `Universal` rotates about the joint frame's x, then about
//! the new y; `Gimbal` is a body-fixed x-y-z sequence; `Ball` and `Free` use the same x-y-z
//! angles as their coordinates (OpenSim's Euler-angle mode), `Free` then translates along F's
//! x, y, z. Ball and Free coordinates get `q̇` as their speeds here, while Simbody's speeds for
//! them are the angular velocity: the reader warns, since a generalized force about those
//! coordinates is conjugate to the angle rates, not to OpenSim's mobilities.

use super::OsimError;
use super::frames::{Frames, component_path, last_segment};
use super::functions::transform_axis_function;
use super::xml::{Ctx, child, elements, set_members};
use crate::model::{
    CoordinateKind, CoordinateSpec, Function, JointKind, JointSpec, SpatialTransform,
    TransformAxis, VelocityProduct,
};
use crate::spatial::{Transform, Vec3};
use roxmltree::Node;

/// Joint element names this reader understands.
pub(crate) const SUPPORTED: &[&str] = &[
    "CustomJoint",
    "PinJoint",
    "WeldJoint",
    "SliderJoint",
    "PlanarJoint",
    "UniversalJoint",
    "GimbalJoint",
    "BallJoint",
    "FreeJoint",
];

/// A coordinate as written in the file.
struct RawCoordinate<'b, 'input> {
    node: Option<Node<'b, 'input>>,
    spec: CoordinateSpec,
}

fn read_coordinates<'b, 'input>(
    ctx: &mut Ctx<'_, 'input>,
    joint: Node<'b, 'input>,
) -> Result<Vec<RawCoordinate<'b, 'input>>, OsimError> {
    // OpenSim 4: <coordinates> list property; OpenSim 3: <CoordinateSet><objects>.
    let list = child(joint, "coordinates").or_else(|| child(joint, "CoordinateSet"));
    let Some(list) = list else {
        return Ok(Vec::new());
    };
    let mut out = Vec::new();
    for c in set_members(list) {
        if c.tag_name().name() != "Coordinate" {
            ctx.warn(c, "ignored: not a <Coordinate>");
            continue;
        }
        let name = ctx.name(c)?.to_string();
        let [lo, hi] = ctx.range(c, "range")?.unwrap_or([-10.0, 10.0]);
        if ctx.bool_or(c, "prescribed", false)? {
            ctx.warn(
                c,
                "prescribed motion is ignored (the coordinate is treated as free)",
            );
        }
        out.push(RawCoordinate {
            node: Some(c),
            spec: CoordinateSpec {
                name,
                kind: CoordinateKind::Rotational,
                default_value: ctx.f64_or(c, "default_value", 0.0)?,
                range: (lo, hi),
                locked: ctx.bool_or(c, "locked", false)?,
                clamped: ctx.bool_or(c, "clamped", false)?,
            },
        });
    }
    Ok(out)
}

fn default_coordinate<'b, 'input>(name: &str, kind: CoordinateKind) -> RawCoordinate<'b, 'input> {
    RawCoordinate {
        node: None,
        spec: CoordinateSpec {
            name: name.to_string(),
            kind,
            default_value: 0.0,
            range: (-10.0, 10.0),
            locked: false,
            clamped: false,
        },
    }
}

/// Builds the coordinate list of a fixed-structure joint (pin, slider, planar).
fn fixed_coordinates(
    ctx: &mut Ctx,
    joint: Node,
    raw: Vec<RawCoordinate>,
    kinds: &[CoordinateKind],
) -> Result<Vec<CoordinateSpec>, OsimError> {
    if raw.len() != kinds.len() {
        return Err(ctx.invalid(
            joint,
            format!(
                "a {} has {} coordinate(s), found {}",
                joint.tag_name().name(),
                kinds.len(),
                raw.len()
            ),
        ));
    }
    Ok(raw
        .into_iter()
        .zip(kinds)
        .map(|(mut c, &k)| {
            c.spec.kind = k;
            c.spec
        })
        .collect())
}

fn unit_axes() -> [Vec3; 3] {
    [Vec3::x(), Vec3::y(), Vec3::z()]
}

fn fixed_transform() -> SpatialTransform {
    let [x, y, z] = unit_axes();
    SpatialTransform {
        rotations: [
            TransformAxis::fixed(x),
            TransformAxis::fixed(y),
            TransformAxis::fixed(z),
        ],
        translations: [
            TransformAxis::fixed(x),
            TransformAxis::fixed(y),
            TransformAxis::fixed(z),
        ],
    }
}

/// One `<TransformAxis>` as read: coordinate name, axis, function.
struct RawAxis {
    coordinate: Option<String>,
    axis: Vec3,
    function: Function,
}

fn read_spatial_transform(ctx: &Ctx, joint: Node) -> Result<[RawAxis; 6], OsimError> {
    const NAMES: [&str; 6] = [
        "rotation1",
        "rotation2",
        "rotation3",
        "translation1",
        "translation2",
        "translation3",
    ];
    let st = child(joint, "SpatialTransform")
        .ok_or_else(|| ctx.invalid(joint, "a CustomJoint needs a <SpatialTransform>"))?;
    let axes: Vec<Node> = elements(st)
        .filter(|e| e.tag_name().name() == "TransformAxis")
        .collect();
    let defaults = unit_axes();
    let mut out = Vec::with_capacity(6);
    for (k, name) in NAMES.iter().enumerate() {
        // By name (OpenSim 4); else by position.
        let node = axes
            .iter()
            .find(|a| a.attribute("name") == Some(name))
            .or_else(|| {
                if axes.iter().all(|a| a.attribute("name").is_none()) {
                    axes.get(k)
                } else {
                    None
                }
            })
            .copied();
        let Some(node) = node else {
            out.push(RawAxis {
                coordinate: None,
                axis: defaults[k % 3],
                function: Function::Constant(0.0),
            });
            continue;
        };
        let names: Vec<String> = ctx
            .text(node, "coordinates")
            .map(|(_, t)| t.split_whitespace().map(String::from).collect())
            .unwrap_or_default();
        if names.len() > 1 {
            return Err(ctx.unsupported(
                node,
                format!("transform axis depends on {} coordinates ({}); only functions of one coordinate are supported", names.len(), names.join(", ")),
            ));
        }
        let axis = ctx.vec3_or(node, "axis", defaults[k % 3])?;
        let n = axis.norm();
        if !(n > 0.0) || !n.is_finite() {
            return Err(ctx.invalid(node, "<axis> must be a non-zero vector"));
        }
        let coordinate = names.into_iter().next();
        let function = match transform_axis_function(ctx, node)? {
            Some(f) => f,
            // OpenSim's SpatialTransform::connectToJoint defaults.
            None if coordinate.is_some() => Function::identity(),
            None => Function::Constant(0.0),
        };
        if coordinate.is_none() && !function.is_constant() {
            return Err(ctx.invalid(
                node,
                "a transform axis without <coordinates> must have a constant function",
            ));
        }
        out.push(RawAxis {
            coordinate,
            axis: axis / n,
            function,
        });
    }
    // Simbody rejects collinear axes (OpenSim checks with tolerance 1e-5).
    for start in [0, 3] {
        for (i, j) in [(0, 1), (0, 2), (1, 2)] {
            if out[start + i].axis.cross(&out[start + j].axis).norm() < 1e-5 {
                return Err(ctx.invalid(
                    st,
                    format!("{} and {} are collinear: the six axes must span rotations and translations", NAMES[start + i], NAMES[start + j]),
                ));
            }
        }
    }
    Ok(out.try_into().ok().expect("six axes"))
}

/// OpenSim's motion type of a CustomJoint coordinate: the last axis on which it appears with a
/// `LinearFunction` of slope ±1 decides rotational/translational; otherwise it is coupled.
fn motion_type(name: &str, axes: &[RawAxis; 6]) -> Option<CoordinateKind> {
    let mut mt = None;
    for (j, a) in axes.iter().enumerate() {
        if a.coordinate.as_deref() != Some(name) {
            continue;
        }
        match a.function {
            Function::Linear { slope, .. } if slope == 1.0 || slope == -1.0 => {
                mt = Some(if j < 3 {
                    CoordinateKind::Rotational
                } else {
                    CoordinateKind::Translational
                });
            }
            _ => {}
        }
    }
    mt
}

/// Reads every joint of the `<JointSet>`.
/// Also returns the names of coordinates of motion type "coupled".
pub(crate) fn read_joints<'b, 'input>(
    ctx: &mut Ctx<'_, 'input>,
    jointset: Node<'b, 'input>,
    frames: &Frames<'_, 'input>,
) -> Result<(Vec<JointSpec>, Vec<String>), OsimError> {
    let mut coupled = Vec::new();
    let mut out = Vec::new();
    for joint in set_members(jointset) {
        let tag = joint.tag_name().name();
        if !SUPPORTED.contains(&tag) {
            return Err(ctx.unsupported(
                joint,
                format!("joint type '{tag}' is not supported (supported: {}); express it as a CustomJoint", SUPPORTED.join(", ")),
            ));
        }
        let name = ctx.name(joint)?.to_string();
        let path = component_path(joint);
        let frame = |ctx: &Ctx, tag: &str| {
            let (n, t) = ctx.required_text(joint, tag)?;
            frames.resolve(ctx, &path, t, n)
        };
        let parent = frame(ctx, "socket_parent_frame")?;
        let child_frame = frame(ctx, "socket_child_frame")?;
        if parent.body == child_frame.body {
            return Err(ctx.invalid(
                joint,
                format!("parent and child frames are both on body '{}'", parent.body),
            ));
        }
        let raw = read_coordinates(ctx, joint)?;
        let [x, y, z] = unit_axes();
        use CoordinateKind::{Rotational as R, Translational as T};
        let (kind, coordinates, transform) = match tag {
            "WeldJoint" => {
                if !raw.is_empty() {
                    return Err(ctx.invalid(joint, "a WeldJoint has no coordinates"));
                }
                (JointKind::Weld, Vec::new(), fixed_transform())
            }
            "PinJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[R])?;
                let mut t = fixed_transform();
                t.rotations[0] = TransformAxis::identity(z, 0);
                t.rotations[1] = TransformAxis::fixed(x);
                t.rotations[2] = TransformAxis::fixed(y);
                (JointKind::Pin, c, t)
            }
            "SliderJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[T])?;
                let mut t = fixed_transform();
                t.translations[0] = TransformAxis::identity(x, 0);
                (JointKind::Custom, c, t)
            }
            "PlanarJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[R, T, T])?;
                let mut t = fixed_transform();
                t.rotations[0] = TransformAxis::identity(z, 0);
                t.rotations[1] = TransformAxis::fixed(x);
                t.rotations[2] = TransformAxis::fixed(y);
                t.translations[0] = TransformAxis::identity(x, 1);
                t.translations[1] = TransformAxis::identity(y, 2);
                (JointKind::Planar, c, t)
            }
            "UniversalJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[R, R])?;
                (JointKind::Universal, c, SpatialTransform::universal())
            }
            "GimbalJoint" | "BallJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[R, R, R])?;
                if tag == "BallJoint" {
                    warn_euler_speeds(ctx, joint);
                }
                let t = SpatialTransform::gimbal();
                let kind = if tag == "BallJoint" {
                    JointKind::Ball
                } else {
                    JointKind::Gimbal
                };
                (kind, c, t)
            }
            "FreeJoint" => {
                let c = fixed_coordinates(ctx, joint, raw, &[R, R, R, T, T, T])?;
                warn_euler_speeds(ctx, joint);
                (JointKind::Free, c, SpatialTransform::free())
            }
            _ => {
                let axes = read_spatial_transform(ctx, joint)?;
                // Coordinates in order of first appearance in the transform (OpenSim reorders
                // the coordinate list to match, opensim-core #3191).
                let mut order: Vec<String> = Vec::new();
                for a in &axes {
                    if let Some(c) = &a.coordinate
                        && !order.contains(c)
                    {
                        order.push(c.clone());
                    }
                }
                if order.is_empty() {
                    return Err(ctx.invalid(
                        joint,
                        "a CustomJoint needs at least one coordinate; use a WeldJoint",
                    ));
                }
                let mut raw = raw;
                for r in &raw {
                    if !order.contains(&r.spec.name) {
                        let n = r.node.unwrap_or(joint);
                        return Err(ctx.invalid(
                            n,
                            format!(
                                "coordinate '{}' is not used by any transform axis of the joint",
                                r.spec.name
                            ),
                        ));
                    }
                }
                let mut coordinates = Vec::new();
                for cname in &order {
                    let mut c = match raw.iter().position(|r| &r.spec.name == cname) {
                        Some(i) => raw.remove(i),
                        None => {
                            ctx.warn(joint, format!("coordinate '{cname}' is not defined in <coordinates>; using OpenSim's defaults (value 0, range -10..10)"));
                            default_coordinate(cname, R)
                        }
                    };
                    c.spec.kind = match motion_type(cname, &axes) {
                        Some(k) => k,
                        None => {
                            let on_rotation = axes[..3]
                                .iter()
                                .any(|a| a.coordinate.as_deref() == Some(cname.as_str()));
                            let k = if on_rotation { R } else { T };
                            ctx.warn(
                                c.node.unwrap_or(joint),
                                format!("coordinate '{cname}' is coupled (no axis is a slope-±1 linear function of it); treated as {k:?}, its motion-file column read in radians/metres as OpenSim does"),
                            );
                            coupled.push(cname.clone());
                            k
                        }
                    };
                    coordinates.push(c.spec);
                }
                let to_axis = |a: &RawAxis| TransformAxis {
                    axis: a.axis,
                    coordinate: a
                        .coordinate
                        .as_ref()
                        .map(|c| order.iter().position(|o| o == c).unwrap()),
                    function: a.function.clone(),
                };
                let [r1, r2, r3, t1, t2, t3] = &axes;
                let transform = SpatialTransform {
                    rotations: [to_axis(r1), to_axis(r2), to_axis(r3)],
                    translations: [to_axis(t1), to_axis(t2), to_axis(t3)],
                };
                (JointKind::Custom, coordinates, transform)
            }
        };
        out.push(JointSpec {
            name,
            kind,
            parent: parent.body.clone(),
            child: child_frame.body.clone(),
            parent_offset: Transform::from_pose(parent.rotation, parent.origin),
            child_offset: Transform::from_pose(child_frame.rotation, child_frame.origin),
            coordinates,
            transform,
            // OpenSim builds every CustomJoint as Simbody's FunctionBased mobilizer: reproduce
            // its velocity-product term (it differs from the exact one where a coordinate drives
            // several rotations, as at Rajagopal's walker knee).
            velocity_product: if kind == JointKind::Custom {
                VelocityProduct::SimbodyFunctionBased
            } else {
                VelocityProduct::Exact
            },
        });
    }
    Ok((out, coupled))
}

/// Ball and free joints: recruit's speeds are the angle rates, Simbody's the angular velocity.
fn warn_euler_speeds(ctx: &mut Ctx, joint: Node) {
    ctx.warn(
        joint,
        "rotations as body-fixed x-y-z angles with their rates as speeds; OpenSim's speeds for this joint are the angular velocity, so generalized forces about these coordinates are conjugate to the angle rates (equal to OpenSim's only where the angles are small)",
    );
}

/// The name of the coordinate a socket path (`/jointset/knee_r/knee_angle_r`) or OpenSim 3
/// name refers to.
pub(crate) fn coordinate_name(path: &str) -> &str {
    last_segment(path)
}
