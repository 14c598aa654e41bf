//! Moment arms of the seed model's muscles from the library's analytic path geometry
//! (`muscle::path`), checked against central differences of the path length, and the ankle
//! muscles against the literature the seed calibrated its points to (§4.4.3): Achilles tendon
//! (soleus, gastrocnemius) 4.3 cm at 15° dorsiflexion to 5.6 cm at 30° plantar flexion
//! (Maganaris et al. 2000), tibialis anterior ≈ 4.5 cm in dorsiflexion falling to 2.9 cm in
//! plantar flexion (Maganaris 1999/2000). Sign: r = −∂L/∂q, so plantarflexors are negative.

use recruit::dynamics::{Workspace, forward_kinematics};
use recruit::model::{Model, PathPoint};
use recruit::muscle::path::{PathWorkspace, path_geometry, path_length};

use crate::common::models::seed_model as seed;

struct Eval {
    ws: Workspace,
    pw: PathWorkspace,
    zeros: Vec<f64>,
    r: Vec<f64>,
}

impl Eval {
    fn new(m: &Model) -> Self {
        Self {
            ws: Workspace::new(m),
            pw: PathWorkspace::new(m),
            zeros: vec![0.0; m.nv()],
            r: vec![0.0; m.nv()],
        }
    }
    fn length(&mut self, m: &Model, path: &[PathPoint], q: &[f64]) -> f64 {
        forward_kinematics(m, &mut self.ws, q, &self.zeros, &self.zeros);
        path_length(m, &self.ws, path, q, &mut self.pw)
    }
    fn arms(&mut self, m: &Model, path: &[PathPoint], q: &[f64]) -> Vec<f64> {
        forward_kinematics(m, &mut self.ws, q, &self.zeros, &self.zeros);
        path_geometry(m, &self.ws, path, q, &self.zeros, &mut self.pw, &mut self.r);
        self.r.clone()
    }
}

fn posture(m: &Model, values: &[(&str, f64)]) -> Vec<f64> {
    let mut q = m.default_positions();
    for (n, v) in values {
        q[m.coordinate_index(n).unwrap()] = v.to_radians();
    }
    q
}

/// Analytic moment arms equal −∂L/∂q by central differences (h = 1e-6: truncation O(h²·L''')
/// ≈ 1e-13, rounding ≈ 1e-16·L/h ≈ 1e-10) for every muscle, path and coordinate.
#[test]
fn analytic_moment_arms_match_finite_differences() {
    let m = seed();
    let mut e = Eval::new(&m);
    let h = 1e-6;
    for values in [
        vec![],
        vec![
            ("hip_flexion_r", 30.0),
            ("knee_angle_r", -60.0),
            ("ankle_angle_r", -20.0),
            ("pelvis_tilt", 8.0),
        ],
        vec![
            ("hip_flexion_l", -15.0),
            ("knee_angle_l", -10.0),
            ("ankle_angle_l", 12.0),
        ],
    ] {
        let q = posture(&m, &values);
        for mu in &m.muscles {
            let paths =
                std::iter::once(&mu.path).chain(mu.alternative_paths.iter().map(|(_, p)| p));
            for path in paths {
                let r = e.arms(&m, path, &q);
                for j in 0..m.nv() {
                    let (mut a, mut b) = (q.clone(), q.clone());
                    a[j] += h;
                    b[j] -= h;
                    let fd = -(e.length(&m, path, &a) - e.length(&m, path, &b)) / (2.0 * h);
                    assert!(
                        (r[j] - fd).abs() < 1e-9,
                        "{} {}: {} vs {fd}",
                        mu.name,
                        m.coordinates[j].name,
                        r[j]
                    );
                }
            }
        }
    }
}

