//! A client's outbox: every frame waiting to be written to one client, bounded in bytes, not in frames.
//!
//! The hub (under its lock, from any connection's task) and the client's own connection put frames in; only the
//! client's connection takes them out and writes them, without ever waiting on the socket. So a client that stops
//! reading costs its own queue and nothing else: pushes that do not fit are dropped and counted, and a reply that
//! does not fit means the client asks faster than it reads, which closes it.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicU64, AtomicUsize, Ordering};

use tokio::sync::mpsc;

/// The sending side of a client's outbox; cheap to clone, one clone in the hub and one in the connection.
#[derive(Clone)]
pub(crate) struct Outbox {
    sender: mpsc::UnboundedSender<Queued>,
    state: Arc<State>,
}

/// The receiving side, owned by the client's connection.
pub(crate) struct Inbox {
    receiver: mpsc::UnboundedReceiver<Queued>,
    state: Arc<State>,
}

/// What the connection takes out of its inbox.
#[derive(Debug, PartialEq)]
pub(crate) enum Queued {
    /// A frame to write, without its newline.
    Frame(String),
    /// A reply did not fit: the client asks faster than it reads, and its connection closes.
    Overflowed,
}

struct State {
    /// The most bytes that may wait: in the channel, and taken out but not yet written.
    limit: usize,
    /// The bytes waiting now, each frame counted with its newline.
    queued: AtomicUsize,
    /// Pushes dropped since the connection last reported them.
    dropped: AtomicU64,
    /// A reply did not fit (and [`Queued::Overflowed`] was sent).
    overflowed: AtomicBool,
}

/// A new outbox that holds at most `limit` bytes.
pub(crate) fn outbox(limit: usize) -> (Outbox, Inbox) {
    let (sender, receiver) = mpsc::unbounded_channel();
    let state = Arc::new(State {
        limit,
        queued: AtomicUsize::new(0),
        dropped: AtomicU64::new(0),
        overflowed: AtomicBool::new(false),
    });
    (
        Outbox {
            sender,
            state: Arc::clone(&state),
        },
        Inbox { receiver, state },
    )
}

impl Outbox {
    /// Queues a frame the server pushes on its own (an event, subscribed positions); one that does not fit is
    /// dropped and counted.
    pub(crate) fn push(&self, line: String) {
        if !self.offer(line) {
            self.state.dropped.fetch_add(1, Ordering::Relaxed);
        }
    }

    /// Queues a reply; one that does not fit marks the outbox overflowed, and the connection closes.
    pub(crate) fn reply(&self, line: String) {
        if !self.offer(line) && !self.state.overflowed.swap(true, Ordering::Relaxed) {
            // Behind every frame already queued; a closed receiver has nobody left to tell.
            let _ = self.sender.send(Queued::Overflowed);
        }
    }

    /// Queues `line` if it fits; a closed receiver (the connection is ending) takes it as written.
    fn offer(&self, line: String) -> bool {
        let bytes = line.len() + 1;
        let reserved =
            self.state
                .queued
                .fetch_update(Ordering::Relaxed, Ordering::Relaxed, |queued| {
                    (queued + bytes <= self.state.limit).then_some(queued + bytes)
                });
        if reserved.is_err() {
            return false;
        }
        if self.sender.send(Queued::Frame(line)).is_err() {
            self.state.queued.fetch_sub(bytes, Ordering::Relaxed);
        }
        true
    }
}

impl Inbox {
    /// The next item put in, waiting for one.
    pub(crate) async fn recv(&mut self) -> Option<Queued> {
        self.receiver.recv().await
    }

    /// The next item put in, if one is waiting.
    pub(crate) fn try_recv(&mut self) -> Option<Queued> {
        self.receiver.try_recv().ok()
    }

    /// Gives back the room of `bytes` written to the socket.
    pub(crate) fn written(&self, bytes: usize) {
        self.state.queued.fetch_sub(bytes, Ordering::Relaxed);
    }

    /// How many pushes were dropped since the last call.
    pub(crate) fn take_dropped(&self) -> u64 {
        self.state.dropped.swap(0, Ordering::Relaxed)
    }

    /// The bytes waiting now.
    #[cfg(test)]
    pub(crate) fn queued(&self) -> usize {
        self.state.queued.load(Ordering::Relaxed)
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn pushes_beyond_the_limit_are_dropped_and_counted() {
        let (outbox, mut inbox) = outbox(100);
        for _ in 0..10 {
            outbox.push("x".repeat(29));
        }
        // Three frames of 30 bytes fit in 100, the fourth does not.
        assert_eq!(inbox.queued(), 90);
        assert_eq!(inbox.take_dropped(), 7);
        assert_eq!(inbox.take_dropped(), 0);
        let Some(Queued::Frame(taken)) = inbox.try_recv() else {
            panic!("a frame was queued");
        };
        inbox.written(taken.len() + 1);
        assert_eq!(inbox.queued(), 60);
        outbox.push("y".repeat(29));
        assert_eq!(inbox.queued(), 90);
        assert_eq!(inbox.take_dropped(), 0);
    }

    #[test]
    fn a_reply_that_does_not_fit_overflows_the_outbox() {
        let (outbox, mut inbox) = outbox(100);
        outbox.reply("x".repeat(60));
        outbox.reply("x".repeat(60));
        outbox.reply("x".repeat(60));
        assert_eq!(inbox.queued(), 61);
        assert_eq!(inbox.try_recv(), Some(Queued::Frame("x".repeat(60))));
        // Said once, behind the frames queued before it.
        assert_eq!(inbox.try_recv(), Some(Queued::Overflowed));
        assert_eq!(inbox.try_recv(), None);
        assert_eq!(inbox.take_dropped(), 0, "a reply is never dropped silently");
    }
}
