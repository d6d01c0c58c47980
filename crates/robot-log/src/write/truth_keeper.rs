//! The log's ground truth, asked once per control period: the source, and the stretches of periods without the
//! truth, which the log writes down (a `/log` warning when one opens, and a [`TRUTH_GAP_METADATA`] record when it
//! closes).

use std::collections::BTreeMap;

use crate::error::LogError;
use crate::truth::{GroundTruth, TruthFrame};

/// The name of the metadata record written for every stretch of control periods the log has no ground truth for
/// (its source's connection was lost): `start_ns` (the log time of the first period without it), `end_ns` (of the
/// first period with it again; empty when it never came back), `periods` (how many went without), `reason`.
pub const TRUTH_GAP_METADATA: &str = "truth_gap";

/// What the log is to write down about its truth, in this order.
#[derive(Debug)]
pub(super) enum TruthNote {
    /// A `/log` warning (its name `ground_truth`) at log time `time_ns`.
    Warning {
        /// The log time.
        time_ns: u64,
        /// The warning.
        text: String,
    },
    /// A gap closed: the fields of its [`TRUTH_GAP_METADATA`] record.
    Gap(BTreeMap<String, String>),
}

/// A stretch of control periods without the ground truth, still open.
#[derive(Debug, Clone)]
struct TruthGap {
    /// The log time of its first period.
    start_ns: u64,
    /// How many periods it has lasted so far.
    periods: u64,
    /// Why the truth went missing.
    reason: String,
    /// The source's connection is lost: it is not asked again until the session reopens and it reconnects.
    awaiting_session: bool,
}

/// The source of the log's ground truth (dropped when it fails for good) and the gap in it under way.
#[derive(Debug)]
pub(super) struct TruthKeeper<G> {
    source: Option<G>,
    gap: Option<TruthGap>,
}

impl<G> TruthKeeper<G> {
    /// The truth read from `source`.
    pub(super) fn new(source: G) -> Self {
        TruthKeeper {
            source: Some(source),
            gap: None,
        }
    }

    /// Whether the source is still there.
    pub(super) fn has_source(&self) -> bool {
        self.source.is_some()
    }

    /// The gap under way, opened at `time_ns` if none is; `awaiting_session` says whether the source waits for
    /// the session to reopen.
    fn open_gap(
        &mut self,
        time_ns: u64,
        reason: &LogError,
        awaiting_session: bool,
    ) -> &mut TruthGap {
        let gap = self.gap.get_or_insert_with(|| TruthGap {
            start_ns: time_ns,
            periods: 0,
            reason: reason.to_string(),
            awaiting_session,
        });
        gap.awaiting_session = awaiting_session;
        gap
    }

    /// Closes the gap under way, if any, into `notes`: a warning and a [`TRUTH_GAP_METADATA`] record. `end_ns` is
    /// the log time of the first period with truth again, `None` when the log ends without it (at `now_ns`).
    pub(super) fn close_gap(
        &mut self,
        end_ns: Option<u64>,
        now_ns: u64,
        notes: &mut Vec<TruthNote>,
    ) {
        let Some(gap) = self.gap.take() else {
            return;
        };
        let seconds = |ns: u64| ns as f64 * 1e-9;
        let text = match end_ns {
            Some(end) => format!(
                "the ground truth is back: it was missing for {} control periods, from {:.1} s to {:.1} s ({})",
                gap.periods,
                seconds(gap.start_ns),
                seconds(end),
                gap.reason
            ),
            None => format!(
                "the ground truth did not come back: missing for the last {} control periods, from {:.1} s ({})",
                gap.periods,
                seconds(gap.start_ns),
                gap.reason
            ),
        };
        notes.push(TruthNote::Warning {
            time_ns: end_ns.unwrap_or(now_ns),
            text,
        });
        let mut fields = BTreeMap::new();
        fields.insert("start_ns".to_owned(), gap.start_ns.to_string());
        fields.insert(
            "end_ns".to_owned(),
            end_ns.map_or_else(String::new, |end| end.to_string()),
        );
        fields.insert("periods".to_owned(), gap.periods.to_string());
        fields.insert("reason".to_owned(), gap.reason);
        notes.push(TruthNote::Gap(fields));
    }
}

impl<G: GroundTruth> TruthKeeper<G> {
    /// Asks the source for the period's truth (at log time `time_ns`). A lost connection opens a gap, and the
    /// source is not asked again until the session reopens; any other failure drops the source with a warning
    /// and opens a gap that lasts to the end. A gap closes at the first period with truth again, and is written
    /// down then.
    pub(super) fn truth_at(
        &mut self,
        step: u64,
        time_ns: u64,
        notes: &mut Vec<TruthNote>,
    ) -> Option<TruthFrame> {
        let waiting = self.gap.as_ref().is_some_and(|gap| gap.awaiting_session);
        let Some(source) = self.source.as_mut().filter(|_| !waiting) else {
            if let Some(gap) = &mut self.gap {
                gap.periods += 1;
            }
            return None;
        };
        match source.truth_at(step) {
            Ok(Some(frame)) => {
                self.close_gap(Some(time_ns), time_ns, notes);
                Some(frame)
            }
            Ok(None) => None,
            Err(error) => {
                let lost = error.is_connection_lost();
                let error = LogError::GroundTruth(error);
                let text = if lost {
                    tracing::warn!(%error, "the MCAP log goes without the ground truth until the link reopens");
                    format!("{error}; no ground truth until the link to the monitor reopens")
                } else {
                    self.source = None;
                    tracing::warn!(%error, "the MCAP log goes on without the ground truth");
                    format!("{error}; the log goes on without the truth")
                };
                notes.push(TruthNote::Warning { time_ns, text });
                self.open_gap(time_ns, &error, lost).periods += 1;
                None
            }
        }
    }

    /// Keeps the source's connection alive while the learning waits; a failure is left for the next read to
    /// find and write down.
    pub(super) fn keep_alive(&mut self) {
        let waiting = self.gap.as_ref().is_some_and(|gap| gap.awaiting_session);
        if let Some(source) = self.source.as_mut().filter(|_| !waiting)
            && let Err(error) = source.keep_alive()
        {
            tracing::debug!(%error, "the ground truth's connection could not be kept alive");
        }
    }

    /// A session reopened (at log time `time_ns`): the source is opened afresh for it (a fresh connection always,
    /// since a restarted monitor's world is not the old one, and the old connection may not have noticed yet).
    pub(super) fn reopen(&mut self, time_ns: u64, notes: &mut Vec<TruthNote>) {
        let Some(source) = self.source.as_mut() else {
            return;
        };
        match source.reconnect() {
            Ok(()) => {
                if let Some(gap) = &mut self.gap {
                    gap.awaiting_session = false;
                }
            }
            Err(error) => {
                self.source = None;
                let error = LogError::GroundTruth(error);
                tracing::warn!(%error, "the MCAP log goes on without the ground truth");
                notes.push(TruthNote::Warning {
                    time_ns,
                    text: format!("{error}; the log goes on without the truth"),
                });
                self.open_gap(time_ns, &error, false);
            }
        }
    }
}
