//! The [`ModelBuilder`], the only way to make a [`Model`]; the specs it collects are in `spec.rs`.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(a > b)` deliberately rejects NaN too

use super::*;
use crate::spatial::Vec3;

/// Collects bodies, joints, muscles and actuators by name, then validates them into a
/// [`Model`]. Bodies may be added in any order; `build` sorts them topologically.
#[derive(Clone, Debug, Default)]
pub struct ModelBuilder {
    /// Model name.
    pub name: String,
    /// Gravity.
    pub gravity: Vec3,
    /// Bodies other than ground.
    pub bodies: Vec<Body>,
    /// Joints.
    pub joints: Vec<JointSpec>,
    /// Muscles.
    pub muscles: Vec<MuscleSpec>,
    /// Actuators.
    pub actuators: Vec<ActuatorSpec>,
    /// Body names of the right and left foot, on which ground reactions tables in recruit's
    /// `grf_r_*`/`grf_l_*` convention act. `None`: the first existing of `calcn_<s>` (OpenSim)
    /// and `foot_<s>` (seed model), else no foot for that side.
    pub feet: [Option<String>; 2],
    /// Coordinate couplings.
    pub couplers: Vec<CouplerSpec>,
    /// Wrap objects with the name of the body each is fixed to (the object's own `body` index
    /// is ignored and set by `build`).
    pub wrap_objects: Vec<(String, WrapObject)>,
    /// Path wraps, in each muscle's order.
    pub path_wraps: Vec<PathWrapSpec>,
    /// Muscles of the source file left out (kept for reporting).
    pub omitted_muscles: Vec<OmittedMuscle>,
    /// Names of coordinates of OpenSim motion type "coupled" (see [`Model::coupled_motion`]).
    pub coupled_motion: Vec<String>,
}

impl ModelBuilder {
    /// An empty model with OpenSim's default gravity.
    pub fn new(name: impl Into<String>) -> Self {
        Self {
            name: name.into(),
            gravity: Vec3::new(0.0, -9.80665, 0.0),
            ..Default::default()
        }
    }

