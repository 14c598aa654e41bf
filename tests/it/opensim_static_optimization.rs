//! Muscle recruitment against OpenSim 4.6 Static Optimization on Gait10dof18musc `subject01.osim`
//! walking (the oracle and its provenance: `data/reference/opensim_so/README.md`).
//!
//! OpenSim SO with `use_muscle_physiology = false` and `activation_exponent = 2` minimises
//! `Σ a_i²` over every actuator of the model (18 muscles, 3 residuals, 7 reserves), where a
//! muscle's force is `a·F0` along its path and an actuator's is `a·optimal_force`, with
//! `min_control ≤ a ≤ max_control`, subject to the model's accelerations equalling the target
//! ones. With the same `q, u, udot` that is the equilibrium `[R | A] x = τ` solved here by
//! `Criterion::Quadratic { linear_weight: 0 }` with strengths F0 and optimal forces.
//!
//! Criterion (issue "Muscle recruitment"): per muscle, the RMS difference over the trial is
//! below 1 % of that muscle's peak SO force.

use crate::common::opensim_oracles::{
    column, gait10dof_with_reserves as model_with_reserves, table,
};
use nalgebra::{DMatrix, DVector};
use recruit::dynamics::{ExternalLoad, Workspace, forward_kinematics, rnea};
use recruit::io::read_external_loads;
use recruit::model::Model;
use recruit::motion::Table;
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry};
use recruit::recruit::{
    Criterion, Frame, RecruitProblem, RecruitSettings, Recruiter, Unknown, UnknownKind, solve_trial,
};
use recruit::spatial::Vec3;
use recruit::trial::actuator_columns;
use std::path::{Path, PathBuf};
use std::time::Instant;

/// The oracle folder inside the repository.
fn oracle_dir() -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("data/reference/opensim_so")
}

/// Per-frame kinematics: `q[k]`, `u[k]`, `udot[k]` from a `<coord>_q/_u/_udot` table.
struct Kinematics {
    time: Vec<f64>,
    q: Vec<Vec<f64>>,
    u: Vec<Vec<f64>>,
    udot: Vec<Vec<f64>>,
}

fn kinematics(model: &Model, t: &Table) -> Kinematics {
    let names = model.coordinate_names();
    let pick = |suffix: &str| -> Vec<Vec<f64>> {
        let cols: Vec<&[f64]> = names
            .iter()
            .map(|n| column(t, &format!("{n}{suffix}")))
            .collect();
        (0..t.rows())
            .map(|k| cols.iter().map(|c| c[k]).collect())
            .collect()
    };
    Kinematics {
        time: t.time.clone(),
        q: pick("_q"),
        u: pick("_u"),
        udot: pick("_udot"),
    }
}

/// `C = [R | A]` (coordinates × (muscles + actuators)) and τ from RNEA with the ground reaction
/// loads, per frame.
fn frames(data: &Path, model: &Model, kin: &Kinematics) -> Vec<Frame> {
    let loads = read_external_loads(
        data.join("opensim/gait10dof18musc/subject01_walk_grf.xml"),
        model,
    )
    .unwrap();
    let (nv, nm, na) = (model.nv(), model.muscles.len(), model.actuators.len());
    let mut ws = Workspace::new(model);
    let mut pw = PathWorkspace::new(model);
    let mut geo = MuscleGeometry::new(model);
    let mut a = DMatrix::zeros(nv, na);
    let zero = ExternalLoad {
        body: 0,
        force: Vec3::zeros(),
        point: Vec3::zeros(),
        torque: Vec3::zeros(),
    };
    let mut ext = vec![zero; loads.len()];
    (0..kin.time.len())
        .map(|k| {
            let (q, u, udot) = (&kin.q[k], &kin.u[k], &kin.udot[k]);
            forward_kinematics(model, &mut ws, q, u, udot);
            muscle_geometry(model, &ws, q, u, &mut pw, &mut geo);
            actuator_columns(model, &ws, &mut a);
            loads.evaluate(kin.time[k], &ws, &mut ext);
            let mut c = DMatrix::zeros(nv, nm + na);
            c.columns_mut(0, nm).copy_from(&geo.moment_arms);
            c.columns_mut(nm, na).copy_from(&a);
            rnea(model, &mut ws, q, u, udot, &ext);
            Frame {
                time: kin.time[k],
                c,
                tau: ws.tau.rows(0, nv).into_owned(),
            }
        })
        .collect()
}

