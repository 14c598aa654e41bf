//! Muscle strength `N(L_MT, V_MT)` for recruitment: the force a muscle produces at full
//! activation at a given musculotendon length and lengthening speed.
//!
//! Recruitment (AnyBody's min/max criterion) divides each muscle force by its strength, so the
//! strength model decides how geometry and speed limit a muscle. Four choices
//! ([`StrengthModel`]):
//!
//! - [`StrengthModel::Constant`]: `N = F0`. This is what the seed's AnyBody runs used ("the simple
//!   muscle model of Anybody, which take only the maximum muscle force into account", §5.2) and
//!   it is the default.
//! - [`StrengthModel::RigidTendon`]: a rigid tendon of length `L_T` and a constant pennation
//!   angle α give the fibre length `l_M = (L_MT − L_T)/cos α` and fibre velocity
//!   `v_M = V_MT/cos α`; then `N = F0 · FL(l_M/Lo) · FV(v_M/Lo, l_M/Lo) · cos α`, with the
//!   curves of either
//!   - the seed's Virtual Muscle (Cheng, Brown & Loeb 2000; seed eqs. 4.14–4.15 with Table B.1's
//!     "This project" column, [`VirtualMuscleCurves`]), or
//!   - the simple Hill forms (seed eq. 3.2 parabola and eq. 3.3 hyperbola with
//!     `a/F0 = b/vmax = 0.25`, [`HillCurves`]).
//! - [`StrengthModel::OpenSim`]: each muscle's own OpenSim curves (Millard2012, Thelen2003,
//!   DeGrooteFregly2016) with a rigid tendon, pennation at constant thickness and no passive
//!   force, as OpenSim's Static Optimization with `use_muscle_physiology = true`
//!   ([`crate::muscle::opensim`]).
//!
//! **Velocity sign:** fibre and musculotendon velocities are *lengthening* velocities: `V > 0`
//! lengthens, `V ≤ 0` shortens (the seed's eq. 4.15 convention, in which `V_max < 0`).
//!
//! The optional passive parallel-elastic force (eq. 4.13) is returned separately
//! ([`Strength::passive`]) because it does not scale with activation. Its `L_max` (the fascicle
//! length at the muscle's maximal anatomical length, in Lo) is a per-muscle morphometric input in
//! Virtual Muscle and is not in Table B.1, so it must be given ([`PassiveElastic::l_max`]); the
//! passive term is off by default.

/// The Virtual Muscle force–length and force–velocity curves (seed eqs. 4.14–4.15).
///
/// Defaults: Table B.1, column "This project" (the seed's 10 % super-slow, 40 % slow, 50 % fast
/// average). All lengths are in units of Lo, velocities in Lo/s.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct VirtualMuscleCurves {
    /// β of eq. 4.14 (default 1.93).
    pub beta: f64,
    /// ω of eq. 4.14 (default 0.93).
    pub omega: f64,
    /// ρ of eq. 4.14 (default 1.87).
    pub rho: f64,
    /// V_max of eq. 4.15, Lo/s, **negative** (shortening) (default −8.5).
    pub v_max: f64,
    /// c_v0 of eq. 4.15 (default 0.1).
    pub cv0: f64,
    /// c_v1 of eq. 4.15 (default 4.6).
    pub cv1: f64,
    /// a_v0 of eq. 4.15 (default −4.7).
    pub av0: f64,
    /// a_v1 of eq. 4.15 (default 8.41).
    pub av1: f64,
    /// a_v2 of eq. 4.15 (default −5.31).
    pub av2: f64,
    /// b_v of eq. 4.15 (default 0.52).
    pub bv: f64,
}

impl Default for VirtualMuscleCurves {
    fn default() -> Self {
        Self {
            beta: 1.93,
            omega: 0.93,
            rho: 1.87,
            v_max: -8.5,
            cv0: 0.1,
            cv1: 4.6,
            av0: -4.7,
            av1: 8.41,
            av2: -5.31,
            bv: 0.52,
        }
    }
}

impl VirtualMuscleCurves {
    /// Eq. 4.14: `FL(L) = exp(−|(L^β − 1)/ω|^ρ)`, `L` = fibre length / Lo (clamped at 0).
    pub fn force_length(&self, l: f64) -> f64 {
        let l = l.max(0.0);
        (-((l.powf(self.beta) - 1.0) / self.omega)
            .abs()
            .powf(self.rho))
        .exp()
    }

