//! End-to-end tests: the monitor server and the robot client over real TCP on loopback.

mod damaged_files;
mod fault_recovery;
mod link_faults;
mod live_view;
mod raw_client;
mod robot_calibrated;
mod robot_experiment;
mod robot_fsm_and_fitness;
mod robot_learning;
mod robot_log;
mod robot_reconnect;
mod robot_resume;
mod robot_search;
mod robot_transfer;
mod robot_trials;
mod run_directories;
mod server_poison;
mod server_protocol;
mod server_stall;
mod util;