/// The unknowns as OpenSim SO sees them: muscles with strength F0 and the model's
/// `min_control..max_control` (Millard: 0.01..1), actuators with their optimal force and
/// `min_control..max_control` (the reserve file: -inf..inf).
fn unknowns(model: &Model) -> Vec<Unknown> {
    let muscles = model.muscles.iter().map(|m| {
        Unknown::muscle(&m.name, m.max_isometric_force).with_bounds(m.min_control, m.max_control)
    });
    let actuators = model.actuators.iter().map(|a| {
        Unknown::actuator(&a.name, a.optimal_force).with_bounds(a.min_control, a.max_control)
    });
    muscles.chain(actuators).collect()
}

/// OpenSim's results reordered to our unknowns: `forces[j][k]`, `activations[j][k]`.
struct Oracle {
    forces: Vec<Vec<f64>>,
    activations: Vec<Vec<f64>>,
}

fn oracle(unknowns: &[Unknown], time: &[f64]) -> Oracle {
    let dir = oracle_dir();
    let act = table(&dir.join("subject01_walk_SO_StaticOptimization_activation.sto"));
    let force = table(&dir.join("subject01_walk_SO_StaticOptimization_force.sto"));
    for t in [&act, &force] {
        assert_eq!(t.rows(), time.len(), "{}: frame count", t.source);
        for (a, b) in t.time.iter().zip(time) {
            assert!((a - b).abs() < 1e-9, "{}: time {a} vs {b}", t.source);
        }
    }
    let pick = |t: &Table| -> Vec<Vec<f64>> {
        unknowns
            .iter()
            .map(|u| column(t, &u.name).to_vec())
            .collect()
    };
    Oracle {
        forces: pick(&force),
        activations: pick(&act),
    }
}

fn rms(a: &[f64], b: &[f64]) -> f64 {
    (a.iter().zip(b).map(|(x, y)| (x - y).powi(2)).sum::<f64>() / a.len() as f64).sqrt()
}

fn peak(a: &[f64]) -> f64 {
    a.iter().fold(0.0f64, |m, v| m.max(v.abs()))
}

/// Everything the tests share: the model, SO's kinematics, the frames, unknowns and oracle.
struct Setup {
    frames: Vec<Frame>,
    unknowns: Vec<Unknown>,
    coordinates: Vec<String>,
    oracle: Oracle,
}

fn setup(data: &Path) -> Setup {
    let model = model_with_reserves(data);
    let kin = kinematics(&model, &table(&oracle_dir().join("so_kinematics.csv")));
    assert_eq!(kin.time.len(), 151, "SO runs over all 151 IK frames");
    let frames = frames(data, &model, &kin);
    let unknowns = unknowns(&model);
    let oracle = oracle(&unknowns, &kin.time);
    Setup {
        frames,
        unknowns,
        coordinates: model
            .coordinate_names()
            .iter()
            .map(|s| s.to_string())
            .collect(),
        oracle,
    }
}

/// Largest |C x − τ| over coordinates and frames for forces `x[j][k]`, and where.
fn worst_equilibrium(frames: &[Frame], x: &[Vec<f64>]) -> (f64, usize, usize) {
    let mut worst = (0.0f64, 0, 0);
    for (k, f) in frames.iter().enumerate() {
        let xk = DVector::from_iterator(x.len(), x.iter().map(|col| col[k]));
        let r = &f.c * xk - &f.tau;
        for (c, v) in r.iter().enumerate() {
            if v.abs() > worst.0 {
                worst = (v.abs(), c, k);
            }
        }
    }
    worst
}

#[test]
fn so_kinematics_are_the_inverse_dynamics_tools_q_u_and_the_speed_splines_udot() {
    let data = require_data!();
    let model = model_with_reserves(&data);
    let so = kinematics(&model, &table(&oracle_dir().join("so_kinematics.csv")));
    let id = kinematics(
        &model,
        &table(&data.join("opensim/gait10dof18musc/reference/id_kinematics_filtered.csv")),
    );
    assert_eq!(so.time.len(), id.time.len());
    let (mut dt, mut dq, mut du, mut dudot) = (0.0f64, 0.0f64, 0.0f64, 0.0f64);
    for k in 0..so.time.len() {
        dt = dt.max((so.time[k] - id.time[k]).abs());
        for c in 0..model.nv() {
            dq = dq.max((so.q[k][c] - id.q[k][c]).abs());
            du = du.max((so.u[k][c] - id.u[k][c]).abs());
            dudot = dudot.max((so.udot[k][c] - id.udot[k][c]).abs());
        }
    }
    eprintln!(
        "SO vs ID tool kinematics: time {dt:.1e} s, q {dq:.1e}, u {du:.1e}, udot {dudot:.3e} (rad, m, s)"
    );
    // Same filter and the same quintic GCV spline of q: q and u agree to the files' rounding.
    assert!(dt < 1e-12 && dq < 1e-8 && du < 1e-8, "{dt} {dq} {du}");
    // SO's target udot differentiates a spline of the sampled u instead of taking the second
    // derivative of the spline of q: close but not equal (the README gives the figures).
    assert!(dudot > 1e-4 && dudot < 0.05, "udot difference {dudot}");
}

