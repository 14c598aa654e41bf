//! The seed model file (data/models/seed.toml): it loads; masses match OpenSim's subject01;
//! segment lengths are as documented; lumping follows eqs. 4.1–4.3 and reproduces Table C.1;
//! the Table 4.1 frames turn Table C.2 into Table C.3; tendon lengths put the fibre at Lo at the
//! Table 4.2 postures; moment-arm signs are anatomical. Geometry is checked against a
//! closed-form planar chain written here, independent of the library's spatial transforms.

use recruit::dynamics::{Workspace, forward_kinematics};
use recruit::io::model_toml::{LumpComponent, lump};
use recruit::model::{Model, Muscle, PathPoint};
use recruit::spatial::{Vec3, axis_angle};

use crate::common::models::seed_model as seed;

const SIDES: [&str; 2] = ["r", "l"];

/// Closed-form planar chain: (rotation about z, origin in ground) of a body.
fn pose(m: &Model, body: usize, q: &[f64]) -> (f64, Vec3) {
    let name = m.bodies[body].name.as_str();
    let c = |n: &str| q[m.coordinate_index(n).unwrap()];
    let tilt = c("pelvis_tilt");
    let hat = Vec3::new(c("pelvis_tx"), c("pelvis_ty"), 0.0);
    if name == "hat" {
        return (tilt, hat);
    }
    let side = &name[name.len() - 1..];
    let zs = if side == "r" { 1.0 } else { -1.0 };
    let rot = |a: f64, v: Vec3| axis_angle(&Vec3::z(), a) * v;
    let hip = c(&format!("hip_flexion_{side}"));
    let knee = c(&format!("knee_angle_{side}"));
    let ankle = c(&format!("ankle_angle_{side}"));
    let thigh_o = hat + rot(tilt, Vec3::new(-0.0707, -0.0661, 0.0835 * zs));
    let shank_o = thigh_o + rot(tilt + hip, Vec3::new(0.0, -0.46, 0.0));
    let foot_o = shank_o + rot(tilt + hip + knee, Vec3::new(0.0, -0.43, 0.0));
    match &name[..name.len() - 2] {
        "thigh" => (tilt + hip, thigh_o),
        "shank" => (tilt + hip + knee, shank_o),
        "foot" => (tilt + hip + knee + ankle, foot_o),
        other => panic!("unexpected body {other}"),
    }
}

fn ground_point(m: &Model, p: &PathPoint, q: &[f64]) -> Vec3 {
    let (a, o) = pose(m, p.body, q);
    o + axis_angle(&Vec3::z(), a) * p.location
}

fn length(m: &Model, path: &[PathPoint], q: &[f64]) -> f64 {
    path.windows(2)
        .map(|w| (ground_point(m, &w[1], q) - ground_point(m, &w[0], q)).norm())
        .sum()
}

/// r = −∂L/∂q by central differences (h = 1e-6 rad; L is smooth, error O(h²)).
fn moment_arm(m: &Model, path: &[PathPoint], q: &[f64], coord: &str) -> f64 {
    let i = m.coordinate_index(coord).unwrap();
    let h = 1e-6;
    let (mut a, mut b) = (q.to_vec(), q.to_vec());
    a[i] += h;
    b[i] -= h;
    -(length(m, path, &a) - length(m, path, &b)) / (2.0 * h)
}

fn muscle<'a>(m: &'a Model, name: &str) -> &'a Muscle {
    &m.muscles[m
        .muscle_index(name)
        .unwrap_or_else(|| panic!("no muscle {name}"))]
}

fn alternative<'a>(mu: &'a Muscle, name: &str) -> &'a [PathPoint] {
    &mu.alternative_paths
        .iter()
        .find(|(n, _)| n == name)
        .unwrap_or_else(|| panic!("{} has no alternative {name}", mu.name))
        .1
}

fn q_with(m: &Model, values: &[(&str, f64)]) -> Vec<f64> {
    let mut q = m.default_positions();
    for (n, v) in values {
        q[m.coordinate_index(n).unwrap()] = v.to_radians();
    }
    q
}

