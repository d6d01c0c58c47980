//! A learning's MCAP log read back, also one cut short by a killed learning or damaged, and what is made of it:
//!
//! - [`Review`]: the log streamed record by record up to its end or its first damage (trusting no length the file
//!   states, holding one chunk at a time), with the configuration, the generations, the runs, the refits, the
//!   attachments and the paths of the runs it can draw; printed as `robot-client review` prints it;
//! - [`write_plots_as`]: its figures, handed to `robot-plots` as plain data ([`fitness_curve`], a run's
//!   trajectory);
//! - [`recover`]: what could be read written into a new, whole and indexed file (`review --recover`);
//! - [`review`]: the command as one call.
//!
//! It decodes the messages with `robot-log`'s schemas and never writes a learning's log.

mod choice;
mod error;
mod figures;
mod item;
mod options;
mod paths;
mod record_body;
mod records;
mod recover;
mod review;
mod text;

#[cfg(test)]
mod round_trip;
#[cfg(test)]
mod tests;

pub use self::choice::RunChoice;
pub use self::error::ReviewError;
pub use self::figures::{fitness_curve, write_plots, write_plots_as};
pub use self::options::{ReviewOptions, ReviewOutcome, review};
pub use self::paths::RunPath;
pub use self::recover::{Recovery, recover};
pub use self::review::{LogAttachment, Readable, Review, Trajectory};
