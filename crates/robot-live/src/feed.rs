//! What the logger hands the live view ([`LiveFeed`]), and what every viewer has still to be sent.
//!
//! The logger's thread publishes each message once; it is copied into the queue of every viewer subscribed to its
//! channel, and that viewer's connection is woken. A queue is bounded in bytes: when a message does not fit, the
//! oldest ones go, and are counted. Publishing never waits for a viewer, only for the lock, which a connection
//! holds just long enough to take its whole queue.
//!
//! The scene (`/pitch`, `/bodies`) and the learning's history (`/learning/run`, `/learning/generation`) are kept,
//! so a viewer that subscribes mid-learning gets the pitch and the fitness curves so far at once.
//!
//! The feed also keeps the learning's clock: the latest log time it heard of, from the messages published and
//! from the logger's every control period. Each time a connection takes its queue it is handed, after the
//! messages, a time frame at that clock if the clock moved since its last one, so a viewer's time is the
//! latest message's and its time frames come at most as often as its connection drains (every 20 ms, or per
//! 64 KiB), never once per message. The feed names one session for its whole life, the same for every viewer.

use std::collections::{BTreeMap, VecDeque};
use std::net::SocketAddr;
use std::sync::atomic::{AtomicU64, AtomicUsize, Ordering};
use std::sync::{Arc, Mutex, MutexGuard};
use std::time::{SystemTime, UNIX_EPOCH};

use tokio::sync::Notify;

use robot_log::channel::Channel;
use robot_log::write::{LiveNews, LiveSink, LiveTotals};

use crate::protocol::{Subscription, channel_id, channel_of_id, message_data, time};

/// At most this many bytes of the learning's history are kept for viewers who join late (the runs and the
/// generations of the default learning are about 1 MB).
const HISTORY_BYTES: usize = 32 * 1024 * 1024;

/// A viewer's connection is woken as soon as this much waits in its queue; less waits for the connection's next
/// tick (every 20 ms), so a learning at full speed wakes it a few hundred times a second rather than once per
/// message.
pub(crate) const WAKE_BYTES: usize = 64 * 1024;

/// How many feeds this process has made: with the wall clock and the process id, it tells apart two learnings
/// started within one millisecond.
static FEEDS: AtomicU64 = AtomicU64::new(0);

/// The logger's end of the live view: a cheap handle, cloned into the logger.
#[derive(Debug, Clone)]
pub struct LiveFeed {
    shared: Arc<Shared>,
}

#[derive(Debug)]
struct Shared {
    /// Per channel, how many subscriptions viewers hold: a message nobody wants is not even encoded.
    subscriptions: [AtomicUsize; Channel::ALL.len()],
    /// The latest log time heard, plus one (0: nothing heard yet, so no time frame is sent before the
    /// learning's first message). An atomic, so that the logger's every period costs no lock.
    clock: AtomicU64,
    /// The session every viewer's `serverInfo` names: one per feed, so one per learning.
    session_id: String,
    state: Mutex<State>,
    max_queued_bytes: usize,
    max_viewers: usize,
}

#[derive(Debug, Default)]
struct State {
    viewers: BTreeMap<u64, Viewer>,
    next_viewer: u64,
    /// The last message of each scene channel.
    scene: BTreeMap<Channel, Kept>,
    /// The runs and generations so far, oldest first, bounded by [`HISTORY_BYTES`].
    history: VecDeque<(Channel, Kept)>,
    history_bytes: usize,
    news: Vec<LiveNews>,
    totals: LiveTotals,
}

/// A message kept for viewers to come.
#[derive(Debug, Clone)]
struct Kept {
    time_ns: u64,
    payload: Arc<[u8]>,
}

/// One connected viewer.
#[derive(Debug)]
struct Viewer {
    peer: SocketAddr,
    /// Its subscriptions: the viewer's id of each, and the channel.
    subscriptions: BTreeMap<u32, Channel>,
    queue: Queue,
    sent: u64,
    /// Of `queue.dropped`, how many the log was told of.
    dropped_told: u64,
    /// The time of the last time frame it was handed.
    time_sent: Option<u64>,
    wake: Arc<Notify>,
}

/// A viewer's frames still to be sent, bounded in bytes.
#[derive(Debug, Default)]
struct Queue {
    frames: VecDeque<Vec<u8>>,
    bytes: usize,
    /// Frames dropped to make room, in all.
    dropped: u64,
}

