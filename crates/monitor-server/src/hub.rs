//! The hub: the one world, who owns which body, and the lockstep barrier, shared by every connection.
//!
//! Connections lock the hub for the few microseconds a request takes; the connection that completes the lockstep
//! barrier steps the world itself, so a round trip needs no extra task hop. Everything a step produces (events,
//! `walked` replies, subscribed positions) goes through each client's outbox, in order, so a robot always sees a
//! step's events before that step's `walked` reply.

use std::collections::BTreeMap;
use std::sync::Arc;

use nalgebra::Point2;

use sim::{Pose, RobotId, WalkingCommand, World};
use tokio::sync::mpsc;

use crate::protocol::{ClockMode, ErrorCode, GroundTruth, Response, ResponseFrame, Role, encode};

/// Identifies one connection for the lifetime of the server.
pub(crate) type ClientId = u64;

/// How many frames may wait in a client's outbox; pushes beyond it are dropped for that client.
pub(crate) const OUTBOX_CAPACITY: usize = 1024;

/// What the hub knows of one open session.
struct Client {
    role: Role,
    outbox: mpsc::Sender<String>,
    subscription: Option<Subscription>,
}

/// A client's standing request for positions.
#[derive(Debug, Clone, Copy)]
pub(crate) struct Subscription {
    /// Push after every this many control periods.
    pub(crate) every_steps: u32,
    /// Add the ground truth to each push.
    pub(crate) truth: bool,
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
    encoded_observation: Option<Arc<str>>,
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
    pub(crate) fn encoded_observation(&mut self) -> Arc<str> {
        let world = &self.world;
        Arc::clone(
            self.encoded_observation
                .get_or_insert_with(|| encode(world.overhead_observation()).into()),
        )
    }

    /// Registers a session; a robot gets the body it asked for, or the lowest free one.
    pub(crate) fn join(
        &mut self,
        client: ClientId,
        role: Role,
        wanted: Option<RobotId>,
        outbox: mpsc::Sender<String>,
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
            entry.subscription = subscription;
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
        if self.clock == ClockMode::Lockstep && !self.pending_walks[index].is_empty() {
            return Err(Refusal {
                code: ErrorCode::OutOfOrder,
                message:
                    "a walk is already waiting for this control period; wait for its `walked` reply"
                        .into(),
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
            for client in self.clients.values() {
                push(client, line.clone());
            }
        }
        for (index, (owner, pending)) in self
            .owners
            .iter()
            .zip(self.pending_walks.iter_mut())
            .enumerate()
        {
            let Some(client) = owner.and_then(|owner| self.clients.get(&owner)) else {
                pending.clear();
                continue;
            };
            if pending.is_empty() {
                continue;
            }
            let Ok(readings) = self.world.onboard_readings(RobotId(index as u32)) else {
                continue;
            };
            for id in pending.drain(..) {
                let response = Response::Walked {
                    step,
                    time_ns,
                    readings: *readings,
                };
                push(
                    client,
                    encode(&ResponseFrame {
                        id: Some(id),
                        response,
                    }),
                );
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
            let line = if subscription.truth {
                let truth = &*with_truth.get_or_insert_with(|| encode(&self.ground_truth()));
                positions_frame(None, &self.encoded_observation(), Some(truth))
            } else {
                plain
                    .get_or_insert_with(|| positions_frame(None, &self.encoded_observation(), None))
                    .clone()
            };
            if let Some(client) = self.clients.get(&id) {
                push(client, line);
            }
        }
    }

    /// Whether `body` is owned by `client`.
    pub(crate) fn owns(&self, client: ClientId, body: RobotId) -> bool {
        self.owners.get(body.0 as usize) == Some(&Some(client))
    }
}

/// A `positions` frame around an already encoded observation (and ground truth), as [`encode`] would write it.
pub(crate) fn positions_frame(id: Option<u64>, observation: &str, truth: Option<&str>) -> String {
    let id = id.map_or_else(|| "null".to_owned(), |id| id.to_string());
    match truth {
        None => format!(r#"{{"id":{id},"type":"positions","observation":{observation}}}"#),
        Some(truth) => format!(
            r#"{{"id":{id},"type":"positions","observation":{observation},"truth":{truth}}}"#
        ),
    }
}

/// Queues a frame for a client; a client whose outbox is full misses it (it is not reading).
fn push(client: &Client, line: String) {
    if client.outbox.try_send(line).is_err() {
        tracing::warn!("a client's outbox is full or closed; a pushed frame was dropped");
    }
}
