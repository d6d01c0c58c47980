//! The learning loop: the three layers run period by period, each run of a learned behaviour evaluates one
//! individual of its GA, and the state is checkpointed after every run.
//!
//! The robot learns where things are only through its [`Body`] (onboard readings) and its [`Monitor`] (the
//! overhead camera's positions); it never sees the simulated world itself.

use fuzzy::Controller;
use ga::Candidate;
use nalgebra::Point2;
use sim::{OnboardReadings, Pose, WalkingCommand};

use super::episode::{random_start, shared_start_rng};
use super::run_end::{detect_end, robot_pose};
use super::{
    CalibratedConfig, Checkpoint, ControlPeriodRecord, DiscardedRun, EpisodeStarts, Evaluation,
    Fitness, LearningConfig, LearningControls, LearningObserver, LearningState, LearningSummary,
    Method, RefitRecord, RunDirectory, RunRecord, Schedule, StopFlag, TransitionRecord,
    model_world,
};
use crate::calibration::{ModelLearning, ModelSearch};
use crate::error::ClientError;
use crate::layers::behaviour::{Behaviours, LearnedBehaviour, PerBehaviour, RunEnd, Situation};
use crate::layers::{CognitionState, Predicates, homing_command, obstacle_found, transition};
use crate::link::{Body, Monitor, Sensed};

/// The run in progress.
#[derive(Debug, Clone)]
struct ActiveRun {
    behaviour: LearnedBehaviour,
    /// The individual evaluated; `None` for a stand-in run of a behaviour that is not learning.
    candidate: Option<Candidate>,
    start_time_ns: u64,
    start_pose: Option<Pose>,
    /// Position-reaching's target.
    target: Point2<f64>,
}

/// How the end of a run went.
enum RunOutcome {
    /// Scored (or a stand-in run, finished).
    Finished,
    /// No valid monitor reading at the end: the run is run again.
    Redo,
}

/// The robot's learning: its layers, its GA populations, and the links it learns through.
///
/// # Examples
///
/// A short learning over the in-process link (the TCP links are used the same way):
///
/// ```
/// use robot_client::{LearnedBehaviour, Learner, LearningConfig, LocalLink, NoopObserver, Schedule};
///
/// let config = LearningConfig {
///     generations: 1,
///     ga: ga::GaConfig { population_size: 2, ..ga::GaConfig::default() },
///     schedule: Schedule::Alone { behaviour: LearnedBehaviour::BallChasing },
///     max_run_time_s: 5.0,
///     ..LearningConfig::default()
/// };
/// let world = sim::World::new(sim::WorldConfig::noiseless(), 1).unwrap();
/// let link = LocalLink::new(world, false);
/// let mut learner = Learner::new(config, None, link.clone(), link, NoopObserver, None).unwrap();
/// let summary = learner.run().unwrap();
/// assert_eq!(summary.behaviours[0].generations, 1);
/// assert_eq!(summary.runs_scored, 2);
/// ```
#[derive(Debug)]
pub struct Learner<B, M, O> {
    config: LearningConfig,
    behaviours: Behaviours,
    body: B,
    monitor: M,
    observer: O,
    directory: Option<RunDirectory>,
    state: LearningState,
    /// The state as of the last checkpoint: what a lost connection rolls back to.
    saved: LearningState,
    controllers: PerBehaviour<Controller>,
    active: Option<ActiveRun>,
    stop_after_runs: Option<u64>,
    /// Asks the learning to stop at its next safe point.
    stop: StopFlag,
    /// Asks the learning to pause, and to confirm a checkpoint, from outside; told where the learning is.
    controls: Option<LearningControls>,
    /// Nothing happened since the last checkpoint: the state on disk is the state in memory and the world is where
    /// the checkpoint left it, so the learning may stop here and resume with no run lost or doubled.
    at_checkpoint: bool,
    runs_this_process: u64,
    /// The world's time at the latest period.
    time_ns: u64,
    /// The world's time at this session's first period, and the state's simulated time then.
    session_start: (u64, u64),
    /// The calibrated learning's search in its model.
    model_learning: Option<Box<dyn ModelLearning>>,
}

