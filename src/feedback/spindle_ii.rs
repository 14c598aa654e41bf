//! Spindle secondary (group II) afferent: Prochazka's linear form and the seed's eq. 3.9
//! (Poppele & Bouwman 1970, made proper).

use super::afferent::{AfferentKind, LinearAfferent};
use super::realisation::{RealisationError, Section};
use super::rolloff::Rolloff;
use super::transfer::{Polynomial, Rational};

/// Prochazka's (1999) human-scaled static II model: `rate = max(0, mean_rate + length_gain·d +
/// emg_gain·EMG)` with `d` the fibre stretch beyond rest length.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct IiLinear {
    /// Rate at rest length, imp/s (default 80).
    pub mean_rate: f64,
    /// Length sensitivity, imp/s per m (default 13 500 = 13.5 per mm).
    pub length_gain: f64,
    /// Fusimotor term per unit of normalised EMG, imp/s (default 20).
    pub emg_gain: f64,
}

impl Default for IiLinear {
    fn default() -> Self {
        Self {
            mean_rate: 80.0,
            length_gain: 13_500.0,
            emg_gain: 20.0,
        }
    }
}

impl IiLinear {
    /// The firing rate, imp/s, for stretch `d` (m) and `emg` (0–1).
    pub fn rate(&self, d: f64, emg: f64) -> f64 {
        (self.mean_rate + self.length_gain * d + self.emg_gain * emg).max(0.0)
    }
}

/// Settings of the Poppele & Bouwman linear II model, seed eq. 3.9:
/// `K_II·(s + 0.4)(s + 11)/(s + 0.8)` on the fibre stretch.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PoppeleBouwman {
    /// `K_II`, imp/s per m times s (default `13 500/5.5 ≈ 2454.5`: the DC gain
    /// `K·0.4·11/0.8 = 5.5·K` then equals Prochazka's 13.5 imp/s per mm; γ_static raises it).
    pub gain: f64,
    /// Rate at zero stretch, imp/s (default 80).
    pub mean_rate: f64,
    /// Fusimotor term per unit of normalised EMG, imp/s (default 20).
    pub emg_gain: f64,
    /// Added poles, rad/s (default 500): three, matched numerator, relative degree 1.
    pub rolloff_pole: f64,
}

impl Default for PoppeleBouwman {
    fn default() -> Self {
        Self {
            gain: 13_500.0 / 5.5,
            mean_rate: 80.0,
            emg_gain: 20.0,
            rolloff_pole: 500.0,
        }
    }
}

impl PoppeleBouwman {
    /// The printed (improper) form.
    pub fn printed(&self) -> Rational {
        Rational::from_factors(self.gain, &[0.4, 11.0], &[0.8])
    }

    /// Made proper and realised: `[(s + 0.4)/(s + 0.8)]·[(s + 11)·R_num(s)/(s + p)^3]`, gain `K`.
    pub fn build(&self) -> Result<LinearAfferent, RealisationError> {
        let rolloff = Rolloff {
            pole: self.rolloff_pole,
            poles: 3,
            relative_degree: 1,
        };
        LinearAfferent::rolled_off(
            AfferentKind::II,
            self.printed(),
            self.gain,
            rolloff,
            vec![Section::new(Polynomial::factor(0.4), 0.8, 1)?],
            Polynomial::factor(11.0),
            self.mean_rate,
            self.emg_gain,
        )
    }
}