#[test]
fn loads_with_the_documented_names() {
    let m = seed();
    let mut bodies: Vec<_> = m.bodies.iter().map(|b| b.name.as_str()).collect();
    bodies.sort_unstable();
    assert_eq!(
        bodies,
        [
            "foot_l", "foot_r", "ground", "hat", "shank_l", "shank_r", "thigh_l", "thigh_r"
        ]
    );
    let mut coords = m.coordinate_names();
    coords.sort_unstable();
    assert_eq!(
        coords,
        [
            "ankle_angle_l",
            "ankle_angle_r",
            "hip_flexion_l",
            "hip_flexion_r",
            "knee_angle_l",
            "knee_angle_r",
            "pelvis_tilt",
            "pelvis_tx",
            "pelvis_ty"
        ]
    );
    for stem in [
        "soleus",
        "gastroc",
        "tib_ant",
        "vasti",
        "hamstrings",
        "rect_fem",
        "bifemsh",
        "glut_max",
        "iliopsoas",
    ] {
        for s in SIDES {
            let mu = muscle(&m, &format!("{stem}_{s}"));
            assert_eq!(mu.path.len(), 2);
            assert_eq!(mu.max_contraction_velocity, 8.5);
        }
    }
    let c = &m.coordinates[m.coordinate_index("knee_angle_l").unwrap()];
    assert!(
        (c.range.0 + 120f64.to_radians()).abs() < 1e-15
            && (c.range.1 - 10f64.to_radians()).abs() < 1e-15
    );
    let ty = &m.coordinates[m.coordinate_index("pelvis_ty").unwrap()];
    assert_eq!(ty.default_value, 1.015);
}

/// The library's kinematics of the TOML joints agree with the closed-form chain, which states
/// the documented segment lengths: hip centres at (−0.0707, −0.0661, ±0.0835) in the HAT,
/// thigh 0.46 m, shank 0.43 m.
#[test]
fn segment_lengths_and_kinematics() {
    let m = seed();
    let mut ws = Workspace::new(&m);
    let zeros = vec![0.0; m.nv()];
    let mut q = m.default_positions();
    for (k, v) in q.iter_mut().enumerate() {
        *v += 0.3 * ((k as f64) * 1.7).sin();
    }
    forward_kinematics(&m, &mut ws, &q, &zeros, &zeros);
    for b in 1..m.bodies.len() {
        let (a, o) = pose(&m, b, &q);
        assert!((ws.origin[b] - o).norm() < 1e-14, "{}", m.bodies[b].name);
        assert!((ws.rotation[b] - axis_angle(&Vec3::z(), a)).norm() < 1e-14);
    }
    for s in SIDES {
        let o = |n: &str| ws.origin[m.body_index(&format!("{n}_{s}")).unwrap()];
        assert!(((o("shank") - o("thigh")).norm() - 0.46).abs() < 1e-14);
        assert!(((o("foot") - o("shank")).norm() - 0.43).abs() < 1e-14);
    }
}

