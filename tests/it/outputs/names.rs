//! Every name recruit prints parses back to the same value.

use recruit::muscle::opensim::OpensimConvention;
use recruit::pipeline::PlotMuscles;
use recruit::recruit::{Criterion, OverloadFallback, SolveStatus};
use recruit::replay::{Cause, Derivatives, Feedback, Interpolation};
use recruit::setup::{FilterChoice, StrengthChoice, criterion_from_name};
use recruit::trial::{ReactionBody, ReactionFrame};
use std::fmt::Display;
use std::str::FromStr;

fn round_trip<T>(values: &[T])
where
    T: Display + FromStr + PartialEq + std::fmt::Debug,
    <T as FromStr>::Err: Display,
{
    for v in values {
        let printed = v.to_string();
        let back: T = printed
            .parse()
            .unwrap_or_else(|e| panic!("'{printed}' (printed for {v:?}) does not parse: {e}"));
        assert_eq!(&back, v, "'{printed}' parses to another value");
        assert!(
            !printed.contains('{') && !printed.contains("::"),
            "'{printed}' looks like Rust's Debug output"
        );
    }
}

#[test]
fn every_printed_criterion_parses_back_in_the_cli_and_the_setup_reader() {
    let all = [
        Criterion::Linear,
        Criterion::Quadratic { linear_weight: 0.0 },
        Criterion::Quadratic {
            linear_weight: 0.25,
        },
        Criterion::Polynomial { power: 3.0 },
        Criterion::Polynomial { power: 2.5 },
        Criterion::MinMaxStrict,
        Criterion::MinMaxAux {
            eps1: 1e-3,
            eps2: 1e-7,
        },
        Criterion::MinMax,
    ];
    round_trip(&all);
    for c in all {
        // The setup reader takes the same spelling as `criterion = "..."`.
        assert_eq!(
            criterion_from_name(&c.to_string(), None, None, None, None),
            Ok(c)
        );
    }
    assert_eq!(
        Criterion::Polynomial { power: 3.0 }.to_string(),
        "polynomial power=3"
    );
    assert_eq!(
        "poly3".parse::<Criterion>(),
        Ok(Criterion::Polynomial { power: 3.0 })
    );
    // Setup keys override the parameters of the name.
    assert_eq!(
        criterion_from_name("polynomial", Some(4.0), None, None, None),
        Ok(Criterion::Polynomial { power: 4.0 })
    );
    let e = "polynomial powr=3".parse::<Criterion>().unwrap_err();
    assert!(e.to_string().contains("takes power"), "{e}");
    assert!("polynomial power=1".parse::<Criterion>().is_err());
}

#[test]
fn every_printed_choice_parses_back() {
    round_trip(&SolveStatus::ALL);
    round_trip(&[OverloadFallback::PerBlock, OverloadFallback::PerFrame]);
    round_trip(&[
        StrengthChoice::Constant,
        StrengthChoice::VirtualMuscle,
        StrengthChoice::Hill,
        StrengthChoice::OpenSim(OpensimConvention::Corrected),
        StrengthChoice::OpenSim(OpensimConvention::AsReleased),
    ]);
    assert_eq!(
        "opensim".parse::<StrengthChoice>(),
        Ok(StrengthChoice::OpenSim(OpensimConvention::Corrected))
    );
    round_trip(&[
        FilterChoice::None,
        FilterChoice::Butterworth {
            cutoff_hz: 6.0,
            order: 4,
        },
        FilterChoice::OpenSim { cutoff_hz: 12.5 },
    ]);
    round_trip(&Interpolation::ALL);
    round_trip(&[Derivatives::Spline, Derivatives::FiniteDifference]);
    round_trip(&[
        Feedback::None,
        Feedback::cmc(0.3),
        Feedback::Spindle {
            length_gain: 2.0,
            velocity_gain: 0.1,
            delay_s: 0.025,
        },
    ]);
    round_trip(&Cause::ALL);
    round_trip(&[PlotMuscles::All, PlotMuscles::Top(12)]);
    round_trip(&[ReactionBody::Child, ReactionBody::Parent]);
    round_trip(&[
        ReactionFrame::Child,
        ReactionFrame::Parent,
        ReactionFrame::Ground,
    ]);
}

#[test]
fn json_carries_the_printed_spelling() {
    for c in Cause::ALL {
        let json = serde_json::to_string(&c).unwrap();
        assert_eq!(json, format!("\"{c}\""));
        assert_eq!(serde_json::from_str::<Cause>(&json).unwrap(), c);
    }
    let d = serde_json::to_string(&Derivatives::FiniteDifference).unwrap();
    assert_eq!(d, "\"fd\"");
}

#[test]
fn replay_sweep_choices_parse_back() {
    use recruit::pipeline::replay::{FeedbackMode, ForceMode};
    round_trip(&[
        ForceMode::Sampled(Interpolation::Hold),
        ForceMode::Sampled(Interpolation::Linear),
        ForceMode::Sampled(Interpolation::Cubic),
        ForceMode::Continuous,
    ]);
    round_trip(&[FeedbackMode::None, FeedbackMode::Pd, FeedbackMode::Spindle]);
}
