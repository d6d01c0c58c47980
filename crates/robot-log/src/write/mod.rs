//! Writing the MCAP log: the [`McapLogger`] observer, the topics and messages it writes ([`topics`], the schemas,
//! how many of them: [`LogDetail`]), the attachments and the provenance ([`Provenance`]),
//! the fast JSON of the per-period messages, and the [`ThreadedObserver`] that runs the logger on a thread of its
//! own.

mod attachments;
mod channel;
mod detail;
mod json;
mod logger;
mod scene;
pub(crate) mod schema;
mod threaded;

pub use self::attachments::{
    FLL_MEDIA_TYPE, IndividualEntry, JSON_MEDIA_TYPE, PopulationAttachment, Provenance,
    best_fll_name, fnv1a64, generation_best_name, population_name,
};
pub use self::channel::Channel;
pub use self::detail::LogDetail;
pub use self::logger::{LEARNING_METADATA, LIVE_METADATA, McapLogger, TRUTH_GAP_METADATA};
pub use self::schema::{
    CommandFitMessage, ControlPeriodMessage, FitnessMessage, GenerationMessage, PointMm, PoseMm,
    ReadingsMessage, RefitMessage, RunMessage, RunNumbering, Time, topics,
};
pub use self::threaded::ThreadedObserver;

pub(crate) use self::logger::write_options;
pub(crate) use self::scene::named_colour;
