//! The classic experiments on one muscle (seed figures 3.9, B.2–B.5), as data for
//! `recruit muscle`: force–frequency–length, force–velocity, passive, tendon, the step
//! response of the activation and a pulse train for sag and yield. Normalised units (F0, L0,
//! f0.5, s).

use super::activation::{self, ActivationOptions};
use super::elements::{self, SeriesElastic};
use super::error::VirtualMuscleError;
use super::mtu::{Tendon, VirtualMuscle};
use super::parameters::MtuParameters;
use super::pools::Composition;
use super::simulate::{MtuInput, SimulationSettings, tendon_force};

/// One point of the force–frequency–length relation.
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct FrequencyPoint {
    /// Input frequency, f0.5.
    pub frequency: f64,
    /// Fibre length, L0.
    pub length: f64,
    /// Active fibre force `Σ w_p Af_p(f, L)·FL_p(L)` at that fixed length, V = 0, α = 0,
    /// `L_eff = L`, `Y = S = 1`, F0.
    pub force: f64,
    /// Passive force PE1 + PE2 at that length (V = 0), F0.
    pub passive: f64,
}

/// The frequency grid 0, 0.1, …, 3 f0.5 × lengths 0.8, 0.85, …, 1.2 L0 (both contain 1
/// exactly: the values are `k/10` and `(16 + k)/20`).
pub fn frequency_length(composition: &Composition, l_max: f64) -> Vec<FrequencyPoint> {
    let passive = composition.passive();
    let mut out = Vec::with_capacity(31 * 9);
    for i in 0..=30 {
        let f = i as f64 / 10.0;
        for j in 0..=8 {
            let l = (16 + j) as f64 / 20.0;
            let force = composition
                .pools()
                .iter()
                .map(|p| {
                    p.fraction
                        * activation::af(&p.parameters, f, l, 1.0, 1.0)
                        * elements::force_length(&p.parameters, l)
                })
                .sum();
            let passive_force = elements::pe1(&passive, l, 0.0, l_max) + elements::pe2(&passive, l);
            out.push(FrequencyPoint {
                frequency: f,
                length: l,
                force,
                passive: passive_force,
            });
        }
    }
    out
}

/// Force–velocity (B.2): `(V, Σ w_p FV_p(V, L))` for V from the slowest pool's V_max to
/// `+|V_max|` at the given fibre lengths; rows `(length, velocity, fv)`.
pub fn force_velocity(composition: &Composition, lengths: &[f64]) -> Vec<(f64, f64, f64)> {
    let v_max = composition
        .pools()
        .iter()
        .map(|p| p.parameters.curves.v_max)
        .fold(f64::NEG_INFINITY, f64::max);
    let mut out = Vec::new();
    for &l in lengths {
        for k in 0..=200 {
            let v = v_max + (-2.0 * v_max) * k as f64 / 200.0;
            let fv = composition
                .pools()
                .iter()
                .map(|p| p.fraction * elements::force_velocity(&p.parameters, v, l))
                .sum();
            out.push((l, v, fv));
        }
    }
    out
}

/// Passive elements (B.3): rows `(length, pe1, pe2)` for L from 0.5 to 1.8 L0 (V = 0).
pub fn passive(composition: &Composition, l_max: f64) -> Vec<(f64, f64, f64)> {
    let p = composition.passive();
    (0..=130)
        .map(|k| {
            let l = 0.5 + k as f64 * 0.01;
            (l, elements::pe1(&p, l, 0.0, l_max), elements::pe2(&p, l))
        })
        .collect()
}

/// The tendon (B.4): rows `(L_T in L0T, F_SE in F0)` for L_T from 0.94 to 1.04.
pub fn tendon() -> Vec<(f64, f64)> {
    let se = SeriesElastic::default();
    (0..=200)
        .map(|k| {
            let x = 0.94 + k as f64 * 0.0005;
            (x, se.force(x))
        })
        .collect()
}

/// A normalised MTU (F0 = 1 N, L0 = 1 m, α0 = 0, L0T = 1 m) for the isometric experiments.
fn unit_mtu(l_max: f64) -> MtuParameters {
    MtuParameters {
        name: "experiment".into(),
        max_isometric_force: 1.0,
        optimal_fiber_length: 1.0,
        pennation_angle: 0.0,
        tendon_length_at_f0: 1.0,
        l_max,
    }
}

