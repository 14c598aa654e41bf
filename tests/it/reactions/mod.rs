//! Joint reactions: OpenSim 4.6's JointReaction analysis reproduced from the same forces on the
//! same kinematics, and the `[reactions]` setup keys.

mod opensim_joint_reaction;
mod setup;
