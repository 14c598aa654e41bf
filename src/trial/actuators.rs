//! Generalized-force columns of the model's actuators: the generalized force each produces per
//! unit of its output (N or N·m), so that recruitment can treat them like muscles.

use crate::dynamics::Workspace;
use crate::model::{ActuatorKind, Model};
use crate::spatial::Vec3;
use nalgebra::DMatrix;

/// Adds the generalized forces `A(q)·f` of the actuator outputs `f` into `tau`, with the
/// columns `A` ([`actuator_columns`], into the caller's `columns`) at the forward kinematics
/// in `ws`; nothing for a model without actuators.
pub(crate) fn add_actuator_forces(
    model: &Model,
    ws: &Workspace,
    f: &[f64],
    columns: &mut DMatrix<f64>,
    tau: &mut [f64],
) {
    if model.actuators.is_empty() {
        return;
    }
    actuator_columns(model, ws, columns);
    for (k, &v) in f.iter().enumerate() {
        if v == 0.0 {
            continue;
        }
        for c in 0..model.nv() {
            tau[c] += columns[(c, k)] * v;
        }
    }
}

/// Fills `out` (nv × actuators) with `∂Q/∂x` per actuator: a unit column for a coordinate
/// actuator, `J_pᵀ d` for a point actuator (point Jacobian transposed times the unit
/// direction), `(J_ω,A − J_ω,B)ᵀ n` for a torque actuator. Needs forward kinematics at `q`.
pub fn actuator_columns(model: &Model, ws: &Workspace, out: &mut DMatrix<f64>) {
    out.fill(0.0);
    for (k, act) in model.actuators.iter().enumerate() {
        match &act.kind {
            ActuatorKind::Coordinate { coordinate } => out[(*coordinate, k)] = 1.0,
            ActuatorKind::Point {
                body,
                point,
                point_is_global,
                direction,
                force_is_global,
            } => {
                let r = ws.rotation[*body];
                let x = if *point_is_global {
                    *point
                } else {
                    ws.origin[*body] + r * point
                };
                let d = if *force_is_global {
                    *direction
                } else {
                    r * direction
                };
                for &c in model.support(*body) {
                    out[(c, k)] = ws.column[c].point_velocity(&x).dot(&d);
                }
            }
            ActuatorKind::Torque {
                body_a,
                body_b,
                axis,
                torque_is_global,
            } => {
                let n: Vec3 = if *torque_is_global {
                    *axis
                } else {
                    ws.rotation[*body_a] * axis
                };
                for &c in model.support(*body_a) {
                    out[(c, k)] += ws.column[c].angular.dot(&n);
                }
                for &c in model.support(*body_b) {
                    out[(c, k)] -= ws.column[c].angular.dot(&n);
                }
            }
        }
    }
}
