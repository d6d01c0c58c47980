//! `monitor-server`: the global monitor over TCP, hosting the simulated pitch. See `PROTOCOL.md`.

use std::io::IsTerminal as _;
use std::net::SocketAddr;
use std::process::ExitCode;
use std::time::Duration;

use anyhow::Context as _;
use clap::Parser;
use monitor_server::{Config, DEFAULT_MAX_QUEUED_BYTES};
use protocol::{ClockMode, DEFAULT_MAX_FRAME_BYTES};
use tokio::signal::unix::{SignalKind, signal};

use crate::world_args::WorldArgs;

mod world_args;

/// The global monitor of "GA-based Learning in Behaviour Based Robotics": an overhead camera that tells robots
/// where they and the ball are, hosting a simulated pitch whose bodies the robots walk.
#[derive(Debug, Parser)]
#[command(version, about)]
struct Cli {
    /// Address to listen on. Anything but loopback requires --token.
    #[arg(long, default_value = "127.0.0.1:7878", value_name = "ADDR")]
    listen: SocketAddr,
    /// How the world's clock runs: `lockstep` steps when every robot has sent its command (deterministic);
    /// `real-time` steps on a timer.
    #[arg(long, value_enum, default_value_t = Clock::Lockstep)]
    clock: Clock,
    /// Real-time speed: simulated seconds per wall second (1 = real time, the default; 0.001 to 1000). Only with
    /// `--clock real-time`.
    #[arg(long, value_name = "FACTOR")]
    speed: Option<f64>,
    /// Extra delay on monitor replies in real-time mode, in milliseconds, as over the paper's network.
    #[arg(long, default_value_t = 0, value_name = "MS")]
    latency_ms: u64,
    /// The world's seed: the same seed and the same commands give the same run.
    #[arg(long, default_value_t = 0)]
    seed: u64,
    /// Let clients place robots and the ball (for experiments and tests).
    #[arg(long)]
    allow_placement: bool,
    /// Shared token clients must present in their hello; required beyond loopback.
    #[arg(long, env = "MONITOR_TOKEN", hide_env_values = true)]
    token: Option<String>,
    /// Close a connection that sends nothing for this many seconds.
    #[arg(long, default_value_t = 120, value_name = "S")]
    idle_timeout_s: u64,
    /// Close a connection that has not said hello this many seconds after it opened.
    #[arg(long, default_value_t = 10, value_name = "S")]
    hello_timeout_s: u64,
    /// How many connections may wait at once to say hello; more are refused.
    #[arg(long, default_value_t = 64, value_name = "N")]
    max_unopened: usize,
    /// Close a client that does not take a write within this many seconds (it is not reading).
    #[arg(long, default_value_t = 10, value_name = "S")]
    write_timeout_s: u64,
    /// The most bytes that may wait to be written to one client: pushes beyond are dropped, a reply beyond
    /// closes the client.
    #[arg(long, default_value_t = DEFAULT_MAX_QUEUED_BYTES, value_name = "BYTES")]
    max_queued_bytes: usize,
    /// The largest frame accepted, in bytes.
    #[arg(long, default_value_t = DEFAULT_MAX_FRAME_BYTES, value_name = "BYTES")]
    max_frame_bytes: usize,
    /// How many observers may connect at once.
    #[arg(long, default_value_t = 16, value_name = "N")]
    max_observers: usize,
    /// Print the world configuration the flags describe (JSON, the `--world-config` shape) and exit, e.g. to save
    /// a world built from motion samples and raised noise as one file.
    #[arg(long)]
    print_world_config: bool,
    /// Print a shell completion script (bash, zsh, fish, elvish, powershell) or the man page (man), generated
    /// from these flags, to stdout and exit; e.g. `monitor-server --generate man > monitor-server.1`.
    #[arg(long, value_name = "KIND")]
    generate: Option<Generated>,
    #[command(flatten)]
    world: WorldArgs,
}

/// What `--generate` prints.
#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Generated {
    Bash,
    Zsh,
    Fish,
    Elvish,
    Powershell,
    Man,
}

