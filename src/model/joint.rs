//! Joints: how a child body moves relative to its parent.
//!
//! Every joint is lowered to one representation, OpenSim's `CustomJoint` spatial transform:
//! three rotations about fixed axes applied in sequence (body-fixed, `R = R₁R₂R₃`) and a
//! translation `p = Σ fₖ tₖ` along three axes of the parent-side joint frame F, each a
//! [`Function`] of at most one coordinate. A pin is one rotation about z; the planar root is a
//! rotation about z and translations along x and y; a weld has no coordinates. Keeping one
//! representation means one set of kinematics (and its exact velocity-product terms) serves all.

use super::function::Function;
use crate::spatial::{Mat3, Motion, Transform, Vec3, axis_angle};

/// One of the six axes of a [`SpatialTransform`].
#[derive(Clone, Debug, PartialEq)]
pub struct TransformAxis {
    /// Unit axis in the parent-side joint frame F (rotations: about it; translations: along it).
    pub axis: Vec3,
    /// Model coordinate index the function takes as argument; `None` for a constant axis.
    pub coordinate: Option<usize>,
    /// Angle (rad) or displacement (m) as a function of the coordinate.
    pub function: Function,
}

impl TransformAxis {
    /// An axis that never moves.
    pub fn fixed(axis: Vec3) -> Self {
        Self {
            axis,
            coordinate: None,
            function: Function::Constant(0.0),
        }
    }
    /// An axis driven one-to-one by a coordinate.
    pub fn identity(axis: Vec3, coordinate: usize) -> Self {
        Self {
            axis,
            coordinate: Some(coordinate),
            function: Function::identity(),
        }
    }
}

/// OpenSim's `SpatialTransform`: rotations 1–3 then translations 1–3.
#[derive(Clone, Debug, PartialEq)]
pub struct SpatialTransform {
    /// Sequential rotations (body-fixed order).
    pub rotations: [TransformAxis; 3],
    /// Translations in F.
    pub translations: [TransformAxis; 3],
}

impl SpatialTransform {
    /// No motion (a weld).
    pub fn fixed() -> Self {
        Self {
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
        }
    }

    /// One rotation about `axis` driven one-to-one by the joint's local coordinate
    /// `coordinate` (a pin; OpenSim's `PinJoint` is `pin(z, 0)`).
    pub fn pin(axis: Vec3, coordinate: usize) -> Self {
        let mut t = Self::fixed();
        t.rotations[0] = TransformAxis::identity(axis, coordinate);
        t
    }

    /// Rotation about x (local coordinate 0), then about the new y (local 1): Simbody's
    /// `Universal` mobilizer, which OpenSim's `UniversalJoint` uses.
    pub fn universal() -> Self {
        let mut t = Self::fixed();
        t.rotations[0] = TransformAxis::identity(Vec3::x(), 0);
        t.rotations[1] = TransformAxis::identity(Vec3::y(), 1);
        t
    }

    /// Body-fixed x-y-z rotations (local coordinates 0-2): Simbody's `Gimbal`, and the
    /// Euler-angle coordinates of OpenSim's `BallJoint`.
    pub fn gimbal() -> Self {
        let mut t = Self::fixed();
        for (k, a) in [Vec3::x(), Vec3::y(), Vec3::z()].into_iter().enumerate() {
            t.rotations[k] = TransformAxis::identity(a, k);
        }
        t
    }

    /// Body-fixed x-y-z rotations (0-2), then translations along the parent frame's x, y, z
    /// (3-5): OpenSim's `FreeJoint` in Euler-angle mode.
    pub fn free() -> Self {
        let mut t = Self::gimbal();
        for (k, a) in [Vec3::x(), Vec3::y(), Vec3::z()].into_iter().enumerate() {
            t.translations[k] = TransformAxis::identity(a, 3 + k);
        }
        t
    }

    /// Rotation about z (local coordinate 0), translations along x and y (local 1 and 2).
    pub fn planar() -> Self {
        let mut t = Self::pin(Vec3::z(), 0);
        t.translations[0] = TransformAxis::identity(Vec3::x(), 1);
        t.translations[1] = TransformAxis::identity(Vec3::y(), 2);
        t
    }
}

/// The kind of joint, kept for reporting; kinematics always use the [`SpatialTransform`].
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum JointKind {
    /// No relative motion.
    Weld,
    /// One rotation about the z axis of the joint frames (OpenSim `PinJoint`).
    Pin,
    /// Rotation about z, translations along x and y (a planar free joint).
    Planar,
    /// A general function-based joint (OpenSim `CustomJoint`).
    Custom,
    /// Rotation about x, then about the new y (OpenSim `UniversalJoint`, Simbody `Universal`).
    Universal,
    /// Body-fixed x-y-z rotations (OpenSim `GimbalJoint`).
    Gimbal,
    /// Three rotations as body-fixed x-y-z angles (OpenSim `BallJoint` in Euler-angle mode).
    Ball,
    /// x-y-z angles, then translations along x, y, z of the parent frame (OpenSim `FreeJoint`).
    Free,
}

