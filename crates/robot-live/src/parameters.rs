//! The learning's controls ([`LearningControls`]) as the protocol's parameters, which Foxglove's Parameters panel
//! lists and edits: three a viewer sets (`paused`, `pace`, `checkpoint`) and facts it reads (`state`,
//! `runsScored`, `simulatedSeconds`, `checkpointsTaken`, `checkpointRuns`).
//!
//! A `setParameters` is taken whole or not at all: any parameter in it that is unknown, read-only, of the wrong
//! type or out of range refuses the whole request, with a `status` error naming why, and nothing changes. Each
//! viewer subscribed to parameters hears of every change of them, whoever made it (a viewer, or the learning
//! itself: its state, its runs, a checkpoint taken), at its connection's next take (every 20 ms); the first
//! take after it subscribes tells it their values. `simulatedSeconds` moves every control period and is not
//! pushed: the time frames carry the learning's clock, and `getParameters` reads it.

use std::collections::{BTreeMap, BTreeSet};

use robot_client::learning::{ControlChange, ControlsSnapshot, LearningControls, Pace};
use serde_json::{Value, json};

use crate::protocol::{ParameterSetting, parameter_values};

/// Pause (`true`) or resume (`false`).
pub(crate) const PAUSED: &str = "paused";
/// Simulated seconds per wall second; 0 for as fast as possible.
pub(crate) const PACE: &str = "pace";
/// Ask for a checkpoint at the end of the run in progress; reads back `false` once it is taken.
pub(crate) const CHECKPOINT: &str = "checkpoint";
/// Where the learning is: `starting`, `running`, `paused`, `stopping`, `finished` or `stopped`.
pub(crate) const STATE: &str = "state";
/// The runs scored so far.
pub(crate) const RUNS_SCORED: &str = "runsScored";
/// The simulated time of the last control period, in seconds.
pub(crate) const SIMULATED_SECONDS: &str = "simulatedSeconds";
/// How many checkpoints asked for have been taken.
pub(crate) const CHECKPOINTS_TAKEN: &str = "checkpointsTaken";
/// The runs the last checkpoint taken on request holds.
pub(crate) const CHECKPOINT_RUNS: &str = "checkpointRuns";

/// Every parameter, in the order `getParameters` lists them.
pub(crate) const NAMES: [&str; 8] = [
    PAUSED,
    PACE,
    CHECKPOINT,
    STATE,
    RUNS_SCORED,
    SIMULATED_SECONDS,
    CHECKPOINTS_TAKEN,
    CHECKPOINT_RUNS,
];

/// The parameters a viewer may set.
const SETTABLE: [&str; 3] = [PAUSED, PACE, CHECKPOINT];

/// The parameter named `name`, as this crate spells it.
fn known(name: &str) -> Option<&'static str> {
    NAMES.into_iter().find(|known| *known == name)
}

/// Whether a change of the parameter is pushed to its subscribers.
fn pushed(name: &str) -> bool {
    name != SIMULATED_SECONDS
}

/// The parameter `name` (one of [`NAMES`]) as `parameterValues` carries it: `{name, value, type?}`, numbers that
/// may be fractional typed `float64` so that a whole value stays a float.
fn parameter(name: &'static str, snapshot: &ControlsSnapshot) -> Value {
    let float = |value: f64| json!({ "name": name, "value": value, "type": "float64" });
    match name {
        PAUSED => json!({ "name": name, "value": snapshot.paused }),
        PACE => float(snapshot.pace.map_or(0.0, Pace::speed)),
        CHECKPOINT => json!({ "name": name, "value": snapshot.checkpoint_asked }),
        STATE => json!({ "name": name, "value": snapshot.phase.name() }),
        RUNS_SCORED => json!({ "name": name, "value": snapshot.runs_scored }),
        SIMULATED_SECONDS => float(snapshot.time_ns as f64 * 1e-9),
        CHECKPOINTS_TAKEN => json!({ "name": name, "value": snapshot.checkpoints_taken }),
        _ => json!({ "name": name, "value": snapshot.checkpoint_runs }),
    }
}

