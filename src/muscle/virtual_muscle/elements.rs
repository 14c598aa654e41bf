//! The mechanical elements of the Virtual Muscle (seed eqs. 4.12–4.15, 4.22) and the
//! pennation geometry. Normalised units: lengths in L0 (tendon in L0T), velocities in L0/s
//! (lengthening positive), forces in F0.

use super::fibre::FibreParameters;

/// `ln(exp(x) + 1)` without overflow.
#[inline]
fn softplus(x: f64) -> f64 {
    if x > 35.0 { x } else { x.exp().ln_1p() }
}

/// The series elastic element (tendon), seed eq. 4.12:
/// `F_SE(x) = c_T·k_T·ln(exp((x' − L_rT)/k_T) + 1)` with `x' = 1 + stiffening·(x − 1)`,
/// `x = L_T/L0T`. `stiffening = 1` is the seed's tendon; a large value approaches a rigid
/// tendon of length L0T (used to test the rigid-tendon variant against the compliant one).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct SeriesElastic {
    /// c_T (27.8).
    pub c_t: f64,
    /// k_T (0.0047).
    pub k_t: f64,
    /// L_rT, in L0T (0.964).
    pub lr_t: f64,
    /// Stretch multiplier about `x = 1` (default 1: the seed's tendon).
    pub stiffening: f64,
}

impl Default for SeriesElastic {
    fn default() -> Self {
        Self {
            c_t: 27.8,
            k_t: 0.0047,
            lr_t: 0.964,
            stiffening: 1.0,
        }
    }
}

impl SeriesElastic {
    /// Tendon force, F0, at tendon length `x` (in L0T).
    #[inline]
    pub fn force(&self, x: f64) -> f64 {
        let x = 1.0 + self.stiffening * (x - 1.0);
        self.c_t * self.k_t * softplus((x - self.lr_t) / self.k_t)
    }
    /// `dF_SE/dx`, F0 per L0T.
    #[inline]
    pub fn stiffness(&self, x: f64) -> f64 {
        let x = 1.0 + self.stiffening * (x - 1.0);
        let z = (x - self.lr_t) / self.k_t;
        self.stiffening * self.c_t / (1.0 + (-z).exp())
    }
}

/// Parallel elastic PE1, seed eq. 4.13, without its viscous term:
/// `c1·k1·ln(exp((L/L_max − L_r1)/k1) + 1)`.
#[inline]
pub fn pe1_elastic(p: &FibreParameters, l: f64, l_max: f64) -> f64 {
    p.c1 * p.k1 * softplus((l / l_max - p.lr1) / p.k1)
}

/// Parallel elastic PE1, seed eq. 4.13, with its viscous term `η·V`.
#[inline]
pub fn pe1(p: &FibreParameters, l: f64, v: f64, l_max: f64) -> f64 {
    pe1_elastic(p, l, l_max) + p.eta * v
}

/// The compressive element PE2, eq. 4.22 as corrected (`shared/docs/virtual-muscle.md`):
/// `F_PE2 = c2·(exp(k2·(L − L_r2)) − 1)`, clipped to ≤ 0. We keep the "− 1": with it the
/// element is exactly zero from `L = L_r2` on and resists (negative force) only below it;
/// without it, it would pull with `c2 = −0.02` F0 at every length. Zero for a set without PE2.
#[inline]
pub fn pe2(p: &FibreParameters, l: f64) -> f64 {
    match p.pe2 {
        // With c2 < 0 and k2 < 0 (every set's) the element is 0 from L_r2 on: no exp there.
        Some((c2, k2, lr2)) if c2 < 0.0 && k2 < 0.0 && l >= lr2 => 0.0,
        Some((c2, k2, lr2)) => (c2 * ((k2 * (l - lr2)).exp() - 1.0)).min(0.0),
        None => 0.0,
    }
}

/// Force–length, seed eq. 4.14: `FL(L) = exp(−|(L^β − 1)/ω|^ρ)` (L clamped at 0).
#[inline]
pub fn force_length(p: &FibreParameters, l: f64) -> f64 {
    let l = l.max(0.0);
    (-((l.powf(p.curves.beta) - 1.0) / p.curves.omega)
        .abs()
        .powf(p.curves.rho))
    .exp()
}

