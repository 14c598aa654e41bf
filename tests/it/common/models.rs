//! Constructed models and analytic trajectories shared by the dynamics and replay tests.
#![allow(dead_code)]

use recruit::dynamics::{Workspace, forward_kinematics, rnea};
use recruit::model::{
    Body, Function, JointSpec, Model, ModelBuilder, Muscle, MuscleModelKind, MuscleSpec,
    PathPointSpec, PathPointSpecKind,
};
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry};
use recruit::replay::{
    AnalyticReference, ContinuousForces, ForceBuffers, ForceError, Reference, ReferenceState,
};
use recruit::spatial::{Mat3, Transform, Vec3};

/// The shipped seed model, `data/models/seed.toml` (panics with the reader's message).
pub fn seed_model() -> Model {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/models/seed.toml");
    recruit::io::model_toml::read_model_toml(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Standard gravity used by `ModelBuilder`, m/s².
pub const G: f64 = 9.80665;

/// A pin about z from `parent` to `child`, the joint frame at `at` in the parent.
pub fn pin(name: &str, parent: &str, child: &str, at: Vec3) -> JointSpec {
    JointSpec::pin(
        name,
        parent,
        child,
        Transform::from_pose(Mat3::identity(), at),
        format!("{name}_angle"),
    )
}

/// A link with mass `m`, COM at `com` (body frame), planar inertia `i_zz` about the COM.
pub fn link(name: &str, m: f64, com: Vec3, i_zz: f64) -> Body {
    Body {
        name: name.into(),
        mass: m,
        com,
        inertia: Mat3::from_diagonal(&Vec3::new(i_zz, i_zz, i_zz)),
    }
}

/// Hanging double pendulum (the tests/double_pendulum.rs parameters): a thigh-and-shank-like
/// swing leg. Coordinates `shoulder_angle`, `elbow_angle`.
pub fn double_pendulum() -> Model {
    let mut b = ModelBuilder::new("double_pendulum");
    b.bodies.push(link(
        "upper",
        1.3,
        Vec3::new(0.0, -0.45, 0.0),
        1.3 * 0.81 / 12.0,
    ));
    b.bodies.push(link(
        "lower",
        0.8,
        Vec3::new(0.0, -0.35, 0.0),
        0.8 * 0.49 / 12.0,
    ));
    b.joints
        .push(pin("shoulder", "ground", "upper", Vec3::zeros()));
    b.joints
        .push(pin("elbow", "upper", "lower", Vec3::new(0.0, -0.9, 0.0)));
    b.build().expect("valid double pendulum")
}

/// Inverted pendulum: a point-like mass `m` at distance `l` *above* a pin (upright at q = 0).
/// Its upright linearisation grows at exactly √(g/l) (the inertia about the COM is 1e-12).
pub fn inverted_pendulum(l: f64) -> Model {
    let mut b = ModelBuilder::new("inverted_pendulum");
    b.bodies
        .push(link("bob", 1.0, Vec3::new(0.0, l, 0.0), 1e-12));
    b.joints.push(pin("pivot", "ground", "bob", Vec3::zeros()));
    b.build().expect("valid inverted pendulum")
}

/// Inverted double pendulum (both links above their pins), the unstable case for PD tests.
pub fn inverted_double_pendulum() -> Model {
    let mut b = ModelBuilder::new("inverted_double_pendulum");
    b.bodies.push(link(
        "upper",
        1.3,
        Vec3::new(0.0, 0.45, 0.0),
        1.3 * 0.81 / 12.0,
    ));
    b.bodies.push(link(
        "lower",
        0.8,
        Vec3::new(0.0, 0.35, 0.0),
        0.8 * 0.49 / 12.0,
    ));
    b.joints
        .push(pin("shoulder", "ground", "upper", Vec3::zeros()));
    b.joints
        .push(pin("elbow", "upper", "lower", Vec3::new(0.0, 0.9, 0.0)));
    b.build().expect("valid inverted double pendulum")
}

/// A generic (rigid-tendon Hill) muscle spec along `path`: maximum isometric force `f0` (N),
/// optimal fibre length 0.1 m, tendon slack length `tendon_slack` (m), no pennation, controls
/// in [0, 1], no alternative paths.
pub fn generic_muscle(
    name: impl Into<String>,
    f0: f64,
    tendon_slack: f64,
    path: Vec<PathPointSpec>,
) -> MuscleSpec {
    MuscleSpec {
        muscle: Muscle {
            name: name.into(),
            path: vec![],
            max_isometric_force: f0,
            optimal_fiber_length: 0.1,
            tendon_slack_length: tendon_slack,
            pennation_angle: 0.0,
            max_contraction_velocity: 10.0,
            min_control: 0.0,
            max_control: 1.0,
            model_kind: MuscleModelKind::Generic,
            curves: Default::default(),
            alternative_paths: vec![],
        },
        path,
        alternative_paths: vec![],
    }
}

fn point(name: &str, body: &str, x: f64, y: f64) -> PathPointSpec {
    PathPointSpec {
        name: name.into(),
        body: body.into(),
        location: Vec3::new(x, y, 0.0),
        kind: PathPointSpecKind::Fixed,
    }
}

/// A hanging arm (pin about z at the ground origin, COM 0.2 m below) with two antagonist
/// muscles: `flexor` from ground (0.08, 0.05) to the arm at (0.03, −0.25) pulls the arm
/// towards +q, `extensor` mirrored pulls towards −q. Their moment arms change with q.
pub fn antagonist_arm() -> Model {
    let mut b = ModelBuilder::new("antagonist_arm");
    b.bodies
        .push(link("arm", 2.0, Vec3::new(0.0, -0.2, 0.0), 0.02));
    b.joints.push(pin("elbow", "ground", "arm", Vec3::zeros()));
    let model = b.build().expect("valid arm");
    let mut mb = model.to_builder();
    mb.muscles.push(generic_muscle(
        "flexor",
        2000.0,
        0.1,
        vec![
            point("flexor_origin", "ground", 0.08, 0.05),
            point("flexor_insertion", "arm", 0.03, -0.25),
        ],
    ));
    mb.muscles.push(generic_muscle(
        "extensor",
        2000.0,
        0.1,
        vec![
            point("extensor_origin", "ground", -0.08, 0.05),
            point("extensor_insertion", "arm", -0.03, -0.25),
        ],
    ));
    let _ = Function::Constant(0.0);
    mb.build().expect("valid arm with muscles")
}

/// The unique continuous recruitment of [`antagonist_arm`] as a force source: the agonist of
/// the inverse-dynamics moment `τ = rnea(q, u, u̇)` carries it all (`f = τ/r`), the other
/// muscle is silent, so a replay of it reproduces the reference exactly.
pub fn agonist_forces()
-> ContinuousForces<impl FnMut(&ReferenceState<'_>, &mut ForceBuffers) -> Result<(), ForceError>> {
    let model = antagonist_arm();
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut geom = MuscleGeometry::new(&model);
    ContinuousForces(move |r: &ReferenceState<'_>, out: &mut ForceBuffers| {
        rnea(&model, &mut ws, r.q, r.u, r.udot, &[]);
        let tau = ws.tau[0];
        forward_kinematics(&model, &mut ws, r.q, r.u, &[0.0]);
        muscle_geometry(&model, &ws, r.q, r.u, &mut pw, &mut geom);
        let (r1, r2) = (geom.moment_arms[(0, 0)], geom.moment_arms[(0, 1)]);
        out.muscles[0] = if tau > 0.0 { tau / r1 } else { 0.0 };
        out.muscles[1] = if tau < 0.0 { tau / r2 } else { 0.0 };
        Ok(())
    })
}

/// One sine term: amplitude, angular frequency (rad/s), phase (rad).
pub type Term = (f64, f64, f64);

/// q_j(t) = Σ_k a_jk sin(ω_jk t + φ_jk) + c_j with exact derivatives.
#[derive(Clone, Debug)]
pub struct Sines {
    /// Per coordinate: constant, and (amplitude, angular frequency, phase) terms.
    pub terms: Vec<(f64, Vec<Term>)>,
}

impl Sines {
    /// Writes q, u, u̇ at `t`.
    pub fn eval(&self, t: f64, q: &mut [f64], u: &mut [f64], a: &mut [f64]) {
        for (j, (c, terms)) in self.terms.iter().enumerate() {
            q[j] = *c;
            u[j] = 0.0;
            a[j] = 0.0;
            for &(amp, w, ph) in terms {
                let s = (w * t + ph).sin();
                let co = (w * t + ph).cos();
                q[j] += amp * s;
                u[j] += amp * w * co;
                a[j] -= amp * w * w * s;
            }
        }
    }
    /// As a replay reference over `span`.
    pub fn reference(self, span: (f64, f64)) -> impl Reference {
        let n = self.terms.len();
        AnalyticReference::new(n, span, move |t, q, u, a| self.eval(t, q, u, a))
    }
}

/// A swing-like trajectory of the double pendulum: hip 0.5 rad amplitude at ~1.1 Hz, knee
/// 0.6 rad at ~2.2 Hz.
pub fn swing() -> Sines {
    Sines {
        terms: vec![
            (0.1, vec![(0.5, 7.0, 0.3)]),
            (-0.6, vec![(0.6, 14.0, -0.5), (0.1, 3.0, 0.2)]),
        ],
    }
}
