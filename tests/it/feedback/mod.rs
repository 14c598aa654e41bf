//! Proprioceptive feedback: afferent realisations against their transfer functions, the Ia
//! power law's ramp-and-hold answer, exact delays, and the spinal mapping's settings.

mod afferents;
mod delay;
mod muscle_driven;
mod settings;
