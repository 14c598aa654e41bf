//! Spatial (6-D) vector algebra after Featherstone, *Rigid Body Dynamics Algorithms* (2008), ch. 2.
//!
//! Motion vectors are `[ω; v]` (angular velocity, then the velocity of the body-fixed point at
//! the frame origin); force vectors are `[n; f]` (moment about the frame origin, then force).
//! A [`Transform`] `ᴮX_A` maps motion coordinates from frame A to frame B; forces use its dual.

use nalgebra::{Matrix3, Matrix6, Vector3};

/// 3-vector of `f64`.
pub type Vec3 = Vector3<f64>;
/// 3×3 matrix of `f64`.
pub type Mat3 = Matrix3<f64>;

/// The parts both spatial vector types share: the 6-vector view and the component-wise sums
/// and differences of their angular and linear parts.
macro_rules! spatial_vector {
    ($T:ident, $layout:literal) => {
        impl $T {
            #[doc = concat!("As a 6-vector ", $layout, ".")]
            pub fn to_vector(&self) -> nalgebra::Vector6<f64> {
                nalgebra::Vector6::new(
                    self.angular.x,
                    self.angular.y,
                    self.angular.z,
                    self.linear.x,
                    self.linear.y,
                    self.linear.z,
                )
            }
        }

        impl std::ops::Add for $T {
            type Output = $T;
            fn add(self, o: $T) -> $T {
                $T {
                    angular: self.angular + o.angular,
                    linear: self.linear + o.linear,
                }
            }
        }

        impl std::ops::AddAssign for $T {
            fn add_assign(&mut self, o: $T) {
                self.angular += o.angular;
                self.linear += o.linear;
            }
        }

        impl std::ops::Sub for $T {
            type Output = $T;
            fn sub(self, o: $T) -> $T {
                $T {
                    angular: self.angular - o.angular,
                    linear: self.linear - o.linear,
                }
            }
        }
    };
}

/// A spatial motion vector `[ω; v]` (rad/s and m/s, or their time derivatives).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Motion {
    /// Angular part ω.
    pub angular: Vec3,
    /// Linear part: velocity of the body point at the frame origin.
    pub linear: Vec3,
}

/// A spatial force vector `[n; f]` (N·m about the frame origin, and N).
#[derive(Clone, Copy, Debug, PartialEq, Default)]
pub struct Force {
    /// Moment about the frame origin.
    pub angular: Vec3,
    /// Force.
    pub linear: Vec3,
}

impl Motion {
    /// The zero motion.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Builds a motion vector from its angular and linear parts.
    pub fn new(angular: Vec3, linear: Vec3) -> Self {
        Self { angular, linear }
    }
    /// Motion cross product `self ×ₘ m` (Featherstone eq. 2.31).
    pub fn cross_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.angular.cross(&m.angular),
            linear: self.angular.cross(&m.linear) + self.linear.cross(&m.angular),
        }
    }
    /// Force cross product `self ×* f` (Featherstone eq. 2.32).
    pub fn cross_force(&self, f: &Force) -> Force {
        Force {
            angular: self.angular.cross(&f.angular) + self.linear.cross(&f.linear),
            linear: self.angular.cross(&f.linear),
        }
    }
    /// Scalar product with a force (power, W).
    pub fn dot(&self, f: &Force) -> f64 {
        self.angular.dot(&f.angular) + self.linear.dot(&f.linear)
    }
    /// Velocity of the point `x` (same coordinates as `self`) moving with this motion.
    pub fn point_velocity(&self, x: &Vec3) -> Vec3 {
        self.linear + self.angular.cross(x)
    }
    /// `self · s`.
    pub fn scale(&self, s: f64) -> Motion {
        Motion {
            angular: self.angular * s,
            linear: self.linear * s,
        }
    }
}

spatial_vector!(Motion, "`[ω; v]`");

impl Force {
    /// The zero force.
    pub fn zero() -> Self {
        Self::default()
    }
    /// Builds a force vector from its moment and force parts.
    pub fn new(angular: Vec3, linear: Vec3) -> Self {
        Self { angular, linear }
    }
    /// A pure force `f` acting at point `x` plus a free moment `torque`, as a spatial force
    /// about the origin of the coordinates `x` is given in.
    pub fn at_point(f: Vec3, x: Vec3, torque: Vec3) -> Self {
        Self {
            angular: torque + x.cross(&f),
            linear: f,
        }
    }
    /// Moment of this force about point `x` (same coordinates).
    pub fn moment_about(&self, x: &Vec3) -> Vec3 {
        self.angular - x.cross(&self.linear)
    }
    /// From a 6-vector `[n; f]`.
    pub fn from_vector(v: &nalgebra::Vector6<f64>) -> Self {
        Self {
            angular: Vec3::new(v[0], v[1], v[2]),
            linear: Vec3::new(v[3], v[4], v[5]),
        }
    }
}