impl Queue {
    /// Queues `frame`, dropping the oldest frames while the queue would hold more than `max_bytes` (the newest
    /// frame always stays).
    fn push(&mut self, frame: Vec<u8>, max_bytes: usize) {
        self.bytes += frame.len();
        self.frames.push_back(frame);
        while self.bytes > max_bytes && self.frames.len() > 1 {
            if let Some(old) = self.frames.pop_front() {
                self.bytes -= old.len();
                self.dropped += 1;
            }
        }
    }
}

impl Viewer {
    /// Queues the message for every subscription of `channel`; says whether the viewer's connection should be
    /// woken now, its queue having reached [`WAKE_BYTES`] (else it takes the queue on its next tick).
    fn queue_message(
        &mut self,
        channel: Channel,
        time_ns: u64,
        payload: &[u8],
        max_bytes: usize,
    ) -> bool {
        let before = self.queue.bytes;
        for (subscription, _) in self.subscriptions.iter().filter(|(_, c)| **c == channel) {
            self.queue
                .push(message_data(*subscription, time_ns, payload), max_bytes);
        }
        before < WAKE_BYTES && self.queue.bytes >= WAKE_BYTES
    }
}

/// A viewer's place in the feed, for its connection.
#[derive(Debug)]
pub(crate) struct Seat {
    pub(crate) id: u64,
    pub(crate) wake: Arc<Notify>,
}

impl LiveFeed {
    /// A feed whose viewers each queue at most `max_queued_bytes`, with at most `max_viewers` at a time.
    pub(crate) fn new(max_queued_bytes: usize, max_viewers: usize) -> LiveFeed {
        // Unique among the learnings of this machine (time, process, feed): a resumed learning is a new process,
        // so it takes a new session (docs/live-view.md says why).
        let millis = SystemTime::now()
            .duration_since(UNIX_EPOCH)
            .map_or(0, |since| since.as_millis());
        let feed = FEEDS.fetch_add(1, Ordering::Relaxed);
        LiveFeed {
            shared: Arc::new(Shared {
                subscriptions: std::array::from_fn(|_| AtomicUsize::new(0)),
                clock: AtomicU64::new(0),
                session_id: format!("{millis}-{}-{feed}", std::process::id()),
                state: Mutex::new(State::default()),
                max_queued_bytes,
                max_viewers,
            }),
        }
    }

    /// The session every viewer of this learning is told of, whenever it connects.
    pub(crate) fn session_id(&self) -> &str {
        &self.shared.session_id
    }

    /// Moves the clock on to `time_ns` (never back).
    fn advance(&self, time_ns: u64) {
        self.shared
            .clock
            .fetch_max(time_ns.saturating_add(1), Ordering::Relaxed);
    }

    /// The latest log time heard, if any.
    fn now(&self) -> Option<u64> {
        self.shared.clock.load(Ordering::Relaxed).checked_sub(1)
    }

