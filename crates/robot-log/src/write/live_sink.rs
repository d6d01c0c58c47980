//! The logger's second sink, as the writer sees it: a live view that takes every message it wants without ever
//! making the logger wait, and tells what it did ([`LiveNews`], [`LiveTotals`]) for the log to write down. The
//! view itself (the Foxglove WebSocket server) is the `robot-live` crate's; the writer knows only this trait.

use std::fmt;
use std::net::SocketAddr;

use crate::channel::Channel;

/// A live view the logger publishes into: every message the file holds, and the control periods the file's level
/// of detail leaves out, on the same [`Channel`]s.
pub trait LiveSink: fmt::Debug + Send + Sync {
    /// Whether a message on `channel` is wanted now (a viewer is subscribed to it, or it is kept for viewers to
    /// come); a message nobody wants is not even encoded.
    fn wants(&self, channel: Channel) -> bool;

    /// Hands the message `payload` (JSON) on `channel`, logged at `time_ns`, to the view; never waits for a
    /// viewer.
    fn publish(&self, channel: Channel, time_ns: u64, payload: &[u8]);

    /// Tells the view the learning's time, `time_ns` on the log's clock, at every control period whether or not
    /// any of its messages is wanted, so that the view's clock follows the learning even for a viewer subscribed
    /// to none of them; never waits for a viewer.
    fn clock(&self, time_ns: u64);

    /// What happened since the last call (viewers that came, fell behind, left), for the log.
    fn take_news(&self) -> Vec<LiveNews>;

    /// What the view has done so far, the viewers still connected included.
    fn totals(&self) -> LiveTotals;
}

/// Something about the live view worth a line in the log.
#[derive(Debug, Clone, PartialEq, Eq)]
pub enum LiveNews {
    /// A viewer connected.
    Joined {
        /// Its address.
        peer: SocketAddr,
    },
    /// A viewer fell behind: this many of its oldest messages were dropped since the last news of it.
    Dropped {
        /// Its address.
        peer: SocketAddr,
        /// Messages dropped.
        messages: u64,
    },
    /// A viewer left (or was closed when the learning ended).
    Left {
        /// Its address.
        peer: SocketAddr,
        /// Messages it was sent.
        sent: u64,
        /// Messages dropped for it, in all.
        dropped: u64,
    },
    /// A connection was refused (too many viewers).
    Refused {
        /// Its address.
        peer: SocketAddr,
        /// Why.
        reason: String,
    },
}

impl fmt::Display for LiveNews {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        match self {
            LiveNews::Joined { peer } => write!(f, "live viewer {peer} connected"),
            LiveNews::Dropped { peer, messages } => write!(
                f,
                "live viewer {peer} reads slower than the learning writes: its {messages} oldest messages were \
                 dropped"
            ),
            LiveNews::Left {
                peer,
                sent,
                dropped,
            } => write!(
                f,
                "live viewer {peer} left: {sent} messages sent, {dropped} dropped"
            ),
            LiveNews::Refused { peer, reason } => {
                write!(f, "live viewer {peer} refused: {reason}")
            }
        }
    }
}

/// What the live view has done so far, over every viewer.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub struct LiveTotals {
    /// Viewers that connected.
    pub viewers: u64,
    /// Messages sent to viewers (each copy counts).
    pub sent: u64,
    /// Messages dropped because a viewer read too slowly.
    pub dropped: u64,
}