/// Force–velocity, seed eq. 4.15 (both branches):
/// shortening `V ≤ 0`: `(V_max − V)/(V_max + (c_V0 + c_V1·L)·V)`, 0 at and beyond `V_max`;
/// lengthening `V > 0`: `(b_V − (a_V0 + a_V1·L + a_V2·L²)·V)/(b_V + V)`. Clipped at 0. The
/// seed's "±" is `+` (the only sign that falls monotonically from 1 to 0, as in
/// [`crate::muscle::strength::VirtualMuscleCurves`]).
#[inline]
pub fn force_velocity(p: &FibreParameters, v: f64, l: f64) -> f64 {
    force_velocity_with_slope(p, v, l).0
}

/// [`force_velocity`] and its derivative `∂FV/∂V` (0 where FV is clipped).
#[inline]
pub fn force_velocity_with_slope(p: &FibreParameters, v: f64, l: f64) -> (f64, f64) {
    if v <= 0.0 {
        if v <= p.curves.v_max {
            return (0.0, 0.0);
        }
        let c = p.curves.cv0 + p.curves.cv1 * l;
        let den = p.curves.v_max + c * v;
        let fv = (p.curves.v_max - v) / den;
        if fv <= 0.0 || !fv.is_finite() {
            return (0.0, 0.0);
        }
        (fv, -p.curves.v_max * (1.0 + c) / (den * den))
    } else {
        let a = p.curves.av0 + p.curves.av1 * l + p.curves.av2 * l * l;
        let den = p.curves.bv + v;
        let fv = (p.curves.bv - a * v) / den;
        if fv <= 0.0 {
            return (0.0, 0.0);
        }
        (fv, -p.curves.bv * (1.0 + a) / (den * den))
    }
}

/// How the pennation angle α changes with fibre length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Default)]
pub enum Pennation {
    /// Constant muscle thickness `L·sin α = sin α0` (in L0), the seed's figure 4.14 (and
    /// Virtual Muscle's, OpenSim's): α grows as the fibre shortens. The default.
    #[default]
    ConstantThickness,
    /// α = α0 at every length, as the static strength ([`crate::muscle::strength`]) uses.
    ConstantAngle,
}

impl Pennation {
    /// `cos α` at normalised fibre length `l`, given `α0` (rad) at `l = 1`. For constant
    /// thickness the fibre cannot be shorter than the thickness `sin α0`; there `cos α → 0`.
    #[inline]
    pub fn cos(self, alpha0: f64, l: f64) -> f64 {
        self.cos_from(alpha0.sin(), alpha0.cos(), l)
    }

    /// [`Pennation::cos`] from `sin α0` and `cos α0` (computed once per muscle, not per
    /// evaluation; the same arithmetic).
    #[inline]
    pub fn cos_from(self, sin_alpha0: f64, cos_alpha0: f64, l: f64) -> f64 {
        match self {
            Pennation::ConstantAngle => cos_alpha0,
            Pennation::ConstantThickness => {
                let s = sin_alpha0 / l.max(f64::MIN_POSITIVE);
                (1.0 - s * s).max(0.0).sqrt()
            }
        }
    }

    /// The fibre length (in L0) whose projection on the line of action is `x` (in L0).
    #[inline]
    pub fn fibre_length(self, alpha0: f64, x: f64) -> f64 {
        match self {
            Pennation::ConstantAngle => x / alpha0.cos(),
            Pennation::ConstantThickness => {
                let s = alpha0.sin();
                (x * x + s * s).sqrt()
            }
        }
    }

    /// The fibre speed `dL/dt` (L0/s) for a projected length `x` and its speed `ẋ` (L0/s).
    #[inline]
    pub fn fibre_speed(self, alpha0: f64, x: f64, x_dot: f64) -> f64 {
        match self {
            Pennation::ConstantAngle => x_dot / alpha0.cos(),
            Pennation::ConstantThickness => {
                let l = self.fibre_length(alpha0, x);
                x * x_dot / l
            }
        }
    }
}
