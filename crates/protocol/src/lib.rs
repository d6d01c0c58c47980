//! The wire protocol between the robot and the global monitor: every frame both sides exchange, and how a line of
//! text becomes one.
//!
//! Frames are single lines of JSON (see `PROTOCOL.md`). Requests carry an `id` that the reply echoes; frames the
//! server pushes on its own (events, subscribed positions) carry `"id": null`. The server (`monitor-server`) and
//! the clients (`robot-client`, the log's truth reader) both depend on this crate and on nothing of each other, so
//! both sides agree on the shapes by construction. The values the frames carry (poses, readings, events) are
//! `sim`'s serde types.
//!
//! The crate's map:
//!
//! - [`Request`] and [`RequestFrame`]: what a client asks, with its id;
//! - [`Response`] and [`ResponseFrame`]: what the server answers or pushes, with [`SessionFacts`], [`ClockMode`],
//!   [`GroundTruth`] and the [`ErrorCode`]s;
//! - [`decode_request`] and [`encode`]: a line into a request, a frame into a line;
//! - [`EncodedObservation`], [`EncodedTruth`] and [`positions_frame`]: the `positions` frame around a camera frame
//!   encoded once for every client that gets it.

mod codec;
mod positions;
mod request;
mod response;

pub use self::codec::{DEFAULT_MAX_FRAME_BYTES, DecodeFailure, decode_request, encode};
pub use self::positions::{
    EncodedObservation, EncodedTruth, positions_frame, write_positions_frame,
};
pub use self::request::{MAX_BATCH, PROTOCOL_VERSION, Request, RequestFrame, Role};
pub use self::response::{
    ClockMode, ErrorCode, GroundTruth, Response, ResponseFrame, SessionFacts,
};
