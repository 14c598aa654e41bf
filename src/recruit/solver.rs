//! Per-frame solution of the recruitment: the [`Recruiter`] (immutable, per trial) and its
//! [`RecruitWorkspace`] (one per thread), results and statuses.

use std::time::Instant;

use clarabel::solver::SolverStatus;

use super::blocks::{self, Block, BlockSplit};
use super::criterion::Criterion;
use super::error::{RecruitError, Result};
use super::minmax_lp::{StrictOutcome, solve_strict};
use super::minmax_revised;
use super::minmax_simplex::LexOutcome;
use super::newton::{self, Smooth};
use super::problem::{Frame, RecruitProblem, UnknownKind};
use super::program::{Form, Program, SolveOutcome};
use super::settings::{OverloadFallback, RecruitSettings};

/// How a frame (or block) was solved, from most to least exact.
#[derive(Debug, Clone, Copy, PartialEq, Eq, PartialOrd, Ord, Hash)]
pub enum SolveStatus {
    /// Closed form: a block with a single unknown (or no block at all).
    ClosedForm,
    /// Active-set shortcut, certified optimal by the KKT conditions.
    FastPath,
    /// Clarabel `Solved`.
    Solved,
    /// Clarabel `AlmostSolved` (reduced tolerances met).
    AlmostSolved,
}

impl SolveStatus {
    fn from_clarabel(s: SolverStatus) -> Self {
        if s == SolverStatus::AlmostSolved {
            SolveStatus::AlmostSolved
        } else {
            SolveStatus::Solved
        }
    }
}

/// The recruitment result of one frame.
#[derive(Debug, Clone, PartialEq)]
pub struct FrameSolution {
    /// Frame index in the trial.
    pub frame: usize,
    /// Frame time (s).
    pub time: f64,
    /// Unknowns `x_i = N_i a_i` (N or N·m), one per problem unknown.
    pub forces: Vec<f64>,
    /// Activities `a_i`.
    pub activities: Vec<f64>,
    /// Largest `|a_i|` over the muscles (over all unknowns if there are no muscles).
    pub max_activity: f64,
    /// True when the upper bound made the frame (or one of its blocks) infeasible and it was
    /// solved by min/max strict without upper bounds; activities may then exceed 1.
    pub overloaded: bool,
    /// True when every block's activities were checked against optimality conditions
    /// recomputed from the data (closed forms; the certified shortcuts; Clarabel answers of the
    /// smooth criteria after a converged Newton polish, KKT to ~1e-12). False when at least one
    /// block carries Clarabel's answer at its own tolerance (the linear and min/max criteria
    /// on the Clarabel path, or a polish that did not converge).
    pub certified: bool,
    /// The criterion's objective at `activities` (the maximum for min/max criteria).
    pub objective: f64,
    /// The least exact status among the frame's blocks.
    pub status: SolveStatus,
    /// Interior-point iterations summed over all conic solves of the frame.
    pub iterations: u32,
    /// Equilibrium residual `‖C x − τ‖∞` over the included coordinates.
    pub residual: f64,
    /// Wall time of the frame's solve (s).
    pub solve_time: f64,
}

impl FrameSolution {
    /// An empty solution, to be filled by [`Recruiter::solve_frame_into`].
    pub fn empty() -> Self {
        FrameSolution {
            frame: 0,
            time: f64::NAN,
            forces: Vec::new(),
            activities: Vec::new(),
            max_activity: f64::NAN,
            overloaded: false,
            certified: false,
            objective: f64::NAN,
            status: SolveStatus::ClosedForm,
            iterations: 0,
            residual: f64::NAN,
            solve_time: 0.0,
        }
    }
}

/// Status, iteration count and certification accumulated over a frame's blocks.
struct Acc {
    status: SolveStatus,
    iterations: u32,
    certified: bool,
}