impl<B: Body, M: Monitor, O: LearningObserver> Learner<B, M, O> {
    /// Prepares a learning under `config`, from `state` (a resumed checkpoint's) or from scratch, writing its
    /// controllers and checkpoints into `directory` when given.
    ///
    /// # Errors
    ///
    /// Any error of [`LearningConfig::validate`] or [`LearningState::new`].
    pub fn new(
        config: LearningConfig,
        state: Option<LearningState>,
        body: B,
        monitor: M,
        observer: O,
        directory: Option<RunDirectory>,
    ) -> Result<Self, ClientError> {
        let behaviours = config.validate()?;
        let state = match state {
            Some(state) => state,
            None => LearningState::new(&config, &behaviours)?,
        };
        let simulated_ns = state.simulated_time_ns();
        let controllers = PerBehaviour::from_fn(|behaviour| behaviours.template(behaviour).clone());
        Ok(Learner {
            config,
            behaviours,
            body,
            monitor,
            observer,
            directory,
            saved: state.clone(),
            state,
            controllers,
            active: None,
            stop_after_runs: None,
            stop: StopFlag::default(),
            controls: None,
            at_checkpoint: false,
            runs_this_process: 0,
            time_ns: 0,
            session_start: (0, simulated_ns),
            model_learning: None,
        })
    }

    /// Stops after `runs` scored runs of this process, right after their checkpoint (for tests and for scheduled
    /// battery changes; continue with a resume).
    #[must_use]
    pub fn stop_after_runs(mut self, runs: Option<u64>) -> Self {
        self.stop_after_runs = runs;
        self
    }

    /// Stops at the first safe point after `stop` is requested: right after the checkpoint of a run's end (or the
    /// first checkpoint, when it is asked before the learning begins), as [`Learner::stop_after_runs`] does. The
    /// summary then says the learning is not finished, and a resume continues with the next run.
    #[must_use]
    pub fn stop_when(mut self, stop: StopFlag) -> Self {
        self.stop = stop;
        self
    }

    /// Takes requests from `controls` (see [`LearningControls`]): pauses at the end of a control period while a
    /// pause is asked for (keeping the links and the observers' connections alive), confirms a checkpoint asked
    /// for once the observers made everything up to it durable, and tells the controls where it is. None of it
    /// changes what the learning computes. (The pace the controls ask for is the [`Pacer`](crate::app::Pacer)'s.)
    #[must_use]
    pub fn controlled_by(mut self, controls: LearningControls) -> Self {
        self.controls = Some(controls);
        self
    }

    /// Gives the calibrated learning its search in the fitted model (see `app::InModel`); the paper's GA does not
    /// use it.
    #[must_use]
    pub fn with_model_learning(mut self, model_learning: Box<dyn ModelLearning>) -> Self {
        self.model_learning = Some(model_learning);
        self
    }

    /// The learning's state now.
    #[must_use]
    pub fn state(&self) -> &LearningState {
        &self.state
    }

    /// The observer, e.g. to read what it gathered.
    #[must_use]
    pub fn observer(&self) -> &O {
        &self.observer
    }

    /// Gives the observer back, e.g. to finish a log it writes.
    #[must_use]
    pub fn into_observer(self) -> O {
        self.observer
    }

    /// Runs the learning until every learned behaviour has done its generations (or the stop-after count, or a
    /// requested stop: [`Learner::stop_when`]), and summarises it.
    ///
    /// A lost connection is reconnected (with the links' backoff) and the run it interrupted is run again from
    /// the last checkpoint's state, never scored from partial data.
    ///
    /// # Errors
    ///
    /// [`ClientError::PlacementNotAllowed`] for the episodic schedule on a monitor without placement,
    /// [`ClientError::InvalidConfig`] for targets off the monitor's pitch ([`LearningConfig::check_pitch`]), a
    /// reconnection that failed, a refused request, or a file that could not be written.
    pub fn run(&mut self) -> Result<LearningSummary, ClientError> {
        let summary = self.run_to_the_end();
        if let Some(controls) = &self.controls {
            controls.end(summary.as_ref().is_ok_and(|summary| summary.finished));
        }
        summary
    }

