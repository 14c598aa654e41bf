//! Muscle strength as OpenSim computes it for Static Optimization with
//! `use_muscle_physiology = true`: each muscle's own active force–length and force–velocity
//! curves, a rigid tendon at its slack length and no passive force.
//!
//! OpenSim's `StaticOptimizationTarget::prepareToOptimize` takes a muscle's "optimal force"
//! (the force at unit activation, its strength) from the muscle's
//! `calcInextensibleTendonActiveFiberForce(s, 1)`. For all three muscle classes the fibre
//! follows OpenSim's `MuscleFixedWidthPennationModel` (constant thickness
//! `h = Lo·sin α₀`): the fibre along the tendon is `L_MT − L_T`, the fibre length
//! `l = √((L_MT − L_T)² + h²)`, `sin α = h/l`, the fibre velocity `v = V_MT·cos α`, and the
//! strength is `F0·fal(l/Lo)·fv(v/(Lo·vmax))·cos α` with the class's curves:
//!
//! - `Millard2012EquilibriumMuscle`: quintic Bézier curves built from the
//!   `ActiveForceLengthCurve` and `ForceVelocityCurve` properties ([`millard`], [`bezier`]),
//!   zero when the fibre is not longer than the muscle's minimum fibre length;
//! - `Thelen2003Muscle`: Thelen's Gaussian and the inverse of his eq. 6 ([`thelen`]), zero
//!   when the fibre is not longer than the pennation model's minimum;
//! - `DeGrooteFregly2016Muscle`: the paper's analytic curves ([`degroote`]).
//!
//! **OpenSim 4.6 as released** ([`OpensimConvention::AsReleased`]) differs from that formula
//! in two places, reproduced under the flag (the default, [`OpensimConvention::Corrected`],
//! uses the formula above):
//!
//! - Millard's `calcActiveFiberForceAlongTendon` takes the pennation angle of the *normalised*
//!   fibre length `l/Lo` as if it were metres (`calcPennationAngle(lceN)`): `sin α = h/(l/Lo)`,
//!   nearly 0 for muscles whose `h` is a few cm, so the cosine is about 1 and the strength of a
//!   pennated muscle is too high by up to `1/cos α₀` (soleus of Rajagopal 2016, α₀ = 0.38:
//!   about 8 %). The fibre *velocity* uses the correct angle.
//! - DeGrooteFregly2016's `calcInextensibleTendonActiveFiberForce` returns the active fibre
//!   force, not its component along the tendon: no `cos α` at all.
//!
//! Thelen2003's implementation has neither quirk; both conventions give the same there.

pub mod bezier;
pub mod degroote;
pub mod millard;
pub mod thelen;

pub use degroote::DeGrooteFreglyCurves;
pub use millard::{ActiveForceLengthParams, ForceVelocityParams, MillardCurves, MillardForm};
pub use thelen::ThelenCurves;

/// SimTK's `SignificantReal`, ε^(7/8).
fn significant_real() -> f64 {
    f64::EPSILON.powf(7.0 / 8.0)
}

/// A muscle's own curves, as its OpenSim class defines them.
// Millard's built curves (about 1 kB) sit inline so that `MuscleParameters` stays `Copy`; one
// per muscle, built once.
#[allow(clippy::large_enum_variant)]
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum OpensimCurves {
    /// Not an OpenSim muscle (seed TOML models): the `opensim` strength refuses it.
    #[default]
    None,
    /// `Millard2012EquilibriumMuscle`.
    Millard(MillardCurves),
    /// `Thelen2003Muscle`.
    Thelen(ThelenCurves),
    /// `DeGrooteFregly2016Muscle`.
    DeGrooteFregly(DeGrooteFreglyCurves),
}

