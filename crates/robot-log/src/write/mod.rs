//! Writing the MCAP log: the [`McapLogger`] observer and the parts it is made of, each doing one thing: the file
//! ([`write_options`]: how our logs are written), the ground truth and its gaps, the metadata records, the frames
//! of a period, the static scene, the attachments and the provenance ([`Provenance`]), the levels of detail
//! ([`LogDetail`]), the fast JSON of the per-period messages, the second sink the live view plugs in
//! ([`LiveSink`]), and the [`ThreadedObserver`] that runs the logger on a thread of its own.

mod attachments;
mod detail;
mod frames;
mod json;
mod live_sink;
mod logger;
mod mcap_file;
mod metadata;
mod scene;
mod threaded;
mod truth_keeper;
mod words;

pub use self::attachments::{
    FLL_MEDIA_TYPE, IndividualEntry, JSON_MEDIA_TYPE, PopulationAttachment, Provenance,
    best_fll_name, fnv1a64, generation_best_name, population_name,
};
pub use self::detail::LogDetail;
pub use self::live_sink::{LiveNews, LiveSink, LiveTotals};
pub use self::logger::McapLogger;
pub use self::mcap_file::write_options;
pub use self::metadata::{LEARNING_METADATA, LIVE_METADATA};
pub use self::threaded::ThreadedObserver;
pub use self::truth_keeper::TRUTH_GAP_METADATA;