    fn run_to_the_end(&mut self) -> Result<LearningSummary, ClientError> {
        if self.config.schedule.needs_placement() && !self.monitor.session().placement_allowed {
            return Err(ClientError::PlacementNotAllowed {
                address: "the monitor".into(),
            });
        }
        // Before the first checkpoint: a learning refused here writes nothing.
        self.config.check_pitch(&self.monitor.session().pitch)?;
        if !self.config.method.is_ga() && self.model_learning.is_none() {
            return Err(ClientError::InvalidConfig {
                field: "method",
                reason: "the calibrated learning needs a search in its model (Learner::with_model_learning)".into(),
            });
        }
        self.state.robot = Some(self.body.robot());
        self.saved.robot = self.state.robot;
        self.observer
            .on_session(self.monitor.session(), &self.config);
        self.checkpoint()?;
        let finished = loop {
            match self.run_periods() {
                Ok(finished) => break finished,
                Err(error) if error.is_connection_lost() => {
                    tracing::warn!(%error, "the link to the monitor dropped; reconnecting and running the run again");
                    let behaviour = self.active.take().map(|run| run.behaviour);
                    self.observer.on_discarded_run(&DiscardedRun {
                        behaviour,
                        reason: error.to_string(),
                        time_ns: self.time_ns,
                    });
                    self.body.reconnect()?;
                    self.monitor.reconnect()?;
                    self.saved.runs_discarded += 1;
                    self.state = self.saved.clone();
                    self.observer
                        .on_session(self.monitor.session(), &self.config);
                }
                Err(error) => return Err(error),
            }
        };
        let summary = LearningSummary::from_state(&self.state, finished, self.simulated_ns());
        if let Some(directory) = &self.directory {
            for behaviour in LearnedBehaviour::ALL {
                if let Some(engine) = self.state.engine(behaviour) {
                    directory.write_history(behaviour, engine.history())?;
                }
            }
            directory.write_summary(&summary)?;
        }
        self.observer.on_finish(&summary);
        Ok(summary)
    }

    /// Runs control periods until the learning is finished (`true`) or stopped early (`false`).
    fn run_periods(&mut self) -> Result<bool, ClientError> {
        let mut sensed = self.body.sense()?;
        self.time_ns = sensed.time_ns;
        self.session_start = (self.time_ns, self.state.simulated_time_ns());
        if let Method::Calibrated(calibrated) = &self.config.method
            && self.state.calibration.as_ref().is_some_and(|c| !c.walked)
        {
            let calibrated = calibrated.clone();
            sensed = self.calibration_walk(&calibrated)?;
            self.learn_in_model(&calibrated.first_search)?;
            self.checkpoint()?;
        }
        loop {
            if self.state.is_finished(self.config.generations) {
                return Ok(true);
            }
            if self
                .stop_after_runs
                .is_some_and(|runs| self.runs_this_process >= runs)
            {
                return Ok(false);
            }
            if self.at_checkpoint && self.stop.is_requested() {
                tracing::info!("stop requested: stopping at the checkpoint of the last run");
                return Ok(false);
            }
            if self.state.episode_pending {
                sensed = self.place_episode()?;
            }
            if self.active.is_none()
                && let Some(behaviour) = self.state.cognition.behaviour().learned()
            {
                self.start_run(behaviour, &sensed)?;
            }
            sensed = self.control_period(sensed)?;
            self.hold();
        }
    }

    /// Episodic schedule: places the robot and the ball at random and sets up the next episode's behaviour.
    fn place_episode(&mut self) -> Result<Sensed, ClientError> {
        let generations = self.config.generations;
        let mut behaviour = self.state.next_episode;
        if !self.state.is_learning(behaviour, generations) {
            behaviour = behaviour.other();
        }
        let other = behaviour.other();
        self.state.next_episode = if self.state.is_learning(other, generations) {
            other
        } else {
            behaviour
        };
        let pitch = &self.monitor.session().pitch;
        let margin = self.config.placement_margin_mm;
        let (start, ball) = match self.config.episode_starts {
            EpisodeStarts::Independent => random_start(&mut self.state.rng, pitch, margin),
            EpisodeStarts::Shared => {
                let generation = self
                    .state
                    .engine(behaviour)
                    .map_or(0, ga::Engine::generation);
                let trial = self.state.trials[behaviour].runs;
                let mut rng = shared_start_rng(self.config.seed, behaviour, generation, trial);
                random_start(&mut rng, pitch, margin)
            }
        };
        let robot = self.body.robot();
        if let Some(calibration) = &mut self.state.calibration {
            calibration.recorder.interrupt();
        }
        self.monitor.place_robot(robot, start)?;
        self.monitor.place_ball(ball)?;
        // The robot put the ball there itself, so that is where it looks first.
        self.state.search.remember_ball(ball);
        self.state.cognition = CognitionState::episode_start(behaviour);
        self.state.search.restart();
        self.state.last_ball = None;
        self.state.pose_estimate = None;
        self.state.episode_pending = false;
        self.body.sense()
    }

