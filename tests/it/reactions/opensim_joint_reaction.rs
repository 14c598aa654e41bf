//! Joint reactions against OpenSim 4.6's JointReaction analysis (AnalyzeTool) on Gait10dof18musc
//! `subject01.osim` walking, from the forces of the Static Optimization oracle (the oracle and
//! its provenance: `data/reference/opensim_jr/README.md`).
//!
//! OpenSim applies the forces file's 18 muscle tensions along their paths and its 10 actuator
//! outputs as overridden actuations, realizes the accelerations by forward dynamics and reports
//! Simbody's mobilizer reaction of hip_r, knee_r and ankle_r, on the child or the parent body,
//! at that body's joint frame origin, expressed in a body frame or ground. recruit computes the
//! same from the same forces with `trial::joint_reactions_trial` and
//! `include_actuators = true`; its accelerations are the kinematic ones SO balanced
//! (`so_kinematics.csv`), which differ from OpenSim's forward-dynamics ones by SO's constraint
//! violation (≤ 3.5e-7 rad/s², `jr_udot.csv`).

use crate::common::opensim_oracles::{
    column, gait10dof_with_reserves as model_with_reserves, table,
};
use nalgebra::DMatrix;
use recruit::dynamics::{ExternalLoad, Workspace, forward_kinematics};
use recruit::io::read_external_loads;
use recruit::model::Model;
use recruit::motion::{Kinematics, Table};
use recruit::spatial::Vec3;
use recruit::trial::{
    JointReactions, ReactionBody, ReactionFrame, ReactionSettings, joint_reactions_trial,
    reaction_names,
};
use std::path::{Path, PathBuf};

const JOINTS: [&str; 3] = ["hip_r", "knee_r", "ankle_r"];

fn reference(dir: &str) -> PathBuf {
    PathBuf::from(env!("CARGO_MANIFEST_DIR"))
        .join("data/reference")
        .join(dir)
}

/// q, u from `so_kinematics.csv`, u̇ from the column `<coord><udot_suffix>` of `acc`.
fn kinematics(model: &Model, kin: &Table, acc: &Table, udot_suffix: &str) -> Kinematics {
    let names: Vec<String> = model
        .coordinate_names()
        .iter()
        .map(|s| s.to_string())
        .collect();
    let n = kin.rows();
    assert_eq!(acc.rows(), n);
    let pick = |t: &Table, suffix: &str| {
        DMatrix::from_fn(n, names.len(), |f, c| {
            column(t, &format!("{}{suffix}", names[c]))[f]
        })
    };
    Kinematics {
        time: kin.time.clone(),
        q: pick(kin, "_q"),
        u: pick(kin, "_u"),
        udot: pick(acc, udot_suffix),
        names,
    }
}

/// The trial's ExternalLoads evaluated at every frame.
fn external_loads(data: &Path, model: &Model, kin: &Kinematics) -> Vec<Vec<ExternalLoad>> {
    let loads = read_external_loads(
        data.join("opensim/gait10dof18musc/subject01_walk_grf.xml"),
        model,
    )
    .unwrap();
    let mut ws = Workspace::new(model);
    let zero = ExternalLoad {
        body: 0,
        force: Vec3::zeros(),
        point: Vec3::zeros(),
        torque: Vec3::zeros(),
    };
    (0..kin.frames())
        .map(|f| {
            let q: Vec<f64> = kin.q.row(f).iter().copied().collect();
            let z = vec![0.0; q.len()];
            forward_kinematics(model, &mut ws, &q, &z, &z);
            let mut out = vec![zero; loads.len()];
            loads.evaluate(kin.time[f], &ws, &mut out);
            out
        })
        .collect()
}

/// The SO forces file as frames × muscles and frames × actuators, by name.
fn so_forces(model: &Model, time: &[f64]) -> (DMatrix<f64>, DMatrix<f64>) {
    let t = table(&reference("opensim_so").join("subject01_walk_SO_StaticOptimization_force.sto"));
    assert_eq!(t.rows(), time.len());
    for (a, b) in t.time.iter().zip(time) {
        assert!((a - b).abs() < 1e-9, "force file time {a} vs {b}");
    }
    let pick = |names: Vec<&str>| {
        DMatrix::from_fn(time.len(), names.len(), |f, k| column(&t, names[k])[f])
    };
    (
        pick(model.muscles.iter().map(|m| m.name.as_str()).collect()),
        pick(model.actuators.iter().map(|a| a.name.as_str()).collect()),
    )
}

struct Fixture {
    model: Model,
    kin: Kinematics,
    ext: Vec<Vec<ExternalLoad>>,
    muscles: DMatrix<f64>,
    actuators: DMatrix<f64>,
}

