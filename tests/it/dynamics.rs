//! Cross-algorithm checks of the rigid-body core on seeded random trees: CRBA against RNEA
//! columns, forward against inverse dynamics, kinematic accelerations against finite
//! differences of velocities, and moment arms against −∂L/∂q.

use crate::common;
use common::kinematics::{ground_accelerations, ground_velocities};
use common::random_model::{Rng, random_model};
use recruit::dynamics::*;
use recruit::muscle::path::{PathWorkspace, path_geometry, path_length};
use recruit::spatial::Vec3;

fn random_state(rng: &mut Rng, n: usize) -> (Vec<f64>, Vec<f64>, Vec<f64>) {
    let q = (0..n).map(|_| rng.range(-1.5, 1.5)).collect();
    let u = (0..n).map(|_| rng.range(-2.0, 2.0)).collect();
    let a = (0..n).map(|_| rng.range(-5.0, 5.0)).collect();
    (q, u, a)
}

#[test]
fn mass_matrix_equals_inverse_dynamics_columns() {
    for seed in 0..20 {
        let model = random_model(seed, 3 + (seed as usize % 6), false, 0);
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng(seed + 100);
        let (q, _, _) = random_state(&mut rng, n);
        crba(&model, &mut ws, &q);
        let m = ws.mass_matrix.clone();
        let zeros = vec![0.0; n];
        let scale = m.amax();
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            rnea(&model, &mut ws, &q, &zeros, &e, &[]);
            for i in 0..n {
                let err = (ws.tau[i] - m[(i, j)]).abs() / scale;
                assert!(
                    err < 1e-10,
                    "seed {seed}: M[{i},{j}] crba {} rnea {} (rel {err:e})",
                    m[(i, j)],
                    ws.tau[i]
                );
            }
        }
        assert!(
            (&m - m.transpose()).amax() <= 1e-12 * scale,
            "mass matrix is symmetric"
        );
    }
}

#[test]
fn forward_dynamics_inverts_inverse_dynamics() {
    for seed in 0..20 {
        let model = random_model(seed, 2 + (seed as usize % 7), true, 0);
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng(seed + 7);
        let (q, u, a) = random_state(&mut rng, n);
        let loads = [ExternalLoad {
            body: model.bodies.len() - 1,
            force: rng.vec3(100.0),
            point: rng.vec3(1.0),
            torque: rng.vec3(10.0),
        }];
        rnea(&model, &mut ws, &q, &u, &a, &loads);
        let tau: Vec<f64> = ws.tau.iter().copied().collect();
        forward_dynamics(&model, &mut ws, &q, &u, &tau, &loads).expect("positive definite");
        let scale = a.iter().fold(0.0f64, |m, x| m.max(x.abs()));
        for i in 0..n {
            let err = (ws.qdd[i] - a[i]).abs() / scale;
            assert!(
                err < 1e-9,
                "seed {seed}: q̈[{i}] {} vs {} (rel {err:e})",
                ws.qdd[i],
                a[i]
            );
        }
    }
}

#[test]
fn kinematic_accelerations_match_finite_differences() {
    // Along q(t) = q0 + u0 t + a t²/2, the ground-frame spatial acceleration is the time
    // derivative of the ground-frame spatial velocity: this checks the joints' bias terms.
    for seed in 0..20 {
        let model = random_model(seed, 3 + (seed as usize % 5), false, 0);
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng(seed + 55);
        let (q0, u0, a) = random_state(&mut rng, n);
        forward_kinematics(&model, &mut ws, &q0, &u0, &a);
        let acc = ground_accelerations(&model, &ws);
        let h = 1e-5;
        let at = |t: f64, ws: &mut Workspace| {
            let q: Vec<f64> = (0..n)
                .map(|i| q0[i] + u0[i] * t + 0.5 * a[i] * t * t)
                .collect();
            let u: Vec<f64> = (0..n).map(|i| u0[i] + a[i] * t).collect();
            forward_kinematics(&model, ws, &q, &u, &a);
            ground_velocities(&model, ws)
        };
        let vp = at(h, &mut ws);
        let vm = at(-h, &mut ws);
        for b in 0..acc.len() {
            for k in 0..6 {
                let fd = (vp[b][k] - vm[b][k]) / (2.0 * h);
                let err = (fd - acc[b][k]).abs();
                assert!(
                    err < 1e-6 * (1.0 + acc[b][k].abs()),
                    "seed {seed} body {b} comp {k}: fd {fd} vs {}",
                    acc[b][k]
                );
            }
        }
    }
}