/// Masses, centres of mass and inertias are subject01's, combined as documented; the total is
/// subject01's 72.6 kg. Read from subject01.osim here, independently of the TOML transcription.
#[test]
fn inertial_parameters_are_subject01s() {
    let data = require_data!();
    let text =
        std::fs::read_to_string(data.join("opensim/gait10dof18musc/subject01.osim")).unwrap();
    let doc = roxmltree::Document::parse(&text).unwrap();
    let vec = |node: roxmltree::Node, tag: &str| -> Vec<f64> {
        node.children()
            .find(|c| c.has_tag_name(tag))
            .unwrap()
            .text()
            .unwrap()
            .split_whitespace()
            .map(|x| x.parse().unwrap())
            .collect()
    };
    let body = |name: &str| {
        let n = doc
            .descendants()
            .find(|n| n.has_tag_name("Body") && n.attribute("name") == Some(name))
            .unwrap();
        (vec(n, "mass")[0], vec(n, "mass_center"), vec(n, "inertia"))
    };
    let offset = |joint: &str, frame: &str| {
        let j = doc
            .descendants()
            .find(|n| n.attribute("name") == Some(joint) && n.tag_name().name().ends_with("Joint"))
            .unwrap();
        let f = j
            .descendants()
            .find(|n| n.has_tag_name("PhysicalOffsetFrame") && n.attribute("name") == Some(frame))
            .unwrap();
        let t = vec(f, "translation");
        Vec3::new(t[0], t[1], t[2])
    };
    let m = seed();
    let osim_total: f64 = doc
        .descendants()
        .filter(|n| n.has_tag_name("Body"))
        .map(|n| vec(n, "mass")[0])
        .sum();
    assert!(
        (m.total_mass() - osim_total).abs() < 1e-9,
        "{} vs {osim_total}",
        m.total_mass()
    );
    assert!((m.total_mass() - 72.6).abs() < 1e-3);
    let mass = |b: &str| m.bodies[m.body_index(b).unwrap()].mass;
    let (pm, pc, pi) = body("pelvis");
    let (tm, tc, ti) = body("torso");
    assert!((mass("hat") - pm - tm).abs() < 1e-9);
    // HAT: Izz about the pelvis origin, summed part by part with the torso at the back joint
    // rotated by the frozen lumbar angle, equals the body's Izz + M·|c_xy|².
    let lumbar = (-20.8f64).to_radians();
    let torso_com = offset("back", "pelvis_offset")
        + axis_angle(&Vec3::z(), lumbar) * Vec3::new(tc[0], tc[1], tc[2]);
    let izz_o = pi[2]
        + pm * (pc[0].powi(2) + pc[1].powi(2))
        + ti[2]
        + tm * (torso_com.x.powi(2) + torso_com.y.powi(2));
    let hat = &m.bodies[m.body_index("hat").unwrap()];
    let com = (Vec3::new(pc[0], pc[1], pc[2]) * pm + torso_com * tm) / (pm + tm);
    assert!((hat.com - com).norm() < 1e-12);
    assert!(
        (hat.inertia[(2, 2)] + hat.mass * (com.x.powi(2) + com.y.powi(2)) - izz_o).abs() < 1e-9
    );
    for s in SIDES {
        let (fm, fc, fi) = body(&format!("femur_{s}"));
        let thigh = &m.bodies[m.body_index(&format!("thigh_{s}")).unwrap()];
        assert_eq!(
            (thigh.mass, thigh.com.y, thigh.inertia[(2, 2)]),
            (fm, fc[1], fi[2])
        );
        let (sm, _, _) = body(&format!("tibia_{s}"));
        assert_eq!(mass(&format!("shank_{s}")), sm);
        let parts = ["talus", "calcn", "toes"].map(|p| body(&format!("{p}_{s}")));
        let foot = &m.bodies[m.body_index(&format!("foot_{s}")).unwrap()];
        assert!((foot.mass - parts.iter().map(|p| p.0).sum::<f64>()).abs() < 1e-12);
        // foot com: parts placed at subtalar and subtalar + mtp offsets
        let sub = offset(&format!("subtalar_{s}"), &format!("talus_{s}_offset"));
        let mtp = offset(&format!("mtp_{s}"), &format!("calcn_{s}_offset"));
        let places = [Vec3::zeros(), sub, sub + mtp];
        let c: Vec3 = parts
            .iter()
            .zip(places)
            .map(|((pm, pc, _), o)| (o + Vec3::new(pc[0], pc[1], pc[2])) * *pm)
            .sum::<Vec3>()
            / foot.mass;
        assert!((foot.com - c).norm() < 1e-8, "{s}: {} vs {c}", foot.com);
    }
}

/// A Table C.1 row: F0 (N), pennation (deg), Lo (m).
type Row = (f64, f64, f64);

fn comps(rows: &[Row]) -> Vec<LumpComponent> {
    rows.iter()
        .map(|&(f, p, l)| LumpComponent {
            max_isometric_force: f,
            pennation: p,
            optimal_fiber_length: l,
        })
        .collect()
}

