//! Per-muscle morphometry for the Virtual Muscle: F0, L0, α0, L0T and L_max, from a model
//! muscle (the seed's TOML model or an OpenSim .osim).

use super::error::VirtualMuscleError;
use crate::dynamics::{Workspace, forward_kinematics};
use crate::model::{CoordinateKind, Model, Muscle};
use crate::muscle::path::{PathWorkspace, path_length};

/// Default L0T/tendon_slack_length (1.05, about Virtual Muscle 4.0's): the seed's tendon
/// (eq. 4.12) carries F_SE(1/1.05 = 0.952) ≈ 0.010 F0 at the slack length, i.e. it is slack
/// there to 1 % of F0, and F0 at L0T.
pub const DEFAULT_L0T_FACTOR: f64 = 1.05;

/// Default L_max (in L0) when a model gives no coordinate ranges: 1.2, the upper end of
/// Virtual Muscle's usual 1.1–1.2. With PE1's L_r1 = 1.17, the passive force starts near
/// 1.4 L0.
pub const DEFAULT_L_MAX: f64 = 1.2;

/// The morphometry of one musculotendon unit (SI).
#[derive(Clone, Debug, PartialEq)]
pub struct MtuParameters {
    /// Name, for messages.
    pub name: String,
    /// F0, N (> 0).
    pub max_isometric_force: f64,
    /// L0, m (> 0): the fascicle length at which tetanic force peaks.
    pub optimal_fiber_length: f64,
    /// α0, rad, in [0, π/2): the pennation angle at L0.
    pub pennation_angle: f64,
    /// L0T, m (> 0 for a compliant tendon, ≥ 0 for a rigid one): the tendon length at F0.
    pub tendon_length_at_f0: f64,
    /// L_max, in L0 (> 0): PE1's reference length, the longest fascicle length the joints
    /// allow.
    pub l_max: f64,
}

/// Where L_max comes from.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum LMaxChoice {
    /// The longest fibre length over the model's coordinate ranges (rigid tendon at its slack
    /// length, coordinate-wise search), or [`DEFAULT_L_MAX`] when the muscle's length does not
    /// vary over the ranges. The default.
    #[default]
    FromRanges,
    /// A given value, in L0.
    Value(f64),
}

impl MtuParameters {
    /// From a model muscle: F0, L0, α0 as given, `L0T = tendon_slack_length × l0t_factor`,
    /// and `l_max` (in L0). For the seed's TOML model the "tendon slack length" is its rigid
    /// tendon length (the fibre at L0 in the reference posture).
    pub fn from_muscle(
        m: &Muscle,
        l0t_factor: f64,
        l_max: f64,
    ) -> Result<Self, VirtualMuscleError> {
        if !(l0t_factor.is_finite() && l0t_factor > 0.0) {
            return Err(VirtualMuscleError::InvalidParameter {
                muscle: m.name.clone(),
                parameter: "l0t_factor",
                value: l0t_factor,
                requirement: "must be finite and > 0 (default 1.05)",
            });
        }
        let p = Self {
            name: m.name.clone(),
            max_isometric_force: m.max_isometric_force,
            optimal_fiber_length: m.optimal_fiber_length,
            pennation_angle: m.pennation_angle,
            tendon_length_at_f0: m.tendon_slack_length * l0t_factor,
            l_max,
        };
        p.validate(false)?;
        Ok(p)
    }

    /// Every muscle of `model`, with L_max chosen by `l_max`.
    pub fn from_model(
        model: &Model,
        l0t_factor: f64,
        l_max: LMaxChoice,
    ) -> Result<Vec<Self>, VirtualMuscleError> {
        (0..model.muscles.len())
            .map(|i| {
                let lm = match l_max {
                    LMaxChoice::Value(v) => v,
                    LMaxChoice::FromRanges => l_max_from_ranges(model, i).unwrap_or(DEFAULT_L_MAX),
                };
                Self::from_muscle(&model.muscles[i], l0t_factor, lm)
            })
            .collect()
    }

