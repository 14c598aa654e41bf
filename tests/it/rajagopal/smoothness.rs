//! Path lengths of the scaled Rajagopal model as functions of the posture: moment arms against
//! central differences of the length on random postures, and every frame of the walk where a
//! length departs from the course its lengthening speed predicts.
use super::{folder, scaled_model};
use crate::common::read_numeric_csv;
use recruit::dynamics::{Workspace, forward_kinematics};
use recruit::muscle::path::{MuscleGeometry, PathWorkspace, muscle_geometry, muscle_length};

/// Lengths of every muscle at `q`, with the coupled coordinates following their couplers.
fn lengths(
    model: &recruit::model::Model,
    ws: &mut Workspace,
    pw: &mut PathWorkspace,
    q: &[f64],
) -> Vec<f64> {
    let zeros = vec![0.0; model.nv()];
    forward_kinematics(model, ws, q, &zeros, &zeros);
    (0..model.muscles.len())
        .map(|m| muscle_length(model, ws, m, q, pw))
        .collect()
}

#[test]
fn moment_arms_are_central_differences_of_the_length_on_random_postures() {
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    let (_, frames) = super::ik_frames(&dir, &model);
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut g = MuscleGeometry::new(&model);
    let zeros = vec![0.0; model.nv()];
    let independent = model.independent_coordinates();
    // Postures: IK frames perturbed by a seeded ±0.1 rad on every leg coordinate.
    let mut seed = 0x2545_f491_4f6c_dd1du64;
    let mut rand = || {
        seed ^= seed << 13;
        seed ^= seed >> 7;
        seed ^= seed << 17;
        (seed >> 11) as f64 / (1u64 << 53) as f64 * 2.0 - 1.0
    };
    let h = 1e-7;
    let (mut worst, mut at) = (0.0f64, String::new());
    let (mut count, mut near_switch) = (0, 0);
    for k in (0..frames.len()).step_by(12) {
        let mut q = frames[k].clone();
        for &c in &independent {
            if model.coordinates[c].name.contains("hip")
                || model.coordinates[c].name.contains("knee")
                || model.coordinates[c].name.contains("ankle")
            {
                q[c] += 0.1 * rand();
            }
        }
        let mut u0 = vec![0.0; model.nv()];
        model.enforce_couplers(&mut q, &mut u0, None);
        forward_kinematics(&model, &mut ws, &q, &zeros, &zeros);
        muscle_geometry(&model, &ws, &q, &zeros, &mut pw, &mut g);
        for &c in &independent {
            let shifted = |s: f64| {
                let mut x = q.clone();
                x[c] += s;
                let mut u0 = vec![0.0; model.nv()];
                model.enforce_couplers(&mut x, &mut u0, None);
                x
            };
            let lp = lengths(&model, &mut ws, &mut pw, &shifted(h));
            let lm = lengths(&model, &mut ws, &mut pw, &shifted(-h));
            let lp2 = lengths(&model, &mut ws, &mut pw, &shifted(10.0 * h));
            let lm2 = lengths(&model, &mut ws, &mut pw, &shifted(-10.0 * h));
            for m in 0..model.muscles.len() {
                let fd = -(lp[m] - lm[m]) / (2.0 * h);
                let fd10 = -(lp2[m] - lm2[m]) / (20.0 * h);
                // A wrap switching on or off (or OpenSim's iteration changing its pass count)
                // inside the stencil makes the derivative meaningless there: two step sizes
                // that disagree mark it, and such points are counted, not compared.
                if (fd - fd10).abs() > 1e-5 {
                    near_switch += 1;
                    continue;
                }
                count += 1;
                let e = (g.moment_arms[(c, m)] - fd).abs();
                if e > worst {
                    worst = e;
                    at = format!(
                        "{} about {} at frame {k}",
                        model.muscles[m].name, model.coordinates[c].name
                    );
                }
            }
        }
    }
    eprintln!(
        "{count} (muscle, coordinate, posture) triples: largest |r − (−ΔL/Δq)| = {worst:.3e} m ({at}); {near_switch} skipped at a wrap switch"
    );
    assert!(near_switch * 100 < count, "{near_switch} of {count}");
    assert!(worst < 1e-6, "{worst} at {at}");
}

