//! The on-line learning (paper 3, 4.2): one GA individual per run of a learned behaviour, scored by the paper's
//! fitness from the monitor's positions, everything that resumes checkpointed after every run, and what happens
//! told to a [`LearningObserver`]; what can be asked of it from outside while it runs, in [`LearningControls`].

mod calibrated;
mod checkpoint;
mod config;
mod controls;
mod episode;
mod evaluation;
mod fitness;
mod learner;
mod observer;
mod records;
mod run_directory;
mod run_end;
mod seed_population;
mod state;
mod stop;
mod summary;
mod time_budget;

pub use self::calibrated::{
    CalibratedBehaviour, CalibrationState, MODEL_SUBSTEPS, RefitRecord, Tally, WORSE_BEYOND_NOISE,
    model_world,
};
pub use self::checkpoint::Checkpoint;
pub use self::config::{
    CalibratedConfig, EpisodeStarts, LearningConfig, MAX_DETECTION_RETRIES, MAX_GENERATIONS,
    MAX_MODEL_STARTS, MAX_POPULATION, MAX_RUN_TIME_S, MAX_RUNS_PER_INDIVIDUAL, MIN_RUN_TIME_S,
    Method, Schedule, default_targets,
};
pub use self::controls::{
    ControlChange, ControlsSnapshot, KEEP_ALIVE, LearningControls, Pace, Phase,
};
pub use self::evaluation::{Evaluation, FitnessMemory, Remembered};
pub use self::fitness::{FITNESS_DISTANCE_MM, Fitness};
pub use self::learner::Learner;
pub use self::observer::{LearningObserver, NoopObserver};
pub use self::records::{ControlPeriodRecord, DiscardedRun, RunRecord, TransitionRecord};
pub use self::run_directory::{FITTED_WORLD_FILE, LOCK_FILE, LOG_FILE, RunDirectory};
pub use self::seed_population::{SeedKind, SeedPopulation, SeedSource};
pub use self::state::{LearningState, Trials};
pub use self::stop::StopFlag;
pub use self::summary::{BehaviourSummary, LearningSummary};
pub use self::time_budget::TimeBudget;

pub(crate) use self::episode::random_start;
pub(crate) use self::run_end::{detect_end, robot_pose};
pub(crate) use self::seed_population::check_fits;