impl Acc {
    /// Takes a block's Clarabel min/max strict-step solution `local` (in block order) into the
    /// frame's activities `a`, adding its iterations and status; a Clarabel solution is not
    /// certified.
    fn take_strict(
        &mut self,
        block: &Block,
        local: &[f64],
        iterations: u32,
        status: SolverStatus,
        a: &mut [f64],
    ) {
        self.iterations += iterations;
        self.status = self.status.max(SolveStatus::from_clarabel(status));
        self.certified = false;
        block.scatter(local, a);
    }
}

/// A block's solver of record. The Clarabel programs are built from the template frame on the
/// block's first frame that the shortcuts do not certify (never, on most trials), so that a
/// workspace is cheap to create; they are the same whenever they are built.
enum Primary {
    /// Block of one unknown: closed form.
    Single,
    Conic(Option<Program>),
    Strict(Option<Program>),
}

struct BlockWorkspace {
    primary: Primary,
    /// Min/max strict without upper bounds, built on the first overloaded frame.
    fallback: Option<Program>,
    /// Newton buffers and warm start (previous frame of this chunk).
    scratch: newton::Scratch,
    /// Simplex buffers of the min/max strict shortcut (revised simplex and its tableau
    /// fallback).
    lex: minmax_revised::LexScratch,
}

/// Per-thread solver state: one Clarabel problem per block (built once, updated per frame).
pub struct RecruitWorkspace {
    blocks: Vec<BlockWorkspace>,
    activities: Vec<f64>,
}

impl RecruitWorkspace {
    /// Forgets the fast path's previous-frame guesses and the min/max simplex's previous basis
    /// (called at each chunk start so results do not depend on which frames a thread solved
    /// before).
    pub fn reset_guesses(&mut self) {
        for b in &mut self.blocks {
            b.scratch.reset();
            b.lex.reset_warm();
        }
    }
}

/// The immutable solver of one trial: problem, settings, block split and the template frame
/// that fixes Clarabel's equilibration.
#[derive(Debug, Clone)]
pub struct Recruiter {
    problem: RecruitProblem,
    settings: RecruitSettings,
    split: BlockSplit,
    /// Block of each coordinate (`usize::MAX`: none).
    coord_block: Vec<usize>,
    template: Frame,
}

impl Recruiter {
    /// Validates the settings and the problem (every included coordinate actuated) and splits
    /// the blocks. `template` is any representative frame (e.g. the first of the trial); it is
    /// used only for the solver's scaling, identically in every workspace.
    pub fn new(
        problem: RecruitProblem,
        settings: RecruitSettings,
        template: &Frame,
    ) -> Result<Self> {
        settings.validate()?;
        problem.check_actuated()?;
        problem.check_frame(0, template)?;
        let split = if settings.block_splitting && settings.criterion.is_separable() {
            blocks::split_blocks(&problem)
        } else {
            blocks::whole(&problem)
        };
        let mut coord_block = vec![usize::MAX; problem.ncoord()];
        for (bi, b) in split.blocks.iter().enumerate() {
            for &c in &b.coordinates {
                coord_block[c] = bi;
            }
        }
        Ok(Recruiter {
            problem,
            settings,
            split,
            coord_block,
            template: template.clone(),
        })
    }

    /// The problem.
    pub fn problem(&self) -> &RecruitProblem {
        &self.problem
    }

    /// The settings.
    pub fn settings(&self) -> &RecruitSettings {
        &self.settings
    }

    /// The blocks solved separately.
    pub fn blocks(&self) -> &BlockSplit {
        &self.split
    }

    /// A new workspace. The Clarabel problems are built when a block first needs one.
    pub fn workspace(&self) -> Result<RecruitWorkspace> {
        let form = Form::of(&self.settings.criterion);
        let mut blocks = Vec::with_capacity(self.split.blocks.len());
        for b in &self.split.blocks {
            let primary = if b.unknowns.len() == 1 && self.settings.criterion.is_separable() {
                Primary::Single
            } else if form == Form::StrictStep {
                Primary::Strict(None)
            } else {
                Primary::Conic(None)
            };
            blocks.push(BlockWorkspace {
                primary,
                fallback: None,
                scratch: newton::Scratch::default(),
                lex: minmax_revised::LexScratch::default(),
            });
        }
        Ok(RecruitWorkspace {
            blocks,
            activities: vec![0.0; self.problem.nunknown()],
        })
    }