/// The ankle moment arms over −30..+15° (plantar flexion negative), printed, against the
/// seed's calibration targets: within 10 % of the literature end values, with the literature's
/// trends (Achilles arm grows towards plantar flexion, tibialis anterior's shrinks), except
/// the gastrocnemius' plateau beyond 20° plantar flexion.
#[test]
fn ankle_moment_arms_against_the_literature() {
    let m = seed();
    let mut e = Eval::new(&m);
    let ankle = m.coordinate_index("ankle_angle_r").unwrap();
    let names = ["soleus_r", "gastroc_r", "tib_ant_r"];
    let mut table = Vec::new();
    eprintln!("ankle_angle_r (deg)  soleus  gastroc  tib_ant   (cm, r = -dL/dq)");
    for a in (-30..=15).step_by(5) {
        let q = posture(&m, &[("ankle_angle_r", a as f64)]);
        let row: Vec<f64> = names
            .iter()
            .map(|n| 100.0 * e.arms(&m, &m.muscles[m.muscle_index(n).unwrap()].path, &q)[ankle])
            .collect();
        eprintln!("{a:>19}  {:6.2}  {:7.2}  {:7.2}", row[0], row[1], row[2]);
        table.push(row);
    }
    let (pf, df) = (&table[0], &table[table.len() - 1]); // −30° and +15°
    let near = |x: f64, lit: f64| (x - lit).abs() <= 0.1 * lit.abs();
    for k in 0..2 {
        assert!(
            near(pf[k], -5.6) && near(df[k], -4.3),
            "{}: {} .. {}",
            names[k],
            pf[k],
            df[k]
        );
    }
    assert!(
        table.windows(2).all(|w| w[1][0] > w[0][0]),
        "soleus: |r| must shrink towards dorsiflexion"
    );
    // The gastrocnemius line (origin on the femur) plateaus in plantar flexion: its |r| peaks
    // near 20-25° plantar flexion (5.55 cm) and is 5.52 cm at 30°, unlike the literature's
    // monotone rise; it is monotone from 20° plantar flexion to 15° dorsiflexion.
    let peak = table.iter().map(|r| -r[1]).fold(0.0, f64::max);
    assert!(
        peak > -pf[1] && peak < -pf[1] * 1.01,
        "gastroc peak {peak} vs {}",
        pf[1]
    );
    assert!(table[2..].windows(2).all(|w| w[1][1] > w[0][1]));
    assert!(
        near(df[2], 4.5) && near(pf[2], 2.9),
        "tib_ant: {} .. {}",
        pf[2],
        df[2]
    );
    assert!(table.windows(2).all(|w| w[1][2] > w[0][2]));
}

/// The rigid-tendon strength of every muscle with a Table 4.2 posture is `F0·cos α` there
/// (fibre at Lo, at rest), with either curve family, and falls away from it.
#[test]
fn rigid_tendon_strength_is_f0_cos_alpha_at_the_table_4_2_postures() {
    use recruit::muscle::strength::{
        Curves, HillCurves, MuscleParameters, StrengthModel, strength,
    };
    let m = seed();
    let mut e = Eval::new(&m);
    let postures: [(&str, &[(&str, f64)]); 6] = [
        ("soleus_r", &[("ankle_angle_r", 15.0)]),
        ("tib_ant_r", &[("ankle_angle_r", -20.0)]),
        ("gastroc_r", &[("ankle_angle_r", 15.0)]),
        ("vasti_r", &[("knee_angle_r", -70.0)]),
        ("rect_fem_r", &[("knee_angle_r", -70.0)]),
        ("hamstrings_r", &[("hip_flexion_r", 50.0)]),
    ];
    for curves in [Curves::default(), Curves::Hill(HillCurves::default())] {
        let model = StrengthModel::RigidTendon {
            curves,
            passive: None,
        };
        for (name, values) in postures {
            let mu = &m.muscles[m.muscle_index(name).unwrap()];
            let p = MuscleParameters::from_muscle(mu);
            let q = posture(&m, values);
            let l = e.length(&m, &mu.path, &q);
            let s = strength(&model, &p, l, 0.0);
            let expected = mu.max_isometric_force * mu.pennation_angle.cos();
            assert!(
                (s.strength - expected).abs() < 1e-9 * expected,
                "{name}: {s:?}"
            );
            let away = strength(&model, &p, l + 0.2 * mu.optimal_fiber_length, 0.0);
            assert!(away.strength < s.strength);
        }
    }
}