#[test]
fn moment_arms_equal_minus_length_gradient() {
    for seed in 0..15 {
        let model = random_model(seed, 4 + (seed as usize % 4), true, 6);
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut pw = PathWorkspace::new(&model);
        let mut rng = Rng(seed + 3);
        let (q, u, _) = random_state(&mut rng, n);
        forward_kinematics(&model, &mut ws, &q, &u, &vec![0.0; n]);
        let mut r = vec![0.0; n];
        for muscle in &model.muscles {
            let state = path_geometry(&model, &ws, &muscle.path, &q, &u, &mut pw, &mut r);
            let h = 1e-6;
            let mut speed_fd = 0.0;
            for j in 0..n {
                let mut dq = vec![0.0; n];
                dq[j] = h;
                let mut qp = vec![0.0; n];
                integrate(&model, &q, &dq, &mut qp);
                dq[j] = -h;
                let mut qm = vec![0.0; n];
                integrate(&model, &q, &dq, &mut qm);
                forward_kinematics(&model, &mut ws, &qp, &u, &vec![0.0; n]);
                let lp = path_length(&model, &ws, &muscle.path, &qp, &mut pw);
                forward_kinematics(&model, &mut ws, &qm, &u, &vec![0.0; n]);
                let lm = path_length(&model, &ws, &muscle.path, &qm, &mut pw);
                let fd = -(lp - lm) / (2.0 * h);
                assert!(
                    (fd - r[j]).abs() < 1e-8,
                    "seed {seed} {} coord {j}: r {} fd {fd}",
                    muscle.name,
                    r[j]
                );
                speed_fd -= fd * u[j];
            }
            assert!(
                (state.speed - speed_fd).abs() < 1e-7,
                "lengthening speed = −r·u"
            );
            forward_kinematics(&model, &mut ws, &q, &u, &vec![0.0; n]);
        }
    }
}

#[test]
fn seed_two_segment_moment_arm_is_reproduced() {
    // Seed §4.4.2 (its Figure 4.8 is missing, eq. 4.6 garbled): origin at distance X from the
    // joint on segment 1, insertion at distance Y on segment 2 at angle α; with i = Y cos α and
    // j = X − Y sin α, β = arctan(i/j) and the moment arm is r = X sin β.
    use recruit::model::*;
    use recruit::spatial::Transform;
    let mut b = ModelBuilder::new("two-segment");
    b.gravity = Vec3::zeros();
    for (name, parent) in [("seg1", "ground"), ("seg2", "seg1")] {
        b.bodies.push(Body {
            name: name.into(),
            mass: 1.0,
            com: Vec3::new(0.0, 0.1, 0.0),
            inertia: recruit::spatial::Mat3::identity() * 0.01,
        });
        let weld = name == "seg1";
        b.joints.push(JointSpec {
            name: format!("{name}_joint"),
            kind: if weld {
                JointKind::Weld
            } else {
                JointKind::Pin
            },
            parent: parent.into(),
            child: name.into(),
            parent_offset: Transform::identity(),
            child_offset: Transform::identity(),
            coordinates: if weld {
                vec![]
            } else {
                vec![CoordinateSpec {
                    name: "theta".into(),
                    kind: CoordinateKind::Rotational,
                    default_value: 0.0,
                    range: (-3.0, 3.0),
                    locked: false,
                    clamped: false,
                }]
            },
            transform: SpatialTransform {
                rotations: [
                    if weld {
                        TransformAxis::fixed(Vec3::z())
                    } else {
                        TransformAxis::identity(Vec3::z(), 0)
                    },
                    TransformAxis::fixed(Vec3::x()),
                    TransformAxis::fixed(Vec3::y()),
                ],
                translations: [
                    TransformAxis::fixed(Vec3::x()),
                    TransformAxis::fixed(Vec3::y()),
                    TransformAxis::fixed(Vec3::z()),
                ],
            },
            velocity_product: recruit::model::VelocityProduct::Exact,
        });
    }
    for (x, y) in [(0.3, 0.2), (0.05, 0.4), (0.25, 0.25)] {
        let mut mb = b.clone();
        let pt = |name: &str, body: &str, loc: Vec3| PathPointSpec {
            name: name.into(),
            body: body.into(),
            location: loc,
            kind: PathPointSpecKind::Fixed,
        };
        // Origin on segment 1 at distance X along +x; insertion on segment 2 at distance Y
        // along its +y, which the pin turns by θ = −α towards +x.
        mb.muscles.push(crate::common::models::generic_muscle(
            "m",
            1.0,
            0.1,
            vec![
                pt("origin", "seg1", Vec3::new(x, 0.0, 0.0)),
                pt("insertion", "seg2", Vec3::new(0.0, y, 0.0)),
            ],
        ));
        let model = mb.build().unwrap();
        let mut ws = Workspace::new(&model);
        let mut pw = PathWorkspace::new(&model);
        for k in 0..50 {
            let alpha: f64 = -1.2 + 2.4 * k as f64 / 49.0;
            let q = [-alpha];
            forward_kinematics(&model, &mut ws, &q, &[0.0], &[0.0]);
            let mut r = [0.0];
            path_geometry(
                &model,
                &ws,
                &model.muscles[0].path,
                &q,
                &[0.0],
                &mut pw,
                &mut r,
            );
            let i = y * alpha.cos();
            let j = x - y * alpha.sin();
            let beta = (i / j).atan();
            let expected = (x * beta.sin()).abs();
            assert!(
                (r[0].abs() - expected).abs() < 1e-12,
                "X={x} Y={y} α={alpha}: |r| {} vs {expected}",
                r[0].abs()
            );
        }
    }
}

