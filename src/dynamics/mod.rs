//! Rigid-body dynamics on an immutable [`Model`](crate::model::Model) with a per-evaluation
//! [`Workspace`]: forward kinematics, recursive Newton–Euler inverse dynamics, the
//! composite-rigid-body mass matrix and forward dynamics (Featherstone 2008, ch. 3–6).

mod crba;
mod forward;
mod kinematics;
mod rnea;
mod workspace;

pub use crba::crba;
pub use forward::{CholeskyError, forward_dynamics};
pub use kinematics::{body_poses, forward_kinematics, integrate, point_jacobian, point_velocity};
pub use rnea::{ExternalLoad, bias_forces, rnea, rnea_after_kinematics};
pub use workspace::Workspace;
