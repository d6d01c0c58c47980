//! Where the threads of a lockstep learning run: the robot and its embedded monitor on one core, the logger on
//! another.
//!
//! In lockstep the robot and the monitor take turns: one always waits for the other's reply. On a machine whose
//! other core is idle, every turn wakes that core, which takes tens of microseconds on a virtual machine (a loopback
//! round trip measured 7 µs with both cores busy and 50 µs with them idle); on one core the turn is a plain context
//! switch. The MCAP logger, which runs at the same time as both, goes to another core.

use core_affinity::CoreId;

/// The cores a lockstep learning's threads are pinned to (none where the machine does not say what it has).
#[derive(Debug, Clone, Copy)]
pub(crate) struct CorePlan {
    /// The core of the robot's thread and of the embedded monitor's thread.
    pub(crate) pair: Option<CoreId>,
    /// The core of the threads that run alongside them (the logger).
    pub(crate) others: Option<CoreId>,
}

impl CorePlan {
    /// The plan for this machine: the first core for the pair, the last one for the rest.
    pub(crate) fn for_this_machine() -> CorePlan {
        let cores = machine_cores();
        CorePlan {
            pair: cores.first().copied(),
            others: cores.last().copied().filter(|_| cores.len() > 1),
        }
    }

    /// No pinning at all.
    pub(crate) fn none() -> CorePlan {
        CorePlan {
            pair: None,
            others: None,
        }
    }
}

/// The machine's cores as this process first saw them. The system lists only the cores the asking thread may
/// run on, so the list is taken once, before any thread is pinned (`CorePlan::for_this_machine` asks before it
/// pins): the calibrated learning's search threads, spawned by a pinned thread, still find both cores.
pub(crate) fn machine_cores() -> &'static [CoreId] {
    static CORES: std::sync::OnceLock<Vec<CoreId>> = std::sync::OnceLock::new();
    CORES.get_or_init(|| core_affinity::get_core_ids().unwrap_or_default())
}

/// Pins the calling thread to `core`, if one is given; a refusal only costs speed, so it is logged and ignored.
pub fn pin_current_thread(core: Option<CoreId>) {
    if let Some(core) = core
        && !core_affinity::set_for_current(core)
    {
        tracing::debug!(
            core = core.id,
            "could not pin a thread to its core; it runs wherever the system puts it"
        );
    }
}
