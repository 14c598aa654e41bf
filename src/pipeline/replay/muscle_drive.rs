//! The feedforward of the muscle-driven replay: the neural input that makes each Virtual
//! Muscle's activation stages follow the recruited forces, inverted at the integrator's own
//! times.
//!
//! At `t`, for each muscle: the recruited force `F(t)` (from any [`ForceSource`]: continuous
//! recruitment, or the forces recruited at N samples and interpolated) at the reference
//! posture; the activation it needs, `Af(t) = (F/(F0·cos α) − F_PE)/(FL·FV)`
//! ([`VirtualMuscle::rigid_activation`], rigid tendon); `f_eff(t) = Af⁻¹(Af, L)`
//! ([`inverse_af`], `L_eff = L`); its first and second time derivatives by the 5-point central
//! differences over `t ± δ, t ± 2δ` (δ = [`STENCIL_STEP`], error O(δ⁴)); then, since both
//! stages share one `T_f` (eq. 4.18), `f_int = f_eff + T_f·ḟ_eff` and
//! `f_env = f_int + T_f·ḟ_int` with `ḟ_int = ḟ_eff·(1 + Ṫ_f) + T_f·f̈_eff`:
//! * fall (`ḟ_eff < 0`): `T_f = (T_f3 + T_f4·Af)/L`, `Ṫ_f = T_f4·Ȧf/L − T_f·L̇/L`, exact;
//! * rise (`ḟ_eff ≥ 0`): `T_f = T_f1·L² + T_f2·f_env` depends on the answer; with
//!   `Ṫ_f = 2·T_f1·L·L̇` (the `T_f2·ḟ_env` part neglected, a relative error of
//!   `T_f·T_f2·ḟ_eff`, a few 1e-4 for swing-phase rates) the relation is a quadratic in `T_f`,
//!   solved for the root that tends to the linear solution as `f̈_eff → 0`; it has one only
//!   while `ḟ_eff·(2 + 2·T_f1·L·L̇) < 1/T_f2`, i.e. `f_eff` cannot rise faster than about
//!   `1/(2·T_f2)` ≈ 24 f0.5/s (seed set) whatever the input (a muscle switching on from zero
//!   activity, where `f_eff ∝ Af^(1/n_f)` is steep, is overloaded for a few ms).
//!
//! A muscle is *overloaded* at `t` when its force needs `Af ≥ 1` (beyond its strength at that
//! length and speed), `Af < 0` (less than its passive force) or a negative input (a fall faster
//! than the fall dynamics), an input above [`MAX_INPUT`], or the rise has no root; its input is
//! then clipped to `[0, MAX_INPUT]` and
//! `Af` to `[0, 1)`, and the replay counts the frame.
//!
//! A muscle whose target activation is below [`OFF_ACTIVATION`] in magnitude is *off*: its
//! input is 0 and it is not overloaded. Interpolated recruited forces of a muscle the
//! recruitment leaves at zero wiggle around 0 by a few mN (a cubic spline through zeros and
//! the neighbouring onsets), and since `f_eff ∝ Af^(1/n_f)` near 0 every such wiggle was an
//! onset with an unbounded rate: the inverse switched between 0 and [`MAX_INPUT`] within a
//! millisecond, forces of several hundred newtons appeared where the target was 1e-3 N, and
//! the integrator's steps collapsed (the 200 000-step limit on setup 5).

use super::*;
use crate::muscle::virtual_muscle::VirtualMuscle;
use crate::muscle::virtual_muscle::activation::inverse_af;
use crate::replay::Reference;
use crate::replay::muscle_driven::{DriveBuffers, MuscleDrive};
use crate::replay::posture::Posture;

/// δ of the 5-point differences, s.
pub const STENCIL_STEP: f64 = 1e-3;

/// Largest feedforward input, f0.5: `Af(10) = 1` to double precision at every length the
/// seed's curves allow; an inverse asking for more (a target beyond the muscle's strength, or
/// the differences across a kink of the recruited force) is capped and the muscle counted as
/// overloaded.
pub const MAX_INPUT: f64 = 10.0;

/// Target activations below this magnitude are treated as zero (the muscle is off; see the
/// module docs): 1e-4 of the muscle's strength at that length and speed, below any force a
/// recruitment or an experiment resolves.
pub const OFF_ACTIVATION: f64 = 1e-4;

/// The inverted feedforward over a force source.
pub struct InvertedDrive<'a> {
    model: &'a Model,
    muscles: &'a [VirtualMuscle],
    source: Box<dyn ForceSource + 'a>,
    reference: &'a dyn Reference,
    /// The reference posture at each stencil time and the muscle geometry there (`geom_ref`).
    posture: Posture,
    forces: ForceBuffers,
    /// Per stencil point (5), per muscle: f_eff, Af, L (L0), the raw Af.
    f: [Vec<f64>; 5],
    af: [Vec<f64>; 5],
    l: [Vec<f64>; 5],
    raw: Vec<f64>,
    /// Whether each muscle's MTU is slack at `t` (no longer than its tendon).
    slack: Vec<bool>,
    target: Vec<f64>,
}

impl<'a> InvertedDrive<'a> {
    /// The drive of `muscles` (rigid tendon, one pool, no effective length: checked by the
    /// caller) along `source`'s forces on `reference`.
    pub fn new(
        model: &'a Model,
        muscles: &'a [VirtualMuscle],
        source: Box<dyn ForceSource + 'a>,
        reference: &'a dyn Reference,
    ) -> Self {
        let nm = model.muscles.len();
        let v = || vec![0.0; nm];
        Self {
            model,
            muscles,
            source,
            reference,
            posture: Posture::new(model, &[]),
            forces: ForceBuffers::new(model),
            f: std::array::from_fn(|_| v()),
            af: std::array::from_fn(|_| v()),
            l: std::array::from_fn(|_| v()),
            raw: v(),
            slack: vec![false; nm],
            target: v(),
        }
    }
}

