//! The log's metadata records: the learning's (its configuration, seed, version and provenance, written once) and
//! the live view's totals (written at the end of a learning watched live).

use std::collections::BTreeMap;

use protocol::SessionFacts;
use serde::Serialize;

use super::attachments::{Provenance, fnv1a64};
use super::detail::LogDetail;
use super::live_sink::LiveTotals;
use robot_client::learning::LearningConfig;

/// The name of the metadata record that describes the learning (configuration, seed, version, GA settings).
pub const LEARNING_METADATA: &str = "learning";

/// The name of the metadata record written at the end of a learning watched live: `viewers` (how many connected),
/// `messages_sent` and `messages_dropped` (over every viewer; a viewer that reads slower than the learning writes
/// loses its oldest messages).
pub const LIVE_METADATA: &str = "live";

/// The fields of the [`LEARNING_METADATA`] record of a learning with `config`, in the session `facts`, logged at
/// `detail` by the binary `provenance` names.
pub(super) fn learning_fields(
    facts: &SessionFacts,
    config: &LearningConfig,
    detail: LogDetail,
    provenance: &Provenance,
) -> BTreeMap<String, String> {
    let mut fields = BTreeMap::new();
    fields.insert("program".to_owned(), "robot-client".to_owned());
    fields.insert("version".to_owned(), env!("CARGO_PKG_VERSION").to_owned());
    fields.insert("seed".to_owned(), config.seed.to_string());
    fields.insert("generations".to_owned(), config.generations.to_string());
    fields.insert(
        "population_size".to_owned(),
        config.ga.population_size.to_string(),
    );
    fields.insert(
        "crossover_probability".to_owned(),
        config.ga.crossover_probability.to_string(),
    );
    fields.insert(
        "mutation_probability".to_owned(),
        config.ga.mutation_probability.to_string(),
    );
    fields.insert("elite_count".to_owned(), config.ga.elite_count.to_string());
    fields.insert("ga".to_owned(), json(&config.ga));
    fields.insert("schedule".to_owned(), json(&config.schedule));
    fields.insert("log_detail".to_owned(), detail.name().to_owned());
    fields.insert("config".to_owned(), json(config));
    fields.insert("session".to_owned(), json(facts));
    fields.insert(
        "commit".to_owned(),
        provenance
            .commit
            .clone()
            .unwrap_or_else(|| "unknown".to_owned()),
    );
    fields.insert("command_line".to_owned(), json(&provenance.command_line));
    fields.insert(
        "behaviours_fnv1a64".to_owned(),
        fnv1a64(json(&config.behaviours).as_bytes()),
    );
    fields
}

/// The fields of the [`LIVE_METADATA`] record for the live view's `totals`.
pub(super) fn live_fields(totals: LiveTotals) -> BTreeMap<String, String> {
    BTreeMap::from([
        ("viewers".to_owned(), totals.viewers.to_string()),
        ("messages_sent".to_owned(), totals.sent.to_string()),
        ("messages_dropped".to_owned(), totals.dropped.to_string()),
    ])
}

/// Serialises a configuration value to JSON text for the metadata record.
fn json<T: Serialize>(value: &T) -> String {
    // Our configuration types hold only string-keyed maps and finite numbers, which serde_json always encodes.
    serde_json::to_string(value).unwrap_or_default()
}
