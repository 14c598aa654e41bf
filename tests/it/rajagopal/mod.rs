//! Rajagopal et al. (2016) full-body model against OpenSim 4.6 (`../shared/data/opensim/
//! rajagopal2016`): inverse dynamics on all 39 coordinates, musculotendon lengths of the 80
//! muscles (42 wrapping over cylinders) and their moment arms.

mod inverse_dynamics;
mod kinematics;
mod paths;
mod pipeline;
mod smoothness;
mod static_optimization;

use crate::common;
use recruit::io::read_osim;
use recruit::model::{CoordinateKind, Model};
use std::path::{Path, PathBuf};

/// The data folder, or `None` (and the test returns) when the shared data is absent.
pub fn folder() -> Option<PathBuf> {
    common::shared_data().map(|d| d.join("opensim/rajagopal2016"))
}

/// The scaled model.
pub fn scaled_model(dir: &Path) -> Model {
    read_osim(dir.join("subject_scaled_walk.osim")).unwrap().0
}

/// The IK file's frames as model q (rad, m): OpenSim converts the rotational columns from
/// degrees except the coupled `knee_angle_*_beta`, which it wrote in radians.
pub fn ik_frames(dir: &Path, model: &Model) -> (Vec<f64>, Vec<Vec<f64>>) {
    let text = std::fs::read_to_string(dir.join("ik_output_walk.mot")).unwrap();
    let mut lines = text
        .lines()
        .skip_while(|l| !l.starts_with("endheader"))
        .skip(1);
    let header: Vec<&str> = lines.next().unwrap().split_whitespace().collect();
    let col: Vec<usize> = model
        .coordinate_names()
        .iter()
        .map(|n| header.iter().position(|h| h == n).unwrap())
        .collect();
    let mut times = Vec::new();
    let mut frames = Vec::new();
    for l in lines {
        let v: Vec<f64> = l.split_whitespace().map(|x| x.parse().unwrap()).collect();
        if v.is_empty() {
            continue;
        }
        times.push(v[0]);
        frames.push(
            model
                .coordinates
                .iter()
                .zip(&col)
                .map(|(c, &k)| {
                    if c.kind == CoordinateKind::Rotational && !c.name.ends_with("_beta") {
                        v[k].to_radians()
                    } else {
                        v[k]
                    }
                })
                .collect(),
        );
    }
    (times, frames)
}
