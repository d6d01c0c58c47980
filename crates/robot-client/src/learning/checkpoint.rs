//! The checkpoint: the learning's settings and state, written atomically after every run so that `--resume`
//! continues after a crash, a kill or a battery change, losing at most the run in progress.

use std::fs::{self, File};
use std::io::Write;
use std::path::Path;

use serde::{Deserialize, Serialize};

use super::{LearningConfig, LearningState, check_fits};
use crate::error::ClientError;
use crate::layers::behaviour::LearnedBehaviour;

/// The `format` tag of a checkpoint file.
const FORMAT: &str = "robot-client-checkpoint";

/// A saved learning: its settings and its state after the last finished run.
#[derive(Debug, Clone, Serialize, Deserialize)]
#[serde(deny_unknown_fields)]
pub struct Checkpoint {
    /// Always `robot-client-checkpoint`.
    pub format: String,
    /// Always 1.
    pub version: u32,
    /// The settings the learning runs under.
    pub config: LearningConfig,
    /// The state after the last finished run.
    pub state: LearningState,
}

impl Checkpoint {
    /// A checkpoint of `state` under `config`.
    #[must_use]
    pub fn new(config: LearningConfig, state: LearningState) -> Checkpoint {
        Checkpoint {
            format: FORMAT.into(),
            version: 1,
            config,
            state,
        }
    }

    /// Writes the checkpoint to `path` atomically: a temporary file beside it, flushed to disk, then renamed
    /// over `path` (and the directory flushed), so `path` always holds a whole checkpoint.
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if writing, flushing or renaming fails.
    pub fn save(&self, path: &Path) -> Result<(), ClientError> {
        let text = serde_json::to_string(self).map_err(|error| ClientError::Checkpoint {
            path: path.to_owned(),
            reason: error.to_string(),
        })?;
        let temporary = path.with_extension("json.tmp");
        let mut file =
            File::create(&temporary).map_err(|error| ClientError::io(&temporary, error))?;
        file.write_all(text.as_bytes())
            .map_err(|error| ClientError::io(&temporary, error))?;
        file.sync_all()
            .map_err(|error| ClientError::io(&temporary, error))?;
        drop(file);
        fs::rename(&temporary, path).map_err(|error| ClientError::io(path, error))?;
        if let Some(directory) = path.parent().filter(|d| !d.as_os_str().is_empty()) {
            // Flushing the directory makes the rename itself durable; not every platform allows opening one.
            if let Ok(directory) = File::open(directory) {
                let _ = directory.sync_all();
            }
        }
        Ok(())
    }

    /// Reads a checkpoint written by [`Checkpoint::save`].
    ///
    /// # Errors
    ///
    /// [`ClientError::Io`] if the file cannot be read, [`ClientError::Checkpoint`] if it is not a valid
    /// checkpoint of this version.
    pub fn load(path: &Path) -> Result<Checkpoint, ClientError> {
        let text = crate::read_bounded(path, "a checkpoint")?;
        let bad = |reason: String| ClientError::Checkpoint {
            path: path.to_owned(),
            reason,
        };
        let checkpoint: Checkpoint =
            serde_json::from_str(&text).map_err(|error| bad(error.to_string()))?;
        if checkpoint.format != FORMAT || checkpoint.version != 1 {
            return Err(bad(format!(
                "format `{}` version {}, expected `{FORMAT}` version 1",
                checkpoint.format, checkpoint.version
            )));
        }
        let behaviours = checkpoint
            .config
            .validate()
            .map_err(|error| bad(error.to_string()))?;
        let learned = checkpoint.config.schedule.learned();
        for behaviour in LearnedBehaviour::ALL {
            // An engine missing for a learned behaviour would silently skip it; one present for another would
            // learn a behaviour the settings do not.
            match (
                learned.contains(&behaviour),
                checkpoint.state.engine(behaviour),
            ) {
                (true, None) => {
                    return Err(bad(format!(
                        "`state.{behaviour}` is null, but the schedule learns {behaviour}"
                    )));
                }
                (false, Some(_)) => {
                    return Err(bad(format!(
                        "`state.{behaviour}` holds a GA, but the schedule does not learn {behaviour}"
                    )));
                }
                (true, Some(engine)) => {
                    if engine.population().len() != checkpoint.config.ga.population_size {
                        return Err(bad(format!(
                            "`state.{behaviour}` holds {} chromosomes, the settings' population is {}",
                            engine.population().len(),
                            checkpoint.config.ga.population_size
                        )));
                    }
                    check_fits(engine.population(), behaviour, &behaviours)
                        .map_err(|reason| bad(format!("`state.{behaviour}`: {reason}")))?;
                }
                (false, None) => {}
            }
        }
        Ok(checkpoint)
    }
}

