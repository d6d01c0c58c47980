//! How the robot reaches the world: its [`Body`] and the [`Monitor`] as traits of one capability each, over TCP
//! ([`TcpBody`], [`TcpMonitor`], both through one [`JsonLinesSession`] type) or in-process ([`LocalLink`]), and
//! [`WorldLink`], which of these a job uses (an embedded monitor server, a remote one, or none).

mod core_sharing;
mod local;
mod session;
mod tcp;
mod traits;
mod world_link;

pub use self::local::LocalLink;
pub use self::session::{
    IgnorePushes, JsonLinesSession, Pushes, SessionOptions, closes_connection,
};
pub use self::tcp::{Heartbeat, LinkConfig, ReconnectPolicy, TcpBody, TcpMonitor};
pub use self::traits::{Body, Monitor, Sensed, TimedEvent};
pub use self::world_link::{EmbeddedServer, StartedServer, TruthSource, WorldLink};

pub(crate) use self::core_sharing::machine_cores;
pub use self::core_sharing::pin_current_thread;

pub(crate) use self::world_link::{with_links, with_links_and_truth};
