//! The hub: the one world, who owns which body, and the lockstep barrier, shared by every connection.
//!
//! Connections lock the hub for the few microseconds a request takes; the connection that completes the lockstep
//! barrier steps the world itself, so a round trip needs no extra task hop. Everything a step produces (events,
//! `walked` replies, subscribed positions) goes through each client's outbox, in order, so a robot always sees a
//! step's events before that step's `walked` reply. A client whose subscription batches has its pushes held back
//! here and sent as one item, so its connection wakes and writes once per batch.

use std::collections::BTreeMap;

use nalgebra::Point2;

use protocol::{
    ClockMode, EncodedObservation, EncodedTruth, ErrorCode, GroundTruth, Response, ResponseFrame,
    Role, encode, positions_frame, write_positions_frame,
};
use sim::{Pose, RobotId, WalkingCommand, World};
use tokio::time::Instant;

use crate::outbox::Outbox;

/// Identifies one connection for the lifetime of the server.
pub(crate) type ClientId = u64;

/// Real-time clock: how many walks of one body may wait for the next tick; more are refused, so a flood of
/// walks cannot grow the hub.
const MAX_PENDING_WALKS: usize = 16;

/// What the hub knows of one open session.
struct Client {
    role: Role,
    outbox: Outbox,
    subscription: Option<Subscription>,
    /// The pushes a batching subscription holds back, one frame per line (no newline after the last).
    held: String,
    /// When the world last answered a walk of this client.
    answered: Option<Instant>,
}

impl Client {
    fn batches(&self) -> bool {
        self.subscription.is_some_and(|s| s.batch > 1)
    }

    /// Sends a push, or holds it back when the subscription batches.
    fn push(&mut self, line: &str) {
        if self.batches() {
            self.hold().push_str(line);
        } else {
            self.outbox.push(line.to_owned());
        }
    }

    /// The held pushes, ready for one more line.
    fn hold(&mut self) -> &mut String {
        if !self.held.is_empty() {
            self.held.push('\n');
        }
        &mut self.held
    }

    /// Sends the pushes held back, if any.
    fn release(&mut self) {
        if !self.held.is_empty() {
            let held = std::mem::take(&mut self.held);
            self.outbox.push(held);
        }
    }
}

/// A client's standing request for positions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Subscription {
    /// Push after every this many control periods.
    pub(crate) every_steps: u32,
    /// Add the ground truth to each push.
    pub(crate) truth: bool,
    /// Send the pushes this many at a time: held back until a step that is a multiple of `every_steps × batch`
    /// (or a request of the client).
    pub(crate) batch: u32,
}

/// The world and everything about it that connections share.
pub(crate) struct Hub {
    world: World,
    clock: ClockMode,
    /// The owner of each body, by body index.
    owners: Vec<Option<ClientId>>,
    /// The ids of `walk` requests waiting for the next step, by body index.
    pending_walks: Vec<Vec<u64>>,
    clients: BTreeMap<ClientId, Client>,
    observers: usize,
    /// The camera's current frame, encoded once however many clients ask for it; cleared when the world changes.
    encoded_observation: Option<EncodedObservation>,
}

/// Why a session could not be opened.
pub(crate) struct Refusal {
    pub(crate) code: ErrorCode,
    pub(crate) message: String,
}

impl Hub {
    pub(crate) fn new(world: World, clock: ClockMode) -> Hub {
        let robots = world.robot_count();
        Hub {
            world,
            clock,
            owners: vec![None; robots],
            pending_walks: vec![Vec::new(); robots],
            clients: BTreeMap::new(),
            observers: 0,
            encoded_observation: None,
        }
    }

    pub(crate) fn world(&self) -> &World {
        &self.world
    }

    /// Places a robot (see [`World::set_robot_pose`]).
    pub(crate) fn place_robot(&mut self, robot: RobotId, pose: Pose) -> Result<(), sim::SimError> {
        self.encoded_observation = None;
        self.world.set_robot_pose(robot, pose)
    }

    /// Places the ball (see [`World::set_ball_position`]).
    pub(crate) fn place_ball(&mut self, position: Point2<f64>) -> Result<(), sim::SimError> {
        self.encoded_observation = None;
        self.world.set_ball_position(position)
    }

    /// The camera's current frame as JSON.
    pub(crate) fn encoded_observation(&mut self) -> EncodedObservation {
        let world = &self.world;
        self.encoded_observation
            .get_or_insert_with(|| EncodedObservation::new(world.overhead_observation()))
            .clone()
    }

