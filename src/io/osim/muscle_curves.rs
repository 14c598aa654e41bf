//! A muscle's own curve properties (`ActiveForceLengthCurve` and `ForceVelocityCurve` of a
//! Millard2012EquilibriumMuscle, Thelen2003's `KshapeActive`, `Af`, `Flen`, ...,
//! DeGrooteFregly2016's `active_force_width_scale`), with OpenSim 4.6's defaults for what a
//! file leaves out. Used by the `opensim` strength ([`crate::muscle::opensim`]).

use super::OsimError;
use super::xml::{Ctx, child};
use crate::model::MuscleModelKind;
use crate::muscle::opensim::{
    ActiveForceLengthParams, DeGrooteFreglyCurves, ForceVelocityParams, MillardCurves, MillardForm,
    OpensimCurves, ThelenCurves,
};
use roxmltree::Node;

/// The curves of the muscle element `node` of class `kind`; errors name the element whose
/// values OpenSim would refuse.
pub(crate) fn read_muscle_curves(
    ctx: &Ctx,
    node: Node,
    kind: MuscleModelKind,
) -> Result<OpensimCurves, OsimError> {
    let default_max_pennation = 0.1f64.acos();
    match kind {
        MuscleModelKind::Millard2012 => {
            let d = ActiveForceLengthParams::default();
            let afl_node = child(node, "ActiveForceLengthCurve");
            let afl = match afl_node {
                None => d,
                Some(n) => ActiveForceLengthParams {
                    min_norm_active_fiber_length: ctx.f64_or(
                        n,
                        "min_norm_active_fiber_length",
                        d.min_norm_active_fiber_length,
                    )?,
                    transition_norm_fiber_length: ctx.f64_or(
                        n,
                        "transition_norm_fiber_length",
                        d.transition_norm_fiber_length,
                    )?,
                    max_norm_active_fiber_length: ctx.f64_or(
                        n,
                        "max_norm_active_fiber_length",
                        d.max_norm_active_fiber_length,
                    )?,
                    shallow_ascending_slope: ctx.f64_or(
                        n,
                        "shallow_ascending_slope",
                        d.shallow_ascending_slope,
                    )?,
                    minimum_value: ctx.f64_or(n, "minimum_value", d.minimum_value)?,
                },
            };
            let d = ForceVelocityParams::default();
            let fv_node = child(node, "ForceVelocityCurve");
            let fv = match fv_node {
                None => d,
                Some(n) => {
                    let get = |tag: &str, default: f64| ctx.f64_or(n, tag, default);
                    ForceVelocityParams {
                        concentric_slope_at_vmax: get(
                            "concentric_slope_at_vmax",
                            d.concentric_slope_at_vmax,
                        )?,
                        concentric_slope_near_vmax: get(
                            "concentric_slope_near_vmax",
                            d.concentric_slope_near_vmax,
                        )?,
                        isometric_slope: get("isometric_slope", d.isometric_slope)?,
                        eccentric_slope_at_vmax: get(
                            "eccentric_slope_at_vmax",
                            d.eccentric_slope_at_vmax,
                        )?,
                        eccentric_slope_near_vmax: get(
                            "eccentric_slope_near_vmax",
                            d.eccentric_slope_near_vmax,
                        )?,
                        max_eccentric_velocity_force_multiplier: get(
                            "max_eccentric_velocity_force_multiplier",
                            d.max_eccentric_velocity_force_multiplier,
                        )?,
                        concentric_curviness: get("concentric_curviness", d.concentric_curviness)?,
                        eccentric_curviness: get("eccentric_curviness", d.eccentric_curviness)?,
                    }
                }
            };
            let form = MillardForm {
                fiber_damping: ctx.f64_or(node, "fiber_damping", 0.1)?,
                rigid_tendon: ctx.bool_or(node, "ignore_tendon_compliance", false)?,
                maximum_pennation_angle: ctx.f64_or(
                    node,
                    "maximum_pennation_angle",
                    default_max_pennation,
                )?,
            };
            MillardCurves::new(afl, fv, form)
                .map(OpensimCurves::Millard)
                .map_err(|why| {
                    let at = if why.starts_with("Active") {
                        afl_node
                    } else {
                        fv_node
                    };
                    ctx.invalid(at.unwrap_or(node), why)
                })
        }
        MuscleModelKind::Thelen2003 => {
            let d = ThelenCurves::default();
            let c = ThelenCurves {
                k_shape_active: ctx.f64_or(node, "KshapeActive", d.k_shape_active)?,
                af: ctx.f64_or(node, "Af", d.af)?,
                flen: ctx.f64_or(node, "Flen", d.flen)?,
                fv_linear_extrap_threshold: ctx.f64_or(
                    node,
                    "fv_linear_extrap_threshold",
                    d.fv_linear_extrap_threshold,
                )?,
                maximum_pennation_angle: ctx.f64_or(
                    node,
                    "maximum_pennation_angle",
                    default_max_pennation,
                )?,
            };
            c.validate().map_err(|why| ctx.invalid(node, why))?;
            Ok(OpensimCurves::Thelen(c))
        }
        MuscleModelKind::DeGrooteFregly2016 => {
            let c = DeGrooteFreglyCurves {
                active_force_width_scale: ctx.f64_or(node, "active_force_width_scale", 1.0)?,
            };
            c.validate().map_err(|why| ctx.invalid(node, why))?;
            Ok(OpensimCurves::DeGrooteFregly(c))
        }
        MuscleModelKind::Generic => Ok(OpensimCurves::None),
    }
}
