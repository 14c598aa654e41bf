//! The muscle-driven replay of a setup: Virtual Muscles built to match the recruitment's
//! `strength = "virtual-muscle"` (rigid tendon at the tendon slack length, constant pennation,
//! one fibre pool, no effective-length state, the recruitment's passive element: none unless
//! `[recruitment] passive` gives one), fed by the inverted feedforward
//! ([`InvertedDrive`]) along continuous recruitment or along the forces recruited at N samples,
//! with optional reflex loops.

use super::muscle_drive::InvertedDrive;
use super::*;
use crate::feedback::{FeedbackSection, FeedbackSettings, MuscleStates};
use crate::muscle::strength::PassiveElastic;
use crate::muscle::virtual_muscle::{ActivationOptions, Pennation, Tendon, VirtualMuscle};
use crate::replay::muscle_driven::{
    MuscleFeedback, MuscleIntegrator, MuscleReplay, MuscleReplayResult, MuscleReplaySettings,
};
use crate::setup::StrengthChoice;

/// Where the feedforward's target forces come from.
#[derive(Clone, Copy, Debug, PartialEq, Eq)]
pub enum MuscleDriveMode {
    /// Continuous recruitment at the integrator's (and the stencil's) times.
    Continuous,
    /// Recruitment at N samples of the window, forces by natural cubic spline (C²).
    Sampled(usize),
}

/// Options of one muscle-driven replay of a setup.
#[derive(Clone, Debug, PartialEq)]
pub struct MuscleRunOptions {
    /// Feedforward (default continuous).
    pub drive: MuscleDriveMode,
    /// Integrator (default Dopri5 rtol 1e-8, atol 1e-10).
    pub integrator: MuscleIntegrator,
    /// Reflex loops (default none).
    pub feedback: Option<FeedbackSettings>,
    /// Free coordinates (default the setup's balanced coordinates).
    pub free: Option<Vec<String>>,
    /// Most integrator steps before the run stops with a step-limit status (default 200 000,
    /// the force-driven replay's).
    pub max_steps: usize,
}

impl Default for MuscleRunOptions {
    fn default() -> Self {
        Self {
            drive: MuscleDriveMode::Continuous,
            integrator: MuscleIntegrator::default(),
            feedback: None,
            free: None,
            max_steps: MuscleReplaySettings::default().max_steps,
        }
    }
}

/// The setup prepared for muscle-driven replays (resolved once, replayed many times).
pub struct MuscleContext {
    ctx: Context,
    muscles: Vec<VirtualMuscle>,
    recruiter: Option<Recruiter>,
}

impl MuscleContext {
    /// Resolves `setup` (which must use `strength = "virtual-muscle"`) and builds its muscles.
    pub fn new(setup: &Setup, free: Option<&[String]>) -> Result<Self, PipelineError> {
        if setup.strength != StrengthChoice::VirtualMuscle {
            return Err(input(format!(
                "{}: the muscle-driven replay inverts the recruitment's Virtual Muscle strength: set [recruitment] strength = \"virtual-muscle\"",
                setup.path.display()
            )));
        }
        let ctx = context(setup, free)?;
        let model = ctx.model();
        let mut mm = setup.muscle_model.clone();
        mm.tendon = Tendon::Rigid;
        mm.l0t_factor = 1.0;
        mm.options = ActivationOptions {
            effective_length: false,
            sag: false,
            yield_: false,
        };
        if mm.pools.len() != 1 {
            return Err(input(format!(
                "{}: [muscle_model] pools: the muscle-driven replay's inverse needs one fibre pool per muscle (give `fibres`)",
                setup.path.display()
            )));
        }
        let muscles = (0..model.muscles.len())
            .map(|m| {
                mm.build(model, m)
                    .map(|vm| {
                        vm.with_pennation(Pennation::ConstantAngle)
                            .with_passive(setup.passive.map(PassiveElastic::seed))
                    })
                    .map_err(|e| input(format!("{}: [muscle_model] {e}", setup.path.display())))
            })
            .collect::<Result<Vec<_>, _>>()?;
        Ok(Self {
            ctx,
            muscles,
            recruiter: None,
        })
    }

    /// The model.
    pub fn model(&self) -> &Model {
        self.ctx.model()
    }

    /// The replay window, s.
    pub fn window(&self) -> (f64, f64) {
        self.ctx.window()
    }