    /// Eq. 4.15, `V` in Lo/s (lengthening positive), `L` fibre length / Lo:
    /// - `V ≤ 0`: `(V_max − V)/(V_max + (c_v0 + c_v1 L) V)`; this is zero at `V = V_max` and
    ///   clamped to 0 for faster shortening. (The seed prints "±" in the denominator; only `+`
    ///   gives a curve that falls monotonically from 1 to 0 with `V_max < 0`.)
    /// - `V > 0`: `(b_v − (a_v0 + a_v1 L + a_v2 L²) V)/(b_v + V)`.
    pub fn force_velocity(&self, v: f64, l: f64) -> f64 {
        if v <= 0.0 {
            if v <= self.v_max {
                return 0.0;
            }
            ((self.v_max - v) / (self.v_max + (self.cv0 + self.cv1 * l) * v)).max(0.0)
        } else {
            let a = self.av0 + self.av1 * l + self.av2 * l * l;
            (self.bv - a * v) / (self.bv + v)
        }
    }
}

/// The simple Hill curves of the seed's §3.2.1.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct HillCurves {
    /// Maximum shortening speed, Lo/s, positive (default 8.5, the magnitude of Table B.1's
    /// "This project" V_max, so both curve families share one speed scale).
    pub v_max: f64,
    /// `a/F0 = b/vmax` of eq. 3.3 (default 0.25, "for many muscles across species").
    pub a: f64,
    /// Asymptotic lengthening force, in F0 (default 1.55, the upper end of the seed's
    /// "between F_max and ±1.55·F_max" for lengthening).
    pub lengthening_max: f64,
}

impl Default for HillCurves {
    fn default() -> Self {
        Self {
            v_max: 8.5,
            a: 0.25,
            lengthening_max: 1.55,
        }
    }
}

impl HillCurves {
    /// Eq. 3.2: `FL = −6.25 x² + 12.5 x − 5.25 = 1 − 6.25 (x − 1)²`, `x` = fibre length / Lo,
    /// clamped to 0 outside `0.6 ≤ x ≤ 1.4`.
    pub fn force_length(&self, x: f64) -> f64 {
        (-6.25 * x * x + 12.5 * x - 5.25).max(0.0)
    }

    /// Eq. 3.3 normalised by F0 for shortening (`v ≤ 0`, shortening speed `s = −v`):
    /// `FV = (b − a s)/(b + s)` with `a = 0.25`, `b = 0.25 v_max` (zero at `s = v_max`, clamped
    /// to 0 beyond). Eq. 3.3 covers shortening only; for lengthening (`v > 0`) we use
    /// `FV = f_e − (f_e − 1) c/(c + v)` with asymptote `f_e` = [`Self::lengthening_max`] and `c`
    /// chosen so the slope at `v = 0` equals the shortening slope `(1 + a)/b` (C¹ at 0). This
    /// lengthening branch is our choice, not the seed's.
    pub fn force_velocity(&self, v: f64) -> f64 {
        let b = self.a * self.v_max;
        if v <= 0.0 {
            let s = -v;
            ((b - self.a * s) / (b + s)).max(0.0)
        } else {
            let slope = (1.0 + self.a) / b;
            let excess = self.lengthening_max - 1.0;
            let c = excess / slope;
            self.lengthening_max - excess * c / (c + v)
        }
    }
}

/// Which force–length–velocity curves a rigid-tendon strength uses.
#[derive(Clone, Copy, Debug, PartialEq)]
pub enum Curves {
    /// Seed eqs. 4.14–4.15 (Virtual Muscle).
    VirtualMuscle(VirtualMuscleCurves),
    /// Seed eqs. 3.2–3.3 (simple Hill).
    Hill(HillCurves),
}

impl Default for Curves {
    /// Virtual Muscle with Table B.1 "This project".
    fn default() -> Self {
        Curves::VirtualMuscle(VirtualMuscleCurves::default())
    }
}

impl Curves {
    /// Active force–length factor at normalised fibre length `l`.
    pub fn force_length(&self, l: f64) -> f64 {
        match self {
            Curves::VirtualMuscle(c) => c.force_length(l),
            Curves::Hill(c) => c.force_length(l),
        }
    }
    /// Force–velocity factor at normalised fibre velocity `v` (Lo/s, lengthening positive) and
    /// normalised length `l` (only Virtual Muscle uses `l`).
    pub fn force_velocity(&self, v: f64, l: f64) -> f64 {
        match self {
            Curves::VirtualMuscle(c) => c.force_velocity(v, l),
            Curves::Hill(c) => c.force_velocity(v),
        }
    }
}

