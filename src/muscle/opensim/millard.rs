//! `Millard2012EquilibriumMuscle`'s active force–length and force–velocity curves (OpenSim's
//! `ActiveForceLengthCurve`, `ForceVelocityCurve`, built by `SmoothSegmentedFunctionFactory`),
//! and the adjustments the muscle makes to them for its damped, rigid-tendon or undamped form.

use super::bezier::{Corner, SegmentedCurve};

/// `ActiveForceLengthCurve` properties; defaults are OpenSim 4.6's (the .osim reader uses
/// them for absent elements).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ActiveForceLengthParams {
    /// `min_norm_active_fiber_length` (default 0.47 − 0.0259).
    pub min_norm_active_fiber_length: f64,
    /// `transition_norm_fiber_length` (default 0.73).
    pub transition_norm_fiber_length: f64,
    /// `max_norm_active_fiber_length` (default 1.8123).
    pub max_norm_active_fiber_length: f64,
    /// `shallow_ascending_slope` (default 0.8616).
    pub shallow_ascending_slope: f64,
    /// `minimum_value` (default 0.1; the muscle may change it, [`MillardCurves::new`]).
    pub minimum_value: f64,
}

impl Default for ActiveForceLengthParams {
    fn default() -> Self {
        Self {
            min_norm_active_fiber_length: 0.47 - 0.0259,
            transition_norm_fiber_length: 0.73,
            max_norm_active_fiber_length: 1.8123,
            shallow_ascending_slope: 0.8616,
            minimum_value: 0.1,
        }
    }
}

/// `ForceVelocityCurve` properties (velocities in units of the maximum contraction velocity,
/// lengthening positive); defaults are OpenSim 4.6's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ForceVelocityParams {
    /// `concentric_slope_at_vmax` (default 0).
    pub concentric_slope_at_vmax: f64,
    /// `concentric_slope_near_vmax` (default 0.25).
    pub concentric_slope_near_vmax: f64,
    /// `isometric_slope` (default 5).
    pub isometric_slope: f64,
    /// `eccentric_slope_at_vmax` (default 0).
    pub eccentric_slope_at_vmax: f64,
    /// `eccentric_slope_near_vmax` (default 0.15).
    pub eccentric_slope_near_vmax: f64,
    /// `max_eccentric_velocity_force_multiplier` (default 1.4).
    pub max_eccentric_velocity_force_multiplier: f64,
    /// `concentric_curviness` (default 0.6).
    pub concentric_curviness: f64,
    /// `eccentric_curviness` (default 0.9).
    pub eccentric_curviness: f64,
}

impl Default for ForceVelocityParams {
    fn default() -> Self {
        Self {
            concentric_slope_at_vmax: 0.0,
            concentric_slope_near_vmax: 0.25,
            isometric_slope: 5.0,
            eccentric_slope_at_vmax: 0.0,
            eccentric_slope_near_vmax: 0.15,
            max_eccentric_velocity_force_multiplier: 1.4,
            concentric_curviness: 0.6,
            eccentric_curviness: 0.9,
        }
    }
}

/// What the Millard muscle's properties say about its form, which decides how it adjusts its
/// curves.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MillardForm {
    /// `fiber_damping` (default 0.1); below 0.001 the muscle is undamped.
    pub fiber_damping: f64,
    /// `ignore_tendon_compliance` (default false).
    pub rigid_tendon: bool,
    /// `maximum_pennation_angle`, rad (default acos 0.1).
    pub maximum_pennation_angle: f64,
}

impl Default for MillardForm {
    fn default() -> Self {
        Self {
            fiber_damping: 0.1,
            rigid_tendon: false,
            maximum_pennation_angle: 0.1f64.acos(),
        }
    }
}

/// A Millard muscle's curves as the muscle evaluates them.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MillardCurves {
    /// The properties as read.
    pub active_force_length_params: ActiveForceLengthParams,
    /// The properties as read.
    pub force_velocity_params: ForceVelocityParams,
    /// The muscle's form.
    pub form: MillardForm,
    /// Active force–length multiplier of l/Lo (after the form's adjustments).
    pub active_force_length: SegmentedCurve<5>,
    /// Force–velocity multiplier of v/(Lo·vmax) (after the form's adjustments).
    pub force_velocity: SegmentedCurve<4>,
}

/// OpenSim's curviness scaling `0.1 + 0.8·c`.
fn scale_curviness(c: f64) -> f64 {
    0.1 + 0.8 * c
}