    /// Starts a run of `behaviour`: the next individual of its GA, or a stand-in when it is not learning.
    fn start_run(
        &mut self,
        behaviour: LearnedBehaviour,
        sensed: &Sensed,
    ) -> Result<(), ClientError> {
        let learning = self.state.is_learning(behaviour, self.config.generations);
        let candidate = if learning {
            self.state.engine(behaviour).map(ga::Engine::ask)
        } else {
            None
        };
        if let Some(candidate) = &candidate {
            self.controllers[behaviour].set_consequents(candidate.chromosome.genes())?;
        }
        let observation = self.monitor.positions()?;
        let start_pose = robot_pose(&observation, self.body.robot());
        if start_pose.is_some() {
            self.state.pose_estimate = start_pose;
        }
        let targets = &self.config.targets;
        let target = targets[self.state.target_index % targets.len()];
        tracing::debug!(
            %behaviour,
            generation = candidate.as_ref().map(|c| c.generation),
            individual = candidate.as_ref().map(|c| c.index),
            "run started"
        );
        self.active = Some(ActiveRun {
            behaviour,
            candidate,
            start_time_ns: sensed.time_ns,
            start_pose,
            target,
        });
        Ok(())
    }

    /// One control period: decide, walk, sense, step the state machine, and end the run if it ended.
    fn control_period(&mut self, sensed: Sensed) -> Result<Sensed, ClientError> {
        self.at_checkpoint = false;
        let before = self.state.cognition;
        let (command, inputs) = self.decide(before, &sensed.readings);
        let mut sensed = self.walk(command)?;
        let period_ns = self.monitor.session().control_period_ns;
        self.state.time.add_period(before.behaviour(), period_ns);
        let readings = sensed.readings;
        if readings.ball.is_some() {
            self.state.last_ball = readings.ball;
        }
        // Position-reaching steers by the monitor's pose; the search asks for it when it walks somewhere (not once
        // the ball is found).
        let searching_on = before == CognitionState::BallSearching
            && readings.ball.is_none()
            && self.state.search.needs_pose();
        let mut monitor_pose = None;
        // The calibrated learning asks when its recorder would use the pose (to open or close a window).
        let calibrating = self
            .state
            .calibration
            .as_ref()
            .is_some_and(|c| c.recorder.wants_pose());
        if before == CognitionState::PositionReaching || searching_on || calibrating {
            let observation = self.monitor.positions()?;
            monitor_pose = robot_pose(&observation, self.body.robot());
            if monitor_pose.is_some() {
                self.state.pose_estimate = monitor_pose;
            }
        }
        if let Some(calibration) = &mut self.state.calibration {
            calibration.period(command, readings.bumped, monitor_pose);
        }
        self.state.search.observe(&readings, monitor_pose);
        let predicates = self.predicates(before, &readings, sensed.time_ns);
        self.observer.on_control_period(&ControlPeriodRecord {
            step: sensed.step,
            time_ns: sensed.time_ns,
            behaviour: before.behaviour(),
            inputs,
            command,
            readings,
            monitor_pose,
        });
        let step = transition(before, predicates);
        if let Some(end) = step.run_ended {
            // A run state always has an active run: `run_periods` starts it before the period.
            let run = self
                .active
                .take()
                .ok_or_else(|| ClientError::Protocol("a run ended that never started".into()))?;
            if let RunOutcome::Redo = self.finish_run(run, end, &mut sensed)? {
                return Ok(sensed);
            }
        }
        if step.next != before {
            self.enter(before, step.next, step.run_ended, sensed.time_ns);
        }
        self.state.cognition = step.next;
        if step.run_ended.is_some() {
            if matches!(self.config.schedule, Schedule::Episodic { .. }) {
                self.state.episode_pending = true;
            }
            self.checkpoint()?;
            self.confirm_checkpoint();
        }
        Ok(sensed)
    }

    /// After a run's checkpoint: a checkpoint asked for from outside is confirmed once the observers made
    /// everything up to it durable.
    fn confirm_checkpoint(&mut self) {
        if let Some(controls) = self.controls.as_ref().filter(|c| c.checkpoint_asked()) {
            self.observer.on_checkpoint_asked(self.state.runs_scored);
            controls.checkpoint_taken(self.state.runs_scored);
        }
    }

    /// At the end of a control period: tells the controls where the learning is, and waits while a pause is asked
    /// for (the observers told first, so that they hand on everything so far; the links and the observers kept
    /// alive meanwhile). A stop lifts the pause.
    fn hold(&mut self) {
        let Some(controls) = self.controls.clone() else {
            return;
        };
        let stopping = self.stop.is_requested();
        controls.reached(self.time_ns, self.state.runs_scored, stopping);
        if stopping || !controls.pause_due() {
            return;
        }
        tracing::info!(time_ns = self.time_ns, "paused");
        self.observer.on_hold();
        let (body, monitor, observer) = (&mut self.body, &mut self.monitor, &mut self.observer);
        controls.wait_while_paused(&self.stop, || {
            // A link that dropped meanwhile is reconnected by the next period, as any lost link is.
            for kept in [body.keep_alive(), monitor.keep_alive()] {
                if let Err(error) = kept {
                    tracing::warn!(%error, "a link dropped while the learning was paused");
                }
            }
            observer.on_hold();
        });
        tracing::info!(time_ns = self.time_ns, "resumed");
    }

