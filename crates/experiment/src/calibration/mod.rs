//! The calibration experiment: the calibrated learning (the robot fits its own motion model from the monitor and
//! learns in it) on-line in target worlds, at the paper's budget of 300 runs per behaviour, against the paper's GA
//! on the same robot, the hand-written FLC and the controllers of the transfer experiment, every controller tested
//! from the same 1 000 starts per seed in the world it is claimed for.
//!
//! Each (world, seed) is a job on a worker thread with an in-process world of its own; the learning never reads
//! the world's configuration, only what its body and the monitor report.

mod report;
mod run;

pub use self::report::CalibrationResults;
pub use self::run::{
    Baseline, CalibrationConfig, CalibrationOutcome, CheckpointTest, ModelError, NamedWorld,
    TEST_SEED_STRIDE, run_calibration,
};