impl Generated {
    /// Prints the completion script or the man page of `command` to stdout; a reader that stops early (`| head`)
    /// ends it quietly.
    fn print(self, mut command: clap::Command) -> anyhow::Result<()> {
        use clap_complete::Shell;
        use std::io::Write as _;
        // Into memory first: clap_complete panics on a write error.
        let mut text = Vec::new();
        let shell = match self {
            Generated::Bash => Some(Shell::Bash),
            Generated::Zsh => Some(Shell::Zsh),
            Generated::Fish => Some(Shell::Fish),
            Generated::Elvish => Some(Shell::Elvish),
            Generated::Powershell => Some(Shell::PowerShell),
            Generated::Man => None,
        };
        match shell {
            Some(shell) => {
                clap_complete::generate(shell, &mut command, "monitor-server", &mut text)
            }
            None => clap_mangen::Man::new(command).render(&mut text)?,
        }
        let mut stdout = std::io::stdout().lock();
        match stdout.write_all(&text).and_then(|()| stdout.flush()) {
            Err(error) if error.kind() != std::io::ErrorKind::BrokenPipe => {
                Err(anyhow::Error::new(error).context("writing to stdout"))
            }
            _ => Ok(()),
        }
    }
}

#[derive(Debug, Clone, Copy, clap::ValueEnum)]
enum Clock {
    Lockstep,
    RealTime,
}

fn main() -> ExitCode {
    let cli = Cli::parse();
    if let Some(generated) = cli.generate {
        return match generated.print(<Cli as clap::CommandFactory>::command()) {
            Ok(()) => ExitCode::SUCCESS,
            Err(error) => {
                eprintln!("error: {error:#}");
                ExitCode::FAILURE
            }
        };
    }
    match run(cli) {
        Ok(()) => ExitCode::SUCCESS,
        Err(error) => {
            // The chain of causes on one line; no backtrace, whatever RUST_BACKTRACE says.
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Serves the world the flags describe until SIGINT (Ctrl-C) or SIGTERM (or prints it, with
/// `--print-world-config`).
fn run(cli: Cli) -> anyhow::Result<()> {
    tracing_subscriber::fmt()
        .with_env_filter(
            tracing_subscriber::EnvFilter::try_from_default_env()
                .unwrap_or_else(|_| tracing_subscriber::EnvFilter::new("info")),
        )
        .with_writer(std::io::stderr)
        // Colours for a person at a terminal, plain text for a pipe or a file.
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    if let (Some(_), Clock::Lockstep) = (cli.speed, cli.clock) {
        anyhow::bail!(
            "--speed goes with --clock real-time: a lockstep world steps when every robot has sent its command"
        );
    }
    let world = cli.world.world_config()?;
    if cli.print_world_config {
        println!("{}", serde_json::to_string_pretty(&world)?);
        return Ok(());
    }
    let config = Config {
        world,
        seed: cli.seed,
        clock: match cli.clock {
            Clock::Lockstep => ClockMode::Lockstep,
            Clock::RealTime => ClockMode::RealTime {
                speed: cli.speed.unwrap_or(1.0),
            },
        },
        monitor_latency: Duration::from_millis(cli.latency_ms),
        allow_placement: cli.allow_placement,
        token: cli.token,
        max_frame_bytes: cli.max_frame_bytes,
        idle_timeout: Duration::from_secs(cli.idle_timeout_s),
        hello_timeout: Duration::from_secs(cli.hello_timeout_s),
        max_unopened: cli.max_unopened,
        write_timeout: Duration::from_secs(cli.write_timeout_s),
        max_queued_bytes: cli.max_queued_bytes,
        max_observers: cli.max_observers,
    };
    let runtime = tokio::runtime::Builder::new_multi_thread()
        .enable_all()
        .build()?;
    monitor_server::check(cli.listen, &config)?;
    runtime.block_on(async {
        let listener = tokio::net::TcpListener::bind(cli.listen)
            .await
            .with_context(|| format!("binding {}", cli.listen))?;
        // Installed before the banner: a signal sent once the address is printed stops the server.
        let mut interrupt = signal(SignalKind::interrupt()).context("cannot watch for SIGINT")?;
        let mut terminate = signal(SignalKind::terminate()).context("cannot watch for SIGTERM")?;
        println!(
            "monitor-server listening on {} (Ctrl-C or SIGTERM to stop)",
            listener.local_addr()?
        );
        let shutdown = async move {
            tokio::select! {
                _ = interrupt.recv() => {}
                _ = terminate.recv() => {}
            }
        };
        monitor_server::run(listener, config, shutdown).await?;
        println!("monitor-server stopped");
        Ok(())
    })
}
