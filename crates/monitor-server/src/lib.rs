//! The global monitor of the paper (section 2.2) as a TCP service, hosting the simulated pitch.
//!
//! In the paper an overhead camera and tracking software tell the robot, whenever it asks, where it and the ball
//! are; the monitor is the server and the robot the client. This crate serves a [`sim::World`] that way. Because
//! in simulation the world also stands in for the dog's own body, the server carries the body's traffic too
//! (walking commands in, onboard readings out), kept apart on the wire (the `protocol` crate, which clients share)
//! from the monitor's service.
//!
//! Start it with [`run`] on a listener you bound, or with [`BackgroundServer`] on a thread of its own.

mod background;
mod config;
mod connection;
mod error;
mod hub;
mod line_codec;
mod outbox;
mod server;

pub use background::BackgroundServer;
pub use config::{Config, DEFAULT_MAX_QUEUED_BYTES};
pub use error::ServerError;
pub use server::{check, run};
