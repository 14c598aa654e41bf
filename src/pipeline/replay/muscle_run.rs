//! The muscle-driven replay of a setup: Virtual Muscles built to match the recruitment's
//! `strength = "virtual-muscle"` (rigid tendon at the tendon slack length, constant pennation,
//! one fibre pool, no effective-length state, the recruitment's passive element: none unless
//! `[recruitment] passive` gives one), fed by the inverted feedforward
//! ([`InvertedDrive`]) along continuous recruitment or along the forces recruited at N samples,
//! with optional reflex loops.

use super::drive_table::{DRIVE_TABLE_STEP, DriveTable, TabulatedDrive};
use super::muscle_drive::InvertedDrive;
use super::*;
use crate::feedback::{FeedbackSection, FeedbackSettings, MuscleStates};
use crate::muscle::strength::PassiveElastic;
use crate::muscle::virtual_muscle::{ActivationOptions, Pennation, Tendon, VirtualMuscle};
use crate::replay::muscle_driven::{
    MuscleDrive, MuscleFeedback, MuscleIntegrator, MuscleReplay, MuscleReplayResult,
    MuscleReplaySettings,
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
    /// Tabulate the feedforward on a grid of this step (s) and interpolate it
    /// ([`DriveTable`]) instead of inverting it at every evaluation (default `None`: exact at
    /// the integrator's times).
    pub tabulate: Option<f64>,
}

impl Default for MuscleRunOptions {
    fn default() -> Self {
        Self {
            drive: MuscleDriveMode::Continuous,
            integrator: MuscleIntegrator::default(),
            feedback: None,
            free: None,
            max_steps: MuscleReplaySettings::default().max_steps,
            tabulate: None,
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
    /// With `opts.tabulate`, the feedforward is tabulated first ([`Self::drive_table`]).
    pub fn run(
        &self,
        opts: &MuscleRunOptions,
        sampled: Option<&SampledForces>,
    ) -> Result<MuscleReplayResult, PipelineError> {
        if opts.tabulate.is_some() {
            let table = self.drive_table(opts, sampled)?;
            return self.run_with_table(opts, &table);
        }
        let mut drive = self.inverted_drive(opts, sampled)?;
        self.replay_with(opts, &mut drive)
    }

    /// The feedforward of `opts`' drive tabulated with step `opts.tabulate` (default
    /// [`DRIVE_TABLE_STEP`]) over the window: the same for every run with that drive, whatever
    /// its feedback, so a study computes it once ([`Self::run_with_table`]).
    pub fn drive_table(
        &self,
        opts: &MuscleRunOptions,
        sampled: Option<&SampledForces>,
    ) -> Result<DriveTable, PipelineError> {
        let mut drive = self.inverted_drive(opts, sampled)?;
        let h = opts.tabulate.unwrap_or(DRIVE_TABLE_STEP);
        if !(h.is_finite() && h > 0.0) {
            return Err(input(format!(
                "the drive table's step must be a positive number of seconds, not {h}"
            )));
        }
        DriveTable::tabulate(
            self.ctx.model(),
            self.ctx.reference(),
            &mut drive,
            self.ctx.window(),
            h,
        )
        .map_err(|e| input(e.to_string()))
    }

    /// One muscle-driven replay over the window driven by `table` (from
    /// [`Self::drive_table`]; `opts.drive` and `opts.tabulate` are not read).
    pub fn run_with_table(
        &self,
        opts: &MuscleRunOptions,
        table: &DriveTable,
    ) -> Result<MuscleReplayResult, PipelineError> {
        self.replay_with(opts, &mut TabulatedDrive::new(table))
    }

    /// The inverted feedforward of `opts`' drive.
    fn inverted_drive(
        &self,
        opts: &MuscleRunOptions,
        sampled: Option<&SampledForces>,
    ) -> Result<InvertedDrive<'_>, PipelineError> {
        let source: Box<dyn ForceSource + '_> = match opts.drive {
            MuscleDriveMode::Continuous => Box::new(self.continuous_source()?),
            MuscleDriveMode::Sampled(n) => match sampled {
                Some(s) => Box::new(s.clone()),
                None => Box::new(self.sampled_forces(n)?),
            },
        };
        let model = self.ctx.model();
        Ok(InvertedDrive::new(
            model,
            &self.muscles,
            source,
            self.ctx.reference(),
        ))
    }

    /// The replay of `opts` (integrator, feedback, free coordinates, budget) driven by `drive`.
    fn replay_with(
        &self,
        opts: &MuscleRunOptions,
        drive: &mut dyn MuscleDrive,
    ) -> Result<MuscleReplayResult, PipelineError> {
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
        let (t0, t1) = self.ctx.window();
        replay
            .run(self.ctx.reference(), drive, t0, t1)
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
