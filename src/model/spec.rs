//! The by-name specs a [`ModelBuilder`] collects: joints, coordinates, path points, muscles,
//! actuators, couplers and path wraps.

#![allow(clippy::neg_cmp_op_on_partial_ord)] // `!(a > b)` deliberately rejects NaN too

use super::*;
use crate::spatial::{Transform, Vec3};

/// A joint as given to the builder, by names.
#[derive(Clone, Debug)]
pub struct JointSpec {
    /// Joint name.
    pub name: String,
    /// Kind, for reporting.
    pub kind: JointKind,
    /// Parent body name (`ground` for the root).
    pub parent: String,
    /// Child body name.
    pub child: String,
    /// `ᶠX_parent`: the joint frame in the parent.
    pub parent_offset: Transform,
    /// `ᴹX_child`: the joint frame in the child.
    pub child_offset: Transform,
    /// Coordinates this joint owns, in order.
    pub coordinates: Vec<CoordinateSpec>,
    /// Axes; `coordinate` fields index into `coordinates` above (local indices).
    pub transform: SpatialTransform,
    /// How the rotations' velocity-product term is formed (the `.osim` reader asks for
    /// Simbody's, as OpenSim computes it, on every CustomJoint).
    pub velocity_product: VelocityProduct,
}

impl JointSpec {
    /// A pin about the z axis of its joint frames with one rotational coordinate `coordinate`
    /// (range ±100 rad, default 0), the joint frame at `parent_offset` in the parent and at the
    /// child's origin.
    pub fn pin(
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        parent_offset: Transform,
        coordinate: impl Into<String>,
    ) -> Self {
        JointSpec {
            name: name.into(),
            kind: JointKind::Pin,
            parent: parent.into(),
            child: child.into(),
            parent_offset,
            child_offset: Transform::identity(),
            coordinates: vec![CoordinateSpec::rotational(coordinate)],
            transform: SpatialTransform::pin(Vec3::z(), 0),
            velocity_product: VelocityProduct::Exact,
        }
    }

    /// A weld of `child` to `parent` at `parent_offset`.
    pub fn weld(
        name: impl Into<String>,
        parent: impl Into<String>,
        child: impl Into<String>,
        parent_offset: Transform,
    ) -> Self {
        JointSpec {
            name: name.into(),
            kind: JointKind::Weld,
            parent: parent.into(),
            child: child.into(),
            parent_offset,
            child_offset: Transform::identity(),
            coordinates: vec![],
            transform: SpatialTransform::fixed(),
            velocity_product: VelocityProduct::Exact,
        }
    }
}

/// A coordinate as given to the builder: the model's [`Coordinate`] itself.
pub type CoordinateSpec = Coordinate;

/// A path point given by body name; `Conditional`/`Moving` coordinates are given by name too.
#[derive(Clone, Debug)]
pub struct PathPointSpec {
    /// Point name.
    pub name: String,
    /// Body name.
    pub body: String,
    /// Location in the body frame.
    pub location: Vec3,
    /// Fixed, conditional (coordinate name, range) or moving (coordinate name, function).
    pub kind: PathPointSpecKind,
}

/// Path-point behaviour with coordinates by name.
#[derive(Clone, Debug)]
pub enum PathPointSpecKind {
    /// Fixed.
    Fixed,
    /// Conditional on a coordinate's range.
    Conditional {
        /// Coordinate name.
        coordinate: String,
        /// Range.
        range: (f64, f64),
    },
    /// Moving with coordinates.
    Moving {
        /// x, y, z components.
        components: [Option<(String, Function)>; 3],
    },
}

/// A muscle given by names.
#[derive(Clone, Debug)]
pub struct MuscleSpec {
    /// All parameters, with `path` and `alternative_paths` left empty (see below).
    pub muscle: Muscle,
    /// Path points by body name.
    pub path: Vec<PathPointSpec>,
    /// Named alternative paths.
    pub alternative_paths: Vec<(String, Vec<PathPointSpec>)>,
}

/// An actuator given by names: its bodies and coordinates are referred to by name.
pub type ActuatorSpec = Actuator<String>;

/// Actuator targets by name.
pub type ActuatorSpecKind = ActuatorKind<String>;

impl JointSpec {
    pub(super) fn from_joint(model: &Model) -> impl Fn(&Joint) -> JointSpec + '_ {
        move |j: &Joint| {
            let first = j.coordinates.start;
            let mut transform = j.transform.clone();
            for a in transform
                .rotations
                .iter_mut()
                .chain(transform.translations.iter_mut())
            {
                a.coordinate = a.coordinate.map(|c| c - first);
            }
            JointSpec {
                name: j.name.clone(),
                kind: j.kind,
                parent: model.bodies[j.parent].name.clone(),
                child: model.bodies[j.child].name.clone(),
                parent_offset: j.parent_offset,
                child_offset: j.child_offset,
                coordinates: j
                    .coordinates
                    .clone()
                    .map(|c| model.coordinates[c].clone())
                    .collect(),
                transform,
                velocity_product: j.velocity_product,
            }
        }
    }
}

impl PathPointSpec {
    fn from_point(model: &Model, p: &PathPoint) -> Self {
        let cname = |c: usize| model.coordinates[c].name.clone();
        PathPointSpec {
            name: p.name.clone(),
            body: model.bodies[p.body].name.clone(),
            location: p.location,
            kind: match &p.kind {
                PathPointKind::Fixed => PathPointSpecKind::Fixed,
                PathPointKind::Conditional { coordinate, range } => {
                    PathPointSpecKind::Conditional {
                        coordinate: cname(*coordinate),
                        range: *range,
                    }
                }
                PathPointKind::Moving { components } => PathPointSpecKind::Moving {
                    components: components.clone().map(|c| c.map(|(i, f)| (cname(i), f))),
                },
            },
        }
    }
}

impl MuscleSpec {
    pub(super) fn from_muscle(model: &Model, m: &Muscle) -> Self {
        let conv = |path: &[PathPoint]| {
            path.iter()
                .map(|p| PathPointSpec::from_point(model, p))
                .collect::<Vec<_>>()
        };
        let mut muscle = m.clone();
        muscle.path.clear();
        muscle.alternative_paths.clear();
        MuscleSpec {
            muscle,
            path: conv(&m.path),
            alternative_paths: m
                .alternative_paths
                .iter()
                .map(|(n, p)| (n.clone(), conv(p)))
                .collect(),
        }
    }
}

impl ActuatorSpec {
    pub(super) fn from_actuator(model: &Model, a: &Actuator) -> Self {
        a.map_refs(
            |&b| model.bodies[b].name.clone(),
            |&c| model.coordinates[c].name.clone(),
        )
    }
}

/// A coordinate coupling by coordinate names (see [`CoordinateCoupler`]).
#[derive(Clone, Debug)]
pub struct CouplerSpec {
    /// Constraint name.
    pub name: String,
    /// Dependent coordinate name.
    pub dependent: String,
    /// Independent coordinate name.
    pub independent: String,
    /// `q_d = function(q_i)`.
    pub function: Function,
}

/// A path wrap by names: muscle `muscle` wraps over wrap object `object`.
#[derive(Clone, Debug)]
pub struct PathWrapSpec {
    /// Muscle name.
    pub muscle: String,
    /// Wrap object name.
    pub object: String,
    /// Path-point range (0-based; `None` = first/last).
    pub range: (Option<usize>, Option<usize>),
}