impl MillardCurves {
    /// The curves of a muscle with these properties, adjusted as
    /// `Millard2012EquilibriumMuscle::extendFinalizeFromProperties` does: for the damped model
    /// (`fiber_damping ≥ 0.001`) or a rigid tendon, a positive `minimum_value` and positive
    /// slopes at ±vmax become 0; for the undamped elastic-tendon model, `minimum_value` is
    /// raised to 0.1 and each slope at vmax to half its near-vmax slope. Errors (with what is
    /// wrong) where OpenSim's curve factory refuses the parameters.
    pub fn new(
        afl: ActiveForceLengthParams,
        fv: ForceVelocityParams,
        form: MillardForm,
    ) -> Result<Self, String> {
        let damped = form.fiber_damping >= 0.001;
        let (mut a, mut f) = (afl, fv);
        if !form.rigid_tendon && !damped {
            if a.minimum_value < 0.1 {
                a.minimum_value = 0.1;
            }
            if f.concentric_slope_at_vmax < 0.5 * f.concentric_slope_near_vmax {
                f.concentric_slope_at_vmax = 0.5 * f.concentric_slope_near_vmax;
            }
            if f.eccentric_slope_at_vmax < 0.5 * f.eccentric_slope_near_vmax {
                f.eccentric_slope_at_vmax = 0.5 * f.eccentric_slope_near_vmax;
            }
        } else {
            if a.minimum_value > 0.0 {
                a.minimum_value = 0.0;
            }
            if f.concentric_slope_at_vmax > 0.0 {
                f.concentric_slope_at_vmax = 0.0;
            }
            if f.eccentric_slope_at_vmax > 0.0 {
                f.eccentric_slope_at_vmax = 0.0;
            }
        }
        Ok(Self {
            active_force_length_params: afl,
            force_velocity_params: fv,
            form,
            active_force_length: active_force_length_curve(&a)?,
            force_velocity: force_velocity_curve(&f)?,
        })
    }
}

/// The five corners of `SmoothSegmentedFunctionFactory::createFiberActiveForceLengthCurve`
/// (curviness 1): from the minimum value at `x0` up the steep ascending limb, along the
/// shallow one of slope `dydx` to the plateau at 1 (l = 1), down to the minimum at `x3`, with
/// a shoulder 5 % of the optimal length wide on either side of the plateau.
fn active_force_length_curve(p: &ActiveForceLengthParams) -> Result<SegmentedCurve<5>, String> {
    let (x0, x1, x2, x3) = (
        p.min_norm_active_fiber_length,
        p.transition_norm_fiber_length,
        1.0,
        p.max_norm_active_fiber_length,
    );
    let (ylow, dydx) = (p.minimum_value, p.shallow_ascending_slope);
    let root_eps = f64::EPSILON.sqrt();
    if !(x0 >= 0.0 && x1 > x0 + root_eps && x2 > x1 + root_eps && x3 > x2 + root_eps) {
        return Err(format!(
            "ActiveForceLengthCurve needs 0 <= min_norm_active_fiber_length ({x0}) < transition_norm_fiber_length ({x1}) < 1 < max_norm_active_fiber_length ({x3})"
        ));
    }
    if ylow.is_nan() || ylow < 0.0 {
        return Err(format!(
            "ActiveForceLengthCurve minimum_value ({ylow}) must be >= 0"
        ));
    }
    let upper = (1.0 - ylow) / (x2 - x1);
    if !(dydx >= 0.0 && dydx < upper) {
        return Err(format!(
            "ActiveForceLengthCurve shallow_ascending_slope ({dydx}) must be >= 0 and < {upper}"
        ));
    }
    let c = scale_curviness(1.0);
    let dx = 0.05 * x2;
    let xs = x2 - dx;
    let y1 = 1.0 - dydx * (xs - x1);
    let dydx01 = 1.25 * y1 / (x1 - x0);
    let (x01, y01) = (x0 + 0.5 * (x1 - x0), 0.5 * y1);
    let (x1s, y1s) = (x1 + 0.5 * (xs - x1), y1 + 0.5 * (1.0 - y1));
    let x23 = (x2 + dx) + 0.5 * (x3 - (x2 + dx));
    let y23 = 0.5;
    let dydx23 = -1.0 / ((x3 - dx) - (x2 + dx));
    let corner = |a, b| {
        Corner::new(a, b, c).map_err(|_| {
            "ActiveForceLengthCurve: these parameters do not give C-shaped corners".to_string()
        })
    };
    Ok(SegmentedCurve {
        corners: [
            corner((x0, ylow, 0.0), (x01, y01, dydx01))?,
            corner((x01, y01, dydx01), (x1s, y1s, dydx))?,
            corner((x1s, y1s, dydx), (x2, 1.0, 0.0))?,
            corner((x2, 1.0, 0.0), (x23, y23, dydx23))?,
            corner((x23, y23, dydx23), (x3, ylow, 0.0))?,
        ],
        left_slope: 0.0,
        right_slope: 0.0,
    })
}

