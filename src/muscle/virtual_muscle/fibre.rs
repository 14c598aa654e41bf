//! Fibre types: the parameter sets of the seed's Table B.1, one per column, written in one
//! place ([`FibreSet::parameters`]).

use super::error::VirtualMuscleError;
use crate::muscle::strength::VirtualMuscleCurves;

/// Sag (seed eq. 4.23, fast fibres): `Ṡ = (a_S − S)/T_S`, `a_S = a_S1` when `f_eff < 0.1`,
/// else `a_S2`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Sag {
    /// a_S1 (human fast 1.76).
    pub a_s1: f64,
    /// a_S2 (human fast 0.96).
    pub a_s2: f64,
    /// T_S, s (human fast 0.043).
    pub t_s: f64,
    /// The `f_eff` threshold between a_S1 and a_S2, f0.5 (0.1, as Virtual Muscle; the seed's
    /// "f_eff < 0" is a misprint, see `shared/docs/virtual-muscle.md`).
    pub threshold: f64,
}

/// Yield (seed eq. 4.24, slow fibres): `Ẏ = (1 − c_Y·(1 − exp(−|V|/V_Y)) − Y)/T_Y`.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Yield {
    /// c_Y (0.35).
    pub c_y: f64,
    /// V_Y, L0/s (0.1).
    pub v_y: f64,
    /// T_Y, s (0.2; the seed's eq. 4.24 prints it T_V).
    pub t_y: f64,
}

/// One fibre type's parameters (seed Table B.1; lengths in L0, velocities in L0/s, times in s,
/// forces in F0, frequencies in f0.5).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FibreParameters {
    /// FL (eq. 4.14: β, ω, ρ) and FV (eq. 4.15: V_max, negative, in L0/s; c_V0, c_V1 of
    /// shortening; a_V0, a_V1, a_V2, b_V of lengthening): the static strength's curve
    /// parameters, one type for both.
    pub curves: VirtualMuscleCurves,
    /// c1 of PE1 (eq. 4.13).
    pub c1: f64,
    /// k1 of PE1.
    pub k1: f64,
    /// L_r1 of PE1 (in units of L_max).
    pub lr1: f64,
    /// η of PE1, F0·s/L0 (Table B.1's "Ns/m" read in normalised units).
    pub eta: f64,
    /// PE2 (eq. 4.22 as corrected): `(c2, k2, L_r2)`; `None` when the set has none (the
    /// seed's own set: Table B.1 prints "−" and the seed did not use eq. 4.22).
    pub pe2: Option<(f64, f64, f64)>,
    /// a_f of Af (eq. 4.21), 0.56.
    pub af: f64,
    /// n_f0 of eq. 4.17, 2.11.
    pub nf0: f64,
    /// n_f1 of eq. 4.17.
    pub nf1: f64,
    /// T_f1 of the rise (eq. 4.18), s.
    pub tf1: f64,
    /// T_f2 of the rise, s per f0.5.
    pub tf2: f64,
    /// T_f3 of the fall, s.
    pub tf3: f64,
    /// T_f4 of the fall, s.
    pub tf4: f64,
    /// T_L of the effective length (eq. 4.16), s (0.088; Table B.1's "msec" is a misprint).
    pub t_l: f64,
    /// Sag, if the type has it (fast fibres).
    pub sag: Option<Sag>,
    /// Yield, if the type has it (slow fibres).
    pub yield_: Option<Yield>,
}

/// The named columns of Table B.1.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum FibreSet {
    /// Cat slow (Brown, Cheng & Loeb).
    CatSlow,
    /// Cat fast.
    CatFast,
    /// Human super-slow (Cheng et al. 2000).
    HumanSuperSlow,
    /// Human slow.
    HumanSlow,
    /// Human fast.
    HumanFast,
    /// The seed's "this project" column (its 10 % super-slow, 40 % slow, 50 % fast average,
    /// as printed). The default.
    #[default]
    Seed,
}

