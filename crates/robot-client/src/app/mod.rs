//! The client's jobs put together as the binary runs them: a whole learning ([`learn`], [`learn_logged`]) and a
//! test of a saved controller ([`test_controller`]), each over an embedded monitor, a remote one, or the
//! in-process world; and the [`Pacer`] that holds a learning to a pace a person can watch.

mod in_model;
mod learn;
mod pacing;
mod search;
mod test;

pub use self::in_model::{InModel, ModelRuns};
pub use self::learn::{LearnOptions, LearnOutcome, LearningLog, learn, learn_logged};
pub use self::pacing::Pacer;
pub use self::search::{SearchOutcome, search_for_the_ball};
pub use self::test::{TestOptions, TestReport, test_controller};