    /// The Clarabel program in `slot`, built from the template frame on first use.
    fn program<'a>(
        &self,
        slot: &'a mut Option<Program>,
        block: &Block,
        form: Form,
        ub: bool,
    ) -> Result<&'a mut Program> {
        if slot.is_none() {
            *slot = Some(Program::build(
                &self.problem,
                block,
                form,
                ub,
                &self.template,
                &self.settings,
            )?);
        }
        slot.as_mut()
            .ok_or_else(|| RecruitError::Solver("program missing".into()))
    }

    /// Solves one frame. `index` is the frame's index in the trial (for messages and results).
    pub fn solve_frame(
        &self,
        ws: &mut RecruitWorkspace,
        index: usize,
        frame: &Frame,
    ) -> Result<FrameSolution> {
        let mut out = FrameSolution::empty();
        self.solve_frame_into(ws, index, frame, &mut out)?;
        Ok(out)
    }

    /// [`Recruiter::solve_frame`] into a reused solution: once the workspace and `out` have
    /// seen a frame of this trial, a frame that the certified shortcuts solve allocates nothing
    /// (the Clarabel path may). On error `out` holds unspecified values.
    pub fn solve_frame_into(
        &self,
        ws: &mut RecruitWorkspace,
        index: usize,
        frame: &Frame,
        out: &mut FrameSolution,
    ) -> Result<()> {
        let start = Instant::now();
        self.problem.check_frame(index, frame)?;
        if ws.blocks.len() != self.split.blocks.len() {
            return Err(RecruitError::DimensionMismatch {
                what: "workspace blocks (use Recruiter::workspace of this recruiter)".into(),
                expected: self.split.blocks.len(),
                got: ws.blocks.len(),
            });
        }
        let unknowns = self.problem.unknowns();
        let ub = self.settings.upper_bound;
        let mut overloaded = false;
        let mut acc = Acc {
            status: SolveStatus::ClosedForm,
            iterations: 0,
            certified: true,
        };
        let a = &mut ws.activities;
        self.idle_activities(ub, a);
        for (bi, (block, bws)) in self.with_workspaces(&mut ws.blocks) {
            let fail = |status, hint| infeasible(index, frame, bi, status, hint);
            let mut infeasible = None;
            let mut failed = None;
            let lex = match bws.primary {
                Primary::Strict(_) if self.settings.fast_path => Some(minmax_revised::solve(
                    &self.problem,
                    block,
                    frame,
                    ub,
                    &mut bws.lex,
                )),
                _ => None,
            };
            match &mut bws.primary {
                Primary::Single => {
                    match single_unknown(&self.problem, block, frame, ub, self.settings.tolerance) {
                        Single::Ok(v) => a[block.unknowns[0]] = v,
                        Single::Over(v) => {
                            a[block.unknowns[0]] = v;
                            overloaded = true;
                        }
                        Single::Infeasible(why) => {
                            return Err(fail(
                                why,
                                "the only unknown of this block cannot balance tau; check C and the bounds",
                            ));
                        }
                    }
                }
                Primary::Conic(slot) => {
                    let smooth = smooth_of(&self.settings.criterion);
                    let mut done = false;
                    // Warm start from the previous frame of the chunk; on a chunk's first frame
                    // a cold start (both deterministic, so results do not depend on threads).
                    if let Some(sm) = smooth
                        && self.settings.fast_path
                        && newton::try_fast(sm, &self.problem, block, frame, ub, &mut bws.scratch)
                    {
                        block.scatter(&bws.scratch.a, a);
                        acc.status = acc.status.max(SolveStatus::FastPath);
                        done = true;
                    }
                    if !done {
                        let p =
                            self.program(slot, block, Form::of(&self.settings.criterion), ub)?;
                        p.load(frame);
                        match p.solve()? {
                            SolveOutcome::Ok(st) => {
                                acc.iterations += p.iterations();
                                acc.status = acc.status.max(SolveStatus::from_clarabel(st));
                                let nb = block.unknowns.len();
                                let polished = smooth.is_some_and(|sm| {
                                    newton::polish(
                                        sm,
                                        &self.problem,
                                        block,
                                        frame,
                                        ub,
                                        &p.x()[..nb],
                                        &mut bws.scratch,
                                    )
                                });
                                for (k, &j) in block.unknowns.iter().enumerate() {
                                    a[j] = if polished { bws.scratch.a[k] } else { p.x()[k] };
                                }
                                acc.certified &= polished;
                                if !polished {
                                    bws.scratch.reset();
                                }
                            }
                            SolveOutcome::Infeasible(st) => {
                                acc.iterations += p.iterations();
                                bws.scratch.reset();
                                infeasible = Some(st);
                            }
                            SolveOutcome::Failed(st) => {
                                acc.iterations += p.iterations();
                                bws.scratch.reset();
                                failed = Some(st);
                            }
                        }
                    }
                }
                Primary::Strict(_) if matches!(lex, Some(LexOutcome::Certified { .. })) => {
                    block.scatter(&bws.lex.a, a);
                    acc.status = acc.status.max(SolveStatus::FastPath);
                }
                Primary::Strict(_) if lex == Some(LexOutcome::InfeasibleCertified) => {
                    acc.status = acc.status.max(SolveStatus::FastPath);
                    infeasible = Some(SolverStatus::PrimalInfeasible);
                }
                Primary::Strict(slot) => {
                    let p = self.program(slot, block, Form::StrictStep, ub)?;
                    p.load(frame);
                    match solve_strict(p, self.settings.determined_test)? {
                        StrictOutcome::Ok {
                            a: loc,
                            iterations: it,
                            status: st,
                            ..
                        } => acc.take_strict(block, &loc, it, st, a),
                        StrictOutcome::Infeasible(st) => infeasible = Some(st),
                        StrictOutcome::Failed(st) => {
                            return Err(fail(
                                format!("{st:?}"),
                                "min/max strict step failed; try a larger tolerance",
                            ));
                        }
                    }
                }
            }
            if let Some(st) = failed {
                // Clarabel can report a nearly infeasible bounded problem as, e.g.,
                // InsufficientProgress rather than PrimalInfeasible. When every unknown of the
                // block is a non-negative bounded activity, the bound is provably infeasible
                // if the block's unbounded min/max optimum exceeds the largest upper bound
                // (every point then has some activity above its bound): that is an overload.
                let provable = ub
                    && block
                        .unknowns
                        .iter()
                        .all(|&j| unknowns[j].upper.is_finite() && unknowns[j].lower >= 0.0);
                let hint =
                    "try a larger max_iterations or tolerance, or check tau and C for outliers";
                if !provable {
                    return Err(fail(format!("{st:?}"), hint));
                }
                self.overload_block(bi, block, bws, frame, index, a, &mut acc)?;
                let hi = block
                    .unknowns
                    .iter()
                    .map(|&j| unknowns[j].upper)
                    .fold(f64::NEG_INFINITY, f64::max);
                let beta = block.unknowns.iter().map(|&j| a[j]).fold(0.0, f64::max);
                if beta <= hi * (1.0 + 1e-6) {
                    return Err(fail(format!("{st:?}"), hint));
                }
                overloaded = true;
                acc.certified = false;
            }
            if let Some(st) = infeasible {
                let bounded = block
                    .unknowns
                    .iter()
                    .any(|&j| unknowns[j].upper.is_finite());
                if !(ub && bounded) {
                    return Err(fail(
                        format!("{st:?}"),
                        "tau cannot be balanced within the lower bounds; add reserve actuators or check the lower bounds",
                    ));
                }
                // Overload: min/max strict without upper bounds for this block (and, with
                // `OverloadFallback::PerFrame`, for every block below).
                overloaded = true;
                self.overload_block(bi, block, bws, frame, index, a, &mut acc)?;
            }
        }
        if overloaded && self.settings.overload == OverloadFallback::PerFrame {
            self.idle_activities(false, a);
            for (bi, (block, bws)) in self.with_workspaces(&mut ws.blocks) {
                self.overload_block(bi, block, bws, frame, index, a, &mut acc)?;
            }
        }
        let (status, iterations, certified) = (acc.status, acc.iterations, acc.certified);
        self.finish(
            index,
            frame,
            overloaded,
            certified,
            status,
            iterations,
            &ws.activities,
            start,
            out,
        );
        Ok(())
    }

    /// The blocks with their workspaces, numbered.
    fn with_workspaces<'a>(
        &'a self,
        ws: &'a mut [BlockWorkspace],
    ) -> impl Iterator<Item = (usize, (&'a Block, &'a mut BlockWorkspace))> + 'a {
        self.split.blocks.iter().zip(ws.iter_mut()).enumerate()
    }

    /// The activities of the idle unknowns (acting on no included coordinate): the
    /// bound-clamped zero, the optimum of every separable criterion (upper bounds when `ub`).
    fn idle_activities(&self, ub: bool, a: &mut [f64]) {
        for &j in &self.split.idle {
            let u = &self.problem.unknowns()[j];
            let hi = if ub { u.upper } else { f64::INFINITY };
            a[j] = 0.0_f64.clamp(u.lower, hi);
        }
    }

    /// Min/max strict without upper bounds for one block (the overload fallback): the
    /// certified simplex shortcut when enabled, else Clarabel's LP sequence.
    #[allow(clippy::too_many_arguments)]
    fn overload_block(
        &self,
        bi: usize,
        block: &Block,
        bws: &mut BlockWorkspace,
        frame: &Frame,
        index: usize,
        a: &mut [f64],
        acc: &mut Acc,
    ) -> Result<()> {
        let fail = |status, hint| infeasible(index, frame, bi, status, hint);
        if let Primary::Single = bws.primary {
            return match single_unknown(&self.problem, block, frame, false, self.settings.tolerance)
            {
                Single::Ok(v) | Single::Over(v) => {
                    a[block.unknowns[0]] = v;
                    Ok(())
                }
                Single::Infeasible(why) => Err(fail(
                    why,
                    "the only unknown of this block cannot balance tau; check C and the bounds",
                )),
            };
        }
        if self.settings.fast_path
            && matches!(
                minmax_revised::solve(&self.problem, block, frame, false, &mut bws.lex),
                LexOutcome::Certified { .. }
            )
        {
            acc.status = acc.status.max(SolveStatus::FastPath);
            block.scatter(&bws.lex.a, a);
            return Ok(());
        }
        let fb = self.program(&mut bws.fallback, block, Form::StrictStep, false)?;
        fb.load(frame);
        match solve_strict(fb, self.settings.determined_test)? {
            StrictOutcome::Ok {
                a: loc,
                iterations: it,
                status: st,
                ..
            } => {
                acc.take_strict(block, &loc, it, st, a);
                Ok(())
            }
            StrictOutcome::Infeasible(st) | StrictOutcome::Failed(st) => Err(fail(
                format!(
                    "overloaded, and the min/max fallback failed: {}",
                    super::names::status_in_words(&format!("{st:?}"))
                ),
                "tau cannot be balanced even without upper bounds; add reserve actuators or check the lower bounds",
            )),
        }
    }

    #[allow(clippy::too_many_arguments)]
    fn finish(
        &self,
        index: usize,
        frame: &Frame,
        overloaded: bool,
        certified: bool,
        status: SolveStatus,
        iterations: u32,
        a: &[f64],
        start: Instant,
        out: &mut FrameSolution,
    ) {
        let unknowns = self.problem.unknowns();
        out.forces.clear();
        out.forces
            .extend(a.iter().zip(unknowns).map(|(a, u)| a * u.strength));
        let forces = &out.forces;
        let any_muscle = unknowns.iter().any(|u| u.kind == UnknownKind::Muscle);
        let max_activity = a
            .iter()
            .zip(unknowns)
            .filter(|(_, u)| !any_muscle || u.kind == UnknownKind::Muscle)
            .fold(0.0_f64, |m, (a, _)| m.max(a.abs()));
        let mut residual = 0.0_f64;
        for c in 0..self.problem.ncoord() {
            if self.problem.is_excluded(c) {
                continue;
            }
            let mut r = -frame.tau[c];
            for &j in self.rows_unknowns(c) {
                r += frame.c[(c, j)] * forces[j];
            }
            residual = residual.max(r.abs());
        }
        out.frame = index;
        out.time = frame.time;
        out.objective = self.settings.criterion.objective(a);
        out.activities.clear();
        out.activities.extend_from_slice(a);
        out.max_activity = max_activity;
        out.overloaded = overloaded;
        out.certified = certified;
        out.status = status;
        out.iterations = iterations;
        out.residual = residual;
        out.solve_time = start.elapsed().as_secs_f64();
    }

    /// The unknowns acting on coordinate `c` (those of its block).
    fn rows_unknowns(&self, c: usize) -> &[usize] {
        match self.coord_block[c] {
            usize::MAX => &[],
            b => &self.split.blocks[b].unknowns,
        }
    }

    /// The criterion being solved.
    pub fn criterion(&self) -> Criterion {
        self.settings.criterion
    }
}