/// The step response (B.5): a unit step of the input at t = 0 with the fibre held at L0
/// (rigid tendon, α = 0, V = 0); rows `(time, active force in F0)` every millisecond over
/// `duration` s.
pub fn step_response(
    composition: &Composition,
    options: ActivationOptions,
    l_max: f64,
    duration: f64,
) -> Result<Vec<(f64, f64)>, VirtualMuscleError> {
    let m = VirtualMuscle::new(unit_mtu(l_max), composition.clone(), options, Tendon::Rigid)?;
    let n = (duration * 1000.0).round() as usize;
    let mut times = vec![0.0, 1e-9];
    times.extend((1..=n).map(|k| k as f64 * 1e-3));
    let length = vec![2.0; times.len()];
    let speed = vec![0.0; times.len()];
    let mut neural = vec![1.0; times.len()];
    neural[0] = 0.0;
    let r = tendon_force(
        &m,
        &MtuInput {
            times: &times,
            length: &length,
            speed: &speed,
            neural: &neural,
        },
        &SimulationSettings::default(),
    )?;
    Ok(times
        .iter()
        .zip(&r.active_force)
        .enumerate()
        .filter(|(k, _)| *k != 1)
        .map(|(_, (&t, &f))| (t, f))
        .collect())
}

/// One row of [`pulse_train`].
#[derive(Clone, Copy, Debug, PartialEq)]
pub struct PulseRow {
    /// Time, s.
    pub time: f64,
    /// Input, f0.5.
    pub input: f64,
    /// Fibre length, L0.
    pub length: f64,
    /// Active fibre force with sag and yield on, F0.
    pub force: f64,
    /// The same with sag and yield off, F0.
    pub force_plain: f64,
}

/// A pulse train for sag and yield: three pulses of `level` f0.5 (0.4 s on, 0.2 s off), the
/// fibre at L0 for the first and last pulse and stretched sinusoidally in the middle one
/// (±0.05 L0 at 4 Hz, |V| up to 1.26 L0/s ≫ V_Y); rigid tendon, α = 0, effective length as in
/// `options`. Compares sag + yield on against off.
pub fn pulse_train(
    composition: &Composition,
    options: ActivationOptions,
    l_max: f64,
    level: f64,
) -> Result<Vec<PulseRow>, VirtualMuscleError> {
    let on = ActivationOptions {
        sag: true,
        yield_: true,
        ..options
    };
    let off = ActivationOptions {
        sag: false,
        yield_: false,
        ..options
    };
    let times: Vec<f64> = (0..=1800).map(|k| k as f64 * 1e-3).collect();
    let w = 2.0 * std::f64::consts::PI * 4.0;
    let stretch = |t: f64| (0.6..1.2).contains(&t);
    let length: Vec<f64> = times
        .iter()
        .map(|&t| {
            1.0 + 1.0
                + if stretch(t) {
                    0.05 * (w * (t - 0.6)).sin()
                } else {
                    0.0
                }
        })
        .collect();
    let speed: Vec<f64> = times
        .iter()
        .map(|&t| {
            if stretch(t) {
                0.05 * w * (w * (t - 0.6)).cos()
            } else {
                0.0
            }
        })
        .collect();
    let neural: Vec<f64> = times
        .iter()
        .map(|&t| if (t % 0.6) < 0.4 { level } else { 0.0 })
        .collect();
    let input = MtuInput {
        times: &times,
        length: &length,
        speed: &speed,
        neural: &neural,
    };
    let settings = SimulationSettings::default();
    let a = tendon_force(
        &VirtualMuscle::new(unit_mtu(l_max), composition.clone(), on, Tendon::Rigid)?,
        &input,
        &settings,
    )?;
    let b = tendon_force(
        &VirtualMuscle::new(unit_mtu(l_max), composition.clone(), off, Tendon::Rigid)?,
        &input,
        &settings,
    )?;
    Ok((0..times.len())
        .map(|k| PulseRow {
            time: times[k],
            input: neural[k],
            length: length[k] - 1.0,
            force: a.active_force[k],
            force_plain: b.active_force[k],
        })
        .collect())
}
