//! Muscles: their path geometry and their parameters.

use super::function::Function;
use crate::muscle::opensim::OpensimCurves;
use crate::spatial::Vec3;

/// A point of a muscle path, fixed on a body unless it is conditional or moving.
#[derive(Clone, Debug, PartialEq)]
pub struct PathPoint {
    /// Point name.
    pub name: String,
    /// Body index the point is attached to.
    pub body: usize,
    /// Location in the body frame, m (for a moving point: its value where no function is given).
    pub location: Vec3,
    /// Fixed, conditional or moving.
    pub kind: PathPointKind,
}

/// How a path point behaves.
#[derive(Clone, Debug, PartialEq)]
pub enum PathPointKind {
    /// Always present at `location`.
    Fixed,
    /// Present only while `coordinate` lies in `range` (OpenSim `ConditionalPathPoint`).
    Conditional {
        /// Model coordinate index.
        coordinate: usize,
        /// Inclusive range (rad or m).
        range: (f64, f64),
    },
    /// Location components are functions of coordinates (OpenSim `MovingPathPoint`);
    /// `None` keeps the component of `location`.
    Moving {
        /// x(q), y(q), z(q): model coordinate index and function.
        components: [Option<(usize, Function)>; 3],
    },
}

/// The seed's muscle model family; parameters live in [`Muscle`].
#[derive(Clone, Copy, Debug, PartialEq, Eq, serde::Serialize, serde::Deserialize)]
#[serde(rename_all = "snake_case")]
pub enum MuscleModelKind {
    /// No particular model (seed TOML models).
    Generic,
    /// OpenSim `Millard2012EquilibriumMuscle`.
    Millard2012,
    /// OpenSim `Thelen2003Muscle`.
    Thelen2003,
    /// OpenSim `DeGrooteFregly2016Muscle`.
    DeGrooteFregly2016,
}

/// A musculotendon unit.
#[derive(Clone, Debug, PartialEq)]
pub struct Muscle {
    /// Name (OpenSim's: `soleus_r`, ...).
    pub name: String,
    /// Path from origin to insertion.
    pub path: Vec<PathPoint>,
    /// Maximum isometric force F0, N.
    pub max_isometric_force: f64,
    /// Optimal fibre length Lo, m.
    pub optimal_fiber_length: f64,
    /// Tendon slack length, m.
    pub tendon_slack_length: f64,
    /// Pennation angle at optimal fibre length, rad.
    pub pennation_angle: f64,
    /// Maximum contraction velocity, Lo/s.
    pub max_contraction_velocity: f64,
    /// Lower activation bound (OpenSim `min_control`).
    pub min_control: f64,
    /// Upper activation bound (OpenSim `max_control`).
    pub max_control: f64,
    /// Which model family the parameters came from.
    pub model_kind: MuscleModelKind,
    /// The OpenSim class's own active force–length and force–velocity curves (for the
    /// `opensim` strength; [`OpensimCurves::None`] for seed models).
    pub curves: OpensimCurves,
    /// Named alternative paths (e.g. the seed's Table C.3 points), selectable by setups.
    pub alternative_paths: Vec<(String, Vec<PathPoint>)>,
}

/// A muscle of the source file that the model leaves out because its path cannot be
/// represented (e.g. it wraps over an ellipsoid). Inverse dynamics needs no muscles, so the
/// model stays usable for it; anything that needs every muscle checks
/// [`Model::require_all_muscles`](super::Model::require_all_muscles).
#[derive(Clone, Debug, PartialEq)]
pub struct OmittedMuscle {
    /// Muscle name.
    pub name: String,
    /// Why, with the file position and what to do.
    pub reason: String,
}