/// Eqs. 4.1–4.3 over the Table C.1 component rows, and the model's lumped muscles, against
/// Table C.1's lumped rows: equal to their printed digits (half a unit of the last digit)
/// except the hamstrings' F0 (table 2059 N, eq. 4.1 2075 N; the table's pennation and Lo are
/// the 2075 N weighting).
#[test]
fn lumped_muscles_follow_eqs_4_1_to_4_3() {
    let m = seed();
    // name, component rows (F0 N, pennation deg, Lo m), Table C.1 lumped row
    let cases: [(&str, Vec<Row>, Row); 5] = [
        (
            "gastroc",
            vec![(1113.0, 17.0, 0.045), (488.0, 8.0, 0.064)],
            (1601.0, 14.3, 0.0508),
        ),
        (
            "vasti",
            vec![
                (1294.0, 5.0, 0.089),
                (1871.0, 5.0, 0.084),
                (1365.0, 3.0, 0.087),
            ],
            (4530.0, 4.4, 0.0863),
        ),
        (
            "hamstrings",
            vec![
                (717.0, 0.0, 0.109),
                (328.0, 5.0, 0.201),
                (1030.0, 15.0, 0.080),
            ],
            (2059.0, 8.2, 0.1091),
        ),
        (
            "glut_max",
            vec![
                (382.0, 5.0, 0.142),
                (546.0, 0.0, 0.147),
                (368.0, 5.0, 0.144),
            ],
            (1296.0, 2.9, 0.1447),
        ),
        (
            "iliopsoas",
            vec![(429.0, 7.0, 0.100), (371.0, 8.0, 0.104)],
            (800.0, 7.5, 0.1019),
        ),
    ];
    for (name, rows, table) in cases {
        let l = lump(&comps(&rows)).unwrap();
        let f: f64 = rows.iter().map(|r| r.0).sum();
        let pen: f64 = rows.iter().map(|r| r.0 * r.1).sum::<f64>() / f;
        let lo: f64 = rows.iter().map(|r| r.0 * r.2).sum::<f64>() / f;
        assert_eq!(l.max_isometric_force, f);
        assert!((l.pennation - pen).abs() < 1e-12 && (l.optimal_fiber_length - lo).abs() < 1e-15);
        for s in SIDES {
            let mu = muscle(&m, &format!("{name}_{s}"));
            assert_eq!(mu.max_isometric_force, f);
            assert!((mu.pennation_angle - pen.to_radians()).abs() < 1e-14);
            assert!((mu.optimal_fiber_length - lo).abs() < 1e-15);
        }
        assert!(
            (pen - table.1).abs() <= 0.05 + 1e-12,
            "{name} pennation {pen} vs C.1 {}",
            table.1
        );
        assert!(
            (lo - table.2).abs() <= 0.00005 + 1e-12,
            "{name} Lo {lo} vs C.1 {}",
            table.2
        );
        eprintln!(
            "{name}: F0 {f} N (C.1 {}), pennation {pen:.3} deg (C.1 {}), Lo {lo:.5} m (C.1 {})",
            table.0, table.1, table.2
        );
        if name == "hamstrings" {
            assert_eq!(f, 2075.0);
            assert_ne!(f, table.0);
            // the table's 2059 N would not give its own pennation and Lo
            let pen_2059 = rows.iter().map(|r| r.0 * r.1).sum::<f64>() / table.0;
            let lo_2059 = rows.iter().map(|r| r.0 * r.2).sum::<f64>() / table.0;
            assert!((pen_2059 - table.1).abs() > 0.05 && (lo_2059 - table.2).abs() > 0.00005);
        } else {
            assert_eq!(f, table.0, "{name}");
        }
    }
}