const SAG: Sag = Sag {
    a_s1: 1.76,
    a_s2: 0.96,
    t_s: 0.043,
    threshold: 0.1,
};
const YIELD: Yield = Yield {
    c_y: 0.35,
    v_y: 0.1,
    t_y: 0.2,
};
const HUMAN_PE2: Option<(f64, f64, f64)> = Some((-0.02, -21.0375, 0.7022));
const CAT_PE2: Option<(f64, f64, f64)> = Some((-0.02, -18.7, 0.79));

impl FibreSet {
    /// Every set, in Table B.1's column order.
    pub const ALL: [FibreSet; 6] = [
        FibreSet::CatSlow,
        FibreSet::CatFast,
        FibreSet::HumanSuperSlow,
        FibreSet::HumanSlow,
        FibreSet::HumanFast,
        FibreSet::Seed,
    ];

    /// The set's name in setups and on the command line (`cat-slow`, `cat-fast`,
    /// `human-super-slow`, `human-slow`, `human-fast`, `seed`).
    pub fn name(self) -> &'static str {
        match self {
            FibreSet::CatSlow => "cat-slow",
            FibreSet::CatFast => "cat-fast",
            FibreSet::HumanSuperSlow => "human-super-slow",
            FibreSet::HumanSlow => "human-slow",
            FibreSet::HumanFast => "human-fast",
            FibreSet::Seed => "seed",
        }
    }

    /// The set called `name` (see [`FibreSet::name`]).
    pub fn from_name(name: &str) -> Result<Self, VirtualMuscleError> {
        Self::ALL
            .into_iter()
            .find(|s| s.name() == name)
            .ok_or_else(|| VirtualMuscleError::UnknownFibreSet {
                name: name.to_string(),
            })
    }

    /// The parameters of this column of Table B.1.
    ///
    /// Where the table and the doc differ the table is followed (time constants with the
    /// table's extra digits, e.g. human slow T_f1 = 34.2833 ms). Gaps in the table: the cat
    /// columns give no η, so the human 0.01 is used (the compliant tendon needs a viscosity to
    /// solve for the fibre velocity); the table prints a_S1 = a_S2 = 1 for cat fast (so its
    /// sag has no effect and is left out) and no V_Y for human slow (0.1, the other slow
    /// columns' value, is used); the seed's column has no PE2, sag or yield.
    pub fn parameters(self) -> FibreParameters {
        let human_slow_like = FibreParameters {
            curves: VirtualMuscleCurves {
                beta: 2.3,
                omega: 1.1244,
                rho: 1.62,
                v_max: -7.88,
                cv0: 5.88,
                cv1: 0.0,
                av0: -4.7,
                av1: 8.41,
                av2: -5.31,
                bv: 0.3494,
            },
            c1: 23.0,
            k1: 0.046,
            lr1: 1.17,
            eta: 0.01,
            pe2: HUMAN_PE2,
            af: 0.56,
            nf0: 2.11,
            nf1: 5.0,
            tf1: 0.034_283_3,
            tf2: 0.022_666_7,
            tf3: 0.047_033_3,
            tf4: 0.025_216_7,
            t_l: 0.088,
            sag: None,
            yield_: Some(YIELD),
        };
        match self {
            FibreSet::CatSlow => FibreParameters {
                curves: VirtualMuscleCurves {
                    omega: 1.26,
                    v_max: -4.70,
                    av2: -5.34,
                    bv: 0.18,
                    ..human_slow_like.curves
                },
                c1: 42.3,
                k1: 0.054,
                lr1: 1.46,
                pe2: CAT_PE2,
                tf1: 0.0484,
                tf2: 0.0320,
                tf3: 0.0664,
                tf4: 0.0356,
                ..human_slow_like
            },
            FibreSet::CatFast => FibreParameters {
                curves: VirtualMuscleCurves {
                    beta: 1.55,
                    omega: 0.81,
                    rho: 2.12,
                    v_max: -7.39,
                    cv0: -3.21,
                    cv1: 4.17,
                    av0: -1.53,
                    av1: 0.0,
                    av2: 0.0,
                    bv: 1.05,
                },
                c1: 166.2,
                k1: 0.050,
                lr1: 1.396,
                pe2: CAT_PE2,
                nf1: 3.31,
                tf1: 0.0121,
                tf2: 0.0080,
                tf3: 0.0166,
                tf4: 0.0089,
                yield_: None,
                ..human_slow_like
            },
            FibreSet::HumanSuperSlow => FibreParameters {
                curves: VirtualMuscleCurves {
                    v_max: -3.94,
                    bv: 0.1747,
                    ..human_slow_like.curves
                },
                tf1: 0.068_566_7,
                tf2: 0.045_333_3,
                tf3: 0.094_066_7,
                tf4: 0.050_433_3,
                ..human_slow_like
            },
            FibreSet::HumanSlow => human_slow_like,
            FibreSet::HumanFast => FibreParameters {
                curves: VirtualMuscleCurves {
                    beta: 1.55,
                    omega: 0.7463,
                    rho: 2.12,
                    v_max: -9.1516,
                    cv0: -5.7,
                    cv1: 9.18,
                    av0: -1.53,
                    av1: 0.0,
                    av2: 0.0,
                    bv: 0.6864,
                },
                nf1: 3.31,
                tf1: 0.020_57,
                tf2: 0.013_60,
                tf3: 0.028_22,
                tf4: 0.015_13,
                sag: Some(SAG),
                yield_: None,
                ..human_slow_like
            },
            FibreSet::Seed => FibreParameters {
                // Table B.1's "this project" column: the static strength's default curves.
                curves: VirtualMuscleCurves::default(),
                pe2: None,
                nf1: 4.15,
                tf1: 0.030_88,
                tf2: 0.021_14,
                tf3: 0.042_20,
                tf4: 0.022_63,
                sag: None,
                yield_: None,
                ..human_slow_like
            },
        }
    }
}

