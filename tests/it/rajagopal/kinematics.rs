//! Independent checks of the Rajagopal model's rigid-body dynamics, with no OpenSim oracle:
//! body accelerations against finite differences of body velocities along a trajectory (the
//! walker knee's spline-driven axes and their velocity-product terms), and RNEA against the
//! Lagrangian `d/dt ∂T/∂q̇ − ∂T/∂q` of the model's kinetic energy by finite differences.
use super::{folder, scaled_model};
use crate::common::kinematics::{ground_accelerations, ground_velocities};
use crate::common::read_numeric_csv;
use recruit::dynamics::{Workspace, forward_kinematics, rnea};
use recruit::model::{Model, VelocityProduct};

/// The scaled model with the exact velocity-product term at every joint (the `.osim` reader
/// gives CustomJoints Simbody's `FunctionBased` term, which OpenSim's ID reproduces but the
/// kinetic energy does not).
fn exact_model(dir: &std::path::Path) -> Model {
    let mut model = scaled_model(dir);
    for joint in &mut model.joints {
        joint.velocity_product = VelocityProduct::Exact;
    }
    model
}

/// A swing-phase state of the ID kinematics (t = 0.76 s, where the swing leg accelerates most).
fn swing_state(model: &Model) -> Option<(Vec<f64>, Vec<f64>, Vec<f64>)> {
    let dir = folder()?;
    let (kh, kin) = read_numeric_csv(&dir.join("reference/id_kinematics.csv"));
    let row = kin.iter().find(|r| (r[0] - 0.76).abs() < 1e-6)?;
    let pick = |s: &str| -> Vec<f64> {
        model
            .coordinate_names()
            .iter()
            .map(|n| row[kh.iter().position(|h| *h == format!("{n}{s}")).unwrap()])
            .collect()
    };
    Some((pick("_q"), pick("_u"), pick("_udot")))
}

#[test]
fn body_accelerations_match_finite_differences_of_velocities() {
    let Some(dir) = folder() else { return };
    let model = exact_model(&dir);
    let (q0, u0, a) = swing_state(&model).expect("t = 0.76 s in the ID kinematics");
    let n = model.nv();
    let mut ws = Workspace::new(&model);
    forward_kinematics(&model, &mut ws, &q0, &u0, &a);
    let acc = ground_accelerations(&model, &ws);
    let h = 1e-5;
    let mut at = |t: f64| {
        let q: Vec<f64> = (0..n)
            .map(|i| q0[i] + u0[i] * t + 0.5 * a[i] * t * t)
            .collect();
        let u: Vec<f64> = (0..n).map(|i| u0[i] + a[i] * t).collect();
        forward_kinematics(&model, &mut ws, &q, &u, &a);
        ground_velocities(&model, &ws)
    };
    let vp = at(h);
    let vm = at(-h);
    let mut worst = 0.0f64;
    for b in 0..acc.len() {
        for k in 0..6 {
            let fd = (vp[b][k] - vm[b][k]) / (2.0 * h);
            let err = (fd - acc[b][k]).abs() / (1.0 + acc[b][k].abs());
            worst = worst.max(err);
            assert!(
                err < 1e-6,
                "body {} comp {k}: fd {fd} vs {}",
                model.bodies[b + 1].name,
                acc[b][k]
            );
        }
    }
    eprintln!("worst relative acceleration error {worst:.2e}");
}

/// Kinetic energy `T = Σ ½ vᵢ·Iᵢvᵢ` (J).
fn kinetic_energy(model: &Model, ws: &mut Workspace, q: &[f64], u: &[f64]) -> f64 {
    let zeros = vec![0.0; model.nv()];
    forward_kinematics(model, ws, q, u, &zeros);
    (1..model.bodies.len())
        .map(|b| {
            let v = ws.velocity[b];
            0.5 * v.dot(&model.bodies[b].spatial_inertia().apply(&v))
        })
        .sum()
}