#[cfg(test)]
mod tests {
    use ga::Engine;

    use super::*;
    use crate::layers::CognitionState;
    use crate::layers::behaviour::Behaviours;

    fn temporary_dir(name: &str) -> std::path::PathBuf {
        let dir = std::env::temp_dir().join(format!("robot-client-{name}-{}", std::process::id()));
        let _ = fs::remove_dir_all(&dir);
        fs::create_dir_all(&dir).unwrap();
        dir
    }

    #[test]
    fn a_checkpoint_round_trips_bit_for_bit() {
        let config = LearningConfig {
            seed: 11,
            ..LearningConfig::default()
        };
        let behaviours = config.validate().unwrap();
        let mut state = LearningState::new(&config, &behaviours).unwrap();
        // Score a few individuals with awkward fitness values, and move the state on.
        let engine: &mut Engine = state.engine_mut(LearnedBehaviour::BallChasing).unwrap();
        for value in [0.1, 1.0 / 3.0, 0.0, 0.123_456_789_012_345_67] {
            let candidate = engine.ask();
            engine.tell(candidate.index, value).unwrap();
        }
        state.cognition = CognitionState::ObstacleAvoiding {
            then: LearnedBehaviour::BallChasing,
        };
        state.target_index = 3;
        state.runs_scored = 4;
        let checkpoint = Checkpoint::new(config, state);
        let dir = temporary_dir("checkpoint");
        let path = dir.join("checkpoint.json");
        checkpoint.save(&path).unwrap();
        assert!(
            !path.with_extension("json.tmp").exists(),
            "the temporary file was renamed"
        );
        let loaded = Checkpoint::load(&path).unwrap();
        assert_eq!(
            serde_json::to_string(&loaded).unwrap(),
            serde_json::to_string(&checkpoint).unwrap()
        );
        // The restored engine continues exactly as the original.
        let mut original = checkpoint.state.ball_chasing.clone().unwrap();
        let mut restored = loaded.state.ball_chasing.unwrap();
        for i in 0..20 {
            let (a, b) = (original.ask(), restored.ask());
            assert_eq!(a, b);
            original.tell(a.index, f64::from(i) / 20.0).unwrap();
            restored.tell(b.index, f64::from(i) / 20.0).unwrap();
        }
        assert_eq!(original.population(), restored.population());
        let _ = Behaviours::paper_default();
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_checkpoint_without_the_ga_of_a_learned_behaviour_is_refused() {
        let config = LearningConfig::default();
        let behaviours = config.validate().unwrap();
        let state = LearningState::new(&config, &behaviours).unwrap();
        let dir = temporary_dir("null-engine");
        let path = dir.join("checkpoint.json");
        let mut json = serde_json::to_value(Checkpoint::new(config, state)).unwrap();
        json["state"]["position_reaching"] = serde_json::Value::Null;
        fs::write(&path, json.to_string()).unwrap();
        let error = Checkpoint::load(&path).unwrap_err().to_string();
        assert!(
            error.contains("state.position_reaching") && error.contains("null"),
            "{error}"
        );
        assert!(error.contains("checkpoint.json"), "names the file: {error}");
        fs::remove_dir_all(dir).unwrap();
    }

    #[test]
    fn a_broken_checkpoint_is_refused() {
        let dir = temporary_dir("broken");
        let path = dir.join("checkpoint.json");
        fs::write(&path, "{\"format\": \"robot-client-checkpoint\"").unwrap();
        assert!(matches!(
            Checkpoint::load(&path),
            Err(ClientError::Checkpoint { .. })
        ));
        assert!(matches!(
            Checkpoint::load(&dir.join("missing.json")),
            Err(ClientError::Io { .. })
        ));
        fs::remove_dir_all(dir).unwrap();
    }
}
