//! The frame the adaptive integrators share: validated settings, the state dimension and the
//! method's preallocated stage buffers, built once and reused by every integration.

use super::{AdaptiveSettings, IntegratorError};

/// The preallocated buffers of one adaptive method, built for a state dimension
/// ([`Dopri5Stages`](super::Dopri5Stages), [`Rodas4Stages`](super::Rodas4Stages)).
pub trait Stages {
    /// Buffers for states of dimension `n`.
    fn new(n: usize) -> Self;
}

/// An adaptive integrator: settings with the error order `P` of its method and the method's
/// stage buffers `W` ([`Dopri5`](super::Dopri5) = `Adaptive<5, Dopri5Stages>`,
/// [`Rodas4`](super::Rodas4) = `Adaptive<4, Rodas4Stages>`).
pub struct Adaptive<const P: u32, W> {
    pub(super) settings: AdaptiveSettings<P>,
    pub(super) n: usize,
    pub(super) work: W,
}

impl<const P: u32, W: Stages> Adaptive<P, W> {
    /// An integrator for states of dimension `n`, after validating `settings`.
    pub fn new(n: usize, settings: AdaptiveSettings<P>) -> Result<Self, IntegratorError> {
        settings.validate(n)?;
        Ok(Self {
            settings,
            n,
            work: W::new(n),
        })
    }

    /// The settings in use.
    pub fn settings(&self) -> &AdaptiveSettings<P> {
        &self.settings
    }

    /// Sets the first trial step of the next integrations ([`AdaptiveSettings::h_init`];
    /// `None`: the default), e.g. the last step of the previous one when an integration is
    /// restarted at a known discontinuity. Refused (settings unchanged) unless finite and > 0.
    pub fn set_h_init(&mut self, h_init: Option<f64>) -> Result<(), IntegratorError> {
        self.settings.set_h_init(h_init)
    }

    /// State dimension.
    pub fn dimension(&self) -> usize {
        self.n
    }
}