#[test]
fn inverse_dynamics_matches_lagrangian_of_kinetic_energy() {
    let Some(dir) = folder() else { return };
    let model = exact_model(&dir);
    let (q0, u0, a) = swing_state(&model).expect("t = 0.76 s in the ID kinematics");
    let n = model.nv();
    let mut ws = Workspace::new(&model);
    // RNEA without gravity: τ(q, q̇, q̈) − τ(q, 0, 0).
    let zeros = vec![0.0; n];
    rnea(&model, &mut ws, &q0, &zeros, &zeros, &[]);
    let gravity: Vec<f64> = ws.tau.iter().copied().collect();
    rnea(&model, &mut ws, &q0, &u0, &a, &[]);
    let tau: Vec<f64> = ws.tau.iter().zip(&gravity).map(|(t, g)| t - g).collect();
    // ∂T/∂q̇ⱼ: T is quadratic in q̇, so a central difference with a unit step is exact.
    let momentum = |ws: &mut Workspace, q: &[f64], u: &[f64], j: usize| {
        let mut up = u.to_vec();
        let mut um = u.to_vec();
        up[j] += 1.0;
        um[j] -= 1.0;
        (kinetic_energy(&model, ws, q, &up) - kinetic_energy(&model, ws, q, &um)) / 2.0
    };
    let dt = 1e-5;
    let hq = 1e-6;
    let state = |t: f64| -> (Vec<f64>, Vec<f64>) {
        (
            (0..n)
                .map(|i| q0[i] + u0[i] * t + 0.5 * a[i] * t * t)
                .collect(),
            (0..n).map(|i| u0[i] + a[i] * t).collect(),
        )
    };
    let (qp, up) = state(dt);
    let (qm, um) = state(-dt);
    let mut worst = (0.0f64, String::new());
    for j in 0..n {
        let dpdt = (momentum(&mut ws, &qp, &up, j) - momentum(&mut ws, &qm, &um, j)) / (2.0 * dt);
        let mut qa = q0.clone();
        let mut qb = q0.clone();
        qa[j] += hq;
        qb[j] -= hq;
        let dtdq = (kinetic_energy(&model, &mut ws, &qa, &u0)
            - kinetic_energy(&model, &mut ws, &qb, &u0))
            / (2.0 * hq);
        let lagrange = dpdt - dtdq;
        let err = (lagrange - tau[j]).abs();
        let name = &model.coordinate_names()[j];
        if err > worst.0 {
            worst = (err, name.to_string());
        }
        eprintln!(
            "{name}: rnea {:.6} lagrange {lagrange:.6} diff {err:.2e}",
            tau[j]
        );
    }
    assert!(worst.0 < 1e-4, "worst {} N·m at {}", worst.0, worst.1);
}

#[test]
fn opensim_custom_joint_convention_differs_from_exact_only_at_the_walker_knee() {
    // The `.osim` reader gives CustomJoints Simbody's FunctionBased velocity-product term, which
    // OpenSim's ID reproduces; it differs from the exact term only where one coordinate drives
    // several rotations (the walker knees), so only the legs and the pelvis see it.
    let Some(dir) = folder() else { return };
    let simbody = scaled_model(&dir);
    let exact = exact_model(&dir);
    let (q, u, a) = swing_state(&exact).expect("t = 0.76 s in the ID kinematics");
    let mut ws = Workspace::new(&exact);
    rnea(&exact, &mut ws, &q, &u, &a, &[]);
    let t_exact: Vec<f64> = ws.tau.iter().copied().collect();
    rnea(&simbody, &mut ws, &q, &u, &a, &[]);
    let names = exact.coordinate_names();
    let diff = |n: &str| {
        let c = names.iter().position(|x| *x == n).unwrap();
        (ws.tau[c] - t_exact[c]).abs()
    };
    for n in [
        "lumbar_extension",
        "arm_flex_r",
        "knee_angle_r_beta",
        "knee_angle_l_beta",
    ] {
        assert!(diff(n) < 1e-9, "{n}: {}", diff(n));
    }
    let legs = diff("hip_flexion_r").max(diff("hip_flexion_l"));
    assert!(legs > 1e-2, "hip flexion differs by only {legs} N·m");
}
