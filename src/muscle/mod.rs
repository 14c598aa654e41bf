//! Muscles: path geometry (length, lengthening speed, moment arms) and strength models.

pub mod lumping;
pub mod opensim;
pub mod path;
pub mod strength;
pub mod virtual_muscle;
pub mod wrap;
