//! The `positions` frame, the one the server writes most: the overhead camera's frame (and, for a subscription
//! that asked, the ground truth) encoded once per step and wrapped for every client that gets it.
//!
//! A frame written here is byte for byte what [`encode`] writes for the [`ResponseFrame`](crate::ResponseFrame)
//! holding the same [`Response::Positions`](crate::Response::Positions); only the encoding of the observation and of the truth is
//! shared between the frames of one step, which a server with many subscribers would otherwise repeat per client.

use std::fmt::Write;
use std::sync::Arc;

use sim::OverheadObservation;

use crate::codec::encode;
use crate::response::GroundTruth;

/// A camera frame encoded once, for any number of `positions` frames; cloning it shares the text.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EncodedObservation(Arc<str>);

impl EncodedObservation {
    /// Encodes `observation` as the `observation` field of a `positions` frame.
    #[must_use]
    pub fn new(observation: &OverheadObservation) -> EncodedObservation {
        EncodedObservation(encode(observation).into())
    }

    /// The encoded JSON object.
    #[must_use]
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// The ground truth of one step encoded once, for the `positions` frames of every subscription that asked for it.
#[derive(Debug, Clone, PartialEq, Eq)]
pub struct EncodedTruth(String);

impl EncodedTruth {
    /// Encodes `truth` as the `truth` field of a `positions` frame.
    #[must_use]
    pub fn new(truth: &GroundTruth) -> EncodedTruth {
        EncodedTruth(encode(truth))
    }

    /// The encoded JSON object.
    #[must_use]
    pub fn as_str(&self) -> &str {
        &self.0
    }
}

/// A `positions` frame (a reply to request `id`, or a push when `None`) as one line without its newline.
#[must_use]
pub fn positions_frame(
    id: Option<u64>,
    observation: &EncodedObservation,
    truth: Option<&EncodedTruth>,
) -> String {
    let mut line = String::new();
    write_positions_frame(&mut line, id, observation, truth);
    line
}

/// Appends the frame of [`positions_frame`] to `out`, so that a batch of frames is written into one text.
pub fn write_positions_frame(
    out: &mut String,
    id: Option<u64>,
    observation: &EncodedObservation,
    truth: Option<&EncodedTruth>,
) {
    out.push_str(r#"{"id":"#);
    match id {
        // Writing into a `String` cannot fail.
        Some(id) => {
            let _ = write!(out, "{id}");
        }
        None => out.push_str("null"),
    }
    out.push_str(r#","type":"positions","observation":"#);
    out.push_str(observation.as_str());
    if let Some(truth) = truth {
        out.push_str(r#","truth":"#);
        out.push_str(truth.as_str());
    }
    out.push('}');
}

#[cfg(test)]
mod tests;
