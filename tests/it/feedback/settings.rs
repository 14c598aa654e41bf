//! The `[feedback]` table: per-muscle delays by distal joint, the gain table, and bad settings
//! as errors that name the key.

use recruit::feedback::{
    AfferentKind, FeedbackError, FeedbackSection, MuscleStates, Offset, reflex_law,
};
use recruit::model::Model;

use crate::common::models::seed_model;

const VIRTUAL_MUSCLE: MuscleStates = MuscleStates {
    fibre_length: true,
    tendon_force: true,
};
const FORCE_ONLY: MuscleStates = MuscleStates {
    fibre_length: false,
    tendon_force: true,
};

fn section(toml_text: &str) -> FeedbackSection {
    toml::from_str(toml_text).unwrap_or_else(|e| panic!("{e}"))
}

fn homonymous_all(model: &Model) -> String {
    model
        .muscles
        .iter()
        .map(|m| {
            format!(
                "[[reflex]]\nto = \"{}\"\nafferent = \"ia\"\ngain = 0.001\n",
                m.name
            )
        })
        .collect()
}

#[test]
fn default_delays_follow_the_most_distal_joint() {
    let model = seed_model();
    let states = vec![VIRTUAL_MUSCLE; model.muscles.len()];
    let s = section(&homonymous_all(&model))
        .validate(&model, &states)
        .unwrap();
    let delay = |name: &str| s.muscle_delays[model.muscle_index(name).unwrap()];
    // Geyer & Herr 2010: ankle 20 ms, knee 10 ms, hip 5 ms; two-joint muscles the distal one.
    for (name, expected) in [
        ("soleus_r", 0.020),
        ("tib_ant_r", 0.020),
        ("gastroc_r", 0.020), // knee + ankle
        ("vasti_r", 0.010),
        ("bifemsh_r", 0.010),
        ("hamstrings_r", 0.010), // hip + knee
        ("rect_fem_r", 0.010),   // hip + knee
        ("glut_max_r", 0.005),
        ("iliopsoas_r", 0.005),
    ] {
        assert_eq!(delay(name), expected, "{name}");
    }
    // A heteronymous loop takes half of each muscle's loop delay.
    let s = section(
        "delay_scale = 2.0\n[[reflex]]\nto = \"tib_ant_r\"\nfrom = \"vasti_r\"\nafferent = \"ib\"\ngain = -0.5\noffset = 3.0\n",
    )
    .validate(&model, &states)
    .unwrap();
    assert_eq!(s.loops.len(), 1);
    assert!((s.loops[0].delay - 2.0 * 0.5 * (0.020 + 0.010)).abs() < 1e-15);
    assert_eq!(s.loops[0].offset, Offset::Rate(3.0));
    assert_eq!(s.loops[0].afferent, AfferentKind::Ib);
}

#[test]
fn partial_feedback_scales_and_filters_loops() {
    let model = seed_model();
    let states = vec![VIRTUAL_MUSCLE; model.muscles.len()];
    let s = section(
        "[[reflex]]\nto = \"soleus_r\"\nafferent = \"ib\"\ngain = 0.004\n\
         [[reflex]]\nto = \"tib_ant_r\"\nfrom = \"soleus_r\"\nafferent = \"ia\"\ngain = -0.002\noffset = 50.0\n",
    )
    .validate(&model, &states)
    .unwrap();
    let half = s.restricted(&[AfferentKind::Ia], 0.5, 0.0);
    assert_eq!(half.loops.len(), 1);
    assert_eq!(half.loops[0].gain, -0.001);
    assert_eq!(half.loops[0].delay, 0.0);
    // The reflex law: u = u_ff + Σ K·(r − offset)⁺, inhibition clipped where r < offset.
    let n = model.muscles.len();
    let u_ff = vec![0.1; n];
    let mut u = vec![0.0; n];
    let sol = model.muscle_index("soleus_r").unwrap();
    let ta = model.muscle_index("tib_ant_r").unwrap();
    reflex_law(&u_ff, &s.loops, |l| [(60.0, 10.0), (70.0, 50.0)][l], &mut u);
    assert!((u[sol] - (0.1 + 0.004 * 50.0)).abs() < 1e-15);
    assert!((u[ta] - (0.1 - 0.002 * 20.0)).abs() < 1e-15);
    reflex_law(&u_ff, &s.loops, |l| [(5.0, 10.0), (40.0, 50.0)][l], &mut u);
    assert_eq!(u[sol], 0.1);
    assert_eq!(u[ta], 0.1);
}

fn err(text: &str, states: &[MuscleStates]) -> FeedbackError {
    let model = seed_model();
    section(text).validate(&model, states).unwrap_err()
}

#[test]
fn bad_settings_name_the_key() {
    let model = seed_model();
    let vm = vec![VIRTUAL_MUSCLE; model.muscles.len()];
    let e = err("delay = { soleus_r = -0.01 }", &vm);
    assert!(matches!(e, FeedbackError::NegativeDelay { .. }), "{e}");
    assert!(e.to_string().contains("delay.soleus_r"), "{e}");
    let e = err("delay_scale = -1.0", &vm);
    assert!(e.to_string().contains("delay_scale"), "{e}");
    let e = err(
        "[[reflex]]\nto = \"soleus\"\nafferent = \"ib\"\ngain = 1.0\n",
        &vm,
    );
    assert!(matches!(e, FeedbackError::UnknownMuscle { .. }), "{e}");
    assert!(
        e.to_string().contains("reflex[0].to") && e.to_string().contains("'soleus'"),
        "{e}"
    );
    let e = err(
        "[[reflex]]\nto = \"soleus_r\"\nfrom = \"vastus\"\nafferent = \"ib\"\ngain = 1.0\n",
        &vm,
    );
    assert!(e.to_string().contains("reflex[0].from"), "{e}");
    let e = err("delay = { tibialis = 0.02 }", &vm);
    assert!(e.to_string().contains("delay.tibialis"), "{e}");
    let e = err(
        "[[reflex]]\nto = \"soleus_r\"\nafferent = \"iii\"\ngain = 1.0\n",
        &vm,
    );
    assert!(e.to_string().contains("reflex[0].afferent"), "{e}");
    // A spindle on a muscle without fibre states (the force-driven replay's muscles).
    let forces = vec![FORCE_ONLY; model.muscles.len()];
    let e = err(
        "[[reflex]]\nto = \"soleus_r\"\nafferent = \"ib\"\ngain = 1.0\n\
         [[reflex]]\nto = \"tib_ant_r\"\nfrom = \"soleus_r\"\nafferent = \"ii\"\ngain = -1.0\n",
        &forces,
    );
    assert!(matches!(e, FeedbackError::MissingState { .. }), "{e}");
    assert!(
        e.to_string().contains("reflex[1].afferent") && e.to_string().contains("soleus_r"),
        "{e}"
    );
    let e = err("ia_model = \"hasan\"", &vm);
    assert!(e.to_string().contains("ia_model"), "{e}");
    // Unknown keys are errors too (serde's message names them).
    let e = toml::from_str::<FeedbackSection>("delays = 1").unwrap_err();
    assert!(e.to_string().contains("delays"), "{e}");
}
