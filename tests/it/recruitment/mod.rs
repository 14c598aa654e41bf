mod closed_forms;
mod gait_robustness;
mod minmax;
mod minmax_degenerate;
mod minmax_fast;
mod optimality;
mod per_frame;
mod robustness;
