//! The Virtual Muscle (`crate::muscle::virtual_muscle`, configured by the setup's
//! `[muscle_model]` section) as the EMG workflow's [`ForceModel`].
//!
//! Per muscle: F0, L0, α0 from the muscle parameter table, L0T = tendon slack length ×
//! `l0t_factor` (Virtual Muscle's default 1.05), L_max from `l_max` (a number; `"ranges"` needs
//! a model's joint ranges, which tables do not give, so it falls back to
//! [`DEFAULT_L_MAX`] = 1.2). The simulation starts at the window's first sample from the muscle's
//! consistent initial state and is integrated by RODAS4 at the Virtual Muscle's default
//! tolerances.
//!
//! **CEINMS activation.** The Virtual Muscle takes a firing frequency. With the CEINMS neural
//! model the activation a(t) is turned into the frequency that makes Virtual Muscle's own
//! activation stages reproduce it, by the Virtual Muscle's exact inverse
//! ([`neural_input`]: f_eff = Af⁻¹(a), then the two first-order stages inverted), with the
//! fibre length taken from a rigid tendon at L0T (constant thickness). So the CEINMS filter and
//! shape replace f_int, f_eff and Af: the activation that multiplies FL·FV is CEINMS's, and no
//! activation dynamics are counted twice. The inverse uses the first fibre pool's parameters.

use super::error::EmgError;
use super::model::{ForceModel, MuscleRun, NeuralInput};
use super::setup::EmgSetup;
use super::tables::MuscleDrive;
use crate::muscle::virtual_muscle::{
    Composition, DEFAULT_L_MAX, LMaxChoice, MtuInput, MtuParameters, MtuResponse, MtuSimulator,
    SimulationSettings, VirtualMuscle, VirtualMuscleError, neural_input,
};
use crate::setup::muscle_model::{MuscleModelSection, MuscleModelSettings, validate};

/// The Virtual Muscle with the setup's `[muscle_model]` settings.
#[derive(Clone, Debug)]
pub struct VirtualMuscleModel {
    /// The validated `[muscle_model]` settings.
    pub settings: MuscleModelSettings,
    /// Integration settings (Virtual Muscle's defaults).
    pub simulation: SimulationSettings,
}

fn model_error(muscle: &str, e: VirtualMuscleError) -> EmgError {
    EmgError::Model {
        muscle: muscle.to_string(),
        message: e.to_string(),
    }
}

impl VirtualMuscleModel {
    /// Builds the muscle of `drive`.
    pub fn muscle(&self, drive: &MuscleDrive) -> Result<VirtualMuscle, EmgError> {
        let p = &drive.parameters;
        let mtu = MtuParameters {
            name: p.name.clone(),
            max_isometric_force: p.max_isometric_force,
            optimal_fiber_length: p.optimal_fiber_length,
            pennation_angle: p.pennation_at_optimal,
            tendon_length_at_f0: p.tendon_slack_length * self.settings.l0t_factor,
            l_max: match self.settings.l_max {
                LMaxChoice::Value(v) => v,
                LMaxChoice::FromRanges => DEFAULT_L_MAX,
            },
        };
        let composition = Composition::from_fractions(&p.name, &self.settings.pools)
            .map_err(|e| model_error(&p.name, e))?;
        VirtualMuscle::new(
            mtu,
            composition,
            self.settings.options,
            self.settings.tendon,
        )
        .map_err(|e| model_error(&p.name, e))
    }
}

impl ForceModel for VirtualMuscleModel {
    fn describe(&self) -> String {
        let pools: Vec<String> = self
            .settings
            .pools
            .iter()
            .map(|(s, f)| format!("{} {:.2}", s.name(), f))
            .collect();
        format!(
            "Virtual Muscle ({}; {:?} tendon, L0T = {} × slack; {:?})",
            pools.join(" + "),
            self.settings.tendon,
            self.settings.l0t_factor,
            self.settings.options
        )
    }

    fn tendon_force(&self, run: &MuscleRun<'_>, force: &mut [f64]) -> Result<(), EmgError> {
        let MuscleRun { drive, dt, input } = *run;
        let name = &drive.parameters.name;
        let vm = self.muscle(drive)?;
        let n = drive.length.len();
        let times: Vec<f64> = (0..n).map(|k| k as f64 * dt).collect();
        let inverted;
        let neural: &[f64] = match input {
            NeuralInput::Frequency(f) => f,
            NeuralInput::Activation(a) => {
                let p = &drive.parameters;
                let l0t = p.tendon_slack_length * self.settings.l0t_factor;
                let h = p.optimal_fiber_length * p.pennation_at_optimal.sin();
                let fibre: Vec<f64> = drive
                    .length
                    .iter()
                    .map(|l| ((l - l0t).max(1e-6).powi(2) + h * h).sqrt() / p.optimal_fiber_length)
                    .collect();
                let rate: Vec<f64> = (0..n)
                    .map(|k| {
                        let (a0, a1) = (k.saturating_sub(1), (k + 1).min(n - 1));
                        (a[a1] - a[a0]) / ((a1 - a0) as f64 * dt)
                    })
                    .collect();
                let pool = vm.composition().pools()[0].parameters;
                inverted = neural_input(&pool, &times, a, &rate, &fibre).f_env;
                &inverted
            }
        };
        let mut sim = MtuSimulator::new(&vm, &self.simulation).map_err(|e| model_error(name, e))?;
        let mut out = MtuResponse::default();
        sim.run(
            &vm,
            &MtuInput {
                times: &times,
                length: &drive.length,
                speed: &drive.speed,
                neural,
            },
            &mut out,
        )
        .map_err(|e| model_error(name, e))?;
        force.copy_from_slice(&out.tendon_force);
        Ok(())
    }
}

/// The setup's muscle model: the Virtual Muscle with its `[muscle_model]` section (defaults
/// when the section is absent).
pub fn virtual_muscle_model(setup: &EmgSetup) -> Result<Box<dyn ForceModel>, EmgError> {
    let file = setup.path.display().to_string();
    let section: MuscleModelSection = match &setup.muscle_model {
        Some(t) => toml::Value::Table(t.clone())
            .try_into()
            .map_err(|e: toml::de::Error| {
                EmgError::setting(&file, "muscle_model", "(section)", e.message().to_string())
            })?,
        None => MuscleModelSection::default(),
    };
    let settings = validate(&setup.path, &section)
        .map_err(|e| EmgError::setting(&file, "muscle_model", "(section)", e.to_string()))?;
    Ok(Box::new(VirtualMuscleModel {
        settings,
        simulation: SimulationSettings::default(),
    }))
}
