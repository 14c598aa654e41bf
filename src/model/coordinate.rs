//! Generalized coordinates.

/// Whether a coordinate is an angle or a length.
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "lowercase")]
pub enum CoordinateKind {
    /// rad (its generalized force is a moment, N·m).
    Rotational,
    /// m (its generalized force is a force, N).
    Translational,
}

/// A generalized coordinate of the model (one position and one speed: `nq = nv` here, since
/// every joint in scope is built from scalar axes; code that perturbs positions still goes
/// through [`crate::dynamics::integrate`] so that ball joints can follow).
///
/// The builder takes it as given in its joint's [`JointSpec`](super::JointSpec)
/// ([`CoordinateSpec`](super::CoordinateSpec) is this type) and the model keeps it in joint
/// order: the joint that owns coordinate `i` is the one whose `coordinates` range holds `i`.
#[derive(Clone, Debug, PartialEq)]
pub struct Coordinate {
    /// Name (OpenSim's: `hip_flexion_r`, `knee_angle_r`, ...).
    pub name: String,
    /// Angle or length.
    pub kind: CoordinateKind,
    /// Default value (rad or m).
    pub default_value: f64,
    /// Allowed range (rad or m).
    pub range: (f64, f64),
    /// Locked at its default value (OpenSim `locked`).
    pub locked: bool,
    /// Clamped to its range (OpenSim `clamped`).
    pub clamped: bool,
}

impl Coordinate {
    /// A free rotational coordinate: default 0, range ±100 rad, not locked or clamped.
    pub fn rotational(name: impl Into<String>) -> Self {
        Coordinate {
            name: name.into(),
            kind: CoordinateKind::Rotational,
            default_value: 0.0,
            range: (-100.0, 100.0),
            locked: false,
            clamped: false,
        }
    }
}
