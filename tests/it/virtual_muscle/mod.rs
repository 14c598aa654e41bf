//! Virtual Muscle (issue 10): oracles, closed-form dynamics, the MTU system, the stiff
//! integrator, parameters and settings.

mod dynamics;
mod mtu;
mod oracles;
mod rodas;
mod settings;
mod stepping;
