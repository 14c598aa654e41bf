//! The feedforward tabulated once and interpolated: a [`MuscleDrive`] that does not depend on
//! the replayed state (only on time and the reference) is the same in every run of a study, and
//! the inverted drive is the costliest part of a muscle-driven right-hand side (five postures
//! and their muscle geometry per evaluation, for its 5-point differences). [`DriveTable`]
//! evaluates a drive on a uniform grid once; [`TabulatedDrive`] interpolates it at the
//! integrator's times: cubic Hermite with central-difference slopes (Catmull–Rom, C¹, local,
//! so a clipped input stays within its neighbours' range apart from a small overshoot, which
//! is clamped at 0), the overload flags and the consistent initial `f_int`, `f_eff` from the
//! grid point at or before `t`.

use super::*;
use crate::replay::Reference;
use crate::replay::muscle_driven::{DriveBuffers, MuscleDrive};
use crate::replay::posture::Posture;

/// Default grid step of a [`DriveTable`], s: a quarter of the inverted drive's difference
/// step ([`super::STENCIL_STEP`]), so the interpolation resolves what the drive resolves.
pub const DRIVE_TABLE_STEP: f64 = 2.5e-4;

/// A drive sampled on `t0 + k·h`, `k = 0..n`, the last point at or after the window's end.
#[derive(Clone, Debug)]
pub struct DriveTable {
    t0: f64,
    h: f64,
    /// One buffer per grid point.
    points: Vec<DriveBuffers>,
    max_step: Option<f64>,
}

impl DriveTable {
    /// Samples `drive` over `[t0, t1]` with step `h` along `reference`.
    pub fn tabulate(
        model: &Model,
        reference: &dyn Reference,
        drive: &mut dyn MuscleDrive,
        (t0, t1): (f64, f64),
        h: f64,
    ) -> Result<Self, ForceError> {
        assert!(
            h > 0.0 && t1 > t0,
            "a drive table needs a positive step and span"
        );
        let n = ((t1 - t0) / h).ceil() as usize + 1;
        let mut posture = Posture::new(model, &[]);
        let mut points = Vec::with_capacity(n);
        for k in 0..n {
            let t = t0 + k as f64 * h;
            posture.set_reference(reference, t);
            let mut out = DriveBuffers::new(model);
            drive.drive(&posture.reference_state(t), &mut out)?;
            points.push(out);
        }
        Ok(Self {
            t0,
            h,
            points,
            max_step: drive.max_step(),
        })
    }

    /// The grid step, s.
    pub fn step(&self) -> f64 {
        self.h
    }
}

/// A [`DriveTable`] as a drive.
pub struct TabulatedDrive<'a> {
    table: &'a DriveTable,
}

impl<'a> TabulatedDrive<'a> {
    /// Interpolates `table`.
    pub fn new(table: &'a DriveTable) -> Self {
        Self { table }
    }
}

/// Cubic Hermite on `[p1, p2]` at `s ∈ [0, 1]` with Catmull–Rom slopes from `p0` and `p3`
/// (already scaled by the interval).
#[inline]
fn hermite(p0: f64, p1: f64, p2: f64, p3: f64, s: f64) -> f64 {
    let m1 = 0.5 * (p2 - p0);
    let m2 = 0.5 * (p3 - p1);
    let s2 = s * s;
    let s3 = s2 * s;
    (2.0 * s3 - 3.0 * s2 + 1.0) * p1
        + (s3 - 2.0 * s2 + s) * m1
        + (-2.0 * s3 + 3.0 * s2) * p2
        + (s3 - s2) * m2
}

impl MuscleDrive for TabulatedDrive<'_> {
    fn drive(&mut self, r: &ReferenceState<'_>, out: &mut DriveBuffers) -> Result<(), ForceError> {
        let tab = self.table;
        let last = tab.points.len() - 1;
        let x = ((r.t - tab.t0) / tab.h).clamp(0.0, last as f64);
        let k = (x.floor() as usize).min(last.saturating_sub(1));
        let s = x - k as f64;
        // Neighbours, the ends reflected to one-sided slopes.
        let i0 = k.saturating_sub(1);
        let i2 = (k + 1).min(last);
        let i3 = (k + 2).min(last);
        let (a, b, c, d) = (
            &tab.points[i0],
            &tab.points[k],
            &tab.points[i2],
            &tab.points[i3],
        );
        let interp = |f: fn(&DriveBuffers) -> &[f64], o: &mut [f64]| {
            let (fa, fb, fc, fd) = (f(a), f(b), f(c), f(d));
            for (j, v) in o.iter_mut().enumerate() {
                // At the first interval p0 = p1 (i0 = k): a one-sided slope.
                let p0 = if i0 == k { 2.0 * fb[j] - fc[j] } else { fa[j] };
                let p3 = if i3 == i2 { 2.0 * fc[j] - fb[j] } else { fd[j] };
                *v = hermite(p0, fb[j], fc[j], p3, s);
            }
        };
        interp(|p| &p.neural, &mut out.neural);
        for u in &mut out.neural {
            *u = u.max(0.0);
        }
        interp(|p| &p.target_force, &mut out.target_force);
        interp(|p| &p.target_activation, &mut out.target_activation);
        interp(|p| &p.actuators, &mut out.actuators);
        interp(|p| &p.generalized, &mut out.generalized);
        let at = if s >= 1.0 { c } else { b };
        out.f_int.copy_from_slice(&at.f_int);
        out.f_eff.copy_from_slice(&at.f_eff);
        out.overloaded.copy_from_slice(&at.overloaded);
        Ok(())
    }

    fn max_step(&self) -> Option<f64> {
        self.table.max_step
    }
}

#[cfg(test)]
mod tests {
    use super::hermite;

    /// Catmull–Rom slopes are exact for quadratics, so the interpolant reproduces one between
    /// any interior grid points; at the grid points it is the sample itself.
    #[test]
    fn catmull_rom_reproduces_quadratics_and_the_samples() {
        let f = |x: f64| 0.7 - 2.0 * x + 3.5 * x * x;
        for k in 1..5 {
            let x = k as f64;
            let (p0, p1, p2, p3) = (f(x - 1.0), f(x), f(x + 1.0), f(x + 2.0));
            for s in [0.0, 0.25, 0.5, 0.9, 1.0] {
                let v = hermite(p0, p1, p2, p3, s);
                assert!(
                    (v - f(x + s)).abs() < 1e-12,
                    "at {x} + {s}: {v} vs {}",
                    f(x + s)
                );
            }
            assert_eq!(hermite(p0, p1, p2, p3, 0.0), p1);
        }
    }
}
