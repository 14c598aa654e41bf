//! Seeded random trees of rigid bodies (with muscles) for cross-algorithm tests.

use recruit::model::*;
use recruit::spatial::{Mat3, Transform, Vec3, axis_angle};

/// A small deterministic generator (xorshift64*), so tests need no extra crate.
pub struct Rng(pub u64);

impl Rng {
    /// Uniform in [0, 1).
    pub fn next(&mut self) -> f64 {
        self.0 ^= self.0 >> 12;
        self.0 ^= self.0 << 25;
        self.0 ^= self.0 >> 27;
        (self.0.wrapping_mul(0x2545F4914F6CDD1D) >> 11) as f64 / (1u64 << 53) as f64
    }
    /// Uniform in [a, b).
    pub fn range(&mut self, a: f64, b: f64) -> f64 {
        a + (b - a) * self.next()
    }
    /// A random vector with components in [-s, s).
    pub fn vec3(&mut self, s: f64) -> Vec3 {
        Vec3::new(self.range(-s, s), self.range(-s, s), self.range(-s, s))
    }
    /// A random unit vector.
    pub fn unit(&mut self) -> Vec3 {
        loop {
            let v = self.vec3(1.0);
            if v.norm() > 0.2 {
                return v.normalize();
            }
        }
    }
    /// A random rotation.
    pub fn rotation(&mut self) -> Mat3 {
        let a = self.unit();
        axis_angle(&a, self.range(-3.0, 3.0))
    }
}

fn coord(name: String, kind: CoordinateKind) -> CoordinateSpec {
    CoordinateSpec {
        name,
        kind,
        default_value: 0.0,
        range: (-10.0, 10.0),
        locked: false,
        clamped: false,
    }
}