    /// Checks ranges; `compliant` additionally needs L0T > 0. Errors name muscle and parameter.
    pub fn validate(&self, compliant: bool) -> Result<(), VirtualMuscleError> {
        let bad = |parameter: &'static str, value: f64, requirement: &'static str| {
            Err(VirtualMuscleError::InvalidParameter {
                muscle: self.name.clone(),
                parameter,
                value,
                requirement,
            })
        };
        if !(self.max_isometric_force.is_finite() && self.max_isometric_force > 0.0) {
            return bad(
                "max_isometric_force",
                self.max_isometric_force,
                "must be finite and > 0 (N)",
            );
        }
        if !(self.optimal_fiber_length.is_finite() && self.optimal_fiber_length > 0.0) {
            return bad(
                "optimal_fiber_length",
                self.optimal_fiber_length,
                "L0 must be finite and > 0 (m)",
            );
        }
        if !(self.pennation_angle.is_finite()
            && self.pennation_angle >= 0.0
            && self.pennation_angle < std::f64::consts::FRAC_PI_2)
        {
            return bad(
                "pennation_angle",
                self.pennation_angle,
                "must lie in [0, π/2) rad",
            );
        }
        if !(self.tendon_length_at_f0.is_finite() && self.tendon_length_at_f0 >= 0.0) {
            return bad(
                "tendon_length_at_f0",
                self.tendon_length_at_f0,
                "L0T must be finite and ≥ 0 (m)",
            );
        }
        if compliant && self.tendon_length_at_f0 <= 0.0 {
            return bad(
                "tendon_length_at_f0",
                self.tendon_length_at_f0,
                "a compliant tendon needs L0T > 0; use tendon = \"rigid\" for a muscle without tendon",
            );
        }
        if !(self.l_max.is_finite() && self.l_max > 0.0) {
            return bad("l_max", self.l_max, "must be finite and > 0 (in L0)");
        }
        Ok(())
    }
}

/// The longest fibre length (in L0) of muscle `index` over the model's coordinate ranges, with
/// the tendon rigid at its slack length and the pennation at constant thickness. A
/// coordinate-wise search: starting from the default pose, each unlocked rotational
/// coordinate is scanned over its range (41 points) and set to its longest-path value; two
/// sweeps. `None` when no coordinate changes the muscle's length.
pub fn l_max_from_ranges(model: &Model, index: usize) -> Option<f64> {
    let m = &model.muscles[index];
    let mut ws = Workspace::new(model);
    let mut pw = PathWorkspace::new(model);
    let nv = model.nv();
    let zeros = vec![0.0; nv];
    let mut q = model.default_positions();
    let length_at = |q: &[f64], ws: &mut Workspace, pw: &mut PathWorkspace| {
        forward_kinematics(model, ws, q, &zeros, &zeros);
        path_length(model, ws, &m.path, q, pw)
    };
    let base = length_at(&q, &mut ws, &mut pw);
    let mut best = base;
    let mut varies = false;
    for _ in 0..2 {
        for (c, coord) in model.coordinates.iter().enumerate() {
            if coord.locked || coord.kind != CoordinateKind::Rotational {
                continue;
            }
            let (lo, hi) = coord.range;
            if hi.is_nan() || lo.is_nan() || hi <= lo {
                continue;
            }
            let keep = q[c];
            let mut arg = keep;
            for k in 0..=40 {
                q[c] = lo + (hi - lo) * k as f64 / 40.0;
                let l = length_at(&q, &mut ws, &mut pw);
                if (l - base).abs() > 1e-9 {
                    varies = true;
                }
                if l > best {
                    best = l;
                    arg = q[c];
                }
            }
            q[c] = arg;
        }
    }
    if !varies {
        return None;
    }
    let x = ((best - m.tendon_slack_length) / m.optimal_fiber_length).max(0.0);
    let s = m.pennation_angle.sin();
    Some((x * x + s * s).sqrt())
}
