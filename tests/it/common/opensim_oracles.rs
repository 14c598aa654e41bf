//! Readers shared by the tests against OpenSim oracles (Static Optimization, JointReaction,
//! strength): tables that must exist, and the models with the actuators the OpenSim runs added.

use recruit::io::{read_actuators, read_osim};
use recruit::model::{ActuatorSpecKind, Model};
use recruit::motion::{Table, read_table};
use std::path::Path;

/// The table at `path`, or a panic naming the file and what is wrong.
pub fn table(path: &Path) -> Table {
    read_table(path).unwrap_or_else(|e| panic!("{e}"))
}

/// Column `name` of `t`, or a panic naming the table and the column.
pub fn column<'a>(t: &'a Table, name: &str) -> &'a [f64] {
    t.column(name)
        .unwrap_or_else(|| panic!("{}: no column '{name}'", t.source))
}

/// Gait10dof18musc's `subject01.osim` with `gait10dof_Reserve_Actuators.xml` appended
/// (`replace_force_set = false`), as the OpenSim runs had it; `data` is the shared data folder.
pub fn gait10dof_with_reserves(data: &Path) -> Model {
    let dir = data.join("opensim/gait10dof18musc");
    let (model, _) = read_osim(dir.join("subject01.osim")).unwrap();
    let (specs, _) = read_actuators(dir.join("gait10dof_Reserve_Actuators.xml"), &model).unwrap();
    let mut b = model.to_builder();
    b.actuators.extend(specs);
    b.build().unwrap()
}

/// Rajagopal's scaled model (in `dir`) with `cmc_actuators.xml` appended
/// (`replace_force_set = false`), as SO's AnalyzeTool has it: the file's PointActuators FX, FY,
/// FZ say `force_is_global` false (their default), but in the tool's model
/// (`opensim.AnalyzeTool(setup).getModel()`) it is true, so SO pushes the pelvis along ground
/// x, y, z (checked through the API; with body-fixed directions SO's own activations leave 6 N
/// unbalanced on pelvis_tz).
pub fn rajagopal_with_cmc_actuators(dir: &Path) -> Model {
    let (model, _) = read_osim(dir.join("subject_scaled_walk.osim")).unwrap();
    let (mut specs, _) = read_actuators(dir.join("cmc_actuators.xml"), &model).unwrap();
    for s in &mut specs {
        if let ActuatorSpecKind::Point {
            force_is_global, ..
        } = &mut s.kind
        {
            *force_is_global = true;
        }
    }
    let mut b = model.to_builder();
    b.actuators.extend(specs);
    b.build().unwrap()
}

/// The recruitment frame of `spec` at time `t` and state `(q, u, u̇)` with the trial's
/// external `loads` applied, assembled in `ws` (its strengths stay there for the caller).
pub fn frame_with_loads(
    spec: &recruit::trial::FrameSpec,
    ws: &mut recruit::trial::FrameWorkspace,
    t: f64,
    (q, u, udot): (&[f64], &[f64], &[f64]),
    loads: &recruit::io::ExternalLoads,
) -> recruit::recruit::Frame {
    let zero = recruit::dynamics::ExternalLoad {
        body: 0,
        force: recruit::spatial::Vec3::zeros(),
        point: recruit::spatial::Vec3::zeros(),
        torque: recruit::spatial::Vec3::zeros(),
    };
    let mut frame = spec.empty_frame();
    recruit::trial::recruitment_frame(
        spec,
        ws,
        t,
        q,
        u,
        udot,
        |w, out| {
            out.clear();
            out.resize(loads.len(), zero);
            loads.evaluate(t, w, out);
            Ok::<(), ()>(())
        },
        &mut frame,
    )
    .unwrap();
    frame
}
