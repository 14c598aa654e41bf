//! Whole-trial computations: the per-frame algorithms of [`crate::dynamics`] and
//! [`crate::muscle`] run over every frame of a motion, in parallel over frames with one
//! workspace per thread. Results do not depend on the number of threads: each frame is computed
//! independently and written to its own row.

mod actuators;
mod frame;
mod inverse_dynamics;
mod paths;
mod reactions;
mod recruitment;

pub use actuators::actuator_columns;
pub(crate) use actuators::add_actuator_forces;
pub use frame::FrameBuffer;
pub use inverse_dynamics::{FrameLoads, inverse_dynamics_trial};
pub use paths::{TrialPaths, muscle_paths_trial};
pub use reactions::{
    JointReactions, ReactionBody, ReactionFrame, ReactionSettings, joint_reactions_trial,
    reaction_names,
};
pub use recruitment::{FrameSpec, FrameWorkspace, recruitment_frame};