    /// The behaviour layer's decision in state `before`: the walking command and the learned behaviour's inputs
    /// (empty for the heuristics).
    fn decide(
        &mut self,
        before: CognitionState,
        readings: &OnboardReadings,
    ) -> (WalkingCommand, Vec<f64>) {
        match (before, &self.active) {
            (CognitionState::BallSearching, _) => {
                let obstacle = obstacle_found(readings, self.config.obstacle_range_mm);
                let pitch = &self.monitor.session().pitch;
                let pose = self.state.pose_estimate;
                let command = self.state.search.command(readings, obstacle, pose, pitch);
                (command, Vec::new())
            }
            (CognitionState::ObstacleAvoiding { .. }, _) => {
                (self.state.avoid.command(readings), Vec::new())
            }
            (CognitionState::BallChasing | CognitionState::PositionReaching, Some(run)) => {
                let spec = run.behaviour.spec();
                let inputs = (spec.feature_states)(&self.situation(readings, run.target));
                let command = if run.candidate.is_some() {
                    self.behaviours
                        .walking_layer()
                        .command(&self.controllers[run.behaviour], &inputs)
                } else {
                    homing_command(inputs[spec.bearing_input])
                };
                (command, inputs)
            }
            // A run state always has its run started by `run_periods`.
            (CognitionState::BallChasing | CognitionState::PositionReaching, None) => {
                (WalkingCommand::Stop, Vec::new())
            }
        }
    }

