//! Spindle primary (group Ia) afferent: the seed's eq. 3.7 (power law) and eq. 3.8 (Chen &
//! Poppele, made proper).

use super::afferent::{AfferentKind, LinearAfferent};
use super::realisation::{RealisationError, Section};
use super::rolloff::Rolloff;
use super::transfer::{Polynomial, Rational};

/// Seed eq. 3.7 (Hasan 1983 as simplified by Prochazka & Gorassini 1998, *J Physiol* 507:277),
/// human-scaled after Prochazka (1999, *Prog Brain Res* 123:133):
///
/// `rate = max(0, mean_rate + length_gain·d + velocity_gain·sign(v)·|v|^exponent + emg_gain·EMG)`
///
/// with `d` the fibre stretch beyond rest length and `v = ḋ`. Prochazka's human numbers are in
/// millimetres (2 imp/s per mm, 4.3 imp/s per (mm/s)^0.6); the fields hold them in SI.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IaPowerLaw {
    /// Rate at rest length, zero velocity and no EMG, imp/s (default 50).
    pub mean_rate: f64,
    /// Length sensitivity, imp/s per m (default 2000 = 2 per mm).
    pub length_gain: f64,
    /// Velocity coefficient, imp/s per (m/s)^exponent (default `4.3·1000^0.6 ≈ 271.3`, i.e.
    /// 4.3 per (mm/s)^0.6).
    pub velocity_gain: f64,
    /// Velocity exponent (default 0.6; Prochazka & Gorassini found 0.5–0.6).
    pub exponent: f64,
    /// Fusimotor term per unit of normalised EMG, imp/s (default 50).
    pub emg_gain: f64,
}

impl Default for IaPowerLaw {
    fn default() -> Self {
        Self {
            mean_rate: 50.0,
            length_gain: 2000.0,
            velocity_gain: 4.3 * 1000f64.powf(0.6),
            exponent: 0.6,
            emg_gain: 50.0,
        }
    }
}

impl IaPowerLaw {
    /// The firing rate, imp/s, for stretch `d` (m), stretch velocity `v` (m/s) and `emg` (0–1).
    pub fn rate(&self, d: f64, v: f64, emg: f64) -> f64 {
        let velocity = self.velocity_gain * v.signum() * v.abs().powf(self.exponent);
        (self.mean_rate + self.length_gain * d + velocity + self.emg_gain * emg).max(0.0)
    }
}

/// Settings of the Chen & Poppele (1978) linear Ia model, seed eq. 3.8, acting on the fibre
/// stretch `d` (the seed's "displacement²" is a misprint: the model is linear in displacement).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct ChenPoppele {
    /// `K_Ia`, imp/s per m times s² (default `2000/242 ≈ 8.26`: the model's gain on its
    /// plateau between 0.04 and 0.4 rad/s, `K·0.4·11·44/0.8 = 242·K`, then equals the power
    /// law's 2 imp/s per mm; γ_dynamic raises it, γ_static lowers it, seed §3.2.3).
    pub gain: f64,
    /// Rate at zero stretch, imp/s (default 50, as the power law).
    pub mean_rate: f64,
    /// Fusimotor term per unit of normalised EMG, imp/s (default 50).
    pub emg_gain: f64,
    /// The seed's footnote: for stretches below 0.5 % of rest length the zero at −11 rad/s moves
    /// to −4 rad/s (default `false`: gait stretches are large).
    pub small_signal: bool,
    /// Where the added poles go, rad/s (default 500, about 80 Hz: above the 0.1–100 Hz band the
    /// model was fitted over in its phase-relevant part, and below the step sizes a 5 ms delay
    /// allows anyway). Four poles with a matched numerator ([`Rolloff`], relative degree 2).
    pub rolloff_pole: f64,
}

impl Default for ChenPoppele {
    fn default() -> Self {
        Self {
            gain: 2000.0 / 242.0,
            mean_rate: 50.0,
            emg_gain: 50.0,
            small_signal: false,
            rolloff_pole: 500.0,
        }
    }
}

impl ChenPoppele {
    /// The printed (improper) form `K·s(s + 0.4)(s + z)(s + 44)/((s + 0.04)(s + 0.8))`,
    /// `z = 11` (or 4 for small signals).
    pub fn printed(&self) -> Rational {
        Rational::from_factors(
            self.gain,
            &[0.0, 0.4, self.middle_zero(), 44.0],
            &[0.04, 0.8],
        )
    }

    fn middle_zero(&self) -> f64 {
        if self.small_signal { 4.0 } else { 11.0 }
    }

    /// The model made proper and realised: `[s/(s + 0.04)]·[(s + 0.4)/(s + 0.8)]·[(s + z)(s +
    /// 44)·R_num(s)/(s + p)^4]`, gain `K`.
    pub fn build(&self) -> Result<LinearAfferent, RealisationError> {
        let rolloff = Rolloff {
            pole: self.rolloff_pole,
            poles: 4,
            relative_degree: 2,
        };
        let sections = vec![
            Section::new(Polynomial::factor(0.0), 0.04, 1)?,
            Section::new(Polynomial::factor(0.4), 0.8, 1)?,
        ];
        LinearAfferent::rolled_off(
            AfferentKind::Ia,
            self.printed(),
            self.gain,
            rolloff,
            sections,
            Polynomial::from_factors(&[self.middle_zero(), 44.0]),
            self.mean_rate,
            self.emg_gain,
        )
    }
}
