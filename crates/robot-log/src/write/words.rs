//! What the log's `/log` lines say of the learning's happenings: a transition, a referee's event, a run scored or
//! discarded, a generation closed, a refit, the end.

use ga::GenerationStats;
use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{
    DiscardedRun, LearningSummary, RefitRecord, RunRecord, TransitionRecord,
};
use sim::WorldEvent;

/// A transition of the cognition layer, with how the run ended if one did.
pub(super) fn transition(record: &TransitionRecord) -> String {
    let ended = record.run_ended.map_or_else(String::new, |end| {
        format!(
            " (run ended: {})",
            serde_json::to_value(end)
                .ok()
                .and_then(|v| v.as_str().map(str::to_owned))
                .unwrap_or_default()
        )
    });
    format!(
        "{} → {}{ended}",
        record.from.behaviour(),
        record.to.behaviour()
    )
}

/// A referee's event.
pub(super) fn event(event: &WorldEvent) -> String {
    match event {
        WorldEvent::BallReturned { from, to } => format!(
            "the referee returned the ball from ({:.0}, {:.0}) mm to ({:.0}, {:.0}) mm",
            from.x, from.y, to.x, to.y
        ),
        WorldEvent::RobotBumped { robot } => format!("robot {robot} bumped into something"),
    }
}

/// A scored run, its fitness factor by factor and how it ended (`end`, as its message names it).
pub(super) fn run(record: &RunRecord, end: &str) -> String {
    let f = &record.fitness;
    format!(
        "{} generation {} individual {}: fitness {:.3} = {:.3} × {:.3} × {:.3} ({})",
        record.behaviour,
        record.generation,
        record.individual,
        f.value,
        f.distance_factor,
        f.angle_factor,
        f.time_factor,
        end
    )
}

/// A run discarded, to be run again.
pub(super) fn discarded(record: &DiscardedRun) -> String {
    let which = record
        .behaviour
        .map_or_else(|| "a run".to_owned(), |b| format!("a {b} run"));
    format!(
        "{which} was discarded and will be run again: {}",
        record.reason
    )
}

/// A generation of `behaviour` closed, with its statistics.
pub(super) fn generation(behaviour: LearnedBehaviour, stats: &GenerationStats) -> String {
    format!(
        "{behaviour} generation {} closed: mean {:.3}, std {:.3}, min {:.3}, max {:.3}",
        stats.generation, stats.mean, stats.std_dev, stats.min, stats.max
    )
}

/// A refit: what the search in the fitted model found.
pub(super) fn refit(record: &RefitRecord) -> String {
    format!(
        "{} learned in the motion model fitted from {} windows: {:.1} % of the model's starts reached, {} model \
         runs{}",
        record.behaviour,
        record.fitted.windows,
        100.0 * record.outcome.score.success_rate(),
        record.outcome.runs,
        if record.challenger {
            "; a challenger to try on-line"
        } else {
            ""
        }
    )
}

/// The learning's end.
pub(super) fn finish(summary: &LearningSummary) -> String {
    format!(
        "learning {}: {} runs scored, {} discarded",
        if summary.finished {
            "finished"
        } else {
            "stopped"
        },
        summary.runs_scored,
        summary.runs_discarded
    )
}
