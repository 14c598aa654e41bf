//! `Thelen2003Muscle`'s active force–length and force–velocity relations (Thelen 2003,
//! *J. Biomech. Eng.* 125(1), eqs. 3, 6, 7, with OpenSim's linear extrapolation of eq. 6).
//!
//! Eq. 6 gives the fibre velocity from the force; OpenSim inverts it for the force–velocity
//! multiplier by Newton's method from `fv = 1`, stopping when the velocity error is below 1e-6
//! (in Lo·vmax/s) *after* taking that step (`Thelen2003Muscle::calcfvInv`). The iteration is
//! reproduced step by step, so the multiplier is OpenSim's, not merely the root.

/// `Thelen2003Muscle` curve properties; defaults are OpenSim 4.6's.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ThelenCurves {
    /// `KshapeActive`, the Gaussian's shape factor (default 0.45).
    pub k_shape_active: f64,
    /// `Af`, the force–velocity shape factor (default 0.25).
    pub af: f64,
    /// `Flen`, the eccentric force plateau in F0 (default 1.4).
    pub flen: f64,
    /// `fv_linear_extrap_threshold`, the fraction of `Flen` beyond which eq. 6 is extended by
    /// its tangent (default 0.95).
    pub fv_linear_extrap_threshold: f64,
    /// `maximum_pennation_angle`, rad (default acos 0.1).
    pub maximum_pennation_angle: f64,
}

impl Default for ThelenCurves {
    fn default() -> Self {
        Self {
            k_shape_active: 0.45,
            af: 0.25,
            flen: 1.4,
            fv_linear_extrap_threshold: 0.95,
            maximum_pennation_angle: 0.1f64.acos(),
        }
    }
}

impl ThelenCurves {
    /// Errors (with what is wrong) for the values `Thelen2003Muscle` refuses.
    pub fn validate(&self) -> Result<(), String> {
        let checks = [
            (self.k_shape_active > 0.0, "KshapeActive must be > 0"),
            (self.af > 0.0, "Af must be > 0"),
            (self.flen > 1.0, "Flen must be > 1"),
            (
                self.fv_linear_extrap_threshold > 1.0 / self.flen,
                "fv_linear_extrap_threshold must exceed 1/Flen",
            ),
        ];
        match checks.iter().find(|(ok, _)| !ok) {
            Some((_, why)) => Err(format!("Thelen2003Muscle: {why} ({self:?})")),
            None => Ok(()),
        }
    }

    /// Eq. 3: `exp(−(l − 1)²/KshapeActive)`, `l` = fibre length / Lo.
    pub fn active_force_length(&self, l: f64) -> f64 {
        (-(l - 1.0) * (l - 1.0) / self.k_shape_active).exp()
    }

    /// Eqs. 6–7 with OpenSim's tangent extension: the normalised fibre velocity (Lo·vmax/s)
    /// at activation `a`, active force–length factor `fal` and active force `fm = a·fal·fv`;
    /// and its derivative with respect to `fm`.
    fn velocity_and_slope(&self, a: f64, fal: f64, fm: f64) -> (f64, f64) {
        let afl = a * fal;
        let asym_e = afl * self.flen;
        let threshold = self.fv_linear_extrap_threshold;
        let k = 0.25 + 0.75 * a;
        let b_of = |f: f64| -> (f64, f64) {
            if f <= afl {
                (afl + f / self.af, 1.0 / self.af)
            } else {
                let s = 2.0 + 2.0 / self.af;
                (
                    s * (afl * self.flen - f) / (self.flen - 1.0),
                    -s / (self.flen - 1.0),
                )
            }
        };
        if fm > 0.0 && fm < asym_e * threshold {
            let (b, db) = b_of(fm);
            let v = k * (fm - afl) / b;
            (v, k / b - k * (fm - afl) / (b * b) * db)
        } else {
            let f0 = if fm <= 0.0 { 0.0 } else { threshold * asym_e };
            let (b, db) = if fm <= 0.0 {
                (afl, 1.0 / self.af)
            } else {
                b_of(f0)
            };
            let v0 = k * (f0 - afl) / b;
            let slope = k / b - k * (f0 - afl) / (b * b) * db;
            (v0 + slope * (fm - f0), slope)
        }
    }

    /// The force–velocity multiplier at normalised fibre velocity `v` (Lo·vmax/s, lengthening
    /// positive) for activation `a` and active force–length factor `fal`, by OpenSim's Newton
    /// iteration (tolerance 1e-6, at most 100 steps, clamped at 0); `None` if it does not
    /// converge (OpenSim throws).
    pub fn force_velocity(&self, a: f64, fal: f64, v: f64) -> Option<f64> {
        let mut fm = a * fal;
        let mut err = 1.0f64;
        let mut iterations = 0;
        while err.abs() >= 1e-6 && iterations < 100 {
            let (v1, slope) = self.velocity_and_slope(a, fal, fm);
            err = v1 - v;
            if slope.abs() > f64::EPSILON.powf(7.0 / 8.0) {
                fm -= err / slope;
            }
            iterations += 1;
        }
        if err.abs() < 1e-6 {
            Some((fm / (a * fal)).max(0.0))
        } else {
            None
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn isometric_and_plateaus() {
        let t = ThelenCurves::default();
        assert_eq!(t.active_force_length(1.0), 1.0);
        assert_eq!(t.force_velocity(1.0, 1.0, 0.0), Some(1.0));
        // Eq. 6 at its concentric asymptote: fm = 0 at v = −(0.25 + 0.75)·1/1 = −1.
        assert!(t.force_velocity(1.0, 1.0, -1.0).unwrap().abs() < 1e-6);
        // The tangent beyond 0.95·Flen keeps rising slowly.
        let fast = t.force_velocity(1.0, 1.0, 2.0).unwrap();
        assert!(fast > 0.95 * 1.4, "{fast}");
        // fv is monotone in v
        let mut prev = -1.0;
        for k in 0..=40 {
            let v = -1.0 + k as f64 * 0.05;
            let f = t.force_velocity(1.0, 1.0, v).unwrap();
            assert!(f >= prev, "{v}");
            prev = f;
        }
    }
}
