//! SIGINT and SIGTERM for the long commands (`learn`, `experiment`, `transfer`): the first asks the work to stop
//! at its next safe point, through the [`StopFlag`] the libraries read (they handle no signal themselves), and the
//! command then ends with [`StopSignal::exit_status`]; the second ends the process at once, as the signal's own
//! default would.
//!
//! The signals are waited for on a thread of their own (`signal-hook`'s iterator), so nothing but setting a flag
//! and printing a line happens on them, and never inside a signal handler.

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, AtomicI32, Ordering};

use anyhow::{Context as _, Result};
use robot_client::learning::StopFlag;
use signal_hook::consts::{SIGINT, SIGTERM};
use signal_hook::iterator::Signals;

/// The exit statuses, as `--help` gives them for the commands that stop on a signal.
pub(crate) const EXIT_STATUS: &str = "Exit status: 0 when done, 1 on an error, 130 after SIGINT (Ctrl-C) and 143 \
after SIGTERM once the work is saved: a learning stops after its run in progress with its checkpoint, summary and \
log written and its directory unlocked (continue it with --resume DIR); experiment and transfer keep the jobs they \
finished (the same command does the rest). A second signal ends it at once (a log then mends with `review \
--recover`).";

/// A signal that stops a long command.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum StopSignal {
    /// SIGINT: Ctrl-C at a terminal.
    Interrupt,
    /// SIGTERM: what `kill`, Slurm (`scancel`, a time limit) and systemd send.
    Terminate,
}

impl StopSignal {
    /// The signal of number `number`, if it is one of the two.
    fn from_number(number: i32) -> Option<StopSignal> {
        match number {
            SIGINT => Some(StopSignal::Interrupt),
            SIGTERM => Some(StopSignal::Terminate),
            _ => None,
        }
    }

    /// The signal's number.
    fn number(self) -> i32 {
        match self {
            StopSignal::Interrupt => SIGINT,
            StopSignal::Terminate => SIGTERM,
        }
    }

    /// The signal's name: `SIGINT` or `SIGTERM`.
    pub(crate) fn name(self) -> &'static str {
        match self {
            StopSignal::Interrupt => "SIGINT",
            StopSignal::Terminate => "SIGTERM",
        }
    }

    /// The exit status of a command that stopped cleanly on this signal: 128 + the signal's number (130 for
    /// SIGINT, 143 for SIGTERM), what a shell reports for a process the signal ended.
    pub(crate) fn exit_status(self) -> u8 {
        // SIGINT is 2 and SIGTERM 15 on every Unix.
        128 + u8::try_from(self.number()).unwrap_or(0)
    }
}

/// SIGINT and SIGTERM watched on a thread of their own, for as long as the process runs.
#[derive(Debug)]
pub(crate) struct StopOnSignal {
    stop: StopFlag,
    /// The number of the first signal received, 0 before any.
    received: Arc<AtomicI32>,
    /// Everything is saved: a signal now ends the process at once.
    nothing_to_save: Arc<AtomicBool>,
}

impl StopOnSignal {
    /// Installs the handlers: from now on the first SIGINT or SIGTERM requests the stop and says on stderr that
    /// the command is `stopping` (what it waits for), and the next one ends the process at once.
    ///
    /// # Errors
    ///
    /// The handlers could not be registered, or their thread could not start.
    pub(crate) fn install(stopping: &'static str) -> Result<StopOnSignal> {
        let mut signals =
            Signals::new([SIGINT, SIGTERM]).context("cannot watch for SIGINT and SIGTERM")?;
        let watched = StopOnSignal {
            stop: StopFlag::default(),
            received: Arc::new(AtomicI32::new(0)),
            nothing_to_save: Arc::new(AtomicBool::new(false)),
        };
        let (stop, received, nothing_to_save) = (
            watched.stop.clone(),
            Arc::clone(&watched.received),
            Arc::clone(&watched.nothing_to_save),
        );
        std::thread::Builder::new()
            .name("signals".into())
            .spawn(move || {
                for number in signals.forever() {
                    let Some(signal) = StopSignal::from_number(number) else {
                        continue;
                    };
                    let first = received
                        .compare_exchange(0, number, Ordering::SeqCst, Ordering::SeqCst)
                        .is_ok();
                    if !first {
                        eprintln!("{}: ending at once", signal.name());
                        end_now(signal);
                    }
                    if nothing_to_save.load(Ordering::SeqCst) {
                        std::process::exit(i32::from(signal.exit_status()));
                    }
                    stop.request();
                    eprintln!("{}: {stopping} (once more to end at once)", signal.name());
                }
            })
            .context("cannot start the thread that watches for signals")?;
        Ok(watched)
    }

    /// The flag the first signal requests.
    pub(crate) fn flag(&self) -> StopFlag {
        self.stop.clone()
    }

    /// The first signal received, if any.
    pub(crate) fn received(&self) -> Option<StopSignal> {
        StopSignal::from_number(self.received.load(Ordering::SeqCst))
    }

    /// Says that everything is saved (what follows, e.g. the end-of-learning test, can be cut short at no
    /// cost): from now on a signal ends the process at once with its exit status. Gives the signal received
    /// before, if any, which the caller then ends with.
    pub(crate) fn nothing_left_to_save(&self) -> Option<StopSignal> {
        self.nothing_to_save.store(true, Ordering::SeqCst);
        self.received()
    }
}

/// Ends the process as `signal` itself would: its default action restored, then raised.
fn end_now(signal: StopSignal) -> ! {
    let _ = signal_hook::low_level::emulate_default_handler(signal.number());
    // Reached only if the default action did not end the process.
    std::process::exit(i32::from(signal.exit_status()))
}

#[cfg(test)]
mod tests {
    use super::*;

    /// The documented statuses: 128 + the signal's number.
    #[test]
    fn a_stopped_command_exits_with_128_plus_the_signal() {
        assert_eq!(StopSignal::Interrupt.exit_status(), 130);
        assert_eq!(StopSignal::Terminate.exit_status(), 143);
    }
}