impl Fixture {
    fn new(data: &Path, udot_from_opensim: bool) -> Fixture {
        let model = model_with_reserves(data);
        let so_kin = table(&reference("opensim_so").join("so_kinematics.csv"));
        let kin = if udot_from_opensim {
            let fd = table(&reference("opensim_jr").join("jr_udot.csv"));
            kinematics(&model, &so_kin, &fd, "_udot")
        } else {
            kinematics(&model, &so_kin, &so_kin, "_udot")
        };
        assert_eq!(kin.frames(), 151);
        let ext = external_loads(data, &model, &kin);
        let (muscles, actuators) = so_forces(&model, &kin.time);
        Fixture {
            model,
            kin,
            ext,
            muscles,
            actuators,
        }
    }

    fn reactions(&self, settings: &ReactionSettings) -> JointReactions {
        let all: Vec<usize> = (0..self.model.nv()).collect();
        joint_reactions_trial(
            &self.model,
            &self.kin,
            &self.ext,
            &self.muscles,
            &self.actuators,
            &all,
            settings,
        )
    }
}

/// Per joint: the largest |recruit − OpenSim| over frames of the force (N), the moment (N·m)
/// and the point (m), and OpenSim's peak |F| (N).
struct Agreement {
    joint: &'static str,
    force: f64,
    moment: f64,
    point: f64,
    peak_force: f64,
    peak_moment: f64,
}

fn compare(fx: &Fixture, settings: &ReactionSettings, oracle: &Table) -> Vec<Agreement> {
    let r = fx.reactions(settings);
    let names = reaction_names(&fx.model, &r.joints, settings);
    JOINTS
        .iter()
        .map(|&joint| {
            let k = names
                .iter()
                .position(|n| n.starts_with(&format!("{joint}_on_")))
                .unwrap_or_else(|| panic!("no reaction columns for {joint}"))
                / 6;
            let root = names[6 * k].trim_end_matches("_fx").to_string();
            let mut a = Agreement {
                joint,
                force: 0.0,
                moment: 0.0,
                point: 0.0,
                peak_force: 0.0,
                peak_moment: 0.0,
            };
            for f in 0..fx.kin.frames() {
                let v = |c: &str| column(oracle, &format!("{root}_{c}"))[f];
                let of = Vec3::new(v("fx"), v("fy"), v("fz"));
                let om = Vec3::new(v("mx"), v("my"), v("mz"));
                let op = Vec3::new(v("px"), v("py"), v("pz"));
                let rf = Vec3::new(
                    r.table[(f, 6 * k)],
                    r.table[(f, 6 * k + 1)],
                    r.table[(f, 6 * k + 2)],
                );
                let rm = Vec3::new(
                    r.table[(f, 6 * k + 3)],
                    r.table[(f, 6 * k + 4)],
                    r.table[(f, 6 * k + 5)],
                );
                let rp = Vec3::new(
                    r.points[(f, 3 * k)],
                    r.points[(f, 3 * k + 1)],
                    r.points[(f, 3 * k + 2)],
                );
                a.force = a.force.max((rf - of).amax());
                a.moment = a.moment.max((rm - om).amax());
                a.point = a.point.max((rp - op).amax());
                a.peak_force = a.peak_force.max(of.norm());
                a.peak_moment = a.peak_moment.max(om.norm());
            }
            a
        })
        .collect()
}

fn choices() -> Vec<(ReactionBody, ReactionFrame, &'static str)> {
    vec![
        (ReactionBody::Child, ReactionFrame::Child, "child_child"),
        (ReactionBody::Child, ReactionFrame::Ground, "child_ground"),
        (ReactionBody::Parent, ReactionFrame::Ground, "parent_ground"),
        (ReactionBody::Parent, ReactionFrame::Parent, "parent_parent"),
    ]
}

fn oracle(tag: &str) -> Table {
    table(&reference("opensim_jr").join(format!("subject01_walk_JR_{tag}_ReactionLoads.sto")))
}

fn print(tag: &str, udot: &str, rows: &[Agreement]) {
    for a in rows {
        eprintln!(
            "{tag} ({udot}) {}: max |dF| {:.2e} N of peak {:.1} N ({:.1e} rel), max |dM| {:.2e} N m of peak {:.1} N m, max |dp| {:.1e} m",
            a.joint,
            a.force,
            a.peak_force,
            a.force / a.peak_force,
            a.moment,
            a.peak_moment,
            a.point
        );
    }
}