/// The parameters `names` asks for (every one when it is empty), those it names that do not exist left out.
pub(crate) fn values(controls: &LearningControls, names: &[String]) -> Vec<Value> {
    let snapshot = controls.snapshot();
    if names.is_empty() {
        return NAMES
            .into_iter()
            .map(|name| parameter(name, &snapshot))
            .collect();
    }
    let mut seen = BTreeSet::new();
    names
        .iter()
        .filter_map(|name| known(name))
        .filter(|name| seen.insert(*name))
        .map(|name| parameter(name, &snapshot))
        .collect()
}

/// The names among `names` that are no parameter, for a warning.
pub(crate) fn unknown(names: &[String]) -> Vec<&str> {
    names
        .iter()
        .map(String::as_str)
        .filter(|name| known(name).is_none())
        .collect()
}

/// The sentence that says `unknown` (names a viewer sent) are no parameters, each cut short when long.
pub(crate) fn no_such(unknown: &[&str]) -> String {
    let unknown: Vec<String> = unknown.iter().take(8).map(|name| shown(name)).collect();
    format!(
        "no parameter {} (the parameters are {})",
        unknown.join(", "),
        NAMES.join(", ")
    )
}

/// `name` for a message, cut short when a viewer sent a long one.
fn shown(name: &str) -> String {
    const MOST: usize = 64;
    match name.char_indices().nth(MOST) {
        Some((end, _)) => format!("`{}…`", &name[..end]),
        None => format!("`{name}`"),
    }
}

/// The change `setting` asks for, added to `change`; `Err` says why it is refused.
fn read_setting(setting: &ParameterSetting, change: &mut ControlChange) -> Result<(), String> {
    let Some(name) = known(&setting.name) else {
        return Err(format!(
            "there is no parameter {} (the parameters are {})",
            shown(&setting.name),
            NAMES.join(", ")
        ));
    };
    if !SETTABLE.contains(&name) {
        return Err(format!(
            "`{name}` is read-only: it says what the learning does (a viewer sets {})",
            SETTABLE.join(", ")
        ));
    }
    let Some(value) = &setting.value else {
        return Err(format!(
            "`{name}` cannot be unset (a setParameters entry without a value)"
        ));
    };
    let already = match name {
        PAUSED => change.paused.is_some(),
        PACE => change.pace.is_some(),
        _ => change.checkpoint.is_some(),
    };
    if already {
        return Err(format!("`{name}` is set twice in one request"));
    }
    match (name, setting.kind.as_deref()) {
        (PACE, None | Some("float64")) => {}
        (PACE, Some(kind)) => {
            return Err(format!(
                "`pace` is a float64, not a {}",
                shown(kind).trim_matches('`')
            ));
        }
        (_, Some(kind)) => {
            return Err(format!(
                "`{name}` is a boolean, not a {}",
                shown(kind).trim_matches('`')
            ));
        }
        (_, None) => {}
    }
    match name {
        PACE => {
            let speed = value.as_f64().ok_or_else(|| {
                format!("`pace` is a number of simulated seconds per wall second, not {value}")
            })?;
            let pace = if speed == 0.0 {
                None
            } else {
                Some(Pace::new(speed).map_err(|_| {
                    format!(
                        "`pace` is 0 (as fast as possible) or above 0 and at most {} simulated seconds per wall \
                         second: {speed} is not",
                        Pace::MAX
                    )
                })?)
            };
            change.pace = Some(pace);
        }
        _ => {
            let Value::Bool(flag) = value else {
                return Err(format!("`{name}` is true or false, not {value}"));
            };
            if name == PAUSED {
                change.paused = Some(*flag);
            } else {
                change.checkpoint = Some(*flag);
            }
        }
    }
    Ok(())
}

/// Sets `settings`, all of them or none.
///
/// # Errors
///
/// Why the request is refused (the first setting refused, or the learning's reason): nothing changed.
pub(crate) fn set(
    controls: &LearningControls,
    settings: &[ParameterSetting],
) -> Result<(), String> {
    let mut change = ControlChange::default();
    for setting in settings {
        read_setting(setting, &mut change)?;
    }
    if change == ControlChange::default() {
        return Ok(());
    }
    controls.change(change)
}

