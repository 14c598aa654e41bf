//! The seed's muscle as a dynamic system: Cheng, Brown & Loeb's Virtual Muscle (seed §3.2,
//! §4.5, eqs. 4.12–4.25, Table B.1; the misprints corrected as in
//! `shared/docs/virtual-muscle.md`), from neural input (firing frequency, "analogous to the
//! EMG") to tendon force.
//!
//! One concept per file:
//! - [`elements`]: F_SE (4.12), PE1 (4.13), PE2 (4.22 as corrected), FL (4.14), FV (4.15),
//!   pennation at constant thickness or constant angle;
//! - [`activation`]: f_int, f_eff (4.18–4.20), n_f and Af (4.17, 4.21, 4.25), L_eff (4.16),
//!   sag (4.23) and yield (4.24), and the inverse [`neural_input`] (activation → input);
//! - [`fibre`]: the parameter sets of Table B.1 ([`FibreSet`]: `cat-slow`, `cat-fast`,
//!   `human-super-slow`, `human-slow`, `human-fast`, `seed`);
//! - [`pools`]: a muscle as fibre pools with PCSA fractions ([`Composition`]);
//! - [`parameters`]: per-muscle F0, L0, α0, L0T, L_max from a model ([`MtuParameters`]);
//! - [`mtu`]: the musculotendon state-space system, compliant or rigid tendon
//!   ([`VirtualMuscle`]);
//! - [`simulate`]: the time-series API below; [`error`]: the errors.
//!
//! # The time-series API (stable: issues 12 and 15 build on it)
//!
//! ```text
//! VirtualMuscle::new(MtuParameters, Composition, ActivationOptions, Tendon) -> Result<VirtualMuscle>
//! tendon_force(&VirtualMuscle, &MtuInput { times, length, speed, neural }, &SimulationSettings)
//!     -> Result<MtuResponse { tendon_force (N), fibre_length (m), fibre_velocity (m/s),
//!                             activation, active_force, passive_force, cos_alpha, states, stats }>
//! MtuSimulator::new(&muscle, &settings)?.run(&muscle, &input, &mut response)   // no allocation
//! neural_input(&FibreParameters, times, activation, activation_rate, fibre_length) -> NeuralInput
//! ```
//!
//! Units at this boundary: SI (s, m, m/s, N); the neural input in f0.5 (≥ 0, unbounded; every
//! pool receives the same input). Inside, lengths are in L0 (tendon in L0T), velocities in
//! L0/s (lengthening positive), forces in F0. The simulation starts from the consistent
//! initial state of [`VirtualMuscle::initial_state`] (activation at steady state for the first
//! input; fibre force = tendon force) and reports at every input time (by default it restarts
//! the integration at every input time and at every rise/fall switch of eq. 4.18,
//! [`Stepping`]). The default integrator is RODAS4 ([`crate::replay::integrator::Rodas4`]):
//! the tendon makes the system stiff (see the README's Virtual Muscle section for step counts
//! against Dormand–Prince).

pub mod activation;
pub mod elements;
pub mod error;
pub mod experiments;
pub mod fibre;
pub mod mtu;
pub mod parameters;
pub mod pools;
pub mod simulate;

pub use activation::{ActivationOptions, NeuralInput, neural_input};
pub use elements::{Pennation, SeriesElastic};
pub use error::VirtualMuscleError;
pub use fibre::{FibreParameters, FibreSet, Sag, Yield};
pub use mtu::{MuscleOutputs, PoolLayout, RigidInverse, Tendon, VirtualMuscle};
pub use parameters::{
    DEFAULT_L_MAX, DEFAULT_L0T_FACTOR, LMaxChoice, MtuParameters, l_max_from_ranges,
};
pub use pools::{Composition, Pool};
pub use simulate::{
    Method, MtuInput, MtuResponse, MtuSimulator, SimulationSettings, Stepping, tendon_force,
};