#[test]
fn actuator_columns_match_applied_loads() {
    // The generalized force of a point or torque actuator equals what RNEA sees when the same
    // force is applied as an external load.
    use recruit::model::{ActuatorSpec, ActuatorSpecKind};
    for seed in 0..10 {
        let base = random_model(seed, 4, true, 0);
        let mut mb = base.to_builder();
        let last = base.bodies.last().unwrap().name.clone();
        let first = base.bodies[1].name.clone();
        mb.actuators.push(ActuatorSpec {
            name: "p".into(),
            optimal_force: 2.0,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            kind: ActuatorSpecKind::Point {
                body: last.clone(),
                point: Vec3::new(0.1, -0.2, 0.05),
                point_is_global: false,
                direction: Vec3::new(0.3, 1.0, -0.2),
                force_is_global: seed % 2 == 0,
            },
        });
        mb.actuators.push(ActuatorSpec {
            name: "t".into(),
            optimal_force: 1.0,
            min_control: f64::NEG_INFINITY,
            max_control: f64::INFINITY,
            kind: ActuatorSpecKind::Torque {
                body_a: last.clone(),
                body_b: first.clone(),
                axis: Vec3::new(0.0, 0.3, 1.0),
                torque_is_global: seed % 2 == 1,
            },
        });
        let model = mb.build().unwrap();
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut rng = Rng(seed + 11);
        let (q, u, a) = random_state(&mut rng, n);
        rnea(&model, &mut ws, &q, &u, &a, &[]);
        let tau0: Vec<f64> = ws.tau.iter().copied().collect();
        let mut cols = nalgebra::DMatrix::zeros(n, 2);
        recruit::trial::actuator_columns(&model, &ws, &mut cols);
        // Point force of 1 N along the actuator's direction.
        let b = model.body_index(&last).unwrap();
        let r = ws.rotation[b];
        let x = ws.origin[b] + r * Vec3::new(0.1, -0.2, 0.05);
        let d = Vec3::new(0.3, 1.0, -0.2).normalize();
        let d = if seed % 2 == 0 { d } else { r * d };
        let axis = Vec3::new(0.0, 0.3, 1.0).normalize();
        let axis = if seed % 2 == 1 { axis } else { r * axis };
        let ba = model.body_index(&first).unwrap();
        let loads = [
            ExternalLoad {
                body: b,
                force: d,
                point: x,
                torque: Vec3::zeros(),
            },
            ExternalLoad {
                body: b,
                force: Vec3::zeros(),
                point: Vec3::zeros(),
                torque: axis,
            },
            ExternalLoad {
                body: ba,
                force: Vec3::zeros(),
                point: Vec3::zeros(),
                torque: -axis,
            },
        ];
        rnea(&model, &mut ws, &q, &u, &a, &loads[..1]);
        for c in 0..n {
            assert!(
                (tau0[c] - ws.tau[c] - cols[(c, 0)]).abs() < 1e-10,
                "point actuator column {c}"
            );
        }
        rnea(&model, &mut ws, &q, &u, &a, &loads[1..]);
        for c in 0..n {
            assert!(
                (tau0[c] - ws.tau[c] - cols[(c, 1)]).abs() < 1e-10,
                "torque actuator column {c}"
            );
        }
    }
}