/// A joint connecting `parent` to `child`.
#[derive(Clone, Debug, PartialEq)]
pub struct Joint {
    /// Joint name.
    pub name: String,
    /// Kind, for reporting.
    pub kind: JointKind,
    /// Parent body index (0 = ground).
    pub parent: usize,
    /// Child body index.
    pub child: usize,
    /// Pose of the joint frame F in the parent body frame (as `ᶠX_parent`).
    pub parent_offset: Transform,
    /// Pose of the joint frame M in the child body frame (as `ᴹX_child`).
    pub child_offset: Transform,
    /// Motion of M relative to F.
    pub transform: SpatialTransform,
    /// The model coordinates this joint owns, contiguous (`first..first+count`).
    pub coordinates: std::ops::Range<usize>,
    /// How the angular velocity-product term is formed.
    pub velocity_product: VelocityProduct,
}

/// The angular velocity-product (bias) term of a joint's rotations.
///
/// The exact term differentiates each rotated axis `wₖ = R₍<ₖ₎aₖ` with the angular velocity of
/// the rotations before it, `ẇₖ = ω₍<ₖ₎ × wₖ`. Simbody's `MobilizedBody::FunctionBased`, which
/// OpenSim builds for every `CustomJoint`, instead uses for axis 2 the angular velocity due to the
/// joint's first coordinate alone and for axis 3 that due to every coordinate but the third. The
/// two agree when coordinate k drives rotation k only (every CustomJoint of gait2392 and the
/// hips, back and shoulders of Rajagopal 2016), and differ when one coordinate drives several
/// rotations: Rajagopal's walker knee (`knee_angle` turns the tibia about x, and through splines
/// about z and y) gets an extra `f₂′f₃′q̇² w₂×w₃`-type term, up to 1.4 N·m at the hip in swing.
/// OpenSim's inverse dynamics carries it, so models read from `.osim` files use it to reproduce
/// OpenSim; the exact term is what the Lagrangian of the kinetic energy gives.
#[derive(Clone, Copy, Debug, Default, PartialEq, Eq)]
pub enum VelocityProduct {
    /// `ẇₖ = ω₍<ₖ₎ × wₖ` (Featherstone; consistent with the kinetic energy).
    #[default]
    Exact,
    /// Simbody's `FunctionBased` mobilizer (OpenSim's `CustomJoint`), as OpenSim computes it.
    SimbodyFunctionBased,
}

/// Joint kinematics at one state: relative transform, motion subspace and velocity-product
/// term, all in child-body coordinates.
#[derive(Clone, Debug, Default)]
pub struct JointState {
    /// `ᶜʰⁱˡᵈX_parent(q)`.
    pub child_from_parent: Transform,
    /// Motion subspace columns `S` (child coordinates), one per joint coordinate (at most 6).
    pub subspace: [Motion; 6],
    /// Number of valid columns in `subspace`.
    pub dof: usize,
    /// Velocity-product acceleration `cJ = S̊ q̇` (child coordinates).
    pub bias: Motion,
    /// Joint velocity `vJ = S q̇` (child coordinates).
    pub velocity: Motion,
}

impl Joint {
    /// Number of coordinates.
    pub fn dof(&self) -> usize {
        self.coordinates.len()
    }

    /// Evaluates the joint at generalized positions `q` and speeds `u` (full model vectors).
    ///
    /// Rotation `R = R₁(φ₁)R₂(φ₂)R₃(φ₃)`, translation `p = Σ fₖ tₖ` in F. With `wₖ = R₍<ₖ₎aₖ`:
    /// `ω_F = Σ φ̇ₖ wₖ`; the joint bias is `Rᵀ Σ (φ''ₖ u² wₖ + φ̇ₖ ω₍<ₖ₎ × wₖ)` (angular) and
    /// `Rᵀ (Σ f''ₖ u² tₖ − ω_F × ṗ)` (linear), the apparent derivative of `S` times `q̇`.
    pub fn evaluate(&self, q: &[f64], u: &[f64], out: &mut JointState) {
        let first = self.coordinates.start;
        let dof = self.dof();
        out.dof = dof;
        let mut s_f = [Motion::zero(); 6];
        let mut rotation = Mat3::identity();
        let mut omega = Vec3::zeros();
        let mut bias_ang = Vec3::zeros();
        // Per rotation axis: (wₖ, φ̇ₖ, φ''ₖu², local coordinate); used by the Simbody convention.
        let mut axes = [(Vec3::zeros(), 0.0, 0.0, None::<usize>); 3];
        for (k, axis) in self.transform.rotations.iter().enumerate() {
            let (phi, dphi, ddphi, local) = axis_values(axis, q, u, first);
            if local.is_none() && phi == 0.0 {
                // A fixed zero rotation (the unused axes of pins and planar joints).
                continue;
            }
            let w = rotation * axis.axis;
            if let Some(j) = local {
                s_f[j].angular += w * dphi.1;
                axes[k] = (w, dphi.1 * dphi.0, ddphi * dphi.0 * dphi.0, local);
                bias_ang += w * (ddphi * dphi.0 * dphi.0) + omega.cross(&w) * (dphi.1 * dphi.0);
                omega += w * (dphi.1 * dphi.0);
            }
            rotation *= axis_angle(&axis.axis, phi);
        }
        if self.velocity_product == VelocityProduct::SimbodyFunctionBased {
            bias_ang = simbody_angular_bias(&axes, dof);
        }
        let mut translation = Vec3::zeros();
        let mut pdot = Vec3::zeros();
        let mut bias_lin = Vec3::zeros();
        for axis in &self.transform.translations {
            let (value, dphi, ddphi, local) = axis_values(axis, q, u, first);
            translation += axis.axis * value;
            if let Some(j) = local {
                s_f[j].linear += axis.axis * dphi.1;
                pdot += axis.axis * (dphi.1 * dphi.0);
                bias_lin += axis.axis * (ddphi * dphi.0 * dphi.0);
            }
        }
        bias_lin -= omega.cross(&pdot);
        let rt = rotation.transpose();
        let child_from_m = self.child_offset.inverse();
        out.child_from_parent = self.child_from_parent(&child_from_m, rt, translation);
        let mut velocity = Motion::zero();
        for (j, col) in s_f.iter().take(dof).enumerate() {
            let s_m = Motion::new(rt * col.angular, rt * col.linear);
            out.subspace[j] = child_from_m.apply_motion(&s_m);
            velocity += out.subspace[j].scale(u[first + j]);
        }
        out.velocity = velocity;
        out.bias = child_from_m.apply_motion(&Motion::new(rt * bias_ang, rt * bias_lin));
    }