spatial_vector!(Force, "`[n; f]`");

impl std::ops::SubAssign for Force {
    fn sub_assign(&mut self, o: Force) {
        self.angular -= o.angular;
        self.linear -= o.linear;
    }
}

impl std::ops::Neg for Force {
    type Output = Force;
    fn neg(self) -> Force {
        Force {
            angular: -self.angular,
            linear: -self.linear,
        }
    }
}

/// Plücker transform `ᴮX_A` from frame A to frame B: `E` rotates A coordinates into B
/// coordinates and `r` is the origin of B in A coordinates (Featherstone eq. 2.24).
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Transform {
    /// Rotation `E` (B coordinates = `E` · A coordinates).
    pub rotation: Mat3,
    /// Origin of B expressed in A, m.
    pub translation: Vec3,
}

impl Default for Transform {
    fn default() -> Self {
        Self::identity()
    }
}

impl Transform {
    /// The identity.
    pub fn identity() -> Self {
        Self {
            rotation: Mat3::identity(),
            translation: Vec3::zeros(),
        }
    }
    /// The transform into a frame B whose origin is at `origin` and whose axes are the columns
    /// of `orientation`, both expressed in A (so `orientation` maps B coordinates to A).
    pub fn from_pose(orientation: Mat3, origin: Vec3) -> Self {
        Self {
            rotation: orientation.transpose(),
            translation: origin,
        }
    }
    /// Motion from A to B coordinates.
    pub fn apply_motion(&self, m: &Motion) -> Motion {
        Motion {
            angular: self.rotation * m.angular,
            linear: self.rotation * (m.linear - self.translation.cross(&m.angular)),
        }
    }
    /// Force from A to B coordinates (`ᴮX_A*`).
    pub fn apply_force(&self, f: &Force) -> Force {
        Force {
            angular: self.rotation * (f.angular - self.translation.cross(&f.linear)),
            linear: self.rotation * f.linear,
        }
    }
    /// Motion from B back to A coordinates (`ᴬX_B = (ᴮX_A)⁻¹`).
    pub fn inverse_apply_motion(&self, m: &Motion) -> Motion {
        let w = self.rotation.transpose() * m.angular;
        Motion {
            angular: w,
            linear: self.rotation.transpose() * m.linear + self.translation.cross(&w),
        }
    }
    /// Force from B back to A coordinates (`ᴬX_B* = (ᴮX_A)ᵀ`).
    pub fn inverse_apply_force(&self, f: &Force) -> Force {
        let lin = self.rotation.transpose() * f.linear;
        Force {
            angular: self.rotation.transpose() * f.angular + self.translation.cross(&lin),
            linear: lin,
        }
    }
    /// Composition `ᶜX_A = self (ᶜX_B) · other (ᴮX_A)`.
    pub fn compose(&self, other: &Transform) -> Transform {
        Transform {
            rotation: self.rotation * other.rotation,
            translation: other.translation + other.rotation.transpose() * self.translation,
        }
    }
    /// The inverse transform `ᴬX_B`.
    pub fn inverse(&self) -> Transform {
        Transform {
            rotation: self.rotation.transpose(),
            translation: -(self.rotation * self.translation),
        }
    }
    /// A point given in A coordinates, expressed in B coordinates.
    pub fn apply_point(&self, x: &Vec3) -> Vec3 {
        self.rotation * (x - self.translation)
    }
    /// A point given in B coordinates, expressed in A coordinates.
    pub fn inverse_apply_point(&self, x: &Vec3) -> Vec3 {
        self.rotation.transpose() * x + self.translation
    }
    /// The 6×6 motion-transform matrix.
    pub fn motion_matrix(&self) -> Matrix6<f64> {
        let e = self.rotation;
        let rx = skew(&self.translation);
        let mut m = Matrix6::zeros();
        m.fixed_view_mut::<3, 3>(0, 0).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 3).copy_from(&e);
        m.fixed_view_mut::<3, 3>(3, 0).copy_from(&(-e * rx));
        m
    }
}

/// Cross-product matrix `[x]×` with `[x]× y = x × y`.
pub fn skew(x: &Vec3) -> Mat3 {
    Mat3::new(0.0, -x.z, x.y, x.z, 0.0, -x.x, -x.y, x.x, 0.0)
}