/// Our reading of the frames: Table C.2 (Delp) points, lumped with eq. 4.3 weights and moved
/// through the Table 4.1 frames (`delp_c2`), reproduce Table C.3 (`delp_c3`) to the tables'
/// rounding: half a unit of the 4th decimal in each table, the C.2 one scaled by up to 1.147,
/// so 0.5e-4·(1 + 1.147) ≈ 1.08e-4 m per coordinate.
#[test]
fn table_4_1_frames_turn_c2_into_c3() {
    let m = seed();
    let tol = 0.5e-4 * (1.0 + 0.46 / 0.401) + 1e-12;
    for stem in [
        "soleus",
        "gastroc",
        "tib_ant",
        "vasti",
        "hamstrings",
        "rect_fem",
        "bifemsh",
    ] {
        for s in SIDES {
            let mu = muscle(&m, &format!("{stem}_{s}"));
            let (c2, c3) = (alternative(mu, "delp_c2"), alternative(mu, "delp_c3"));
            for (a, b) in c2.iter().zip(c3) {
                assert_eq!(a.body, b.body);
                let d = a.location - b.location;
                assert!(
                    d.amax() <= tol,
                    "{} {}: C.2→{} vs C.3 {}",
                    mu.name,
                    a.name,
                    a.location,
                    b.location
                );
            }
        }
    }
    // A few points by hand: pelvis-frame hamstrings origin, thigh-frame gastroc origin, the
    // left side mirrored through z = 0.
    let h = muscle(&m, "hamstrings_r");
    assert!(
        (h.path[0].location - Vec3::new(-0.0561 - 0.0707, -0.0579 - 0.0661, 0.0835)).norm() < 1e-15
    );
    let h = muscle(&m, "hamstrings_l");
    assert!(
        (h.path[0].location - Vec3::new(-0.0561 - 0.0707, -0.0579 - 0.0661, -0.0835)).norm()
            < 1e-15
    );
    let g = muscle(&m, "gastroc_l");
    assert_eq!(
        alternative(g, "delp_c3")[0].location,
        Vec3::new(-0.0136, -0.4513, 0.0080)
    );
}

/// Setup 2's gastrocnemius origin on the shank: (−0.0126, 0.0313, 0), 0.4615 m from the
/// ankle, and the same path length as the C.4 path whenever the knee is straight.
#[test]
fn gastroc_on_shank_is_the_straight_knee_image_of_c4() {
    let m = seed();
    for s in SIDES {
        let mu = muscle(&m, &format!("gastroc_{s}"));
        let alt = alternative(mu, "gastroc_on_shank");
        assert_eq!(m.bodies[alt[0].body].name, format!("shank_{s}"));
        let o = alt[0].location;
        assert!((o.x + 0.0126).abs() < 1e-15 && (o.y - 0.0313).abs() < 1e-14 && o.z == 0.0);
        let to_ankle = (o - Vec3::new(0.0, -0.43, 0.0)).norm();
        assert!((to_ankle - 0.4615).abs() < 5e-5, "{to_ankle}");
        for ankle in [-30.0, -10.0, 0.0, 15.0] {
            for hip in [-20.0, 30.0] {
                let q = q_with(
                    &m,
                    &[
                        (&format!("ankle_angle_{s}"), ankle),
                        (&format!("hip_flexion_{s}"), hip),
                    ],
                );
                assert!((length(&m, alt, &q) - length(&m, &mu.path, &q)).abs() < 1e-14);
            }
        }
        // ... but not when the knee bends: the alternative no longer crosses the knee.
        let q = q_with(&m, &[(&format!("knee_angle_{s}"), -40.0)]);
        assert!((length(&m, alt, &q) - length(&m, &mu.path, &q)).abs() > 1e-3);
        assert!(moment_arm(&m, alt, &q, &format!("knee_angle_{s}")).abs() < 1e-9);
    }
}

