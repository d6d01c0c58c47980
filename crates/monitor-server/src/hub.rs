//! The hub: the one world, who owns which body, and the lockstep barrier, shared by every connection.
//!
//! Connections lock the hub for the few microseconds a request takes; the connection that completes the lockstep
//! barrier steps the world itself, so a round trip needs no extra task hop. Everything a step produces (events,
//! `walked` replies, subscribed positions) goes through each client's outbox, in order, so a robot always sees a
//! step's events before that step's `walked` reply.

use std::collections::BTreeMap;

use sim::{RobotId, WalkingCommand, World};
use tokio::sync::mpsc;

use crate::protocol::{ClockMode, ErrorCode, Response, ResponseFrame, Role, encode};

/// Identifies one connection for the lifetime of the server.
pub(crate) type ClientId = u64;

/// How many frames may wait in a client's outbox; pushes beyond it are dropped for that client.
pub(crate) const OUTBOX_CAPACITY: usize = 1024;

/// What the hub knows of one open session.
struct Client {
    role: Role,
    outbox: mpsc::Sender<String>,
    subscription: Option<u32>,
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
        }
    }

    pub(crate) fn world(&self) -> &World {
        &self.world
    }

    pub(crate) fn world_mut(&mut self) -> &mut World {
        &mut self.world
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
                                    message: format!("robot {} is owned by another connection", robot.0),
                                });
                            }
                            Some(None) => index,
                        }
                    }
                    None => self.owners.iter().position(Option::is_none).ok_or_else(|| Refusal {
                        code: ErrorCode::NoBody,
                        message: format!("all {} bodies are taken", self.owners.len()),
                    })?,
                };
                self.owners[index] = Some(client);
                Some(RobotId(index as u32))
            }
        };
        self.clients.insert(client, Client { role, outbox, subscription: None });
        Ok(body)
    }

    /// Forgets a session; its body is freed and stands still, and the lockstep barrier no longer waits for it.
    pub(crate) fn leave(&mut self, client: ClientId) {
        let Some(entry) = self.clients.remove(&client) else { return };
        if entry.role == Role::Observer {
            self.observers -= 1;
        }
        for (index, owner) in self.owners.iter_mut().enumerate() {
            if *owner == Some(client) {
                *owner = None;
                self.pending_walks[index].clear();
                // The body exists, so setting its command cannot fail.
                let _ = self.world.set_command(RobotId(index as u32), WalkingCommand::Stop);
            }
        }
        if self.clock == ClockMode::Lockstep {
            self.step_if_everyone_walked();
        }
    }

    pub(crate) fn subscribe(&mut self, client: ClientId, every_steps: Option<u32>) {
        if let Some(entry) = self.clients.get_mut(&client) {
            entry.subscription = every_steps;
        }
    }

    /// Sets a body's walking command for the next period; `id` is answered with `walked` after that period.
    pub(crate) fn walk(&mut self, body: RobotId, command: WalkingCommand, id: u64) -> Result<(), Refusal> {
        let index = body.0 as usize;
        if self.clock == ClockMode::Lockstep && !self.pending_walks[index].is_empty() {
            return Err(Refusal {
                code: ErrorCode::OutOfOrder,
                message: "a walk is already waiting for this control period; wait for its `walked` reply".into(),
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
        let step = self.world.step_count();
        let time_ns = self.world.time_ns();
        for event in report.events {
            let line = encode(&ResponseFrame { id: None, response: Response::Event { step, time_ns, event } });
            for client in self.clients.values() {
                push(client, line.clone());
            }
        }
        for (index, (owner, pending)) in self.owners.iter().zip(self.pending_walks.iter_mut()).enumerate() {
            let Some(client) = owner.and_then(|owner| self.clients.get(&owner)) else {
                pending.clear();
                continue;
            };
            if pending.is_empty() {
                continue;
            }
            let Ok(readings) = self.world.onboard_readings(RobotId(index as u32)) else { continue };
            for id in pending.drain(..) {
                let response = Response::Walked { step, time_ns, readings: readings.clone() };
                push(client, encode(&ResponseFrame { id: Some(id), response }));
            }
        }
        let mut positions = None;
        for client in self.clients.values() {
            if let Some(every) = client.subscription
                && step % u64::from(every) == 0
            {
                let line = positions.get_or_insert_with(|| {
                    encode(&ResponseFrame {
                        id: None,
                        response: Response::Positions { observation: self.world.overhead_observation().clone() },
                    })
                });
                push(client, line.clone());
            }
        }
    }

    /// Whether `body` is owned by `client`.
    pub(crate) fn owns(&self, client: ClientId, body: RobotId) -> bool {
        self.owners.get(body.0 as usize) == Some(&Some(client))
    }
}

/// Queues a frame for a client; a client whose outbox is full misses it (it is not reading).
fn push(client: &Client, line: String) {
    if client.outbox.try_send(line).is_err() {
        tracing::warn!("a client's outbox is full or closed; a pushed frame was dropped");
    }
}