/// Whether to reproduce OpenSim 4.6's slips in `calcInextensibleTendonActiveFiberForce` (see
/// the module docs). Default: [`OpensimConvention::Corrected`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum OpensimConvention {
    /// The pennation angle of the fibre length in metres, and the force along the tendon, for
    /// every class.
    #[default]
    Corrected,
    /// As OpenSim 4.6 computes it: Millard's cosine from the normalised length,
    /// DeGrooteFregly's without the cosine.
    AsReleased,
}

/// OpenSim's `MuscleFixedWidthPennationModel` for one muscle.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FixedWidthPennation {
    /// Pennation angle at the optimal fibre length α₀, rad.
    pub pennation_at_optimal: f64,
    /// Maximum pennation angle, rad.
    pub maximum_pennation_angle: f64,
    /// Parallelogram height `h = Lo·sin α₀`, m.
    pub height: f64,
    /// Minimum fibre length: `h/sin(α_max)`, or 1 % of Lo when α_max is 0, m.
    pub minimum_fiber_length: f64,
}

impl FixedWidthPennation {
    /// The model of a muscle with optimal fibre length `lo` (m), `pennation_at_optimal` and
    /// `maximum_pennation_angle` (rad).
    pub fn new(lo: f64, pennation_at_optimal: f64, maximum_pennation_angle: f64) -> Self {
        let height = lo * pennation_at_optimal.sin();
        let minimum_fiber_length = if maximum_pennation_angle > significant_real() {
            height / maximum_pennation_angle.sin()
        } else {
            0.01 * lo
        };
        Self {
            pennation_at_optimal,
            maximum_pennation_angle,
            height,
            minimum_fiber_length,
        }
    }

    /// Fibre length (m) of a musculotendon of length `muscle_length` with a tendon of
    /// `tendon_length`: `√((L − L_T)² + h²)`, or the minimum fibre length when the fibre along
    /// the tendon is shorter than the minimum's.
    pub fn fiber_length(&self, muscle_length: f64, tendon_length: f64) -> f64 {
        let along = muscle_length - tendon_length;
        if along >= self.minimum_fiber_length * self.maximum_pennation_angle.cos() {
            (self.height * self.height + along * along).sqrt()
        } else {
            self.minimum_fiber_length
        }
    }

    /// Pennation angle (rad) of a fibre of length `l` (OpenSim compares `l` with the minimum
    /// fibre length in metres, whatever `l` is): `asin(h/l)`, capped at the maximum angle.
    pub fn pennation_angle(&self, l: f64) -> f64 {
        if self.pennation_at_optimal <= f64::EPSILON {
            return 0.0;
        }
        if l > self.minimum_fiber_length {
            let s = self.height / l;
            if s < self.maximum_pennation_angle.sin() {
                return s.asin();
            }
        }
        self.maximum_pennation_angle
    }
}

/// The muscle parameters an OpenSim strength needs (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpensimMuscle<'a> {
    /// Maximum isometric force F0, N.
    pub max_isometric_force: f64,
    /// Optimal fibre length Lo, m.
    pub optimal_fiber_length: f64,
    /// Tendon slack length (the rigid tendon's length), m.
    pub tendon_slack_length: f64,
    /// Pennation angle at the optimal fibre length, rad.
    pub pennation_at_optimal: f64,
    /// Maximum contraction velocity, Lo/s.
    pub max_contraction_velocity: f64,
    /// The class's curves.
    pub curves: &'a OpensimCurves,
}

/// What [`opensim_strength`] finds.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct OpensimStrength {
    /// Force along the path at full activation, N (≥ 0 except as released, see
    /// [`opensim_strength`]).
    pub strength: f64,
    /// Fibre length / Lo.
    pub fiber_length: f64,
    /// Fibre velocity / Lo, 1/s (lengthening positive).
    pub fiber_velocity: f64,
}