/// The names a `setParameters` answer carries: the known ones it named, in order, once each.
pub(crate) fn named(settings: &[ParameterSetting]) -> Vec<String> {
    let mut seen = BTreeSet::new();
    settings
        .iter()
        .filter_map(|setting| known(&setting.name))
        .filter(|name| seen.insert(*name))
        .map(str::to_owned)
        .collect()
}

/// One viewer's subscriptions to parameters, and what it was last told of each.
#[derive(Debug, Default)]
pub(crate) struct Subscriptions {
    names: BTreeSet<&'static str>,
    /// The value of each parameter in the last `parameterValues` the viewer was sent.
    told: BTreeMap<String, Value>,
    /// The controls' revision the viewer's values are as of; `None` after a new subscription.
    revision: Option<u64>,
}

impl Subscriptions {
    /// Subscribes to `names` (every parameter when empty); a name subscribed already stays so.
    ///
    /// # Errors
    ///
    /// The names that are no parameter: nothing is subscribed then.
    pub(crate) fn subscribe(&mut self, names: &[String]) -> Result<(), String> {
        let unknown = unknown(names);
        if !unknown.is_empty() {
            return Err(format!("{}: nothing subscribed", no_such(&unknown)));
        }
        if names.is_empty() {
            self.names.extend(NAMES);
        } else {
            self.names
                .extend(names.iter().filter_map(|name| known(name)));
        }
        self.revision = None;
        Ok(())
    }

    /// Ends the subscriptions to `names` (to every parameter when empty); names not subscribed are ignored.
    pub(crate) fn unsubscribe(&mut self, names: &[String]) {
        if names.is_empty() {
            self.names.clear();
        } else {
            for name in names {
                self.names.remove(name.as_str());
            }
        }
    }

    /// Notes `parameters` as told to the viewer (in any `parameterValues`).
    pub(crate) fn told(&mut self, parameters: &[Value]) {
        for parameter in parameters {
            if let (Some(name), Some(value)) = (parameter["name"].as_str(), parameter.get("value"))
            {
                self.told.insert(name.to_owned(), value.clone());
            }
        }
    }

