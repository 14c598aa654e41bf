//! The integration tests as one binary (one link step in CI), modules by area; shared
//! fixtures (models, the counting allocator, CLI helpers, oracle readers) live in `common`.

#[macro_use]
mod common;

mod batch;
mod cli;
mod compare;
mod double_pendulum;
mod dynamics;
mod emg;
mod feedback;
mod fuzz;
mod hostile;
mod integrator;
mod motion;
mod opensim_static_optimization;
mod opensim_strength;
mod osim;
mod outputs;
mod pipeline_id;
mod plot_render;
mod rajagopal;
mod reactions;
mod recruitment;
mod replay;
mod seed;
mod setup_files;
mod validation;
mod virtual_muscle;