    /// `ᶜʰⁱˡᵈX_parent` at positions `q` alone: the position stage of [`Joint::evaluate`] with the
    /// same operations (so the same bits), without the subspace, velocity and bias (what a
    /// finite difference of a posture needs).
    pub fn pose(&self, q: &[f64]) -> Transform {
        let mut rotation = Mat3::identity();
        for axis in &self.transform.rotations {
            let phi = axis_value(axis, q);
            if axis.coordinate.is_none() && phi == 0.0 {
                continue;
            }
            rotation *= axis_angle(&axis.axis, phi);
        }
        let mut translation = Vec3::zeros();
        for axis in &self.transform.translations {
            translation += axis.axis * axis_value(axis, q);
        }
        let child_from_m = self.child_offset.inverse();
        self.child_from_parent(&child_from_m, rotation.transpose(), translation)
    }

    /// `ᴹX_F` from the joint's rotation (transposed, `rt`) and translation, then into child-body
    /// coordinates with the fixed `ᶜʰⁱˡᵈX_M = (ᴹX_child)⁻¹`.
    fn child_from_parent(
        &self,
        child_from_m: &Transform,
        rt: Mat3,
        translation: Vec3,
    ) -> Transform {
        let m_from_f = Transform {
            rotation: rt,
            translation,
        };
        child_from_m.compose(&m_from_f).compose(&self.parent_offset)
    }
}

/// The value of one axis's function at `q` (at 0 for an axis without a coordinate).
fn axis_value(axis: &TransformAxis, q: &[f64]) -> f64 {
    match axis.coordinate {
        Some(c) => axis.function.evaluate(q[c]).value,
        None => axis.function.evaluate(0.0).value,
    }
}

/// Simbody's `FunctionBased` angular bias in F: `Σₖ φ''ₖu² wₖ + φ̇ₖ Ωₖ × wₖ`, with `Ω₁ = 0`, `Ω₂` the
/// angular velocity due to local coordinate 0 and `Ω₃` that due to every local coordinate but 2.
fn simbody_angular_bias(axes: &[(Vec3, f64, f64, Option<usize>); 3], dof: usize) -> Vec3 {
    let due_to = |keep: &dyn Fn(usize) -> bool| -> Vec3 {
        axes.iter()
            .filter(|a| a.3.is_some_and(keep))
            .map(|a| a.0 * a.1)
            .sum()
    };
    let omega2 = due_to(&|j| j == 0);
    let omega3 = due_to(&|j| dof <= 2 || j != 2);
    let mut bias = Vec3::zeros();
    for (k, (w, rate, second, local)) in axes.iter().enumerate() {
        if local.is_none() {
            continue;
        }
        bias += w * *second;
        match k {
            1 => bias += omega2.cross(w) * *rate,
            2 => bias += omega3.cross(w) * *rate,
            _ => {}
        }
    }
    bias
}

/// (value, (speed of the coordinate, f'), f'', local coordinate index) of one axis.
fn axis_values(
    axis: &TransformAxis,
    q: &[f64],
    u: &[f64],
    first: usize,
) -> (f64, (f64, f64), f64, Option<usize>) {
    match axis.coordinate {
        Some(c) => {
            let v = axis.function.evaluate(q[c]);
            (v.value, (u[c], v.first), v.second, Some(c - first))
        }
        None => (axis.function.evaluate(0.0).value, (0.0, 0.0), 0.0, None),
    }
}