    fn state(&self) -> MutexGuard<'_, State> {
        // A connection that panicked while holding the lock left the state whole: every change is one step.
        self.shared
            .state
            .lock()
            .unwrap_or_else(std::sync::PoisonError::into_inner)
    }

    /// Seats a new viewer from `peer`, or refuses it (`Err` says why) when the view is full.
    pub(crate) fn join(&self, peer: SocketAddr) -> Result<Seat, String> {
        let mut state = self.state();
        if state.viewers.len() >= self.shared.max_viewers {
            let reason = format!(
                "{} viewers are connected already, the most this server serves",
                state.viewers.len()
            );
            state.news.push(LiveNews::Refused {
                peer,
                reason: reason.clone(),
            });
            return Err(reason);
        }
        let id = state.next_viewer;
        state.next_viewer += 1;
        let wake = Arc::new(Notify::new());
        state.viewers.insert(
            id,
            Viewer {
                peer,
                subscriptions: BTreeMap::new(),
                queue: Queue::default(),
                sent: 0,
                dropped_told: 0,
                time_sent: None,
                wake: Arc::clone(&wake),
            },
        );
        state.totals.viewers += 1;
        state.news.push(LiveNews::Joined { peer });
        Ok(Seat { id, wake })
    }

    /// Adds a viewer's subscriptions and queues, for each, what is kept of its channel (the scene, the history so
    /// far). `Err` says which subscription was refused and why (an unknown channel, an id in use); the ones
    /// before it stand.
    pub(crate) fn subscribe(
        &self,
        viewer: u64,
        subscriptions: &[Subscription],
    ) -> Result<(), String> {
        let max_bytes = self.shared.max_queued_bytes;
        let mut state = self.state();
        let State {
            viewers,
            scene,
            history,
            ..
        } = &mut *state;
        let Some(seated) = viewers.get_mut(&viewer) else {
            return Ok(());
        };
        for subscription in subscriptions {
            let Some(channel) = channel_of_id(subscription.channel_id) else {
                return Err(format!(
                    "channel {} is not advertised (the channels are 1 to {})",
                    subscription.channel_id,
                    channel_id(Channel::Generation)
                ));
            };
            if seated.subscriptions.contains_key(&subscription.id) {
                return Err(format!(
                    "subscription id {} is in use already",
                    subscription.id
                ));
            }
            seated.subscriptions.insert(subscription.id, channel);
            self.shared.subscriptions[channel.index()].fetch_add(1, Ordering::Relaxed);
            let frame = |kept: &Kept| message_data(subscription.id, kept.time_ns, &kept.payload);
            if let Some(kept) = scene.get(&channel) {
                seated.queue.push(frame(kept), max_bytes);
            }
            for (_, kept) in history.iter().filter(|(c, _)| *c == channel) {
                seated.queue.push(frame(kept), max_bytes);
            }
        }
        if !seated.queue.frames.is_empty() {
            seated.wake.notify_one();
        }
        Ok(())
    }

    /// Seats a viewer subscribed to `channels` (subscription ids 0, 1, …), for the logger's tests.
    #[cfg(test)]
    pub(crate) fn test_viewer(&self, channels: &[Channel]) -> u64 {
        let viewer = self.join("127.0.0.1:1".parse().unwrap()).unwrap().id;
        let subscriptions: Vec<Subscription> = (0..)
            .zip(channels)
            .map(|(id, channel)| Subscription {
                id,
                channel_id: channel_id(*channel),
            })
            .collect();
        self.subscribe(viewer, &subscriptions).unwrap();
        viewer
    }

    /// Ends a viewer's subscriptions; ids it does not hold are ignored, as the protocol asks.
    pub(crate) fn unsubscribe(&self, viewer: u64, ids: &[u32]) {
        let mut state = self.state();
        let Some(seated) = state.viewers.get_mut(&viewer) else {
            return;
        };
        for id in ids {
            if let Some(channel) = seated.subscriptions.remove(id) {
                self.shared.subscriptions[channel.index()].fetch_sub(1, Ordering::Relaxed);
            }
        }
    }

    /// Moves everything queued for `viewer` into `frames`, then a time frame at the clock if it moved since the
    /// viewer's last one.
    pub(crate) fn take_frames(&self, viewer: u64, frames: &mut Vec<Vec<u8>>) {
        let mut state = self.state();
        if let Some(seated) = state.viewers.get_mut(&viewer) {
            seated.sent += seated.queue.frames.len() as u64;
            seated.queue.bytes = 0;
            frames.extend(seated.queue.frames.drain(..));
            // Read under the lock: every message just taken counted its time before it was queued, so the time
            // frame is never behind them, and it is at most what the learning has reached.
            if let Some(now) = self.now()
                && seated.time_sent != Some(now)
            {
                frames.push(time(now));
                seated.time_sent = Some(now);
            }
        }
    }

    /// Removes a viewer (its connection ended), its subscriptions with it.
    pub(crate) fn leave(&self, viewer: u64) {
        let mut state = self.state();
        let Some(seated) = state.viewers.remove(&viewer) else {
            return;
        };
        for channel in seated.subscriptions.values() {
            self.shared.subscriptions[channel.index()].fetch_sub(1, Ordering::Relaxed);
        }
        state.totals.sent += seated.sent;
        state.totals.dropped += seated.queue.dropped;
        state.news.push(LiveNews::Left {
            peer: seated.peer,
            sent: seated.sent,
            dropped: seated.queue.dropped,
        });
    }
}

impl LiveSink for LiveFeed {
    /// Whether a message on `channel` is wanted now: a viewer is subscribed to it, or it is kept for viewers to
    /// come (the scene, the runs, the generations).
    fn wants(&self, channel: Channel) -> bool {
        kept(channel) || self.shared.subscriptions[channel.index()].load(Ordering::Relaxed) > 0
    }

