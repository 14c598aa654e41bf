//! Recruitable actuators that are not muscles: reserves and residuals.

use crate::spatial::Vec3;

/// An ideal actuator whose control `u` (bounded by `min_control..max_control`) produces
/// `optimal_force · u`.
///
/// `R` is how it names the bodies and coordinates it acts on: model indices (`usize`, the
/// default) in a [`Model`](super::Model), names (`String`) in the
/// [`ActuatorSpec`](super::ActuatorSpec) given to the builder.
#[derive(Clone, Debug, PartialEq)]
pub struct Actuator<R = usize> {
    /// Name.
    pub name: String,
    /// Strength: force (N) or moment (N·m) at control 1.
    pub optimal_force: f64,
    /// Lower control bound (may be `-inf`).
    pub min_control: f64,
    /// Upper control bound (may be `+inf`).
    pub max_control: f64,
    /// What it acts on.
    pub kind: ActuatorKind<R>,
}

/// How an actuator acts; `R` refers to bodies and coordinates (see [`Actuator`]).
#[derive(Clone, Debug, PartialEq)]
pub enum ActuatorKind<R = usize> {
    /// A generalized force on one coordinate (OpenSim `CoordinateActuator`).
    Coordinate {
        /// The coordinate.
        coordinate: R,
    },
    /// A force at a point of a body (OpenSim `PointActuator`).
    Point {
        /// The body.
        body: R,
        /// Application point: in the body frame, or in ground if `point_is_global`.
        point: Vec3,
        /// `point` is in ground.
        point_is_global: bool,
        /// Unit direction: in the body frame, or in ground if `force_is_global`.
        direction: Vec3,
        /// `direction` is in ground.
        force_is_global: bool,
    },
    /// A pure torque on `body_a`, equal and opposite on `body_b` (OpenSim `TorqueActuator`).
    Torque {
        /// Body receiving `+torque`.
        body_a: R,
        /// Body receiving `-torque`.
        body_b: R,
        /// Unit axis: in ground if `torque_is_global`, else in `body_a`'s frame.
        axis: Vec3,
        /// `axis` is in ground.
        torque_is_global: bool,
    },
}

impl<R> Actuator<R> {
    /// The same actuator with its bodies and coordinates referred to by `body(r)` and
    /// `coordinate(r)` instead (names to indices, or back), stopping at the first error.
    pub fn try_map_refs<S, E>(
        &self,
        mut body: impl FnMut(&R) -> Result<S, E>,
        mut coordinate: impl FnMut(&R) -> Result<S, E>,
    ) -> Result<Actuator<S>, E> {
        let kind = match &self.kind {
            ActuatorKind::Coordinate { coordinate: c } => ActuatorKind::Coordinate {
                coordinate: coordinate(c)?,
            },
            &ActuatorKind::Point {
                body: ref b,
                point,
                point_is_global,
                direction,
                force_is_global,
            } => ActuatorKind::Point {
                body: body(b)?,
                point,
                point_is_global,
                direction,
                force_is_global,
            },
            &ActuatorKind::Torque {
                ref body_a,
                ref body_b,
                axis,
                torque_is_global,
            } => ActuatorKind::Torque {
                body_a: body(body_a)?,
                body_b: body(body_b)?,
                axis,
                torque_is_global,
            },
        };
        Ok(Actuator {
            name: self.name.clone(),
            optimal_force: self.optimal_force,
            min_control: self.min_control,
            max_control: self.max_control,
            kind,
        })
    }

    /// [`Actuator::try_map_refs`] with infallible maps.
    pub fn map_refs<S>(
        &self,
        mut body: impl FnMut(&R) -> S,
        mut coordinate: impl FnMut(&R) -> S,
    ) -> Actuator<S> {
        let mapped = self
            .try_map_refs::<S, std::convert::Infallible>(|r| Ok(body(r)), |r| Ok(coordinate(r)));
        match mapped {
            Ok(a) => a,
            Err(never) => match never {},
        }
    }
}