    /// What a learned behaviour sees this period.
    fn situation<'a>(&self, readings: &'a OnboardReadings, target: Point2<f64>) -> Situation<'a> {
        Situation {
            readings,
            last_ball: self.state.last_ball,
            pose_estimate: self.state.pose_estimate,
            target,
        }
    }

    /// The predicates p1–p6 at the end of a period in state `before`.
    fn predicates(
        &self,
        before: CognitionState,
        readings: &OnboardReadings,
        time_ns: u64,
    ) -> Predicates {
        let nearness = self.config.nearness();
        // A learned behaviour's goal counts only in its own state, for the run in progress.
        let reached = |behaviour: LearnedBehaviour| {
            self.active.as_ref().is_some_and(|run| {
                run.behaviour == behaviour
                    && before == CognitionState::running(behaviour)
                    && (behaviour.spec().reached)(&self.situation(readings, run.target), &nearness)
            })
        };
        let elapsed_s = self
            .active
            .as_ref()
            .map_or(0.0, |run| (time_ns - run.start_time_ns) as f64 * 1e-9);
        let timed_out = elapsed_s >= self.config.max_run_time_s;
        Predicates {
            ball_found: readings.ball.is_some(),
            obstacle_found: match before {
                CognitionState::ObstacleAvoiding { .. } => !self.state.avoid.is_clear(),
                _ => obstacle_found(readings, self.config.obstacle_range_mm),
            },
            ball_near: reached(LearnedBehaviour::BallChasing),
            target_near: reached(LearnedBehaviour::PositionReaching),
            chasing_timed_out: before == CognitionState::BallChasing && timed_out,
            reaching_timed_out: before == CognitionState::PositionReaching && timed_out,
        }
    }

    /// Reports a change of state and starts the heuristic that runs next.
    fn enter(
        &mut self,
        from: CognitionState,
        to: CognitionState,
        run_ended: Option<RunEnd>,
        time_ns: u64,
    ) {
        self.observer.on_transition(&TransitionRecord {
            time_ns,
            from,
            to,
            run_ended,
        });
        if from == CognitionState::BallSearching {
            self.state.time.end_search();
        }
        match to {
            CognitionState::ObstacleAvoiding { .. } => {
                let left = self.state.search.last_seen_left();
                self.state.avoid.start(left);
            }
            CognitionState::BallSearching => self.state.search.restart(),
            CognitionState::BallChasing | CognitionState::PositionReaching => {}
        }
    }

    /// Walks one period and passes on the world's events.
    fn walk(&mut self, command: WalkingCommand) -> Result<Sensed, ClientError> {
        walk_and_report(
            &mut self.body,
            &mut self.observer,
            &mut self.time_ns,
            command,
        )
    }

    /// Ends a run: asks the monitor where things are (again, after a missed detection), scores and reports it.
    fn finish_run(
        &mut self,
        mut run: ActiveRun,
        end: RunEnd,
        sensed: &mut Sensed,
    ) -> Result<RunOutcome, ClientError> {
        let end_time_ns = sensed.time_ns;
        if let Some(calibration) = &mut self.state.calibration {
            // The end's detection walks periods it does not record.
            calibration.recorder.interrupt();
        }
        let Some(candidate) = run.candidate.take() else {
            // A stand-in run of a behaviour that is not learning: nothing to score.
            self.advance_target(run.behaviour);
            return Ok(RunOutcome::Finished);
        };
        let robot = self.body.robot();
        let retries = self.config.detection_retries;
        let (body, observer, time_ns) = (&mut self.body, &mut self.observer, &mut self.time_ns);
        let detected = detect_end(
            &mut self.monitor,
            robot,
            run.behaviour,
            run.target,
            retries,
            || {
                *sensed = walk_and_report(
                    &mut *body,
                    &mut *observer,
                    &mut *time_ns,
                    WalkingCommand::Stop,
                )?;
                Ok(())
            },
        )?;
        let Some((pose, goal)) = detected else {
            let misses = retries + 1;
            tracing::warn!(behaviour = %run.behaviour, "no monitor detection at the end of the run; running it again");
            self.state.runs_discarded += 1;
            self.observer.on_discarded_run(&DiscardedRun {
                behaviour: Some(run.behaviour),
                reason: format!(
                    "no detection of the robot and its goal in {misses} monitor frames"
                ),
                time_ns: sensed.time_ns,
            });
            return Ok(RunOutcome::Redo);
        };
        self.state.pose_estimate = Some(pose);
        if run.behaviour == LearnedBehaviour::BallChasing {
            // The monitor just said where the ball is: where the next search looks first.
            self.state.search.remember_ball(goal);
        }
        self.advance_target(run.behaviour);
        let elapsed_s = (end_time_ns - run.start_time_ns) as f64 * 1e-9;
        let fitness = Fitness::at_end(pose, goal, elapsed_s, self.config.max_run_time_s);
        self.score(&run, candidate, end, fitness, (pose, goal), end_time_ns)?;
        Ok(RunOutcome::Finished)
    }

    /// Tells the GA a scored run (the mean of the individual's runs once they are complete), reports it, and saves
    /// the best controller and the history of a generation it closed.
    fn score(
        &mut self,
        run: &ActiveRun,
        candidate: Candidate,
        end: RunEnd,
        fitness: Fitness,
        (end_pose, goal): (Pose, Point2<f64>),
        end_time_ns: u64,
    ) -> Result<(), ClientError> {
        let trials = &mut self.state.trials[run.behaviour];
        let trial = trials.runs;
        let mut individual_fitness = trials.add(fitness.value, self.config.runs_per_individual);
        if self.config.evaluation == Evaluation::MeanOfEvaluations {
            let mean =
                self.state.fitness_memory[run.behaviour].add(&candidate.chromosome, fitness.value);
            individual_fitness = individual_fitness.map(|_| mean);
        }
        if let Some(calibration) = &mut self.state.calibration {
            calibration.tally(
                run.behaviour,
                candidate.chromosome.genes(),
                end.reached_goal(),
                fitness.value,
            );
        }
        let engine = self.state.engine_mut(run.behaviour).ok_or_else(|| {
            ClientError::Protocol("a learning run of a behaviour without a GA".into())
        })?;
        tracing::debug!(
            behaviour = %run.behaviour,
            generation = candidate.generation,
            individual = candidate.index,
            ?end,
            fitness = fitness.value,
            distance_mm = fitness.distance_mm,
            angle_deg = fitness.angle_deg,
            time_s = fitness.time_s,
            "run scored"
        );
        let closed = match individual_fitness {
            Some(mean) => engine.tell(candidate.index, mean)?,
            None => None,
        };
        // Copied only for a closed generation's files: the engine's borrow must end before the observer is told.
        let history =
            (closed.is_some() && self.directory.is_some()).then(|| engine.history().to_vec());
        self.state.runs_scored += 1;
        self.state
            .time
            .add_scored_run(end_time_ns.saturating_sub(run.start_time_ns));
        self.runs_this_process += 1;
        self.observer.on_run(&RunRecord {
            behaviour: run.behaviour,
            generation: candidate.generation,
            individual: candidate.index,
            trial,
            chromosome: candidate.chromosome,
            fitness,
            individual_fitness,
            end,
            start_pose: run.start_pose,
            end_pose,
            goal,
            start_time_ns: run.start_time_ns,
            end_time_ns,
        });
        if let Some(stats) = closed {
            let mut kept = stats.best_chromosome.clone();
            if let Method::Calibrated(calibrated) = &self.config.method {
                let calibrated = calibrated.clone();
                kept =
                    self.close_calibrated_generation(run.behaviour, stats.generation, &calibrated)?;
            }
            if let (Some(directory), Some(history)) = (&self.directory, history) {
                let controller = self.behaviours.controller(run.behaviour, kept.genes())?;
                directory.write_controller(run.behaviour, stats.generation, &controller)?;
                directory.write_history(run.behaviour, &history)?;
            }
            self.observer.on_generation(run.behaviour, &stats);
        }
        Ok(())
    }

    /// The calibrated learning's walk before its first run: every walking command in turn for the configured
    /// periods, the monitor asked after each; then the first fit.
    fn calibration_walk(&mut self, calibrated: &CalibratedConfig) -> Result<Sensed, ClientError> {
        self.at_checkpoint = false;
        let period_ns = self.monitor.session().control_period_ns;
        let robot = self.body.robot();
        let mut sensed = self.body.sense()?;
        for command in WalkingCommand::ALL {
            for _ in 0..calibrated.walk_periods {
                sensed = self.walk(command)?;
                self.state.time.calibration_walk_ns += period_ns;
                let pose = robot_pose(&self.monitor.positions()?, robot);
                if let Some(calibration) = &mut self.state.calibration {
                    calibration.period(command, sensed.readings.bumped, pose);
                }
                self.observer.on_control_period(&ControlPeriodRecord {
                    step: sensed.step,
                    time_ns: sensed.time_ns,
                    behaviour: self.state.cognition.behaviour(),
                    inputs: Vec::new(),
                    command,
                    readings: sensed.readings,
                    monitor_pose: pose,
                });
                self.hold();
            }
        }
        if let Some(calibration) = &mut self.state.calibration {
            calibration.walked = true;
            calibration.recorder.interrupt();
        }
        // The heuristics start from where the walk left the robot.
        self.state.pose_estimate = robot_pose(&self.monitor.positions()?, robot);
        Ok(sensed)
    }

    /// Fits the model again and learns every behaviour still learning in it, with `search`: from the GA's first
    /// random individual the first time, from the deployed controller after.
    fn learn_in_model(&mut self, search: &ModelSearch) -> Result<(), ClientError> {
        for behaviour in LearnedBehaviour::ALL {
            if self.state.is_learning(behaviour, self.config.generations) {
                self.refit_and_search(behaviour, 0, search)?;
            }
        }
        Ok(())
    }

    /// Fits the model from every window so far, searches `behaviour` in it from the deployed controller (or the
    /// GA's first individual), takes in what it found, and sets the behaviour's next generation.
    fn refit_and_search(
        &mut self,
        behaviour: LearnedBehaviour,
        generation: usize,
        search: &ModelSearch,
    ) -> Result<(), ClientError> {
        let period_ns = self.monitor.session().control_period_ns;
        let population_size = self.config.ga.population_size;
        let Some(calibration) = &mut self.state.calibration else {
            return Ok(());
        };
        let fitted = calibration.refit(period_ns).clone();
        let world = model_world(self.monitor.session(), &fitted);
        if let Some(directory) = &self.directory {
            directory.write_fitted_world(&world)?;
        }
        let searches = calibration.behaviours[behaviour].searches as u64;
        let deployed = calibration.behaviours[behaviour].deployed.clone();
        let from = match &deployed {
            Some(deployed) => deployed.clone(),
            None => self
                .state
                .engine(behaviour)
                .map(|engine| engine.population()[0].genes().to_vec())
                .ok_or_else(|| {
                    ClientError::Protocol("a calibrated behaviour without a GA".into())
                })?,
        };
        let model_learning =
            self.model_learning
                .as_mut()
                .ok_or_else(|| ClientError::InvalidConfig {
                    field: "method",
                    reason: "the calibrated learning needs a search in its model".into(),
                })?;
        let own_starts = ModelSearch {
            first_seed: search.first_seed + 100_000 * searches,
            ..*search
        };
        let outcome = model_learning.learn(&world, behaviour, &from, &own_starts)?;
        let validation_starts = match &self.config.method {
            Method::Calibrated(calibrated) => calibrated.validation_starts,
            Method::Ga => 0,
        };
        let mut validation = None;
        if let Some(deployed) = deployed.filter(|d| *d != outcome.genes && validation_starts > 0) {
            // Held out from at least as many starts as the search's, so that the check is no noisier than the find.
            let held_out = ModelSearch {
                starts: validation_starts.max(search.starts),
                first_seed: search.first_seed + 50_000_000 + 100_000 * searches,
                max_sweeps: 0,
                ..*search
            };
            let found = model_learning.score(&world, behaviour, &outcome.genes, &held_out)?;
            let kept = model_learning.score(&world, behaviour, &deployed, &held_out)?;
            validation = Some((found, kept));
        }
        let Some(calibration) = &mut self.state.calibration else {
            return Ok(());
        };
        let validated = validation.is_none_or(|(found, kept)| found.beats(&kept));
        let challenger = calibration.searched(behaviour, &outcome, validated);
        tracing::info!(
            %behaviour,
            generation,
            model_success = outcome.score.success_rate(),
            model_runs = outcome.runs,
            challenger,
            "learned in the fitted model"
        );
        let population = calibration.population(behaviour, population_size);
        if let (Some(population), Some(engine)) = (population, self.state.engine_mut(behaviour)) {
            engine.replace_population(population)?;
        }
        self.observer.on_refit(&RefitRecord {
            behaviour,
            generation,
            time_ns: self.time_ns,
            fitted,
            outcome,
            challenger,
            validation,
        });
        Ok(())
    }

    /// Closes a generation of the calibrated learning: the challenger is deployed unless its runs scored worse beyond their noise,
    /// the model fitted again and the behaviour learned again if this generation is one of the refits, and the next
    /// generation set. Gives the deployed controller, which is the generation's controller file.
    fn close_calibrated_generation(
        &mut self,
        behaviour: LearnedBehaviour,
        generation: usize,
        calibrated: &CalibratedConfig,
    ) -> Result<ga::Chromosome, ClientError> {
        let population_size = self.config.ga.population_size;
        let done = generation + 1;
        if let Some(calibration) = &mut self.state.calibration {
            let replaced = calibration.decide(behaviour);
            tracing::debug!(%behaviour, generation, replaced, "calibrated generation closed");
        }
        if calibrated.refits.contains(&done) && done < self.config.generations {
            let search = if calibrated.is_last_refit(done, self.config.generations) {
                &calibrated.last_search
            } else {
                &calibrated.search
            };
            self.refit_and_search(behaviour, done, search)?;
        } else if let Some(calibration) = &self.state.calibration {
            let population = calibration.population(behaviour, population_size);
            if let (Some(population), Some(engine)) = (population, self.state.engine_mut(behaviour))
            {
                engine.replace_population(population)?;
            }
        }
        self.state
            .calibration
            .as_ref()
            .and_then(|c| c.behaviours[behaviour].deployed.clone())
            .map(ga::Chromosome::new)
            .ok_or_else(|| {
                ClientError::Protocol("a calibrated generation without a controller".into())
            })
    }

    fn advance_target(&mut self, behaviour: LearnedBehaviour) {
        if behaviour == LearnedBehaviour::PositionReaching {
            self.state.target_index = (self.state.target_index + 1) % self.config.targets.len();
        }
    }

    /// The simulated time the learning took so far: the state's at this session's start, and this session's since.
    fn simulated_ns(&self) -> u64 {
        let (start_ns, before_ns) = self.session_start;
        before_ns + self.time_ns.saturating_sub(start_ns)
    }

    /// Saves the state: in memory (for a lost connection) and, with a directory, on disk.
    fn checkpoint(&mut self) -> Result<(), ClientError> {
        self.state.simulated_ns = self.simulated_ns();
        self.saved = self.state.clone();
        if let Some(directory) = &self.directory {
            Checkpoint::new(self.config.clone(), self.state.clone())
                .save(&directory.checkpoint_path())?;
        }
        self.at_checkpoint = true;
        Ok(())
    }
}

/// Walks one period with `body`, keeps the world's time and passes the world's events on to `observer`.
fn walk_and_report(
    body: &mut impl Body,
    observer: &mut impl LearningObserver,
    time_ns: &mut u64,
    command: WalkingCommand,
) -> Result<Sensed, ClientError> {
    let sensed = body.walk(command)?;
    *time_ns = sensed.time_ns;
    for event in body.drain_events() {
        observer.on_event(&event);
    }
    Ok(sensed)
}
