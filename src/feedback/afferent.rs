//! What the afferent models have in common: the kind, the signal they transduce, and the linear
//! ones' realisation.

use super::realisation::{Cascade, RealisationError, Section};
use super::rolloff::Rolloff;
use super::transfer::{Polynomial, Rational};

/// The afferent classes of seed §3.2.3.
#[derive(Clone, Copy, Debug, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum AfferentKind {
    /// Spindle primary ending (group Ia): length and, mostly, velocity.
    Ia,
    /// Spindle secondary ending (group II): length.
    II,
    /// Golgi tendon organ (group Ib): tendon force.
    Ib,
}

impl AfferentKind {
    /// All kinds, in the order of reports.
    pub const ALL: [AfferentKind; 3] = [AfferentKind::Ia, AfferentKind::II, AfferentKind::Ib];

    /// Lower-case name used in setup files and reports (`ia`, `ii`, `ib`).
    pub fn name(self) -> &'static str {
        match self {
            AfferentKind::Ia => "ia",
            AfferentKind::II => "ii",
            AfferentKind::Ib => "ib",
        }
    }

    /// The kind named `name` (case-insensitive), if any.
    pub fn from_name(name: &str) -> Option<Self> {
        Self::ALL
            .into_iter()
            .find(|k| k.name().eq_ignore_ascii_case(name))
    }

    /// The muscle quantity the afferent transduces.
    pub fn input(self) -> AfferentInput {
        match self {
            AfferentKind::Ia | AfferentKind::II => AfferentInput::FibreStretch,
            AfferentKind::Ib => AfferentInput::TendonForce,
        }
    }
}

/// The muscle quantity an afferent transduces.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum AfferentInput {
    /// Stretch of the fibre beyond its rest length, `d = l_fibre − l_rest`, m (and its rate,
    /// m/s). `l_fibre` is the fibre length along the fibres (not projected on the tendon), the
    /// rest length the optimal fibre length `Lo` unless a setup says otherwise. Needs a muscle
    /// with a fibre-length state or a rigid tendon.
    FibreStretch,
    /// Tendon force normalised by the maximum isometric force, `F_T/F0` (dimensionless).
    TendonForce,
}

/// A linear afferent: `rate = max(0, mean_rate + H(s)·input + emg_gain·EMG)`, with `H` the
/// literature's transfer function made proper (if needed) and realised as a [`Cascade`].
#[derive(Clone, Debug, PartialEq)]
pub struct LinearAfferent {
    /// Which afferent.
    pub kind: AfferentKind,
    /// The transfer function as printed (possibly improper), input to imp/s.
    pub printed: Rational,
    /// The poles added to make it proper (`None` if it was proper as printed).
    pub rolloff: Option<Rolloff>,
    /// The realisation of `printed × rolloff`.
    pub realisation: Cascade,
    /// Rate at zero input, imp/s.
    pub mean_rate: f64,
    /// Fusimotor (α–γ linked) term per unit of normalised EMG or activation, imp/s.
    pub emg_gain: f64,
}

impl LinearAfferent {
    /// A spindle afferent whose `printed` form is made proper by `rolloff`: realised as the
    /// first-order `sections`, then `zeros·R_num(s)/(s + p)^m` (the remaining zeros over the
    /// roll-off's poles), with gain `gain`.
    #[allow(clippy::too_many_arguments)]
    pub(crate) fn rolled_off(
        kind: AfferentKind,
        printed: Rational,
        gain: f64,
        rolloff: Rolloff,
        mut sections: Vec<Section>,
        zeros: Polynomial,
        mean_rate: f64,
        emg_gain: f64,
    ) -> Result<Self, RealisationError> {
        sections.push(Section::new(
            zeros.mul(&rolloff.numerator()),
            rolloff.pole,
            rolloff.poles,
        )?);
        Ok(LinearAfferent {
            kind,
            printed,
            rolloff: Some(rolloff),
            realisation: Cascade { gain, sections },
            mean_rate,
            emg_gain,
        })
    }

    /// Number of filter states.
    pub fn order(&self) -> usize {
        self.realisation.order()
    }

    /// The firing rate, imp/s, from the filter state `x`, the current input `u` and `emg`;
    /// clipped at zero (a rate cannot be negative).
    pub fn rate(&self, x: &[f64], u: f64, emg: f64) -> f64 {
        (self.mean_rate + self.realisation.output(x, u) + self.emg_gain * emg).max(0.0)
    }

    /// The modulation `H(s)·u` alone (no mean rate, no clipping), imp/s.
    pub fn modulation(&self, x: &[f64], u: f64) -> f64 {
        self.realisation.output(x, u)
    }
}