impl MuscleDrive for InvertedDrive<'_> {
    fn drive(&mut self, r: &ReferenceState<'_>, out: &mut DriveBuffers) -> Result<(), ForceError> {
        let model = self.model;
        let d = STENCIL_STEP;
        for k in 0..5 {
            let tk = r.t + (k as f64 - 2.0) * d;
            self.posture.set_reference(self.reference, tk);
            self.forces.clear();
            self.source
                .forces(&self.posture.reference_state(tk), &mut self.forces)?;
            if k == 2 {
                out.actuators.copy_from_slice(&self.forces.actuators);
                out.generalized.copy_from_slice(&self.forces.generalized);
                self.target.copy_from_slice(&self.forces.muscles);
            }
            self.posture.reference_geometry(model);
            for (m, vm) in self.muscles.iter().enumerate() {
                let inv = vm
                    .rigid_activation(
                        self.posture.geom_ref.lengths[m],
                        self.posture.geom_ref.speeds[m],
                        self.forces.muscles[m],
                    )
                    .expect("the muscle-driven replay builds rigid one-pool muscles");
                let p = &vm.composition().pools()[0].parameters;
                let a = inv.activation.clamp(0.0, 1.0 - 1e-12);
                if k == 2 {
                    self.raw[m] = inv.activation;
                    self.slack[m] = inv.slack;
                }
                self.af[k][m] = a;
                self.l[k][m] = inv.fibre_length;
                self.f[k][m] = inverse_af(p, a, inv.fibre_length).0;
            }
        }
        let d1 = |v: &[Vec<f64>; 5], m: usize| {
            (v[0][m] - 8.0 * v[1][m] + 8.0 * v[3][m] - v[4][m]) / (12.0 * d)
        };
        let d2 = |v: &[Vec<f64>; 5], m: usize| {
            (-v[0][m] + 16.0 * v[1][m] - 30.0 * v[2][m] + 16.0 * v[3][m] - v[4][m]) / (12.0 * d * d)
        };
        for (m, vm) in self.muscles.iter().enumerate() {
            let p = &vm.composition().pools()[0].parameters;
            let (f, f1, f2) = (self.f[2][m], d1(&self.f, m), d2(&self.f, m));
            let (a, a1) = (self.af[2][m], d1(&self.af, m));
            let (l, l1) = (self.l[2][m], d1(&self.l, m));
            let raw = self.raw[m];
            if self.slack[m] || raw.abs() < OFF_ACTIVATION {
                // Off or slack: nothing to drive. A slack muscle (its inverse gave `raw` = 0)
                // is overloaded if its target needs force all the same.
                let f0 = vm.mtu().max_isometric_force;
                out.neural[m] = 0.0;
                out.target_force[m] = self.target[m];
                out.target_activation[m] = raw.max(0.0);
                out.f_int[m] = Some(0.0);
                out.f_eff[m] = Some(0.0);
                out.overloaded[m] = self.slack[m] && self.target[m] > OFF_ACTIVATION * f0;
                continue;
            }
            let mut overloaded = !(0.0..1.0).contains(&raw);
            let t_f = if f1 < 0.0 {
                (p.tf3 + p.tf4 * a) / l
            } else {
                // f̈ T² + (B − 1/T2) T + (f + c/T2) = 0, T = c + T2·u.
                let c = p.tf1 * l * l;
                let b = f1 * (2.0 + 2.0 * p.tf1 * l * l1) - 1.0 / p.tf2;
                let c0 = f + c / p.tf2;
                // Physical only for b < 0 (then T = −c0/b when f̈ = 0): b ≥ 0 is a rise of
                // f_eff faster than any input can drive (ḟ_eff above about 1/(2·T_f2)).
                let disc = b * b - 4.0 * f2 * c0;
                let t = if b < 0.0 && disc >= 0.0 {
                    // The root continuous with the linear one: T = 2·c0/(−b + √disc).
                    2.0 * c0 / (-b + disc.sqrt())
                } else {
                    overloaded = true;
                    f64::NAN
                };
                if !(t.is_finite() && t >= c) {
                    overloaded = true;
                    c + p.tf2 * f.max(0.0)
                } else {
                    t
                }
            };
            let t_dot = if f1 < 0.0 {
                p.tf4 * a1 / l - t_f * l1 / l
            } else {
                2.0 * p.tf1 * l * l1
            };
            let f_int = f + t_f * f1;
            let mut u = f_int + t_f * (f1 * (1.0 + t_dot) + t_f * f2);
            if f1 >= 0.0 && !overloaded {
                // The rise root gives u = (T − c)/T2 exactly; use it (same value, no
                // cancellation).
                u = (t_f - p.tf1 * l * l) / p.tf2;
            }
            if !(u.is_finite() && (0.0..=MAX_INPUT).contains(&u)) {
                overloaded = true;
                u = if u.is_nan() {
                    0.0
                } else {
                    u.clamp(0.0, MAX_INPUT)
                };
            }
            out.neural[m] = u;
            out.target_force[m] = self.target[m];
            out.target_activation[m] = a;
            out.f_int[m] = Some(f_int);
            out.f_eff[m] = Some(f);
            out.overloaded[m] = overloaded;
        }
        Ok(())
    }

    fn max_step(&self) -> Option<f64> {
        self.source.max_step()
    }
}
