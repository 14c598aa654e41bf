//! `--compare` on the Rajagopal walk: EMG-driven forces beside the recruitment's, checked
//! against an independent solve of the recruitment setup and against the grid's own curves;
//! and its bad inputs.

use crate::common::cli::{recruit, repo, scratch, text};
use recruit::emg::{
    Cost, FactorSource, prepare, read_emg_setup, run_comparison, run_emg, virtual_muscle_model,
    write_outputs,
};
use recruit::pipeline::run_solve_with;
use recruit::recruit::Criterion;
use recruit::setup::{Override, read_setup_with};

#[test]
fn compare_on_the_rajagopal_walk_matches_a_direct_solve_and_the_grid() {
    let _data = require_data!();
    let setup = read_emg_setup(&repo("problems/rajagopal-emg-ankle.toml")).unwrap();
    let model = virtual_muscle_model(&setup).unwrap();
    let prepared = prepare(&setup).unwrap();
    let mut run = run_emg(&setup, &prepared, model.as_ref(), false).unwrap();
    let c = run_comparison(&setup, &prepared, &run, model.as_ref()).unwrap();

    // Every muscle of the ten channels, both default criteria, every frame of 0.45–1.02 s.
    let mapped: usize = setup.channels.entries.iter().map(|(_, m)| m.len()).sum();
    assert_eq!(setup.channels.entries.len(), 10);
    assert_eq!(c.muscles.len(), mapped);
    assert_eq!(
        c.criteria,
        [
            Criterion::MinMaxStrict,
            Criterion::Quadratic { linear_weight: 0.0 }
        ]
    );
    assert_eq!(c.time.len(), 58, "{:?}", c.time);
    assert!((c.time[0] - 0.45).abs() < 1e-9 && (c.time[57] - 1.02).abs() < 1e-9);
    assert_eq!(c.failed_frames, [0, 0]);
    for m in &c.muscles {
        assert!(m.emg_force.iter().all(|f| f.is_finite()), "{}", m.muscle);
        for r in &m.recruited {
            assert!(r.iter().all(|f| f.is_finite()), "{}", m.muscle);
        }
    }

    // Factors: the grid's squared-cost argmin for the grid muscles, 1.0 (uncalibrated) else.
    let [sol, gas] = run.grid.best_factors(Cost::Squared);
    for m in &c.muscles {
        let (f, src) = match m.muscle.as_str() {
            "soleus_r" => (sol, FactorSource::Grid("squared".into())),
            "gaslat_r" | "gasmed_r" => (gas, FactorSource::Grid("squared".into())),
            _ => (1.0, FactorSource::Uncalibrated),
        };
        assert_eq!((m.factor, &m.source), (f, &src), "{}", m.muscle);
    }

    // The EMG-driven soleus (and the two gastrocnemius heads summed) at the grid's factors is
    // the grid's own group curve at its argmin, read at the frame times (on the 1 kHz base).
    let parts = &run.grid.best_parts[Cost::Squared.number() - 1];
    let base = &prepared.main.target.time;
    let by = |name: &str| c.muscles.iter().find(|m| m.muscle == name).unwrap();
    for (k, &t) in c.time.iter().enumerate() {
        let i = ((t - base[0]) * 1000.0).round() as usize;
        assert!((base[i] - t).abs() < 1e-9);
        let s = by("soleus_r").emg_force[k];
        assert!(
            (s - parts[0][i]).abs() <= 1e-9 * parts[0][i].abs(),
            "{t}: {s} vs {}",
            parts[0][i]
        );
        let g = by("gaslat_r").emg_force[k] + by("gasmed_r").emg_force[k];
        assert!(
            (g - parts[1][i]).abs() <= 1e-9 * parts[1][i].abs(),
            "{t}: {g} vs {}",
            parts[1][i]
        );
    }

    // The recruited forces equal a separate solve of the recruitment setup on 0.60–0.62 s.
    let o = |k: &str, v: &str| Override::new(k, v, "test");
    let rec = read_setup_with(
        &repo("problems/rajagopal-walk.toml"),
        &[o("window.start", "0.60"), o("window.end", "0.62")],
    )
    .unwrap();
    let direct = run_solve_with(&rec, Criterion::Quadratic { linear_weight: 0.0 }).unwrap();
    let kd = direct
        .kinematics
        .time
        .iter()
        .position(|t| (t - 0.61).abs() < 1e-9)
        .unwrap();
    let kc = c.time.iter().position(|t| (t - 0.61).abs() < 1e-9).unwrap();
    let names = direct.model.muscle_names();
    for m in &c.muscles {
        let j = names.iter().position(|n| *n == m.muscle).unwrap();
        let (a, b) = (m.recruited[1][kc], direct.muscle_forces[(kd, j)]);
        assert!(
            (a - b).abs() <= 1e-6 * b.abs().max(1.0),
            "{}: {a} vs {b}",
            m.muscle
        );
    }

    // The files: one row per frame, one per muscle × criterion, a plot per muscle.
    run.comparison = Some(c);
    let out = scratch("emg", "compare");
    write_outputs(&out, &setup, &prepared, &run, &model.describe(), true).unwrap();
    let per_frame = std::fs::read_to_string(out.join("emg_compare.csv")).unwrap();
    assert_eq!(per_frame.lines().count(), 1 + 58);
    let header = per_frame.lines().next().unwrap();
    assert_eq!(header.split(',').count(), 1 + 3 * mapped);
    assert!(header.contains("soleus_r_emg_N,soleus_r_minmax_strict_N,soleus_r_quadratic_N"));
    let summary = std::fs::read_to_string(out.join("emg_compare_summary.csv")).unwrap();
    assert_eq!(summary.lines().count(), 1 + 2 * mapped);
    assert!(summary.contains("tibant_r,TA,1,false,"), "{summary}");
    for (_, muscles) in &setup.channels.entries {
        for m in muscles {
            for ext in ["png", "svg"] {
                assert!(
                    out.join(format!("emg_compare_{m}.{ext}")).is_file(),
                    "{m}.{ext}"
                );
            }
        }
    }
    let s: serde_json::Value =
        serde_json::from_str(&std::fs::read_to_string(out.join("emg_summary.json")).unwrap())
            .unwrap();
    assert_eq!(s["compare"]["muscles"].as_array().unwrap().len(), mapped);
}