/// The Virtual Muscle parallel-elastic element PE1 (seed eq. 4.13):
/// `F_PE1/F0 = c1 k1 ln(exp((L/L_max − L_r1)/k1) + 1) + η V`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PassiveElastic {
    /// c1 (Table B.1: 23).
    pub c1: f64,
    /// k1 (Table B.1: 0.046).
    pub k1: f64,
    /// L_r1 (Table B.1: 1.17).
    pub lr1: f64,
    /// η, viscosity (Table B.1: 0.01; the table's unit "Ns/m" is read as F0·s/Lo, the
    /// normalised units of the rest of eq. 4.13).
    pub eta: f64,
    /// L_max, the fascicle length at the muscle's maximal anatomical length, in Lo. Not in
    /// Table B.1; no default.
    pub l_max: f64,
}

impl PassiveElastic {
    /// Table B.1 "This project" values with the given `l_max` (Lo).
    pub fn seed(l_max: f64) -> Self {
        Self {
            c1: 23.0,
            k1: 0.046,
            lr1: 1.17,
            eta: 0.01,
            l_max,
        }
    }
    /// Passive fibre force in F0 at normalised length `l` and velocity `v` (Lo/s).
    pub fn force(&self, l: f64, v: f64) -> f64 {
        let x = (l / self.l_max - self.lr1) / self.k1;
        // ln(exp(x) + 1) without overflow.
        let softplus = if x > 30.0 { x } else { x.exp().ln_1p() };
        self.c1 * self.k1 * softplus + self.eta * v
    }
}

use super::opensim::{OpensimConvention, OpensimCurves, OpensimMuscle, opensim_strength};

/// How muscle strength is computed. Default: [`StrengthModel::Constant`], the seed's AnyBody
/// "simple muscle".
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub enum StrengthModel {
    /// `N = F0`.
    #[default]
    Constant,
    /// Rigid tendon, constant pennation, force–length–velocity curves.
    RigidTendon {
        /// The FL/FV curves.
        curves: Curves,
        /// Optional passive element (off: `None`).
        passive: Option<PassiveElastic>,
    },
    /// Each muscle's own OpenSim curves with a rigid tendon and no passive force, as OpenSim's
    /// Static Optimization computes strength with `use_muscle_physiology = true`
    /// ([`crate::muscle::opensim`]).
    OpenSim {
        /// Corrected formula (default) or OpenSim 4.6's as released.
        convention: OpensimConvention,
    },
}

/// The muscle parameters a strength evaluation needs (SI).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct MuscleParameters {
    /// Maximum isometric force F0, N.
    pub max_isometric_force: f64,
    /// Optimal fibre length Lo, m.
    pub optimal_fiber_length: f64,
    /// Rigid tendon length L_T, m.
    pub tendon_length: f64,
    /// Constant pennation angle α, rad (for [`StrengthModel::OpenSim`]: the angle at the
    /// optimal fibre length, the fibre keeping its thickness).
    pub pennation_angle: f64,
    /// Maximum contraction velocity, Lo/s (only [`StrengthModel::OpenSim`] uses it).
    pub max_contraction_velocity: f64,
    /// The muscle's OpenSim curves (only [`StrengthModel::OpenSim`] uses them).
    pub curves: OpensimCurves,
}

impl MuscleParameters {
    /// From a model muscle; its `tendon_slack_length` is read as the rigid tendon length.
    pub fn from_muscle(m: &crate::model::Muscle) -> Self {
        Self {
            max_isometric_force: m.max_isometric_force,
            optimal_fiber_length: m.optimal_fiber_length,
            tendon_length: m.tendon_slack_length,
            pennation_angle: m.pennation_angle,
            max_contraction_velocity: m.max_contraction_velocity,
            curves: m.curves,
        }
    }
}

/// Result of a strength evaluation.
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Strength {
    /// Force along the musculotendon path at full activation, active part only, N (≥ 0; may
    /// be negative only for [`StrengthModel::OpenSim`] as released, as OpenSim's).
    pub strength: f64,
    /// Passive force along the path, N (0 unless a passive element is configured).
    pub passive: f64,
    /// Normalised fibre length l_M/Lo (NaN for [`StrengthModel::Constant`]).
    pub fiber_length: f64,
    /// Normalised fibre velocity v_M/Lo, Lo/s (NaN for [`StrengthModel::Constant`]).
    pub fiber_velocity: f64,
}