/// Rotation matrix for an angle `angle` (rad) about the unit `axis` (Rodrigues).
pub fn axis_angle(axis: &Vec3, angle: f64) -> Mat3 {
    let k = skew(axis);
    let (s, c) = angle.sin_cos();
    Mat3::identity() + k * s + k * k * (1.0 - c)
}

/// Rotation matrix of OpenSim's body-fixed X-Y-Z Euler angles (rad), as used by
/// `PhysicalOffsetFrame.orientation`: `R = Rx(a) Ry(b) Rz(c)`.
pub fn body_fixed_xyz(angles: &Vec3) -> Mat3 {
    axis_angle(&Vec3::x(), angles.x)
        * axis_angle(&Vec3::y(), angles.y)
        * axis_angle(&Vec3::z(), angles.z)
}

/// Spatial inertia of a rigid body about its frame origin.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct Inertia {
    /// Mass, kg.
    pub mass: f64,
    /// Centre of mass in body coordinates, m.
    pub com: Vec3,
    /// Rotational inertia about the centre of mass, in body axes, kg·m².
    pub inertia_com: Mat3,
}

impl Inertia {
    /// Momentum `I·v` of the body moving with `v` (Featherstone eq. 2.63).
    pub fn apply(&self, v: &Motion) -> Force {
        let vc = v.linear + v.angular.cross(&self.com);
        let p = vc * self.mass;
        Force {
            angular: self.inertia_com * v.angular + self.com.cross(&p),
            linear: p,
        }
    }
    /// The 6×6 spatial inertia matrix about the frame origin.
    pub fn matrix(&self) -> Matrix6<f64> {
        let cx = skew(&self.com);
        let m = self.mass;
        let mut out = Matrix6::zeros();
        out.fixed_view_mut::<3, 3>(0, 0)
            .copy_from(&(self.inertia_com + cx * cx.transpose() * m));
        out.fixed_view_mut::<3, 3>(0, 3).copy_from(&(cx * m));
        out.fixed_view_mut::<3, 3>(3, 0)
            .copy_from(&(cx.transpose() * m));
        out.fixed_view_mut::<3, 3>(3, 3)
            .copy_from(&(Mat3::identity() * m));
        out
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn random_transform(seed: f64) -> Transform {
        let axis = Vec3::new(seed.sin(), (2.0 * seed).cos(), 0.3 + seed).normalize();
        Transform {
            rotation: axis_angle(&axis, 0.7 * seed),
            translation: Vec3::new(0.1 * seed, -0.2, 0.3 * seed.cos()),
        }
    }

    #[test]
    fn transform_matrix_matches_apply_and_compose() {
        let a = random_transform(1.3);
        let b = random_transform(-0.4);
        let m = Motion::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(-0.5, 0.2, 0.9));
        let direct = a.apply_motion(&m).to_vector();
        let via_matrix = a.motion_matrix() * m.to_vector();
        assert!((direct - via_matrix).norm() < 1e-14);
        let ab = a.compose(&b);
        let two_step = a.apply_motion(&b.apply_motion(&m));
        assert!((ab.apply_motion(&m).to_vector() - two_step.to_vector()).norm() < 1e-14);
        let back = a.inverse_apply_motion(&a.apply_motion(&m));
        assert!((back.to_vector() - m.to_vector()).norm() < 1e-14);
        assert!(
            (a.inverse().apply_motion(&m).to_vector() - a.inverse_apply_motion(&m).to_vector())
                .norm()
                < 1e-14
        );
    }

    #[test]
    fn power_is_invariant_under_transform() {
        let x = random_transform(0.8);
        let m = Motion::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(-0.5, 0.2, 0.9));
        let f = Force::new(Vec3::new(1.0, 2.0, -3.0), Vec3::new(4.0, -0.5, 0.25));
        let p_a = m.dot(&f);
        let p_b = x.apply_motion(&m).dot(&x.apply_force(&f));
        assert!((p_a - p_b).abs() < 1e-12);
        let f_back = x.inverse_apply_force(&x.apply_force(&f));
        assert!((f_back.to_vector() - f.to_vector()).norm() < 1e-12);
    }

    #[test]
    fn inertia_matrix_matches_apply() {
        let i = Inertia {
            mass: 3.0,
            com: Vec3::new(0.1, -0.2, 0.05),
            inertia_com: Mat3::new(0.2, 0.01, 0.0, 0.01, 0.3, 0.02, 0.0, 0.02, 0.1),
        };
        let v = Motion::new(Vec3::new(0.3, -1.0, 2.0), Vec3::new(-0.5, 0.2, 0.9));
        let diff = i.matrix() * v.to_vector() - i.apply(&v).to_vector();
        assert!(diff.norm() < 1e-13);
    }
}