    /// The `parameterValues` of the subscribed parameters that changed since the viewer was last told of them,
    /// if any did.
    pub(crate) fn updates(&mut self, controls: &LearningControls) -> Option<String> {
        if self.names.is_empty() {
            return None;
        }
        let revision = controls.revision();
        if self.revision == Some(revision) {
            return None;
        }
        self.revision = Some(revision);
        let snapshot = controls.snapshot();
        let changed: Vec<Value> = self
            .names
            .iter()
            .filter(|name| pushed(name))
            .map(|name| parameter(name, &snapshot))
            .filter(|parameter| {
                let name = parameter["name"].as_str().unwrap_or_default();
                self.told.get(name) != parameter.get("value")
            })
            .collect();
        if changed.is_empty() {
            return None;
        }
        self.told(&changed);
        Some(parameter_values(&changed, None))
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use robot_client::learning::Phase;

    fn setting(name: &str, value: Value, kind: Option<&str>) -> ParameterSetting {
        ParameterSetting {
            name: name.into(),
            value: Some(value),
            kind: kind.map(str::to_owned),
        }
    }

    fn by_name(values: &[Value]) -> BTreeMap<String, Value> {
        values
            .iter()
            .map(|v| (v["name"].as_str().unwrap().to_owned(), v["value"].clone()))
            .collect()
    }

    #[test]
    fn every_parameter_is_listed_with_its_value() {
        let controls = LearningControls::new();
        let all = by_name(&values(&controls, &[]));
        assert_eq!(all.len(), NAMES.len());
        assert_eq!(all[PAUSED], false);
        assert_eq!(all[PACE], 0.0);
        assert_eq!(all[STATE], "starting");
        let some = values(&controls, &["pace".into(), "nothing".into(), "pace".into()]);
        assert_eq!(some.len(), 1, "{some:?}");
        assert_eq!(some[0]["type"], "float64");
        assert_eq!(unknown(&["pace".into(), "nothing".into()]), ["nothing"]);
    }

    #[test]
    fn a_request_is_taken_whole_or_refused_whole_with_the_reason() {
        let controls = LearningControls::new();
        set(
            &controls,
            &[
                setting(PAUSED, json!(true), None),
                setting(PACE, json!(2.5), Some("float64")),
                setting(CHECKPOINT, json!(true), None),
            ],
        )
        .unwrap();
        let snapshot = controls.snapshot();
        assert!(snapshot.paused && snapshot.checkpoint_asked);
        assert_eq!(snapshot.pace.map(Pace::speed), Some(2.5));
        let revision = controls.revision();
        let refusals = [
            (setting(PACE, json!(10_001), None), "at most 10000"),
            (setting(PACE, json!(-1), None), "at most 10000"),
            (setting(PACE, json!(1e300), None), "at most 10000"),
            (setting(PACE, json!("fast"), None), "not \"fast\""),
            (
                setting(PACE, json!(1), Some("byte_array")),
                "not a byte_array",
            ),
            (setting(PAUSED, json!(1), None), "true or false"),
            (
                setting(PAUSED, json!(true), Some("float64")),
                "is a boolean",
            ),
            (setting(STATE, json!("running"), None), "read-only"),
            (setting(RUNS_SCORED, json!(0), None), "read-only"),
            (setting("speed", json!(1), None), "no parameter `speed`"),
            (
                ParameterSetting {
                    name: PAUSED.into(),
                    value: None,
                    kind: None,
                },
                "cannot be unset",
            ),
        ];
        for (bad, reason) in refusals {
            // A good setting first: the bad one refuses both.
            let refused = set(
                &controls,
                &[setting(CHECKPOINT, json!(false), None), bad.clone()],
            )
            .unwrap_err();
            assert!(refused.contains(reason), "{bad:?}: {refused}");
            assert_eq!(controls.revision(), revision, "{bad:?} changed something");
        }
        let twice = set(
            &controls,
            &[
                setting(PAUSED, json!(false), None),
                setting(PAUSED, json!(true), None),
            ],
        )
        .unwrap_err();
        assert!(twice.contains("twice"), "{twice}");
        let long = "x".repeat(10_000);
        let refused = set(&controls, &[setting(&long, json!(1), None)]).unwrap_err();
        assert!(refused.len() < 400, "a long name is cut: {refused}");
        set(&controls, &[setting(PACE, json!(0), None)]).unwrap();
        assert_eq!(controls.snapshot().pace, None, "0: as fast as possible");
        assert_eq!(controls.snapshot().phase, Phase::Starting);
    }

    #[test]
    fn a_subscriber_hears_of_each_change_once_and_not_of_the_clock() {
        let controls = LearningControls::new();
        let mut subscriptions = Subscriptions::default();
        assert!(
            subscriptions.updates(&controls).is_none(),
            "nothing subscribed"
        );
        let refused = subscriptions
            .subscribe(&["paused".into(), "nope".into()])
            .unwrap_err();
        assert!(refused.contains("`nope`"), "{refused}");
        assert!(
            subscriptions.updates(&controls).is_none(),
            "nothing subscribed"
        );
        subscriptions.subscribe(&[]).unwrap();
        let first: Value =
            serde_json::from_str(&subscriptions.updates(&controls).unwrap()).unwrap();
        let told = by_name(first["parameters"].as_array().unwrap());
        assert_eq!(told.len(), NAMES.len() - 1, "all but the clock: {told:?}");
        assert!(!told.contains_key(SIMULATED_SECONDS));
        assert!(subscriptions.updates(&controls).is_none(), "no change");
        set(&controls, &[setting(PAUSED, json!(true), None)]).unwrap();
        let update: Value =
            serde_json::from_str(&subscriptions.updates(&controls).unwrap()).unwrap();
        assert_eq!(
            update["parameters"],
            json!([{ "name": "paused", "value": true }]),
            "only what changed"
        );
        assert!(update.get("id").is_none());
        subscriptions.unsubscribe(&["paused".into()]);
        set(&controls, &[setting(PAUSED, json!(false), None)]).unwrap();
        assert!(subscriptions.updates(&controls).is_none(), "unsubscribed");
        subscriptions.unsubscribe(&[]);
        set(&controls, &[setting(CHECKPOINT, json!(true), None)]).unwrap();
        assert!(subscriptions.updates(&controls).is_none());
    }
}