    /// Registers a session; a robot gets the body it asked for, or the lowest free one.
    pub(crate) fn join(
        &mut self,
        client: ClientId,
        role: Role,
        wanted: Option<RobotId>,
        outbox: Outbox,
        max_observers: usize,
    ) -> Result<Option<RobotId>, Refusal> {
        let body = match role {
            Role::Observer => {
                if self.observers >= max_observers {
                    return Err(Refusal {
                        code: ErrorCode::Forbidden,
                        message: format!("the server allows at most {max_observers} observers"),
                    });
                }
                self.observers += 1;
                None
            }
            Role::Robot => {
                let index = match wanted {
                    Some(robot) => {
                        let index = robot.0 as usize;
                        match self.owners.get(index) {
                            None => {
                                return Err(Refusal {
                                    code: ErrorCode::NoBody,
                                    message: format!(
                                        "robot {} does not exist; the world has {} bodies",
                                        robot.0,
                                        self.owners.len()
                                    ),
                                });
                            }
                            Some(Some(_)) => {
                                return Err(Refusal {
                                    code: ErrorCode::NoBody,
                                    message: format!(
                                        "robot {} is owned by another connection",
                                        robot.0
                                    ),
                                });
                            }
                            Some(None) => index,
                        }
                    }
                    None => self
                        .owners
                        .iter()
                        .position(Option::is_none)
                        .ok_or_else(|| Refusal {
                            code: ErrorCode::NoBody,
                            message: format!("all {} bodies are taken", self.owners.len()),
                        })?,
                };
                self.owners[index] = Some(client);
                Some(RobotId(index as u32))
            }
        };
        self.clients.insert(
            client,
            Client {
                role,
                outbox,
                subscription: None,
                held: String::new(),
                answered: None,
            },
        );
        Ok(body)
    }

    /// Forgets a session; its body is freed and stands still, and the lockstep barrier no longer waits for it.
    pub(crate) fn leave(&mut self, client: ClientId) {
        let Some(entry) = self.clients.remove(&client) else {
            return;
        };
        if entry.role == Role::Observer {
            self.observers -= 1;
        }
        for (index, owner) in self.owners.iter_mut().enumerate() {
            if *owner == Some(client) {
                *owner = None;
                self.pending_walks[index].clear();
                // The body exists, so setting its command cannot fail.
                let _ = self
                    .world
                    .set_command(RobotId(index as u32), WalkingCommand::Stop);
            }
        }
        if self.clock == ClockMode::Lockstep {
            self.step_if_everyone_walked();
        }
    }

    pub(crate) fn subscribe(&mut self, client: ClientId, subscription: Option<Subscription>) {
        if let Some(entry) = self.clients.get_mut(&client) {
            // What the old subscription held back goes first.
            entry.release();
            entry.subscription = subscription;
        }
    }

    /// Sends what `client`'s batching subscription holds back (before the reply to a request of it).
    pub(crate) fn release_held(&mut self, client: ClientId) {
        if let Some(entry) = self.clients.get_mut(&client) {
            entry.release();
        }
    }

    /// Where everything really is.
    fn ground_truth(&self) -> GroundTruth {
        let robots = (0..self.world.robot_count())
            .filter_map(|index| self.world.robot_pose(RobotId(index as u32)).ok())
            .collect();
        GroundTruth {
            robots,
            ball: self.world.ball_position(),
        }
    }

    /// Sets a body's walking command for the next period; `id` is answered with `walked` after that period.
    pub(crate) fn walk(
        &mut self,
        body: RobotId,
        command: WalkingCommand,
        id: u64,
    ) -> Result<(), Refusal> {
        let index = body.0 as usize;
        let waiting = self.pending_walks[index].len();
        if self.clock == ClockMode::Lockstep && waiting > 0 {
            return Err(Refusal {
                code: ErrorCode::OutOfOrder,
                message:
                    "a walk is already waiting for this control period; wait for its `walked` reply"
                        .into(),
            });
        }
        if waiting >= MAX_PENDING_WALKS {
            return Err(Refusal {
                code: ErrorCode::OutOfOrder,
                message: format!(
                    "{MAX_PENDING_WALKS} walks are already waiting for the next control period"
                ),
            });
        }
        // The body was handed out by `join`, so it exists.
        let _ = self.world.set_command(body, command);
        self.pending_walks[index].push(id);
        if self.clock == ClockMode::Lockstep {
            self.step_if_everyone_walked();
        }
        Ok(())
    }