impl FibreParameters {
    /// The static FL/FV curves of [`crate::muscle::strength`] with these parameters.
    pub fn static_curves(&self) -> VirtualMuscleCurves {
        self.curves
    }

    /// Checks signs and ranges; errors name `muscle` and the parameter.
    pub fn validate(&self, muscle: &str) -> Result<(), VirtualMuscleError> {
        let bad = |parameter: &'static str, value: f64, requirement: &'static str| {
            Err(VirtualMuscleError::InvalidParameter {
                muscle: muscle.to_string(),
                parameter,
                value,
                requirement,
            })
        };
        let positive: [(&'static str, f64); 12] = [
            ("omega", self.curves.omega),
            ("rho", self.curves.rho),
            ("bv", self.curves.bv),
            ("k1", self.k1),
            ("lr1", self.lr1),
            ("af", self.af),
            ("tf1", self.tf1),
            ("tf3", self.tf3),
            ("t_l", self.t_l),
            ("eta", self.eta),
            ("beta", self.curves.beta),
            ("nf0", self.nf0),
        ];
        for (p, v) in positive {
            if !(v.is_finite() && v > 0.0) {
                return bad(p, v, "must be finite and > 0");
            }
        }
        for (p, v) in [("tf2", self.tf2), ("tf4", self.tf4), ("c1", self.c1)] {
            if !(v.is_finite() && v >= 0.0) {
                return bad(
                    p,
                    v,
                    "must be finite and ≥ 0 (time constants cannot be negative)",
                );
            }
        }
        if !(self.curves.v_max.is_finite() && self.curves.v_max < 0.0) {
            return bad(
                "v_max",
                self.curves.v_max,
                "must be finite and < 0 (shortening is negative)",
            );
        }
        if let Some(s) = self.sag
            && !(s.t_s.is_finite() && s.t_s > 0.0)
        {
            return bad("t_s", s.t_s, "must be finite and > 0");
        }
        if let Some(y) = self.yield_ {
            if !(y.t_y.is_finite() && y.t_y > 0.0) {
                return bad("t_y", y.t_y, "must be finite and > 0");
            }
            if !(y.v_y.is_finite() && y.v_y > 0.0) {
                return bad("v_y", y.v_y, "must be finite and > 0");
            }
        }
        Ok(())
    }
}