/// With the kinematic accelerations SO balanced, for every (on, in) choice with the generalized
/// forces included. The remainder is SO's constraint violation: OpenSim's forward-dynamics u̇
/// differs from the u̇ SO balanced by up to 3.5e-7 rad/s² (`jr_udot.csv`), which on a leg of
/// about 12 kg at lever arms under 1 m is a few µN and µN·m: hence 1e-8 of the joint's peak
/// force (2.2e-5 N at the hip) and 1e-7 of its peak moment (4.3e-6 N·m). Measured: 2.2e-6 N and
/// 1.3e-6 N·m at the hip, less elsewhere; the points agree to rounding.
#[test]
fn reactions_match_opensim_joint_reaction_from_the_same_forces() {
    let data = require_data!();
    let fx = Fixture::new(&data, false);
    for (on, expressed_in, tag) in choices() {
        let settings = ReactionSettings {
            on,
            expressed_in,
            include_actuators: true,
        };
        let rows = compare(&fx, &settings, &oracle(tag));
        print(tag, "SO's udot", &rows);
        for a in &rows {
            assert!(
                a.force < 1e-8 * a.peak_force,
                "{tag} {}: force {:e} N",
                a.joint,
                a.force
            );
            assert!(
                a.moment < 1e-7 * a.peak_moment,
                "{tag} {}: moment {:e} N m",
                a.joint,
                a.moment
            );
            assert!(a.point < 1e-12, "{tag} {}: point {:e} m", a.joint, a.point);
        }
    }
}

/// The remainder above is OpenSim's forward-dynamics accelerations: with them (`jr_udot.csv`,
/// written to 17 digits) the agreement is at rounding, 1e-11 of the peaks (measured ≤ 3e-13 of
/// the peak force, 1.0e-9 N, and ≤ 5e-13 of the peak moment).
#[test]
fn with_opensims_own_accelerations_the_remainder_vanishes() {
    let data = require_data!();
    let fx = Fixture::new(&data, true);
    for (on, expressed_in, tag) in choices() {
        let settings = ReactionSettings {
            on,
            expressed_in,
            include_actuators: true,
        };
        let rows = compare(&fx, &settings, &oracle(tag));
        print(tag, "OpenSim's udot", &rows);
        for a in &rows {
            assert!(
                a.force < 1e-11 * a.peak_force,
                "{tag} {}: force {:e} N",
                a.joint,
                a.force
            );
            assert!(
                a.moment < 1e-11 * a.peak_moment,
                "{tag} {}: moment {:e} N m",
                a.joint,
                a.moment
            );
        }
    }
}

/// recruit's default leaves the reserves' and moving path points' generalized forces out, as
/// pure couples about the joint axes; OpenSim keeps them. The forces agree as above; the
/// moments differ by those couples: 12.1 N·m at the knee (the moving path points of the
/// quadriceps and the knee reserve), 7.4e-3 N·m at the hip and 1.3e-3 N·m at the ankle (their
/// reserves, which carry little here), far beyond the agreement above.
#[test]
fn the_default_excludes_what_opensim_includes() {
    let data = require_data!();
    let fx = Fixture::new(&data, false);
    let settings = ReactionSettings {
        on: ReactionBody::Child,
        expressed_in: ReactionFrame::Child,
        include_actuators: false,
    };
    let r = fx.reactions(&settings);
    let names = reaction_names(&fx.model, &r.joints, &ReactionSettings::default());
    let with = fx.reactions(&ReactionSettings {
        include_actuators: true,
        ..settings
    });
    let o = oracle("child_child");
    for joint in JOINTS {
        let k = names
            .iter()
            .position(|n| n == &format!("{joint}_fx"))
            .unwrap()
            / 6;
        let child = fx.model.joints[r.joints[k]].child;
        let root = format!("{joint}_on_{0}_in_{0}", fx.model.bodies[child].name);
        let (mut df, mut dm) = (0.0f64, 0.0f64);
        for f in 0..fx.kin.frames() {
            for c in 0..3 {
                let comp = ["x", "y", "z"][c];
                df = df.max(
                    (r.table[(f, 6 * k + c)] - column(&o, &format!("{root}_f{comp}"))[f]).abs(),
                );
                dm = dm.max(
                    (r.table[(f, 6 * k + 3 + c)] - column(&o, &format!("{root}_m{comp}"))[f]).abs(),
                );
            }
        }
        let dw = (&r.table - &with.table).columns(6 * k, 6).amax();
        eprintln!(
            "default vs OpenSim {joint}: max |dF| {df:.3e} N, max |dM| {dm:.3e} N m; default vs include_actuators {dw:.3e}"
        );
        assert!(
            df < 1e-8 * 3600.0,
            "{joint}: forces should agree ({df:e} N)"
        );
        assert!(
            dm > 1e-3,
            "{joint}: the default should differ from OpenSim ({dm:e} N m)"
        );
        assert!(
            (dm - dw).abs() < 1e-5,
            "{joint}: the whole difference is the couples"
        );
    }
}
