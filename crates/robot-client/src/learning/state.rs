//! Everything the learning must remember between two control periods that matters beyond one run: both GA
//! engines (with their generators), the cognition layer's state, the counters, the client's generator, the
//! target index and the heuristics' memory. It is what a checkpoint saves.

use ga::{Engine, GaConfig};
use rand::{Rng, SeedableRng};
use rand_chacha::ChaCha8Rng;
use serde::{Deserialize, Serialize};
use sim::{BallSighting, Pose, RobotId};

use super::{CalibrationState, FitnessMemory, LearningConfig, TimeBudget};
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour, PerBehaviour};
use crate::layers::{BallSearching, CognitionState, ObstacleAvoiding};

/// The learning's state as of the end of a run (or the start), serialisable as it is.
#[derive(Debug, Clone, Serialize, Deserialize)]
pub struct LearningState {
    /// Ball-chasing's GA, when it is learned.
    pub ball_chasing: Option<Engine>,
    /// Position-reaching's GA, when it is learned.
    pub position_reaching: Option<Engine>,
    /// The cognition layer's state.
    pub cognition: CognitionState,
    /// The client's own generator (episodic placement).
    pub rng: ChaCha8Rng,
    /// The index of position-reaching's current target.
    pub target_index: usize,
    /// How many runs were scored so far.
    pub runs_scored: u64,
    /// How many runs were discarded and run again (lost connection, missed detections).
    pub runs_discarded: u64,
    /// The body this robot owns, once known (reclaimed on reconnection and resume).
    pub robot: Option<RobotId>,
    /// The ball-searching heuristic's memory.
    pub search: BallSearching,
    /// The obstacle-avoiding heuristic's state.
    pub avoid: ObstacleAvoiding,
    /// The last onboard sighting of the ball (ball-chasing uses it while the ball is unseen).
    pub last_ball: Option<BallSighting>,
    /// The last pose the monitor reported (position-reaching uses it after a missed detection).
    pub pose_estimate: Option<Pose>,
    /// Episodic schedule: the next episode's placement is still to be done.
    pub episode_pending: bool,
    /// Episodic schedule: the behaviour of the next episode.
    pub next_episode: LearnedBehaviour,
    /// The runs so far of each behaviour's current individual, when an individual is evaluated by more than one
    /// run.
    #[serde(default)]
    pub trials: PerBehaviour<Trials>,
    /// Where the simulated time went so far.
    #[serde(default)]
    pub time: TimeBudget,
    /// The simulated time the learning took up to this state, in nanoseconds: each session's world clock counted
    /// from its first period, so that a learning resumed on a world whose clock started again (a fresh embedded
    /// monitor) still counts the time before.
    #[serde(default)]
    pub simulated_ns: u64,
    /// With the noise-robust evaluation: every run's fitness per chromosome, per behaviour.
    #[serde(default)]
    pub fitness_memory: PerBehaviour<FitnessMemory>,
    /// With the calibrated learning: its windows, fitted model and controllers (left out of the paper's GA's
    /// checkpoints, which read as before).
    #[serde(default, skip_serializing_if = "Option::is_none")]
    pub calibration: Option<CalibrationState>,
}

/// The runs that evaluated the current individual so far; the GA is told their mean when they are complete.
#[derive(Debug, Clone, Copy, Default, PartialEq, Serialize, Deserialize)]
pub struct Trials {
    /// How many runs of the individual were scored.
    pub runs: usize,
    /// The sum of their fitness values.
    pub fitness_sum: f64,
}

impl Trials {
    /// Adds a run's fitness; returns the mean fitness when this was the last of `runs_per_individual` runs (and
    /// starts over for the next individual), `None` while runs remain.
    ///
    /// # Examples
    ///
    /// ```
    /// use robot_client::Trials;
    ///
    /// let mut trials = Trials::default();
    /// assert_eq!(trials.add(0.25, 2), None);
    /// assert_eq!(trials.add(0.75, 2), Some(0.5));
    /// assert_eq!(trials, Trials::default());
    /// ```
    pub fn add(&mut self, fitness: f64, runs_per_individual: usize) -> Option<f64> {
        self.runs += 1;
        self.fitness_sum += fitness;
        if self.runs < runs_per_individual {
            return None;
        }
        let mean = self.fitness_sum / self.runs as f64;
        *self = Trials::default();
        Some(mean)
    }
}