    /// The free coordinates.
    pub fn free_names(&self) -> &[String] {
        &self.ctx.free_names
    }

    /// The Virtual Muscles, model order.
    pub fn muscles(&self) -> &[VirtualMuscle] {
        &self.muscles
    }

    /// Validates a `[feedback]` table against the model (every muscle has a fibre length and a
    /// tendon force here).
    pub fn feedback(&self, section: &FeedbackSection) -> Result<FeedbackSettings, PipelineError> {
        let states = vec![
            MuscleStates {
                fibre_length: true,
                tendon_force: true,
            };
            self.model().muscles.len()
        ];
        section
            .validate(self.model(), &states)
            .map_err(|e| input(format!("[feedback] {e}")))
    }

    /// Builds the recruiter of continuous recruitment (once), which
    /// [`MuscleDriveMode::Continuous`] runs need.
    pub fn prepare_continuous(&mut self) -> Result<(), PipelineError> {
        if self.recruiter.is_none() {
            let r = continuous_recruiter(&self.ctx, self.ctx.resolved.setup.criterion)
                .map_err(|e| input(e.to_string()))?;
            self.recruiter = Some(r);
        }
        Ok(())
    }

    fn continuous_source(&self) -> Result<ContinuousRecruitment<'_>, PipelineError> {
        let r = self.recruiter.as_ref().ok_or_else(|| {
            input("continuous recruitment: call MuscleContext::prepare_continuous first".into())
        })?;
        ContinuousRecruitment::new(&self.ctx, r).map_err(|e| input(e.to_string()))
    }

    /// The forces recruited at `n` samples, cubic spline.
    pub fn sampled_forces(&self, n: usize) -> Result<SampledForces, PipelineError> {
        let criterion = self.ctx.resolved.setup.criterion;
        recruit_sampled(&self.ctx, n, Derivatives::Spline, criterion)
            .and_then(|r| r.forces(self.ctx.model()))
            .map(|s| s.with_interpolation(Interpolation::Cubic))
            .map_err(|e| input(e.to_string()))
    }

    /// One muscle-driven replay over the window; `sampled` gives the forces of a
    /// [`MuscleDriveMode::Sampled`] drive (else they are recruited here).
    pub fn run(
        &self,
        opts: &MuscleRunOptions,
        sampled: Option<&SampledForces>,
    ) -> Result<MuscleReplayResult, PipelineError> {
        let source: Box<dyn ForceSource + '_> = match opts.drive {
            MuscleDriveMode::Continuous => Box::new(self.continuous_source()?),
            MuscleDriveMode::Sampled(n) => match sampled {
                Some(s) => Box::new(s.clone()),
                None => Box::new(self.sampled_forces(n)?),
            },
        };
        let feedback = opts
            .feedback
            .clone()
            .map(MuscleFeedback::new)
            .transpose()
            .map_err(|e| input(format!("[feedback] {e}")))?;
        let settings = MuscleReplaySettings {
            free: FreeCoordinates::Named(self.ctx.free_names.clone()),
            integrator: opts.integrator,
            max_steps: opts.max_steps,
            ..MuscleReplaySettings::default()
        };
        let model = self.ctx.model();
        let replay = MuscleReplay::new(model, self.muscles.clone(), feedback, settings)
            .map_err(|e| input(e.to_string()))?;
        let mut drive = InvertedDrive::new(model, &self.muscles, source, self.ctx.reference());
        let (t0, t1) = self.ctx.window();
        replay
            .run(self.ctx.reference(), &mut drive, t0, t1)
            .map_err(|e| input(e.to_string()))
    }

    /// The force-driven replay of continuous recruitment over the window (open loop), the
    /// muscle-driven replay's reference.
    pub fn force_replay_continuous(
        &mut self,
        rtol: f64,
        atol: f64,
    ) -> Result<ReplayResult, PipelineError> {
        self.prepare_continuous()?;
        let mut source = self.continuous_source()?;
        let ctx = &self.ctx;
        let settings = ReplaySettings {
            free: FreeCoordinates::Named(ctx.free_names.clone()),
            integrator: ReplayIntegrator::Dopri5 { rtol, atol },
            ..ReplaySettings::default()
        };
        let replay = Replay::new(ctx.model(), settings).map_err(|e| input(e.to_string()))?;
        let (t0, t1) = ctx.window();
        replay
            .run(ctx.reference(), &mut source, t0, t1)
            .map_err(|e| input(e.to_string()))
    }
}