/// A random tree of `n` bodies. Joint kinds cycle through pins about random axes, a planar-like
/// joint, a general joint with three rotations and coupled (linear-function) translations,
/// welds, and OpenSim's universal, gimbal and free joints; every body carries random inertia. With `muscles`, adds muscles between random bodies
/// with conditional and moving points.
pub fn random_model(seed: u64, n: usize, gravity: bool, muscles: usize) -> Model {
    let mut rng = Rng(seed.wrapping_mul(0x9E3779B97F4A7C15) | 1);
    let mut b = ModelBuilder::new(format!("random{seed}"));
    if !gravity {
        b.gravity = Vec3::zeros();
    }
    let mut names = vec!["ground".to_string()];
    for i in 0..n {
        let name = format!("b{i}");
        let l = rng.range(0.01, 0.3);
        let m = Mat3::new(
            rng.range(0.05, 0.2),
            0.0,
            0.0,
            0.0,
            rng.range(0.05, 0.2),
            0.0,
            0.0,
            0.0,
            rng.range(0.05, 0.2),
        );
        let r = rng.rotation();
        b.bodies.push(Body {
            name: name.clone(),
            mass: rng.range(0.5, 5.0),
            com: rng.vec3(0.2),
            inertia: r * m * r.transpose() * l.max(0.05),
        });
        let parent = names[(rng.next() * names.len() as f64) as usize].clone();
        let parent_offset = Transform::from_pose(rng.rotation(), rng.vec3(0.4));
        let child_offset = Transform::from_pose(rng.rotation(), rng.vec3(0.2));
        let kind = i % 7;
        let (kind, coordinates, transform) = match kind {
            0 => (
                JointKind::Pin,
                vec![coord(format!("q{i}"), CoordinateKind::Rotational)],
                SpatialTransform {
                    rotations: [
                        TransformAxis::identity(rng.unit(), 0),
                        TransformAxis::fixed(Vec3::x()),
                        TransformAxis::fixed(Vec3::y()),
                    ],
                    translations: [
                        TransformAxis::fixed(Vec3::x()),
                        TransformAxis::fixed(Vec3::y()),
                        TransformAxis::fixed(Vec3::z()),
                    ],
                },
            ),
            1 => (
                JointKind::Planar,
                vec![
                    coord(format!("q{i}_rz"), CoordinateKind::Rotational),
                    coord(format!("q{i}_tx"), CoordinateKind::Translational),
                    coord(format!("q{i}_ty"), CoordinateKind::Translational),
                ],
                SpatialTransform {
                    rotations: [
                        TransformAxis::identity(Vec3::z(), 0),
                        TransformAxis::fixed(Vec3::x()),
                        TransformAxis::fixed(Vec3::y()),
                    ],
                    translations: [
                        TransformAxis::identity(Vec3::x(), 1),
                        TransformAxis::identity(Vec3::y(), 2),
                        TransformAxis::fixed(Vec3::z()),
                    ],
                },
            ),
            2 => {
                let lin = |rng: &mut Rng, c: usize| TransformAxis {
                    axis: rng.unit(),
                    coordinate: Some(c),
                    function: Function::Multiplier {
                        scale: rng.range(0.5, 1.5),
                        function: Box::new(Function::Linear {
                            slope: rng.range(-0.3, 0.3),
                            intercept: rng.range(-0.1, 0.1),
                        }),
                    },
                };
                let rot = |rng: &mut Rng, c: usize| TransformAxis {
                    axis: rng.unit(),
                    coordinate: Some(c),
                    function: Function::Linear {
                        slope: rng.range(0.5, 1.5),
                        intercept: rng.range(-0.5, 0.5),
                    },
                };
                (
                    JointKind::Custom,
                    vec![
                        coord(format!("q{i}_a"), CoordinateKind::Rotational),
                        coord(format!("q{i}_b"), CoordinateKind::Rotational),
                    ],
                    SpatialTransform {
                        rotations: [rot(&mut rng, 0), rot(&mut rng, 1), rot(&mut rng, 0)],
                        translations: [
                            lin(&mut rng, 0),
                            lin(&mut rng, 1),
                            TransformAxis::fixed(Vec3::z()),
                        ],
                    },
                )
            }
            4 => (
                JointKind::Universal,
                vec![
                    coord(format!("q{i}_x"), CoordinateKind::Rotational),
                    coord(format!("q{i}_y"), CoordinateKind::Rotational),
                ],
                SpatialTransform::universal(),
            ),
            5 => (
                JointKind::Gimbal,
                (0..3)
                    .map(|k| coord(format!("q{i}_r{k}"), CoordinateKind::Rotational))
                    .collect(),
                SpatialTransform::gimbal(),
            ),
            6 => (
                JointKind::Free,
                (0..6)
                    .map(|k| {
                        let kind = if k < 3 {
                            CoordinateKind::Rotational
                        } else {
                            CoordinateKind::Translational
                        };
                        coord(format!("q{i}_f{k}"), kind)
                    })
                    .collect(),
                SpatialTransform::free(),
            ),
            _ => (
                JointKind::Weld,
                vec![],
                SpatialTransform {
                    rotations: [
                        TransformAxis::fixed(Vec3::x()),
                        TransformAxis::fixed(Vec3::y()),
                        TransformAxis::fixed(Vec3::z()),
                    ],
                    translations: [
                        TransformAxis::fixed(Vec3::x()),
                        TransformAxis::fixed(Vec3::y()),
                        TransformAxis::fixed(Vec3::z()),
                    ],
                },
            ),
        };
        b.joints.push(JointSpec {
            name: format!("j{i}"),
            kind,
            parent,
            child: name.clone(),
            parent_offset,
            child_offset,
            coordinates,
            transform,
            velocity_product: recruit::model::VelocityProduct::Exact,
        });
        names.push(name);
    }
    let model = b.build().expect("random model builds");
    if muscles == 0 {
        return model;
    }
    let coords: Vec<String> = model.coordinates.iter().map(|c| c.name.clone()).collect();
    let mut mb = model.to_builder();
    let mut rng2 = Rng(seed ^ 0xABCDEF);
    for k in 0..muscles {
        let npts = 2 + (k % 3);
        let mut path = Vec::new();
        for p in 0..npts {
            let body = names[1 + (rng2.next() * (names.len() - 1) as f64) as usize].clone();
            let kind = if p == 1 && k % 2 == 0 && !coords.is_empty() {
                let c = coords[(rng2.next() * coords.len() as f64) as usize].clone();
                PathPointSpecKind::Moving {
                    components: [
                        Some((
                            c.clone(),
                            Function::Linear {
                                slope: rng2.range(-0.1, 0.1),
                                intercept: rng2.range(-0.1, 0.1),
                            },
                        )),
                        None,
                        Some((c, Function::Constant(0.05))),
                    ],
                }
            } else if p == 1 && !coords.is_empty() {
                let c = coords[(rng2.next() * coords.len() as f64) as usize].clone();
                PathPointSpecKind::Conditional {
                    coordinate: c,
                    range: (-10.0, 10.0),
                }
            } else {
                PathPointSpecKind::Fixed
            };
            path.push(PathPointSpec {
                name: format!("m{k}p{p}"),
                body,
                location: rng2.vec3(0.3),
                kind,
            });
        }
        mb.muscles.push(super::models::generic_muscle(
            format!("m{k}"),
            1000.0,
            0.2,
            path,
        ));
    }
    mb.build().expect("random model with muscles builds")
}