/// The four corners of `SmoothSegmentedFunctionFactory::createFiberForceVelocityCurve` over
/// `v ∈ [−1, 1]` (v/vmax, lengthening positive): 0 at −1, 1 at 0 with the isometric slope, the
/// eccentric maximum at 1, with "near vmax" points at ±0.9; lines of the end slopes beyond.
fn force_velocity_curve(p: &ForceVelocityParams) -> Result<SegmentedCurve<4>, String> {
    let fmax = p.max_eccentric_velocity_force_multiplier;
    let (dc, dnc, diso) = (
        p.concentric_slope_at_vmax,
        p.concentric_slope_near_vmax,
        p.isometric_slope,
    );
    let (de, dne) = (p.eccentric_slope_at_vmax, p.eccentric_slope_near_vmax);
    let (cc, ce) = (p.concentric_curviness, p.eccentric_curviness);
    let checks = [
        (
            fmax > 1.0,
            "max_eccentric_velocity_force_multiplier must be > 1",
        ),
        (
            (0.0..1.0).contains(&dc),
            "concentric_slope_at_vmax must be in [0, 1)",
        ),
        (
            dnc > dc && dnc <= 1.0,
            "concentric_slope_near_vmax must exceed concentric_slope_at_vmax and be <= 1",
        ),
        (diso > 1.0, "isometric_slope must be > 1"),
        (
            de >= 0.0 && de < fmax - 1.0,
            "eccentric_slope_at_vmax must be in [0, max_eccentric_velocity_force_multiplier - 1)",
        ),
        (
            dne >= de && dne < fmax - 1.0,
            "eccentric_slope_near_vmax must be in [eccentric_slope_at_vmax, max_eccentric_velocity_force_multiplier - 1)",
        ),
        (
            (0.0..=1.0).contains(&cc),
            "concentric_curviness must be in [0, 1]",
        ),
        (
            (0.0..=1.0).contains(&ce),
            "eccentric_curviness must be in [0, 1]",
        ),
    ];
    if let Some((_, why)) = checks.iter().find(|(ok, _)| !ok) {
        return Err(format!("ForceVelocityCurve: {why} ({p:?})"));
    }
    let (cc, ce) = (scale_curviness(cc), scale_curviness(ce));
    let (xc, yc) = (-1.0, 0.0);
    let xnc = -0.9;
    let ync = yc + 0.5 * dnc * (xnc - xc) + 0.5 * dc * (xnc - xc);
    let (xe, ye) = (1.0, fmax);
    let xne = 0.9;
    let yne = ye + 0.5 * dne * (xne - xe) + 0.5 * de * (xne - xe);
    let corner = |a, b, c| {
        Corner::new(a, b, c).map_err(|_| {
            "ForceVelocityCurve: these parameters do not give C-shaped corners".to_string()
        })
    };
    Ok(SegmentedCurve {
        corners: [
            corner((xc, yc, dc), (xnc, ync, dnc), cc)?,
            corner((xnc, ync, dnc), (0.0, 1.0, diso), cc)?,
            corner((0.0, 1.0, diso), (xne, yne, dne), ce)?,
            corner((xne, yne, dne), (xe, ye, de), ce)?,
        ],
        left_slope: dc,
        right_slope: de,
    })
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn default_curves_have_their_fixed_points() {
        let m = MillardCurves::new(
            ActiveForceLengthParams::default(),
            ForceVelocityParams::default(),
            MillardForm::default(),
        )
        .unwrap();
        assert!((m.active_force_length.value(1.0) - 1.0).abs() < 1e-15);
        // damped: the minimum value is 0 at and beyond the ends
        assert_eq!(m.active_force_length.value(0.3), 0.0);
        assert_eq!(m.active_force_length.value(2.0), 0.0);
        assert!((m.force_velocity.value(0.0) - 1.0).abs() < 1e-15);
        assert_eq!(m.force_velocity.value(-1.0), 0.0);
        assert!((m.force_velocity.value(1.0) - 1.4).abs() < 1e-15);
        assert!((m.force_velocity.value(3.0) - 1.4).abs() < 1e-15);
    }

    #[test]
    fn the_undamped_elastic_model_lifts_the_minimum_and_the_end_slopes() {
        let form = MillardForm {
            fiber_damping: 0.0,
            ..MillardForm::default()
        };
        let m = MillardCurves::new(Default::default(), Default::default(), form).unwrap();
        assert!((m.active_force_length.value(0.2) - 0.1).abs() < 1e-15);
        assert!((m.force_velocity.left_slope - 0.125).abs() < 1e-15);
        assert!((m.force_velocity.right_slope - 0.075).abs() < 1e-15);
    }

    #[test]
    fn bad_parameters_are_refused() {
        let afl = ActiveForceLengthParams {
            transition_norm_fiber_length: 1.2,
            ..Default::default()
        };
        assert!(MillardCurves::new(afl, Default::default(), Default::default()).is_err());
        let fv = ForceVelocityParams {
            isometric_slope: 0.5,
            ..Default::default()
        };
        assert!(MillardCurves::new(Default::default(), fv, Default::default()).is_err());
    }
}
