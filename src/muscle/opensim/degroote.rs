//! `DeGrooteFregly2016Muscle`'s active force–length and force–velocity curves (De Groote,
//! Kinney, Rao & Fregly 2016, *Ann. Biomed. Eng.* 44(10), supplement; the constants are
//! OpenSim 4.6's, which take the active curve's from the authors' optcntrlmuscle code with b11
//! adjusted so that the curve is 1 at l = Lo).

/// `DeGrooteFregly2016Muscle` curve properties; defaults are OpenSim 4.6's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct DeGrooteFreglyCurves {
    /// `active_force_width_scale` (≥ 1, default 1): stretches the active curve about l = 1.
    pub active_force_width_scale: f64,
}

impl Default for DeGrooteFreglyCurves {
    fn default() -> Self {
        Self {
            active_force_width_scale: 1.0,
        }
    }
}

/// The three Gaussian-like terms `b1·exp(−½ (x − b2)²/(b3 + b4 x)²)` of the active curve.
const ACTIVE: [[f64; 4]; 3] = [
    [
        0.8150671134243542,
        1.055033428970575,
        0.162384573599574,
        0.063303448465465,
    ],
    [
        0.433004984392647,
        0.716775413397760,
        -0.029947116970696,
        0.200356847296188,
    ],
    [0.1, 1.0, 0.353553390593274, 0.0],
];

/// The force–velocity curve `d1·ln(w + √(w² + 1)) + d4`, `w = d2·v + d3`.
const D1: f64 = -0.3211346127989808;
const D2: f64 = -8.149;
const D3: f64 = -0.374;
const D4: f64 = 0.8825327733249912;

impl DeGrooteFreglyCurves {
    /// Errors for the values `DeGrooteFregly2016Muscle` refuses.
    pub fn validate(&self) -> Result<(), String> {
        if self.active_force_width_scale >= 1.0 {
            Ok(())
        } else {
            Err(format!(
                "DeGrooteFregly2016Muscle: active_force_width_scale ({}) must be >= 1",
                self.active_force_width_scale
            ))
        }
    }

    /// Active force–length multiplier at `l` = fibre length / Lo.
    pub fn active_force_length(&self, l: f64) -> f64 {
        let x = (l - 1.0) / self.active_force_width_scale + 1.0;
        ACTIVE
            .iter()
            .map(|[b1, b2, b3, b4]| {
                let s = b3 + b4 * x;
                b1 * (-0.5 * (x - b2) * (x - b2) / (s * s)).exp()
            })
            .sum()
    }

    /// Force–velocity multiplier at `v` = fibre velocity / (Lo·vmax), lengthening positive.
    pub fn force_velocity(v: f64) -> f64 {
        let w = D2 * v + D3;
        D1 * (w + (w * w + 1.0).sqrt()).ln() + D4
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn one_at_the_optimum() {
        let d = DeGrooteFreglyCurves::default();
        assert!((d.active_force_length(1.0) - 1.0).abs() < 1e-15);
        assert!((DeGrooteFreglyCurves::force_velocity(0.0) - 1.0).abs() < 1e-15);
        let wide = DeGrooteFreglyCurves {
            active_force_width_scale: 2.0,
        };
        assert!((wide.active_force_length(1.4) - d.active_force_length(1.2)).abs() < 1e-15);
    }
}