    /// Validates and builds the model.
    pub fn build(&self) -> Result<Model, ModelError> {
        let mut names = std::collections::HashSet::new();
        names.insert("ground".to_string());
        for b in &self.bodies {
            if !names.insert(b.name.clone()) {
                return Err(ModelError::DuplicateName {
                    what: "body",
                    name: b.name.clone(),
                });
            }
            if !(b.mass >= 0.0) || !b.mass.is_finite() {
                return Err(ModelError::InvalidValue {
                    context: format!("body '{}'", b.name),
                    message: format!("mass {} kg must be finite and non-negative", b.mass),
                });
            }
            // Derived values (parts combined, mirrored, scaled) overflow where the inputs did
            // not: a huge part mass makes com = Σ m c / Σ m = inf/inf.
            if b.com.iter().chain(b.inertia.iter()).any(|v| !v.is_finite()) {
                return Err(ModelError::InvalidValue {
                    context: format!("body '{}'", b.name),
                    message: format!(
                        "centre of mass {:?} m or inertia {:?} kg·m² is not finite (a mass or \
                         length too large for double precision?)",
                        b.com.as_slice(),
                        b.inertia.as_slice()
                    ),
                });
            }
        }
        let body_known = || {
            std::iter::once("ground")
                .chain(self.bodies.iter().map(|b| b.name.as_str()))
                .collect::<Vec<_>>()
                .join(", ")
        };
        // Each body is the child of exactly one joint.
        for b in &self.bodies {
            let count = self.joints.iter().filter(|j| j.child == b.name).count();
            if count != 1 {
                return Err(ModelError::JointCount {
                    body: b.name.clone(),
                    count,
                });
            }
        }
        let mut joint_names = std::collections::HashSet::new();
        for j in &self.joints {
            if !joint_names.insert(j.name.clone()) {
                return Err(ModelError::DuplicateName {
                    what: "joint",
                    name: j.name.clone(),
                });
            }
            for n in [&j.parent, &j.child] {
                if !names.contains(n) {
                    return Err(ModelError::UnknownName {
                        what: "body",
                        name: n.clone(),
                        context: format!("joint '{}'", j.name),
                        known: body_known(),
                    });
                }
            }
            if j.child == "ground" {
                return Err(ModelError::InvalidValue {
                    context: format!("joint '{}'", j.name),
                    message: "ground cannot be a joint's child".into(),
                });
            }
        }
        // Topological order that keeps the given order wherever it already lists parents
        // before children (as OpenSim files do), so coordinates come out in the file's order.
        let mut order: Vec<String> = vec!["ground".into()];
        let mut joint_order: Vec<usize> = Vec::new();
        let mut placed = vec![false; self.joints.len()];
        loop {
            let mut progress = false;
            for (ji, j) in self.joints.iter().enumerate() {
                if !placed[ji] && order.contains(&j.parent) {
                    placed[ji] = true;
                    order.push(j.child.clone());
                    joint_order.push(ji);
                    progress = true;
                }
            }
            if !progress {
                break;
            }
        }
        if order.len() != self.bodies.len() + 1 {
            let unreachable: Vec<_> = self
                .bodies
                .iter()
                .filter(|b| !order.contains(&b.name))
                .map(|b| b.name.clone())
                .collect();
            return Err(ModelError::InvalidValue {
                context: "model".into(),
                message: format!(
                    "bodies not connected to ground (a joint loop or a missing joint): {}",
                    unreachable.join(", ")
                ),
            });
        }
        let body_index = |n: &str| order.iter().position(|o| o == n);
        let mut bodies = vec![Body::massless("ground")];
        for n in &order[1..] {
            bodies.push(self.bodies.iter().find(|b| &b.name == n).unwrap().clone());
        }
        let mut coordinates: Vec<Coordinate> = Vec::new();
        let mut joints = Vec::new();
        for (k, &ji) in joint_order.iter().enumerate() {
            let j = &self.joints[ji];
            let first = coordinates.len();
            for c in &j.coordinates {
                if coordinates.iter().any(|o| o.name == c.name) {
                    return Err(ModelError::DuplicateName {
                        what: "coordinate",
                        name: c.name.clone(),
                    });
                }
                if !(c.range.0 <= c.range.1) {
                    return Err(ModelError::InvalidValue {
                        context: format!("coordinate '{}'", c.name),
                        message: format!("range ({}, {}) is empty or NaN", c.range.0, c.range.1),
                    });
                }
                coordinates.push(c.clone());
            }
            let mut transform = j.transform.clone();
            for a in transform
                .rotations
                .iter_mut()
                .chain(transform.translations.iter_mut())
            {
                if let Some(c) = a.coordinate {
                    if c >= j.coordinates.len() {
                        return Err(ModelError::InvalidValue {
                            context: format!("joint '{}'", j.name),
                            message: format!(
                                "transform axis refers to local coordinate {c}, but the joint has {}",
                                j.coordinates.len()
                            ),
                        });
                    }
                    a.coordinate = Some(first + c);
                }
                let n = a.axis.norm();
                if !(n > 0.0) || !n.is_finite() {
                    return Err(ModelError::InvalidValue {
                        context: format!("joint '{}'", j.name),
                        message: "transform axis has zero or non-finite length".into(),
                    });
                }
                a.axis /= n;
            }
            joints.push(Joint {
                name: j.name.clone(),
                kind: j.kind,
                parent: body_index(&j.parent).unwrap(),
                child: k + 1,
                parent_offset: j.parent_offset,
                child_offset: j.child_offset,
                transform,
                coordinates: first..coordinates.len(),
                velocity_product: j.velocity_product,
            });
        }
        let coord_known = || {
            coordinates
                .iter()
                .map(|c| c.name.as_str())
                .collect::<Vec<_>>()
                .join(", ")
        };
        let coord_index = |n: &str, context: &str| {
            coordinates
                .iter()
                .position(|c| c.name == n)
                .ok_or_else(|| ModelError::UnknownName {
                    what: "coordinate",
                    name: n.to_string(),
                    context: context.to_string(),
                    known: coord_known(),
                })
        };
        let body_lookup = |n: &str, context: &str| {
            body_index(n).ok_or_else(|| ModelError::UnknownName {
                what: "body",
                name: n.to_string(),
                context: context.to_string(),
                known: body_known(),
            })
        };
        let convert_path = |path: &[PathPointSpec],
                            context: &str|
         -> Result<Vec<PathPoint>, ModelError> {
            path.iter()
                .map(|p| {
                    let ctx = format!("{context}, path point '{}'", p.name);
                    // Derived locations (lumped, mirrored, scaled) can overflow.
                    if p.location.iter().any(|v| !v.is_finite()) {
                        return Err(ModelError::InvalidValue {
                            context: ctx,
                            message: format!(
                                "location {:?} m is not finite (a length too large for double \
                                 precision?)",
                                p.location.as_slice()
                            ),
                        });
                    }
                    Ok(PathPoint {
                        name: p.name.clone(),
                        body: body_lookup(&p.body, &ctx)?,
                        location: p.location,
                        kind: match &p.kind {
                            PathPointSpecKind::Fixed => PathPointKind::Fixed,
                            PathPointSpecKind::Conditional { coordinate, range } => {
                                PathPointKind::Conditional {
                                    coordinate: coord_index(coordinate, &ctx)?,
                                    range: *range,
                                }
                            }
                            PathPointSpecKind::Moving { components } => {
                                let mut out: [Option<(usize, Function)>; 3] = [None, None, None];
                                for (k, c) in components.iter().enumerate() {
                                    if let Some((n, f)) = c {
                                        out[k] = Some((coord_index(n, &ctx)?, f.clone()));
                                    }
                                }
                                PathPointKind::Moving { components: out }
                            }
                        },
                    })
                })
                .collect()
        };
        let mut muscles: Vec<Muscle> = Vec::new();
        for m in &self.muscles {
            let name = &m.muscle.name;
            if muscles.iter().any(|o| &o.name == name) {
                return Err(ModelError::DuplicateName {
                    what: "muscle",
                    name: name.clone(),
                });
            }
            let ctx = format!("muscle '{name}'");
            let mut muscle = m.muscle.clone();
            muscle.path = convert_path(&m.path, &ctx)?;
            if muscle.path.len() < 2 {
                return Err(ModelError::InvalidValue {
                    context: ctx,
                    message: "a path needs at least an origin and an insertion".into(),
                });
            }
            muscle.alternative_paths = m
                .alternative_paths
                .iter()
                .map(|(n, p)| {
                    Ok((
                        n.clone(),
                        convert_path(p, &format!("{ctx}, alternative '{n}'"))?,
                    ))
                })
                .collect::<Result<_, ModelError>>()?;
            for (what, v) in [
                ("max_isometric_force", muscle.max_isometric_force),
                ("optimal_fiber_length", muscle.optimal_fiber_length),
            ] {
                if !(v > 0.0) || !v.is_finite() {
                    return Err(ModelError::InvalidValue {
                        context: ctx,
                        message: format!("{what} = {v} must be positive"),
                    });
                }
            }
            muscles.push(muscle);
        }
        let mut actuators: Vec<Actuator> = Vec::new();
        for a in &self.actuators {
            if actuators.iter().any(|o| o.name == a.name) {
                return Err(ModelError::DuplicateName {
                    what: "actuator",
                    name: a.name.clone(),
                });
            }
            let ctx = format!("actuator '{}'", a.name);
            if !(a.optimal_force > 0.0) || !a.optimal_force.is_finite() {
                return Err(ModelError::InvalidValue {
                    context: ctx,
                    message: format!("optimal_force = {} must be positive", a.optimal_force),
                });
            }
            let mut actuator =
                a.try_map_refs(|b| body_lookup(b, &ctx), |c| coord_index(c, &ctx))?;
            // Unit directions and axes, whatever length they were given with.
            match &mut actuator.kind {
                ActuatorKind::Point { direction, .. } => *direction = direction.normalize(),
                ActuatorKind::Torque { axis, .. } => *axis = axis.normalize(),
                ActuatorKind::Coordinate { .. } => {}
            }
            actuators.push(actuator);
        }
        let mut feet = [None, None];
        for (k, side) in ["r", "l"].iter().enumerate() {
            feet[k] = match &self.feet[k] {
                Some(n) => Some(body_lookup(n, &format!("feet ({side})"))?),
                None => [format!("calcn_{side}"), format!("foot_{side}")]
                    .iter()
                    .find_map(|n| body_index(n)),
            };
        }
        let mut couplers: Vec<CoordinateCoupler> = Vec::new();
        for k in &self.couplers {
            let ctx = format!("constraint '{}'", k.name);
            let dependent = coord_index(&k.dependent, &ctx)?;
            let independent = coord_index(&k.independent, &ctx)?;
            if dependent == independent || couplers.iter().any(|o| o.dependent == dependent) {
                return Err(ModelError::InvalidValue {
                    context: ctx,
                    message: format!(
                        "coordinate '{}' is coupled to itself or by two constraints; each dependent coordinate needs exactly one coupler",
                        k.dependent
                    ),
                });
            }
            couplers.push(CoordinateCoupler {
                name: k.name.clone(),
                dependent,
                independent,
                function: k.function.clone(),
            });
        }
        for k in &couplers {
            if couplers.iter().any(|o| o.dependent == k.independent) {
                return Err(ModelError::InvalidValue {
                    context: format!("constraint '{}'", k.name),
                    message: format!(
                        "its independent coordinate '{}' is itself dependent; chains of couplers are not supported",
                        coordinates[k.independent].name
                    ),
                });
            }
        }
        let mut wrap_objects: Vec<WrapObject> = Vec::new();
        for (body, w) in &self.wrap_objects {
            let ctx = format!("wrap object '{}'", w.name);
            if wrap_objects.iter().any(|o| o.name == w.name) {
                return Err(ModelError::DuplicateName {
                    what: "wrap object",
                    name: w.name.clone(),
                });
            }
            let mut w = w.clone();
            w.body = body_lookup(body, &ctx)?;
            let dims = match w.geometry {
                WrapGeometry::Cylinder { radius, length } => vec![radius, length],
                WrapGeometry::Sphere { radius } => vec![radius],
            };
            if dims.iter().any(|d| !(*d >= 0.0) || !d.is_finite()) {
                return Err(ModelError::InvalidValue {
                    context: ctx,
                    message: format!("dimensions {dims:?} m must be finite and non-negative"),
                });
            }
            wrap_objects.push(w);
        }
        let mut path_wraps: Vec<Vec<PathWrap>> = vec![Vec::new(); muscles.len()];
        for pw in &self.path_wraps {
            let ctx = format!("muscle '{}', wrap '{}'", pw.muscle, pw.object);
            let m = muscles
                .iter()
                .position(|o| o.name == pw.muscle)
                .ok_or_else(|| ModelError::UnknownName {
                    what: "muscle",
                    name: pw.muscle.clone(),
                    context: ctx.clone(),
                    known: muscles
                        .iter()
                        .map(|o| o.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
            let object = wrap_objects
                .iter()
                .position(|o| o.name == pw.object)
                .ok_or_else(|| ModelError::UnknownName {
                    what: "wrap object",
                    name: pw.object.clone(),
                    context: ctx.clone(),
                    known: wrap_objects
                        .iter()
                        .map(|o| o.name.as_str())
                        .collect::<Vec<_>>()
                        .join(", "),
                })?;
            let n = muscles[m].path.len();
            if let (Some(a), Some(b)) = pw.range
                && (a > b || b >= n)
            {
                return Err(ModelError::InvalidValue {
                    context: ctx,
                    message: format!(
                        "path-point range {}..{} (1-based {} {}) does not fit a path of {n} points",
                        a,
                        b,
                        a + 1,
                        b + 1
                    ),
                });
            }
            path_wraps[m].push(PathWrap {
                object,
                range: pw.range,
            });
        }
        let coupled_motion = self
            .coupled_motion
            .iter()
            .map(|n| coord_index(n, "coupled motion type"))
            .collect::<Result<Vec<_>, _>>()?;
        let mut support = vec![Vec::new(); bodies.len()];
        for b in 1..bodies.len() {
            let j = &joints[b - 1];
            let mut s = support[j.parent].clone();
            s.extend(j.coordinates.clone());
            s.sort_unstable();
            support[b] = s;
        }
        Ok(Model {
            name: self.name.clone(),
            gravity: self.gravity,
            bodies,
            joints,
            coordinates,
            muscles,
            actuators,
            couplers,
            wrap_objects,
            path_wraps,
            omitted_muscles: self.omitted_muscles.clone(),
            coupled_motion,
            feet,
            support,
        })
    }
}