#[test]
fn length_departures_from_the_speed_predicted_course_are_listed() {
    // On the ID tool's unfiltered kinematics (q and u of one quintic spline): between frames
    // k and k+1 the length should change by about the trapezoid of its speed,
    // ΔL ≈ (L̇ₖ + L̇ₖ₊₁)·Δt/2. Where it departs by more than 1 mm the path jumped.
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    let (h, rows) = read_numeric_csv(&dir.join("reference/id_kinematics.csv"));
    let names = model.coordinate_names();
    let col = |n: &str| h.iter().position(|x| x == n).unwrap();
    let qc: Vec<usize> = names.iter().map(|n| col(&format!("{n}_q"))).collect();
    let uc: Vec<usize> = names.iter().map(|n| col(&format!("{n}_u"))).collect();
    let mut ws = Workspace::new(&model);
    let mut pw = PathWorkspace::new(&model);
    let mut g = MuscleGeometry::new(&model);
    let mut prev: Option<(f64, Vec<f64>, Vec<f64>)> = None;
    let mut departures = Vec::new();
    let mut worst_smooth = 0.0f64;
    for row in &rows {
        let q: Vec<f64> = qc.iter().map(|&c| row[c]).collect();
        let u: Vec<f64> = uc.iter().map(|&c| row[c]).collect();
        let zeros = vec![0.0; model.nv()];
        forward_kinematics(&model, &mut ws, &q, &u, &zeros);
        muscle_geometry(&model, &ws, &q, &u, &mut pw, &mut g);
        if let Some((t0, l0, v0)) = &prev {
            let dt = row[0] - t0;
            for m in 0..model.muscles.len() {
                let d = (g.lengths[m] - l0[m]) - 0.5 * (g.speeds[m] + v0[m]) * dt;
                if d.abs() > 1e-3 {
                    departures.push(format!(
                        "{} {:.2}–{:.2} s: ΔL − L̇Δt = {:+.2} mm",
                        model.muscles[m].name,
                        t0,
                        row[0],
                        d * 1e3
                    ));
                } else {
                    worst_smooth = worst_smooth.max(d.abs());
                }
            }
        }
        prev = Some((row[0], g.lengths.clone(), g.speeds.clone()));
    }
    eprintln!(
        "{} departures over 1 mm (elsewhere at most {:.3} mm):\n{}",
        departures.len(),
        worst_smooth * 1e3,
        departures.join("\n")
    );
    // Every departure is a wrapping muscle's (a straight path is smooth in q).
    for d in &departures {
        let name = d.split(' ').next().unwrap();
        let m = model.muscle_index(name).unwrap();
        assert!(!model.path_wraps[m].is_empty(), "{d}");
    }
    assert!(worst_smooth < 1e-3);
}

#[test]
fn geometry_for_the_balanced_coordinates_equals_the_full_geometry_there() {
    // Recruitment's workspace (`PathWorkspace::for_coordinates`) skips a wrapping muscle's
    // central differences about coordinates it is not asked for (the locked subtalar joint of
    // the gastrocnemii): on the others its lengths, speeds and moment arms must be the full
    // geometry's, bit for bit, and the skipped arms NaN, never a silent 0.
    let Some(dir) = folder() else { return };
    let model = scaled_model(&dir);
    let (_, frames) = super::ik_frames(&dir, &model);
    let independent = model.independent_coordinates();
    let mut ws = Workspace::new(&model);
    let mut full = PathWorkspace::new(&model);
    let mut part = PathWorkspace::for_coordinates(&model, &independent);
    let (mut g_full, mut g_part) = (MuscleGeometry::new(&model), MuscleGeometry::new(&model));
    let zeros = vec![0.0; model.nv()];
    let locked: Vec<usize> = (0..model.nv())
        .filter(|&c| model.coordinates[c].locked)
        .collect();
    let mut skipped = 0;
    for k in (0..frames.len()).step_by(10) {
        let q = &frames[k];
        // Speeds on the unlocked coordinates (a locked one does not move).
        let u: Vec<f64> = (0..model.nv())
            .map(|c| {
                if model.coordinates[c].locked {
                    0.0
                } else {
                    0.3 + 0.01 * c as f64
                }
            })
            .collect();
        forward_kinematics(&model, &mut ws, q, &u, &zeros);
        muscle_geometry(&model, &ws, q, &u, &mut full, &mut g_full);
        muscle_geometry(&model, &ws, q, &u, &mut part, &mut g_part);
        assert_eq!(g_full.lengths, g_part.lengths, "frame {k}: lengths");
        assert_eq!(g_full.speeds, g_part.speeds, "frame {k}: speeds");
        for m in 0..model.muscles.len() {
            for &c in &independent {
                assert_eq!(
                    g_full.moment_arms[(c, m)].to_bits(),
                    g_part.moment_arms[(c, m)].to_bits(),
                    "frame {k}: {} about {}",
                    model.muscles[m].name,
                    model.coordinates[c].name
                );
            }
            for &c in &locked {
                let (a, b) = (g_full.moment_arms[(c, m)], g_part.moment_arms[(c, m)]);
                if a.to_bits() != b.to_bits() {
                    assert!(
                        b.is_nan() && !model.path_wraps[m].is_empty() && a != 0.0,
                        "frame {k}: {} about {}: {a} vs {b}",
                        model.muscles[m].name,
                        model.coordinates[c].name
                    );
                    skipped += 1;
                }
            }
        }
    }
    // The gastrocnemii cross the subtalar joint: their arms there are the ones skipped.
    assert!(skipped > 0, "no moment arm was skipped");
}
