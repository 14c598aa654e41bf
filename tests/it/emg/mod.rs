//! EMG-driven muscle forces (issue 15): the EMG chain on synthetic signals, the setup's bad
//! inputs, the grid on the Rajagopal walk, and `--compare` against the recruitment.

mod chain;
mod compare;
mod rajagopal;
mod setup_errors;