#[test]
fn so_forces_balance_our_inverse_dynamics_with_sos_udot_and_not_with_the_id_tools() {
    // An independent check of which kinematics SO used: OpenSim's own forces must satisfy our
    // equilibrium (our RNEA, moment arms and actuator columns) with the udot recorded for SO
    // far better than with the ID tool's udot.
    let data = require_data!();
    let s = setup(&data);
    let (e_so, c, k) = worst_equilibrium(&s.frames, &s.oracle.forces);
    eprintln!(
        "SO forces vs our equilibrium with SO's udot: max |C x − τ| = {e_so:.3e} ({} at t = {:.4})",
        s.coordinates[c], s.frames[k].time
    );
    let model = model_with_reserves(&data);
    let id = kinematics(
        &model,
        &table(&data.join("opensim/gait10dof18musc/reference/id_kinematics_filtered.csv")),
    );
    let id_frames = frames(&data, &model, &id);
    let (e_id, c2, k2) = worst_equilibrium(&id_frames, &s.oracle.forces);
    eprintln!(
        "SO forces vs our equilibrium with the ID tool's udot: {e_id:.3e} ({} at t = {:.4})",
        s.coordinates[c2], id_frames[k2].time
    );
    // SO's constraint violations are ≤ 6e-7 rad/s² (its log); the .sto files keep 12 digits.
    assert!(e_so < 1e-4, "SO's forces leave {e_so} N·m (N) unbalanced");
    assert!(e_id > 10.0 * e_so, "ID udot {e_id} vs SO udot {e_so}");
}

/// Our recruitment of every frame: forces `[j][k]`, the per-frame solutions, and the wall time.
fn recruit_trial(s: &Setup) -> (Vec<Vec<f64>>, Vec<recruit::recruit::FrameSolution>, f64) {
    let problem =
        RecruitProblem::from_frames(s.coordinates.clone(), s.unknowns.clone(), &s.frames).unwrap();
    let settings = RecruitSettings::with_criterion(Criterion::Quadratic { linear_weight: 0.0 });
    let recruiter = Recruiter::new(problem, settings, &s.frames[0]).unwrap();
    // Warm-up (thread pool, allocation) outside the timing.
    let _ = solve_trial(&recruiter, &s.frames[..4]);
    let start = Instant::now();
    let trial = solve_trial(&recruiter, &s.frames);
    let wall = start.elapsed().as_secs_f64();
    let sol = trial.into_result().unwrap();
    let ours = (0..s.unknowns.len())
        .map(|j| sol.iter().map(|f| f.forces[j]).collect())
        .collect();
    (ours, sol, wall)
}