/// The error of block `block` of frame `index` that could not be solved.
fn infeasible(
    index: usize,
    frame: &Frame,
    block: usize,
    status: String,
    hint: &'static str,
) -> RecruitError {
    RecruitError::Infeasible {
        frame: index,
        time: frame.time,
        block,
        status,
        hint,
    }
}

/// The smooth separable form of a criterion, if it has one.
fn smooth_of(c: &Criterion) -> Option<Smooth> {
    match *c {
        Criterion::Quadratic { linear_weight } => Some(Smooth {
            p: 2.0,
            w: linear_weight,
        }),
        Criterion::Polynomial { power } => Some(Smooth { p: power, w: 0.0 }),
        _ => None,
    }
}

enum Single {
    Ok(f64),
    Over(f64),
    Infeasible(String),
}

/// A block with one unknown: least squares over its coordinates, which must be consistent.
fn single_unknown(
    problem: &RecruitProblem,
    block: &Block,
    frame: &Frame,
    ub: bool,
    tol: f64,
) -> Single {
    let j = block.unknowns[0];
    let u = &problem.unknowns()[j];
    let (mut num, mut den, mut tmax) = (0.0, 0.0, 0.0_f64);
    for &c in &block.coordinates {
        let g = frame.c[(c, j)] * u.strength;
        num += g * frame.tau[c];
        den += g * g;
        tmax = tmax.max(frame.tau[c].abs());
    }
    let hi = if ub { u.upper } else { f64::INFINITY };
    let a = if den > 0.0 {
        num / den
    } else {
        0.0_f64.clamp(u.lower, hi)
    };
    let mut res = 0.0_f64;
    for &c in &block.coordinates {
        res = res.max((frame.c[(c, j)] * u.strength * a - frame.tau[c]).abs());
    }
    if res > tol.sqrt() * 1e-2 * tmax.max(1.0) {
        return Single::Infeasible(format!(
            "unknown '{}' alone leaves residual {res:.3e} on its coordinates",
            u.name
        ));
    }
    let slack = 1e-12 * a.abs().max(1.0);
    if a < u.lower - slack {
        return Single::Infeasible(format!(
            "unknown '{}' would need activity {a} below its lower bound {}",
            u.name, u.lower
        ));
    }
    if a > hi + slack {
        // Min/max without the upper bound has this single feasible point.
        return Single::Over(a);
    }
    Single::Ok(a)
}