#[test]
fn muscle_path_loads_reproduce_moment_arm_forces() {
    // Applying a muscle's tension along its path (plus the moving points' own share) gives the
    // generalized force r · F on every coordinate.
    use recruit::muscle::path::{moving_point_generalized_force, path_loads};
    for seed in 0..10 {
        let model = random_model(seed, 5, true, 6);
        let n = model.nv();
        let mut ws = Workspace::new(&model);
        let mut pw = PathWorkspace::new(&model);
        let mut rng = Rng(seed + 21);
        let (q, u, a) = random_state(&mut rng, n);
        rnea(&model, &mut ws, &q, &u, &a, &[]);
        let tau0: Vec<f64> = ws.tau.iter().copied().collect();
        let tension = 350.0;
        for muscle in &model.muscles {
            let mut r = vec![0.0; n];
            path_geometry(&model, &ws, &muscle.path, &q, &u, &mut pw, &mut r);
            let mut loads = Vec::new();
            path_loads(&model, &ws, muscle, &q, tension, &mut pw, &mut loads);
            let mut moving = vec![0.0; n];
            moving_point_generalized_force(&model, &ws, muscle, &q, tension, &mut pw, &mut moving);
            rnea(&model, &mut ws, &q, &u, &a, &loads);
            for c in 0..n {
                let applied = tau0[c] - ws.tau[c] + moving[c];
                assert!(
                    (applied - r[c] * tension).abs() < 1e-8 * tension,
                    "seed {seed} {} coord {c}: {applied} vs {}",
                    muscle.name,
                    r[c] * tension
                );
            }
            rnea(&model, &mut ws, &q, &u, &a, &[]);
        }
    }
}

#[test]
fn seed_model_mass_matrix_and_forward_dynamics_agree_with_rnea() {
    let path = std::path::PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/models/seed.toml");
    let (model, _) = recruit::io::read_model(&path).unwrap();
    let n = model.nv();
    let mut ws = Workspace::new(&model);
    let mut rng = Rng(2024);
    for _ in 0..20 {
        let (q, u, a) = random_state(&mut rng, n);
        // Mass matrix against RNEA columns: RNEA(q, 0, e_j) − RNEA(q, 0, 0) with gravity.
        crba(&model, &mut ws, &q);
        let m = ws.mass_matrix.clone();
        let zeros = vec![0.0; n];
        rnea(&model, &mut ws, &q, &zeros, &zeros, &[]);
        let g: Vec<f64> = ws.tau.iter().copied().collect();
        for j in 0..n {
            let mut e = vec![0.0; n];
            e[j] = 1.0;
            rnea(&model, &mut ws, &q, &zeros, &e, &[]);
            for i in 0..n {
                let err = (ws.tau[i] - g[i] - m[(i, j)]).abs() / m.amax();
                assert!(err < 1e-10, "M[{i},{j}]: rel {err:e}");
            }
        }
        // Forward dynamics of the inverse-dynamics torques.
        rnea(&model, &mut ws, &q, &u, &a, &[]);
        let tau: Vec<f64> = ws.tau.iter().copied().collect();
        forward_dynamics(&model, &mut ws, &q, &u, &tau, &[]).unwrap();
        let scale = a.iter().fold(0.0f64, |s, x| s.max(x.abs()));
        for i in 0..n {
            assert!((ws.qdd[i] - a[i]).abs() / scale < 1e-9, "q̈[{i}]");
        }
    }
}