#[test]
fn quadratic_recruitment_matches_opensim_static_optimization() {
    let data = require_data!();
    let s = setup(&data);
    let nm = s
        .unknowns
        .iter()
        .filter(|u| u.kind == UnknownKind::Muscle)
        .count();
    assert_eq!(nm, 18);
    let (ours, sol, wall) = recruit_trial(&s);
    // The rest of the pipeline for the same frames: kinematics, moment arms, actuator columns,
    // external loads and RNEA (the file reading is left out).
    let model = model_with_reserves(&data);
    let kin = kinematics(&model, &table(&oracle_dir().join("so_kinematics.csv")));
    let start = Instant::now();
    let again = frames(&data, &model, &kin);
    let build = start.elapsed().as_secs_f64();
    assert_eq!(again, s.frames);
    eprintln!(
        "building C and τ for {} frames (external loads file read included): {:.2} ms",
        again.len(),
        build * 1e3
    );
    let per_frame: f64 = sol.iter().map(|f| f.solve_time).sum::<f64>() / sol.len() as f64;
    eprintln!(
        "our recruitment: {} frames in {:.2} ms wall ({:.1} µs per frame, single-frame solve time; {} threads)",
        sol.len(),
        wall * 1e3,
        per_frame * 1e6,
        rayon::current_num_threads()
    );
    assert!(
        sol.iter().all(|f| !f.overloaded),
        "no frame is overloaded in SO either"
    );

    let (e_ours, _, _) = worst_equilibrium(&s.frames, &ours);
    assert!(e_ours < 1e-6, "our equilibrium residual {e_ours}");

    // Optimality: SO is feasible to ~1e-7 and stops at IPOPT's tolerance 1e-4, so its Σa² can
    // only be above ours (minus what its constraint violation buys).
    let (mut worst_obj, mut best_obj) = (f64::NEG_INFINITY, f64::INFINITY);
    for (k, f) in sol.iter().enumerate() {
        let so: f64 = s.oracle.activations.iter().map(|a| a[k] * a[k]).sum();
        let rel = (f.objective - so) / so;
        worst_obj = worst_obj.max(rel);
        best_obj = best_obj.min(rel);
    }
    eprintln!("(ours − SO)/SO of Σa² over frames: from {best_obj:.3e} to {worst_obj:.3e}");
    assert!(worst_obj < 1e-6, "ours above SO's objective by {worst_obj}");

    let mut lines = Vec::new();
    let mut failures = Vec::new();
    for (j, u) in s.unknowns.iter().enumerate() {
        let (so, us) = (&s.oracle.forces[j], &ours[j]);
        let (d, p) = (rms(us, so), peak(so));
        let da = rms(
            &us.iter().map(|x| x / u.strength).collect::<Vec<_>>(),
            &s.oracle.activations[j],
        );
        let rel = d / p;
        lines.push(format!(
            "{:<26} RMS {:>9.3e} ({:>7.4} % of peak {:>9.3e}), activation RMS {:.2e}",
            u.name,
            d,
            100.0 * rel,
            p,
            da
        ));
        if u.kind == UnknownKind::Muscle && (rel.is_nan() || rel >= 0.01) {
            failures.push(format!("{} {:.3} %", u.name, 100.0 * rel));
        }
    }
    let text = lines.join("\n");
    eprintln!("ours vs OpenSim 4.6 SO (forces in N or N·m):\n{text}");
    assert!(
        failures.is_empty(),
        "muscles whose RMS difference is not below 1 % of peak: {failures:?}\n{text}"
    );
}

#[test]
fn opensim_moves_towards_our_answer_when_its_tolerance_is_tightened() {
    // The remaining differences are IPOPT's: SO stops at optimizer_convergence_criterion = 1e-4,
    // and an interior-point iterate keeps bound-active muscles above their 0.01 floor (ours sit
    // on it exactly). The same SO at 3e-5 (the tightest at which nearly every frame converges;
    // the frames where IPOPT reported failure are left out) must be closer to ours, muscle by
    // muscle.
    let data = require_data!();
    let s = setup(&data);
    let (ours, _, _) = recruit_trial(&s);
    let dir = oracle_dir();
    let tight = table(&dir.join("subject01_walk_SO_tol3e-5_StaticOptimization_activation.sto"));
    let failed = table(&dir.join("so_tol3e-5_failed_frames.csv"));
    assert_eq!(tight.rows(), s.frames.len());
    let keep: Vec<usize> = (0..tight.rows())
        .filter(|&k| !failed.time.iter().any(|t| (t - tight.time[k]).abs() < 1e-9))
        .collect();
    assert_eq!(keep.len(), s.frames.len() - failed.rows());
    let mut lines = Vec::new();
    let mut worse = Vec::new();
    for (j, u) in s.unknowns.iter().enumerate() {
        if u.kind != UnknownKind::Muscle {
            continue;
        }
        let p = peak(&s.oracle.forces[j]);
        let pick = |v: &dyn Fn(usize) -> f64| keep.iter().map(|&k| v(k)).collect::<Vec<f64>>();
        let us = pick(&|k| ours[j][k]);
        let default = pick(&|k| s.oracle.forces[j][k]);
        let tol = pick(&|k| column(&tight, &u.name)[k] * u.strength);
        let (d_default, d_tight) = (rms(&us, &default) / p, rms(&us, &tol) / p);
        lines.push(format!(
            "{:<14} ours − SO(1e-4) {:.4} %, ours − SO(3e-5) {:.4} % of peak",
            u.name,
            100.0 * d_default,
            100.0 * d_tight
        ));
        if d_tight.is_nan() || d_tight >= d_default {
            worse.push(u.name.clone());
        }
    }
    let text = lines.join("\n");
    eprintln!("{text}");
    assert!(worse.is_empty(), "not closer at 3e-5: {worse:?}\n{text}");
}
