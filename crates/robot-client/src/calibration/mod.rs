//! Calibration: the robot fits its own motion model from what the monitor shows it: [`WindowRecorder`] cuts its
//! walking into [`Window`]s between two monitor frames, and [`fit_motion`] fits the per-command model from them,
//! as the paper built its simulator from statistical samples of the real dog's walks (4.3). Learning in that model
//! is `app`'s (`search_in_model`), since it runs the same tests as `test`.
//!
//! Pure: nothing here talks to the world.

mod fit;
mod search;
mod windows;

pub use self::fit::{CommandFit, FittedMotion, PRIOR_PERIODS, fit_motion};
pub use self::search::{ModelLearning, ModelScore, ModelSearch, SearchOutcome};
pub use self::windows::{MAX_WINDOW_PERIODS, WINDOW_PERIODS, Window, WindowRecorder};