/// The problem file with `from` replaced by `to`, written into a scratch folder.
fn edited(name: &str, from: &str, to: &str) -> std::path::PathBuf {
    let text_in = std::fs::read_to_string(repo("problems/rajagopal-emg-ankle.toml")).unwrap();
    assert!(text_in.contains(from), "{from}");
    let dir = scratch("emg", name);
    let p = dir.join(format!("{name}.toml"));
    std::fs::write(&p, text_in.replace(from, to)).unwrap();
    p
}

#[test]
fn a_missing_recruitment_setup_names_the_setting_and_the_file() {
    let p = edited(
        "nosetup",
        "setup = \"rajagopal-walk.toml\"",
        "setup = \"no-such-walk.toml\"",
    );
    let o = recruit(&["emg", p.to_str().unwrap(), "--compare", "--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("nosetup.toml")
            && t.contains("compare.setup")
            && t.contains("no-such-walk.toml"),
        "{t}"
    );
}

#[test]
fn an_unknown_criterion_is_named() {
    let p = edited(
        "badcrit",
        "criteria = [\"minmax-strict\", \"quadratic\"]",
        "criteria = [\"minmax-strict\", \"maxmin\"]",
    );
    let o = recruit(&["emg", p.to_str().unwrap(), "--compare", "--no-plots"]);
    assert_eq!(o.status.code(), Some(2), "{}", text(&o));
    let t = text(&o);
    assert!(
        t.contains("badcrit.toml") && t.contains("compare.criteria") && t.contains("maxmin"),
        "{t}"
    );
}
