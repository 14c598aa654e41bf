//! The curves and the strength of eight muscles of the three OpenSim classes (defaults and
//! non-default curve parameters, pennation, damped, undamped and rigid-tendon Millard muscles)
//! against OpenSim 4.6 itself (`data/reference/opensim_strength/README.md`).

use super::{read_rows, reference};
use recruit::io::read_osim;
use recruit::model::Model;
use recruit::muscle::opensim::{DeGrooteFreglyCurves, OpensimConvention, OpensimCurves};
use recruit::muscle::strength::{MuscleParameters, StrengthModel, strength};

fn model() -> Model {
    read_osim(reference("opensim_strength").join("strength_muscles.osim"))
        .unwrap()
        .0
}

fn num(s: &str) -> f64 {
    s.parse()
        .unwrap_or_else(|_| panic!("'{s}' is not a number"))
}

#[test]
fn each_class_curves_match_opensim_to_1e_9() {
    let model = model();
    assert_eq!(model.muscles.len(), 8);
    let rows = read_rows(&reference("opensim_strength").join("curves.csv"));
    assert!(rows.len() > 1900, "{} rows", rows.len());
    let mut worst = std::collections::BTreeMap::<String, f64>::new();
    for r in &rows {
        let (name, curve, x, expected) = (&r[0], r[1].as_str(), num(&r[2]), num(&r[3]));
        let m = &model.muscles[model.muscle_index(name).unwrap()];
        let ours = match (&m.curves, curve) {
            (OpensimCurves::Millard(c), "afl") => c.active_force_length.value(x),
            (OpensimCurves::Millard(c), "fv") => c.force_velocity.value(x),
            (OpensimCurves::DeGrooteFregly(c), "afl") => c.active_force_length(x),
            (OpensimCurves::DeGrooteFregly(_), "fv") => DeGrooteFreglyCurves::force_velocity(x),
            // OpenSim's oracle: calcActiveFiberForceAlongTendon(1, l, v) with F0 = 1, α = 0.
            (OpensimCurves::Thelen(c), "afl") => c.active_force_length(x),
            (OpensimCurves::Thelen(c), "fv") => c.force_velocity(1.0, 1.0, x).unwrap(),
            other => panic!("{name}: unexpected {other:?}"),
        };
        let e = worst.entry(format!("{name} {curve}")).or_insert(0.0);
        *e = e.max((ours - expected).abs());
    }
    let text: Vec<String> = worst.iter().map(|(k, v)| format!("{k}: {v:.1e}")).collect();
    eprintln!(
        "largest |ours − OpenSim| per curve:\n  {}",
        text.join("\n  ")
    );
    let bad: Vec<&String> = worst
        .iter()
        .filter(|(_, v)| v.is_nan() || **v > 1e-9)
        .map(|(k, _)| k)
        .collect();
    assert!(bad.is_empty(), "curves off by more than 1e-9: {bad:?}");
}

/// The oracle's rows: muscle index, length, speed, OpenSim's strength.
fn oracle(model: &Model) -> Vec<(usize, f64, f64, f64)> {
    read_rows(&reference("opensim_strength").join("strength.csv"))
        .iter()
        .map(|r| {
            (
                model.muscle_index(&r[0]).unwrap(),
                num(&r[1]),
                num(&r[2]),
                num(&r[3]),
            )
        })
        .collect()
}

#[test]
fn strength_as_released_is_opensims_calc_inextensible_tendon_active_fiber_force() {
    let model = model();
    let sm = StrengthModel::OpenSim {
        convention: OpensimConvention::AsReleased,
    };
    let mut worst = vec![0.0f64; model.muscles.len()];
    let (mut nan, mut negative, mut n) = (0, 0, 0);
    for (m, length, speed, expected) in oracle(&model) {
        let p = MuscleParameters::from_muscle(&model.muscles[m]);
        let ours = strength(&sm, &p, length, speed).strength;
        if expected.is_nan() {
            // DeGrooteFregly2016 without pennation at L_MT = L_T: 0/0 in OpenSim.
            assert_eq!(ours, 0.0);
            nan += 1;
            continue;
        }
        negative += usize::from(expected < 0.0);
        n += 1;
        worst[m] = worst[m].max((ours - expected).abs() / p.max_isometric_force);
    }
    let text: Vec<String> = model
        .muscles
        .iter()
        .zip(&worst)
        .map(|(m, e)| format!("{}: {e:.1e} F0", m.name))
        .collect();
    eprintln!(
        "as released vs OpenSim at {n} points ({negative} of them negative in OpenSim, {nan} NaN):\n  {}",
        text.join("\n  ")
    );
    assert!(negative > 50 && nan > 0 && n > 3000);
    for (m, e) in model.muscles.iter().zip(&worst) {
        assert!(*e <= 1e-9, "{}: {e:e} of F0", m.name);
    }
}

/// The corrected strength against OpenSim's with the closed-form fix: Millard's value times
/// cos α(l)/cos α(l/Lo), DeGrooteFregly's times cos α(l), Thelen's as it is; 0 where that is
/// not positive or the tendon is not taut.
#[test]
fn the_corrected_strength_is_opensims_with_the_pennation_cosine_of_the_fibre_length() {
    let model = model();
    let sm = StrengthModel::OpenSim {
        convention: OpensimConvention::Corrected,
    };
    let mut worst = vec![0.0f64; model.muscles.len()];
    let mut change = vec![0.0f64; model.muscles.len()];
    for (m, length, speed, expected) in oracle(&model) {
        let muscle = &model.muscles[m];
        let p = MuscleParameters::from_muscle(muscle);
        let ours = strength(&sm, &p, length, speed).strength;
        let (lo, f0) = (muscle.optimal_fiber_length, muscle.max_isometric_force);
        let h = lo * muscle.pennation_angle.sin();
        let along = length - muscle.tendon_slack_length;
        let l = (along * along + h * h).sqrt();
        let fixed = if expected.is_nan() || along <= 0.0 {
            0.0
        } else {
            match muscle.curves {
                OpensimCurves::Millard(_) => {
                    expected * (along / l) / (1.0 - (h / (l / lo)).powi(2)).sqrt()
                }
                OpensimCurves::DeGrooteFregly(_) => expected * along / l,
                _ => expected,
            }
        }
        .max(0.0);
        worst[m] = worst[m].max((ours - fixed).abs() / f0);
        if expected.is_finite() {
            change[m] = change[m].max((ours - expected).abs() / f0);
        }
    }
    let text: Vec<String> = model
        .muscles
        .iter()
        .enumerate()
        .map(|(m, mu)| {
            format!(
                "{}: vs fixed OpenSim {:.1e} F0; vs OpenSim as released up to {:.2} % of F0",
                mu.name,
                worst[m],
                100.0 * change[m]
            )
        })
        .collect();
    eprintln!("corrected:\n  {}", text.join("\n  "));
    for (m, e) in model.muscles.iter().zip(&worst) {
        assert!(*e <= 1e-9, "{}: {e:e} of F0", m.name);
    }
    // The fix matters for the pennated Millard muscles (and not for the unpennated default).
    let at = |n: &str| change[model.muscle_index(n).unwrap()];
    assert!(at("millard_soleus") > 0.01 && at("millard_default") < 1e-12);
}