/// OpenSim's `calcInextensibleTendonActiveFiberForce(s, 1)` of a muscle at path length
/// `length` (m) and lengthening speed `speed` (m/s), under `convention`. `None` for a muscle
/// without OpenSim curves.
///
/// Where OpenSim's value is negative (a force–velocity curve that goes below 0 beyond −vmax:
/// Millard's undamped model, whose end slopes OpenSim makes positive, and DeGrooteFregly's) or
/// comes from a slack tendon (DeGrooteFregly with `L_MT < L_T`: OpenSim mirrors the fibre and
/// reports a force), [`OpensimConvention::Corrected`] gives 0: a rigid tendon that is not
/// taut, or a fibre shortening faster than vmax, transmits nothing.
/// [`OpensimConvention::AsReleased`] keeps OpenSim's value, negative included (SO then lets
/// the muscle push), except a NaN (DeGrooteFregly with no pennation at exactly `L_MT = L_T`),
/// which becomes 0.
pub fn opensim_strength(
    m: &OpensimMuscle<'_>,
    convention: OpensimConvention,
    length: f64,
    speed: f64,
) -> Option<OpensimStrength> {
    let lo = m.optimal_fiber_length;
    let vmax = m.max_contraction_velocity;
    let f0 = m.max_isometric_force;
    let lts = m.tendon_slack_length;
    let out = |force: f64, l: f64, v: f64| OpensimStrength {
        strength: match convention {
            OpensimConvention::Corrected if force > 0.0 => force,
            OpensimConvention::Corrected => 0.0,
            OpensimConvention::AsReleased if force.is_nan() => 0.0,
            OpensimConvention::AsReleased => force,
        },
        fiber_length: l / lo,
        fiber_velocity: v / lo,
    };
    match m.curves {
        OpensimCurves::None => None,
        OpensimCurves::Millard(c) => {
            let pen = FixedWidthPennation::new(
                lo,
                m.pennation_at_optimal,
                c.form.maximum_pennation_angle,
            );
            let l = pen.fiber_length(length, lts);
            let alpha = pen.pennation_angle(l);
            let v = speed * alpha.cos();
            let minimum = significant_real().max(
                (c.active_force_length_params.min_norm_active_fiber_length * lo)
                    .max(pen.minimum_fiber_length),
            );
            if l <= minimum {
                return Some(out(0.0, l, v));
            }
            let fal = c.active_force_length.value(l / lo);
            let fv = c.force_velocity.value(v / (lo * vmax));
            let cos = match convention {
                OpensimConvention::Corrected => alpha.cos(),
                OpensimConvention::AsReleased => pen.pennation_angle(l / lo).cos(),
            };
            Some(out(f0 * fal * fv * cos, l, v))
        }
        OpensimCurves::Thelen(c) => {
            let pen =
                FixedWidthPennation::new(lo, m.pennation_at_optimal, c.maximum_pennation_angle);
            let l = pen.fiber_length(length, lts);
            if l <= pen.minimum_fiber_length {
                return Some(out(0.0, l, 0.0));
            }
            let alpha = pen.pennation_angle(l);
            let v = speed * alpha.cos();
            let fal = c.active_force_length(l / lo);
            let force = c
                .force_velocity(1.0, fal, v / (lo * vmax))
                .map_or(0.0, |fv| f0 * fal * fv * alpha.cos());
            Some(out(force, l, v))
        }
        OpensimCurves::DeGrooteFregly(c) => {
            let width = lo * m.pennation_at_optimal.sin();
            let along = length - lts;
            let l = (along * along + width * width).sqrt();
            if l.is_nan() || l <= 0.0 {
                return Some(out(0.0, 0.0, 0.0));
            }
            let cos = along / l;
            let v = speed * cos;
            let active = f0
                * c.active_force_length(l / lo)
                * DeGrooteFreglyCurves::force_velocity(v / (lo * vmax));
            let force = match convention {
                // A slack rigid tendon transmits nothing (OpenSim mirrors the fibre instead).
                OpensimConvention::Corrected if along <= 0.0 => 0.0,
                OpensimConvention::Corrected => active * cos,
                OpensimConvention::AsReleased => active,
            };
            Some(out(force, l, v))
        }
    }
}