/// Strength of one muscle at musculotendon length `length` (m) and lengthening speed `speed`
/// (m/s, positive = lengthening).
///
/// For [`StrengthModel::RigidTendon`]: `l_M = (L_MT − L_T)/cos α`, `v_M = V_MT/cos α`,
/// `N = F0·FL(l_M/Lo)·FV(v_M/Lo, l_M/Lo)·cos α` and, if configured, passive
/// `F0·F_PE1(l_M/Lo, v_M/Lo)·cos α`. A path no longer than its tendon (`l_M ≤ 0`) is slack:
/// an inextensible tendon that is not taut transmits nothing, so strength and passive force are
/// 0 there (the Virtual Muscle's FL is 0.32 at zero length, and reading it there let a slack
/// muscle carry a third of F0; seed setup 5's gastrocnemius is slack through most of swing).
pub fn strength(model: &StrengthModel, p: &MuscleParameters, length: f64, speed: f64) -> Strength {
    match model {
        StrengthModel::Constant => Strength {
            strength: p.max_isometric_force,
            passive: 0.0,
            fiber_length: f64::NAN,
            fiber_velocity: f64::NAN,
        },
        StrengthModel::RigidTendon { curves, passive } => {
            let cos = p.pennation_angle.cos();
            let lo = p.optimal_fiber_length;
            let l = ((length - p.tendon_length) / cos / lo).max(0.0);
            let v = speed / cos / lo;
            if l <= 0.0 {
                return Strength {
                    strength: 0.0,
                    passive: 0.0,
                    fiber_length: 0.0,
                    fiber_velocity: v,
                };
            }
            let active =
                p.max_isometric_force * curves.force_length(l) * curves.force_velocity(v, l) * cos;
            let passive = passive
                .map(|pe| (p.max_isometric_force * pe.force(l, v) * cos).max(0.0))
                .unwrap_or(0.0);
            Strength {
                strength: active.max(0.0),
                passive,
                fiber_length: l,
                fiber_velocity: v,
            }
        }
        StrengthModel::OpenSim { convention } => {
            let m = OpensimMuscle {
                max_isometric_force: p.max_isometric_force,
                optimal_fiber_length: p.optimal_fiber_length,
                tendon_slack_length: p.tendon_length,
                pennation_at_optimal: p.pennation_angle,
                max_contraction_velocity: p.max_contraction_velocity,
                curves: &p.curves,
            };
            match opensim_strength(&m, *convention, length, speed) {
                Some(s) => Strength {
                    strength: s.strength,
                    passive: 0.0,
                    fiber_length: s.fiber_length,
                    fiber_velocity: s.fiber_velocity,
                },
                // Refused before a trial starts (a muscle without OpenSim curves); F0 if
                // called directly.
                None => Strength {
                    strength: p.max_isometric_force,
                    passive: 0.0,
                    fiber_length: f64::NAN,
                    fiber_velocity: f64::NAN,
                },
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn virtual_muscle_fixed_points() {
        let c = VirtualMuscleCurves::default();
        assert_eq!(c.force_length(1.0), 1.0);
        for l in [0.7, 1.0, 1.3] {
            assert_eq!(c.force_velocity(0.0, l), 1.0);
            assert!(c.force_velocity(c.v_max, l).abs() < 1e-15);
            assert_eq!(c.force_velocity(1.5 * c.v_max, l), 0.0);
            // continuity at V = 0 from both sides
            let h = 1e-9;
            assert!((c.force_velocity(h, l) - 1.0).abs() < 1e-7);
            assert!((c.force_velocity(-h, l) - 1.0).abs() < 1e-7);
        }
    }

    #[test]
    fn virtual_muscle_shapes() {
        let c = VirtualMuscleCurves::default();
        // FL peaks at 1 and falls on both sides.
        for (a, b) in [(0.6, 0.8), (0.8, 0.95), (1.2, 1.05), (1.5, 1.3)] {
            assert!(c.force_length(a) < c.force_length(b), "{a} {b}");
        }
        // FV: monotone increasing in V, below 1 when shortening, above 1 when lengthening,
        // with the lengthening asymptote -(av0 + av1 + av2) = 1.6 at L = 1.
        let mut prev = 0.0;
        for k in 0..=200 {
            let v = c.v_max + k as f64 * 0.1;
            let f = c.force_velocity(v, 1.0);
            assert!(f >= prev - 1e-15, "not monotone at {v}");
            prev = f;
        }
        assert!(c.force_velocity(-1.0, 1.0) < 1.0);
        assert!(c.force_velocity(1.0, 1.0) > 1.0);
        assert!((c.force_velocity(1e6, 1.0) - 1.6).abs() < 1e-5);
    }

    #[test]
    fn hill_fixed_points_and_shapes() {
        let c = HillCurves::default();
        assert_eq!(c.force_length(1.0), 1.0);
        assert!(c.force_length(0.6).abs() < 1e-12 && c.force_length(1.4).abs() < 1e-12);
        assert_eq!(c.force_length(0.5), 0.0);
        assert!((c.force_length(0.8) - 0.75).abs() < 1e-12);
        assert_eq!(c.force_velocity(0.0), 1.0);
        assert!(c.force_velocity(-c.v_max).abs() < 1e-15);
        assert_eq!(c.force_velocity(-2.0 * c.v_max), 0.0);
        // Hill's hyperbola: (F + a)(v + b) = (F0 + a) b
        let (a, b) = (0.25, 0.25 * c.v_max);
        for s in [0.5, 2.0, 6.0] {
            let f = c.force_velocity(-s);
            assert!(((f + a) * (s + b) - (1.0 + a) * b).abs() < 1e-12);
        }
        // C¹ at 0 and the lengthening asymptote.
        let h = 1e-6;
        let left = (c.force_velocity(0.0) - c.force_velocity(-h)) / h;
        let right = (c.force_velocity(h) - c.force_velocity(0.0)) / h;
        assert!((left - right).abs() < 1e-4 * left.abs(), "{left} {right}");
        assert!((c.force_velocity(1e9) - 1.55).abs() < 1e-6);
    }

    /// F0 1000 N, Lo 0.1 m, a 0.3 m rigid tendon, pennation `alpha`.
    fn muscle(alpha: f64) -> MuscleParameters {
        MuscleParameters {
            max_isometric_force: 1000.0,
            optimal_fiber_length: 0.1,
            tendon_length: 0.3,
            pennation_angle: alpha,
            max_contraction_velocity: 10.0,
            curves: OpensimCurves::None,
        }
    }

    #[test]
    fn rigid_tendon_strength_at_optimum() {
        let p = muscle(0.3);
        let m = StrengthModel::RigidTendon {
            curves: Curves::default(),
            passive: None,
        };
        let lmt = 0.3 + 0.1 * 0.3f64.cos();
        let s = strength(&m, &p, lmt, 0.0);
        assert!((s.fiber_length - 1.0).abs() < 1e-12);
        assert!((s.strength - 1000.0 * 0.3f64.cos()).abs() < 1e-9);
        // shortening at V_max (fibre speed −8.5 Lo/s) gives zero strength
        let s = strength(&m, &p, lmt, -8.5 * 0.1 * 0.3f64.cos());
        assert!(s.strength.abs() < 1e-9);
        // a path shorter than its tendon does not panic
        let s = strength(&m, &p, 0.1, 0.0);
        assert!(s.strength.is_finite() && s.fiber_length == 0.0);
        assert_eq!(
            strength(&StrengthModel::default(), &p, 0.2, 5.0).strength,
            1000.0
        );
    }

    /// A path no longer than its tendon is slack: no strength and no passive force, although
    /// the Virtual Muscle's FL is about 0.32 at zero length (so a fibre a hair longer than zero
    /// still reads a third of F0: the curve's, not the slack rule's, doing).
    #[test]
    fn a_path_no_longer_than_its_tendon_is_slack() {
        let p = muscle(0.0);
        let m = StrengthModel::RigidTendon {
            curves: Curves::default(),
            passive: Some(PassiveElastic::seed(1.2)),
        };
        let fl0 = VirtualMuscleCurves::default().force_length(0.0);
        let expected = (-(1.0f64 / 0.93).powf(1.87)).exp();
        assert!((fl0 - expected).abs() < 1e-12 && fl0 > 0.3, "FL(0) = {fl0}");
        for length in [0.3, 0.29, 0.0] {
            let s = strength(&m, &p, length, 0.0);
            assert_eq!((s.strength, s.passive), (0.0, 0.0), "at {length} m");
        }
        let s = strength(&m, &p, 0.3 + 1e-9, 0.0);
        assert!((s.strength - 1000.0 * fl0).abs() < 1e-3, "{}", s.strength);
    }

    #[test]
    fn passive_element_rises_past_lr1() {
        let pe = PassiveElastic::seed(1.0);
        let low = pe.force(1.0, 0.0);
        let high = pe.force(1.3, 0.0);
        assert!(low < 0.03 && high > 23.0 * 0.046 * 2.0, "{low} {high}");
        // asymptotically linear with slope c1 / l_max
        let d = pe.force(2.1, 0.0) - pe.force(2.0, 0.0);
        assert!((d - 23.0 * 0.1).abs() < 1e-6);
        assert!((pe.force(1.2, 1.0) - pe.force(1.2, 0.0) - 0.01).abs() < 1e-12);
    }
}