impl LearningState {
    /// The simulated time the learning took up to this state, in nanoseconds: [`LearningState::simulated_ns`], or
    /// for a checkpoint from before it was kept (0 there), its periods' time, the nearest there is.
    #[must_use]
    pub fn simulated_time_ns(&self) -> u64 {
        if self.simulated_ns == 0 {
            self.time.total_ns()
        } else {
            self.simulated_ns
        }
    }

    /// The state before the first run: fresh populations, the cognition layer in ball-searching.
    ///
    /// The client's generator is seeded with `config.seed`; each engine's seed is drawn from it.
    ///
    /// # Errors
    ///
    /// [`ClientError::Ga`] if the GA refuses the settings.
    pub fn new(
        config: &LearningConfig,
        behaviours: &Behaviours,
    ) -> Result<LearningState, ClientError> {
        let mut rng = ChaCha8Rng::seed_from_u64(config.seed);
        let learned = config.schedule.learned();
        let mut engine =
            |behaviour: LearnedBehaviour, ga: GaConfig| -> Result<Option<Engine>, ClientError> {
                let seed: u64 = rng.random();
                if !learned.contains(&behaviour) {
                    return Ok(None);
                }
                let seeded = config
                    .seed_population
                    .as_ref()
                    .and_then(|seed| seed.populations[behaviour].clone());
                Ok(Some(match seeded {
                    Some(population) => {
                        Engine::with_population(ga, behaviours.singleton_count(), population, seed)?
                    }
                    None => Engine::new(
                        ga,
                        behaviours.rule_count(behaviour),
                        behaviours.singleton_count(),
                        seed,
                    )?,
                }))
            };
        let ball_chasing = engine(LearnedBehaviour::BallChasing, config.ga)?;
        let position_reaching = engine(LearnedBehaviour::PositionReaching, config.ga)?;
        Ok(LearningState {
            ball_chasing,
            position_reaching,
            cognition: CognitionState::BallSearching,
            rng,
            target_index: 0,
            runs_scored: 0,
            runs_discarded: 0,
            robot: None,
            search: BallSearching::new(config.search, config.avoid),
            avoid: ObstacleAvoiding::new(config.avoid),
            last_ball: None,
            pose_estimate: None,
            episode_pending: config.schedule.needs_placement(),
            next_episode: learned[0],
            trials: PerBehaviour::default(),
            time: TimeBudget::default(),
            simulated_ns: 0,
            fitness_memory: PerBehaviour::default(),
            calibration: (!config.method.is_ga()).then(CalibrationState::default),
        })
    }

    /// The GA of `behaviour`, if it is learned.
    #[must_use]
    pub fn engine(&self, behaviour: LearnedBehaviour) -> Option<&Engine> {
        match behaviour {
            LearnedBehaviour::BallChasing => self.ball_chasing.as_ref(),
            LearnedBehaviour::PositionReaching => self.position_reaching.as_ref(),
        }
    }

    /// The GA of `behaviour`, mutably, if it is learned.
    pub fn engine_mut(&mut self, behaviour: LearnedBehaviour) -> Option<&mut Engine> {
        self.engine_slot(behaviour).as_mut()
    }

    /// Where the GA of `behaviour` is kept (`None` when it is not learned), e.g. to start it from a population of
    /// one's own.
    pub fn engine_slot(&mut self, behaviour: LearnedBehaviour) -> &mut Option<Engine> {
        match behaviour {
            LearnedBehaviour::BallChasing => &mut self.ball_chasing,
            LearnedBehaviour::PositionReaching => &mut self.position_reaching,
        }
    }

    /// Whether `behaviour` is being learned: it has a GA that has not done `generations` yet.
    #[must_use]
    pub fn is_learning(&self, behaviour: LearnedBehaviour, generations: usize) -> bool {
        self.engine(behaviour)
            .is_some_and(|engine| engine.generation() < generations)
    }

    /// Whether every learned behaviour has done its `generations`.
    #[must_use]
    pub fn is_finished(&self, generations: usize) -> bool {
        LearnedBehaviour::ALL
            .into_iter()
            .all(|behaviour| !self.is_learning(behaviour, generations))
    }
}