/// Table 4.2 in the seed's signs (ankle + plantar flexion, knee + flexion, hip − flexion),
/// converted here to OpenSim's by negation; with the rigid tendon, the fibre is at Lo there.
#[test]
fn tendon_lengths_put_the_fibre_at_lo_at_the_table_4_2_postures() {
    let m = seed();
    // (muscle, [(joint, seed angle deg)])
    let table: [(&str, &[(&str, f64)]); 9] = [
        ("soleus", &[("ankle", -15.0)]),
        ("tib_ant", &[("ankle", 20.0)]),
        ("gastroc", &[("ankle", -15.0), ("knee", 0.0)]),
        ("vasti", &[("knee", 70.0)]),
        ("rect_fem", &[("knee", 70.0), ("hip", 0.0)]),
        ("hamstrings", &[("knee", 0.0), ("hip", -50.0)]),
        // not in Table 4.2: our documented choices
        ("bifemsh", &[("knee", 0.0)]),
        ("iliopsoas", &[("hip", 0.0)]),
        ("glut_max", &[]),
    ];
    for (stem, posture) in table {
        for s in SIDES {
            let mu = muscle(&m, &format!("{stem}_{s}"));
            let values: Vec<(String, f64)> = posture
                .iter()
                .map(|(j, a)| {
                    let coord = match *j {
                        "ankle" => "ankle_angle",
                        "knee" => "knee_angle",
                        _ => "hip_flexion",
                    };
                    (format!("{coord}_{s}"), -a)
                })
                .collect();
            let refs: Vec<(&str, f64)> = values.iter().map(|(n, v)| (n.as_str(), *v)).collect();
            let q = q_with(&m, &refs);
            let l = length(&m, &mu.path, &q);
            if stem == "glut_max" {
                assert_eq!(mu.tendon_slack_length, 0.0);
                continue;
            }
            let fibre = (l - mu.tendon_slack_length) / mu.pennation_angle.cos();
            assert!(
                (fibre - mu.optimal_fiber_length).abs() < 1e-13,
                "{}: {fibre}",
                mu.name
            );
            assert!(mu.tendon_slack_length > 0.0);
            if s == "r" {
                eprintln!(
                    "{}: L_T = {:.4} m (L_MT {:.4} m at {:?})",
                    mu.name, mu.tendon_slack_length, l, refs
                );
            }
        }
    }
}

/// Moment arms r = −∂L/∂q have the anatomical signs on both sides, and the left equals the
/// right (mirror image). Prints the ankle plantarflexor/dorsiflexor moment arms over −30..+15°.
#[test]
fn moment_arm_signs_and_ankle_table() {
    let m = seed();
    // (muscle, coordinate stem, sign of r): OpenSim convention, r > 0 produces a positive
    // generalized force: hip flexion, knee extension, ankle dorsiflexion.
    let expect = [
        ("soleus", "ankle_angle", -1.0),
        ("gastroc", "ankle_angle", -1.0),
        ("gastroc", "knee_angle", -1.0),
        ("tib_ant", "ankle_angle", 1.0),
        ("vasti", "knee_angle", 1.0),
        ("rect_fem", "knee_angle", 1.0),
        ("rect_fem", "hip_flexion", 1.0),
        ("hamstrings", "knee_angle", -1.0),
        ("hamstrings", "hip_flexion", -1.0),
        ("bifemsh", "knee_angle", -1.0),
        ("glut_max", "hip_flexion", -1.0),
        ("iliopsoas", "hip_flexion", 1.0),
    ];
    for (stem, coord, sign) in expect {
        // over the walking ranges
        let angles: &[f64] = match coord {
            "ankle_angle" => &[-30.0, -15.0, 0.0, 15.0],
            "knee_angle" => &[-90.0, -60.0, -30.0, 0.0],
            _ => &[-20.0, 0.0, 30.0, 60.0],
        };
        for &angle in angles {
            let mut r = [0.0; 2];
            for (k, s) in SIDES.iter().enumerate() {
                let mu = muscle(&m, &format!("{stem}_{s}"));
                let c = format!("{coord}_{s}");
                let q = q_with(&m, &[(&c, angle)]);
                r[k] = moment_arm(&m, &mu.path, &q, &c);
                assert!(
                    r[k] * sign > 0.0,
                    "{} about {c} at {angle}: r = {}",
                    mu.name,
                    r[k]
                );
            }
            assert!((r[0] - r[1]).abs() < 1e-8, "{stem} {coord}: {r:?}");
        }
    }
    eprintln!("ankle moment arms (cm), r = -dL/dq, ankle_angle in deg (OpenSim: + dorsiflexion)");
    eprintln!("angle   soleus  gastroc  tib_ant");
    for a in (-30..=15).step_by(5) {
        let q = q_with(&m, &[("ankle_angle_r", a as f64)]);
        let r = |n: &str| 100.0 * moment_arm(&m, &muscle(&m, n).path, &q, "ankle_angle_r");
        eprintln!(
            "{a:5}  {:7.2}  {:7.2}  {:7.2}",
            r("soleus_r"),
            r("gastroc_r"),
            r("tib_ant_r")
        );
    }
}