    /// Lockstep: steps once every owned body has a walk waiting.
    fn step_if_everyone_walked(&mut self) {
        let mut owned = 0;
        for (owner, pending) in self.owners.iter().zip(&self.pending_walks) {
            if owner.is_some() {
                owned += 1;
                if pending.is_empty() {
                    return;
                }
            }
        }
        if owned > 0 {
            self.step();
        }
    }

    /// Advances the world one control period and sends everything the step produced.
    pub(crate) fn step(&mut self) {
        let report = self.world.step();
        self.encoded_observation = None;
        let step = self.world.step_count();
        let time_ns = self.world.time_ns();
        for event in report.events {
            let line = encode(&ResponseFrame {
                id: None,
                response: Response::Event {
                    step,
                    time_ns,
                    event,
                },
            });
            for client in self.clients.values_mut() {
                client.push(&line);
            }
        }
        let answered = Instant::now();
        for (index, (owner, pending)) in self
            .owners
            .iter()
            .zip(self.pending_walks.iter_mut())
            .enumerate()
        {
            let Some(client) = owner.and_then(|owner| self.clients.get_mut(&owner)) else {
                pending.clear();
                continue;
            };
            if pending.is_empty() {
                continue;
            }
            let Ok(readings) = self.world.onboard_readings(RobotId(index as u32)) else {
                continue;
            };
            client.answered = Some(answered);
            for id in pending.drain(..) {
                let response = Response::Walked {
                    step,
                    time_ns,
                    readings: *readings,
                };
                // A reply: whatever the client's subscription held back goes first.
                client.release();
                client.outbox.reply(encode(&ResponseFrame {
                    id: Some(id),
                    response,
                }));
            }
        }
        // Encoded at most once per kind, however many clients subscribed.
        let (mut plain, mut with_truth) = (None, None);
        let subscribers: Vec<_> = self
            .clients
            .iter()
            .filter_map(|(&id, client)| client.subscription.map(|subscription| (id, subscription)))
            .filter(|(_, subscription)| step.is_multiple_of(u64::from(subscription.every_steps)))
            .collect();
        for (id, subscription) in subscribers {
            let observation = self.encoded_observation();
            if subscription.truth && with_truth.is_none() {
                with_truth = Some(EncodedTruth::new(&self.ground_truth()));
            }
            let truth = with_truth.as_ref().filter(|_| subscription.truth);
            let Some(client) = self.clients.get_mut(&id) else {
                continue;
            };
            if client.batches() {
                // Written straight into the held text: no frame of its own.
                write_positions_frame(client.hold(), None, &observation, truth);
                let group = u64::from(subscription.every_steps) * u64::from(subscription.batch);
                if step.is_multiple_of(group) {
                    client.release();
                }
            } else if subscription.truth {
                client
                    .outbox
                    .push(positions_frame(None, &observation, truth));
            } else {
                let line = plain.get_or_insert_with(|| positions_frame(None, &observation, None));
                client.outbox.push(line.clone());
            }
        }
    }

    /// Whether `client` waits for the world, not the other way round, so that its silence is not idleness: it
    /// owns a body whose walk waits for the next step, or it subscribed to pushes (a log's ground truth, a
    /// viewer), which it reads without having to ask. A lockstep world stands still while one robot holds the
    /// barrier, and a subscriber then hears nothing and has nothing to say; one that stops reading is closed by
    /// the write timeout once the world moves again.
    pub(crate) fn awaits_world(&self, client: ClientId) -> bool {
        let subscribed = self
            .clients
            .get(&client)
            .is_some_and(|entry| entry.subscription.is_some());
        subscribed
            || self
                .owners
                .iter()
                .zip(&self.pending_walks)
                .any(|(owner, pending)| *owner == Some(client) && !pending.is_empty())
    }

    /// When the world last answered a walk of `client`: its silence counts from then, not from the walk, since the
    /// time the walk waited at the barrier was the world's.
    pub(crate) fn answered_at(&self, client: ClientId) -> Option<Instant> {
        self.clients.get(&client).and_then(|entry| entry.answered)
    }

    /// Whether `body` is owned by `client`.
    pub(crate) fn owns(&self, client: ClientId, body: RobotId) -> bool {
        self.owners.get(body.0 as usize) == Some(&Some(client))
    }
}