    /// Hands every viewer subscribed to `channel` the message `payload` (JSON) logged at `time_ns`; never waits
    /// for a viewer.
    fn publish(&self, channel: Channel, time_ns: u64, payload: &[u8]) {
        self.advance(time_ns);
        let subscribed = self.shared.subscriptions[channel.index()].load(Ordering::Relaxed) > 0;
        if !subscribed && !kept(channel) {
            return;
        }
        let max_bytes = self.shared.max_queued_bytes;
        let mut state = self.state();
        if kept(channel) {
            let message = Kept {
                time_ns,
                payload: Arc::from(payload),
            };
            if let Channel::Run | Channel::Generation = channel {
                state.history_bytes += payload.len();
                state.history.push_back((channel, message));
                while state.history_bytes > HISTORY_BYTES {
                    let Some((_, old)) = state.history.pop_front() else {
                        break;
                    };
                    state.history_bytes -= old.payload.len();
                }
            } else {
                state.scene.insert(channel, message);
            }
        }
        if !subscribed {
            return;
        }
        for viewer in state.viewers.values_mut() {
            if viewer.queue_message(channel, time_ns, payload, max_bytes) {
                viewer.wake.notify_one();
            }
        }
    }

    /// Moves the clock on to `time_ns`; the viewers hear of it at their connection's next take.
    fn clock(&self, time_ns: u64) {
        self.advance(time_ns);
    }

    /// What happened since the last call (viewers that came, fell behind, left), for the log.
    fn take_news(&self) -> Vec<LiveNews> {
        let mut state = self.state();
        let mut news = std::mem::take(&mut state.news);
        for viewer in state.viewers.values_mut() {
            if viewer.queue.dropped > viewer.dropped_told {
                news.push(LiveNews::Dropped {
                    peer: viewer.peer,
                    messages: viewer.queue.dropped - viewer.dropped_told,
                });
                viewer.dropped_told = viewer.queue.dropped;
            }
        }
        news
    }

    /// What the live view has done so far, the viewers still connected included.
    fn totals(&self) -> LiveTotals {
        let state = self.state();
        let mut totals = state.totals;
        for viewer in state.viewers.values() {
            totals.sent += viewer.sent;
            totals.dropped += viewer.queue.dropped;
        }
        totals
    }
}

/// Whether `channel`'s messages are kept for viewers who join later.
fn kept(channel: Channel) -> bool {
    matches!(
        channel,
        Channel::Pitch | Channel::Bodies | Channel::Run | Channel::Generation
    )
}

#[cfg(test)]
mod tests {
    use super::*;

    fn peer() -> SocketAddr {
        "127.0.0.1:5000".parse().unwrap()
    }

    fn subscribe(feed: &LiveFeed, viewer: u64, id: u32, channel: Channel) {
        feed.subscribe(
            viewer,
            &[Subscription {
                id,
                channel_id: channel_id(channel),
            }],
        )
        .unwrap();
    }

    /// The message frames taken for `viewer` (its time frames left out).
    fn taken(feed: &LiveFeed, viewer: u64) -> Vec<Vec<u8>> {
        let mut frames = Vec::new();
        feed.take_frames(viewer, &mut frames);
        frames.retain(|frame| frame[0] != crate::protocol::TIME);
        frames
    }

    /// Every frame taken for `viewer`, time frames included.
    fn all_taken(feed: &LiveFeed, viewer: u64) -> Vec<Vec<u8>> {
        let mut frames = Vec::new();
        feed.take_frames(viewer, &mut frames);
        frames
    }

    #[test]
    fn a_time_frame_follows_the_messages_at_the_latest_time_and_only_when_it_moved() {
        let feed = LiveFeed::new(1 << 20, 4);
        let viewer = feed.join(peer()).unwrap().id;
        assert!(
            all_taken(&feed, viewer).is_empty(),
            "no time before the learning's first"
        );
        subscribe(&feed, viewer, 3, Channel::Tf);
        feed.publish(Channel::Tf, 100, b"{}");
        feed.publish(Channel::Tf, 200, b"{}");
        assert_eq!(
            all_taken(&feed, viewer),
            vec![
                message_data(3, 100, b"{}"),
                message_data(3, 200, b"{}"),
                time(200)
            ]
        );
        assert!(
            all_taken(&feed, viewer).is_empty(),
            "the clock did not move: no time frame"
        );
        // A period none of whose messages is wanted still moves the clock, and it never goes back.
        feed.clock(300);
        feed.clock(250);
        assert_eq!(all_taken(&feed, viewer), vec![time(300)]);
        let late = feed.join(peer()).unwrap().id;
        assert_eq!(
            all_taken(&feed, late),
            vec![time(300)],
            "a viewer that joins late hears the time at once, subscribed or not"
        );
        let totals = feed.totals();
        assert_eq!(totals.sent, 2, "time frames are not messages: {totals:?}");
    }

