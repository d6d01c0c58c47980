//! The transfer experiment (the paper's section 5: "transfer the results evolved in the simulation to real robots
//! in order to speed up the learning process"): a simulation learning per seed, then on-line learnings at the
//! paper's budget in a target world that stands for the real robot (from scratch, seeded from the simulation,
//! with the paper's and a noise-robust evaluation), the unrefined simulation controller, and random search, all
//! tested from the same starts in the target world.

mod config;
mod progress;
mod report;
mod run;

pub use self::config::{TransferCondition, TransferConfig};
pub use self::progress::{PROGRESS_FILE, TransferProgress};
pub use self::run::{
    HandWrittenOutcome, OnlineBehaviour, SavedSimulations, SimulationBehaviour, SimulationOutcome,
    Tested, TransferOutcome, TransferResults, online_seed, run_transfer, run_transfer_from,
    run_transfer_kept,
};