    #[test]
    fn one_feed_names_one_session_for_every_viewer_and_two_feeds_two() {
        let feed = LiveFeed::new(1 << 20, 4);
        assert_eq!(feed.session_id(), feed.clone().session_id());
        assert!(!feed.session_id().is_empty());
        assert_ne!(feed.session_id(), LiveFeed::new(1 << 20, 4).session_id());
    }

    #[test]
    fn a_message_reaches_only_the_subscriptions_of_its_channel() {
        let feed = LiveFeed::new(1 << 20, 4);
        let a = feed.join(peer()).unwrap().id;
        let b = feed.join(peer()).unwrap().id;
        assert!(!feed.wants(Channel::Tf));
        subscribe(&feed, a, 10, Channel::Tf);
        assert!(feed.wants(Channel::Tf));
        feed.publish(Channel::Tf, 5, b"{}");
        feed.publish(Channel::Log, 6, b"{}");
        assert_eq!(taken(&feed, a), vec![message_data(10, 5, b"{}")]);
        assert!(taken(&feed, b).is_empty());
        feed.unsubscribe(a, &[10, 99]);
        assert!(!feed.wants(Channel::Tf));
    }

    #[test]
    fn a_late_subscriber_gets_the_scene_and_the_history_first() {
        let feed = LiveFeed::new(1 << 20, 4);
        feed.publish(Channel::Pitch, 0, b"old pitch");
        feed.publish(Channel::Pitch, 1, b"pitch");
        feed.publish(Channel::Generation, 2, b"g0");
        feed.publish(Channel::Run, 3, b"r0");
        feed.publish(Channel::Generation, 4, b"g1");
        let viewer = feed.join(peer()).unwrap().id;
        subscribe(&feed, viewer, 1, Channel::Pitch);
        subscribe(&feed, viewer, 2, Channel::Generation);
        assert_eq!(
            taken(&feed, viewer),
            vec![
                message_data(1, 1, b"pitch"),
                message_data(2, 2, b"g0"),
                message_data(2, 4, b"g1")
            ]
        );
    }

    #[test]
    fn a_full_queue_drops_its_oldest_messages_and_counts_them() {
        let frame_bytes = message_data(0, 0, b"0123456789").len();
        let feed = LiveFeed::new(3 * frame_bytes, 4);
        let viewer = feed.join(peer()).unwrap().id;
        subscribe(&feed, viewer, 0, Channel::Tf);
        for time in 0..10 {
            feed.publish(Channel::Tf, time, b"0123456789");
        }
        let frames = taken(&feed, viewer);
        assert_eq!(
            frames,
            (7..10)
                .map(|time| message_data(0, time, b"0123456789"))
                .collect::<Vec<_>>()
        );
        let news = feed.take_news();
        assert!(news.contains(&LiveNews::Dropped {
            peer: peer(),
            messages: 7
        }));
        assert!(feed.take_news().is_empty(), "drops are told once");
        feed.leave(viewer);
        assert_eq!(
            feed.take_news(),
            vec![LiveNews::Left {
                peer: peer(),
                sent: 3,
                dropped: 7
            }]
        );
        assert_eq!(
            feed.totals(),
            LiveTotals {
                viewers: 1,
                sent: 3,
                dropped: 7
            }
        );
        assert!(
            !feed.wants(Channel::Tf),
            "a viewer's subscriptions leave with it"
        );
    }

    #[test]
    fn viewers_beyond_the_most_are_refused_and_bad_subscriptions_named() {
        let feed = LiveFeed::new(1 << 20, 1);
        let viewer = feed.join(peer()).unwrap().id;
        assert!(feed.join(peer()).unwrap_err().contains("1 viewers"));
        let unknown = feed
            .subscribe(
                viewer,
                &[Subscription {
                    id: 1,
                    channel_id: 77,
                }],
            )
            .unwrap_err();
        assert!(
            unknown.contains("channel 77 is not advertised"),
            "{unknown}"
        );
        subscribe(&feed, viewer, 1, Channel::Log);
        let again = feed
            .subscribe(
                viewer,
                &[Subscription {
                    id: 1,
                    channel_id: channel_id(Channel::Tf),
                }],
            )
            .unwrap_err();
        assert!(again.contains("in use"), "{again}");
    }
}
