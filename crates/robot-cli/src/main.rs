//! The `robot-client` binary: parses the command line, starts the tracing output, and dispatches to a command.
//!
//! `robot-client` alone runs the whole learning of the paper with an embedded monitor server; `test` runs a
//! saved controller; `show` prints a controller's rules, evaluates it and exports it to FLL; `review` reads a
//! learning's log back; `experiment` runs the paper's experiments over many seeds with baselines; `transfer` runs
//! the transfer from simulation to a world that stands for the real robot.

#[macro_use]
mod output;

mod calibration;
mod embedded;
mod experiment;
mod ga_args;
mod generate;
mod learn;
mod monitor_args;
mod numbers;
mod progress;
mod review;
mod show;
mod signals;
mod test;
mod transfer;

use std::io::IsTerminal as _;
use std::process::ExitCode;

use anyhow::Result;
use clap::{Parser, Subcommand};

/// The robot of "GA-based Learning in Behaviour Based Robotics" (Gu, Hu, Reynolds, Tsang, 2003): it learns
/// ball-chasing and position-reaching on-line, talking to the global monitor over TCP.
#[derive(Debug, Parser)]
#[command(
    name = "robot-client",
    // The commit too, as the log's provenance names it: two builds of 0.1.0 may learn differently.
    version = concat!(env!("CARGO_PKG_VERSION"), " (", env!("ROBOT_CLIENT_COMMIT"), ")"),
    args_conflicts_with_subcommands = true,
    // `--mutation -0.1` reaches the value parser (and its clear error), not clap's "unexpected argument '-0'".
    allow_negative_numbers = true,
    after_help = signals::EXIT_STATUS
)]
struct Cli {
    #[command(subcommand)]
    command: Option<Command>,
    #[command(flatten)]
    learn: learn::LearnArgs,
}

#[derive(Debug, Subcommand)]
enum Command {
    /// Learn ball-chasing and position-reaching (the default when no command is given).
    #[command(allow_negative_numbers = true, after_help = signals::EXIT_STATUS)]
    Learn(learn::LearnArgs),
    /// Run a saved controller once from a given or random start; print where it ended, why, and its fitness
    /// (`--json`: as one JSON document).
    #[command(allow_negative_numbers = true)]
    Test(test::TestArgs),
    /// Print a controller's rules in words, evaluate it at given inputs, export it to FLL; `--json` prints the
    /// controller as one JSON document.
    #[command(allow_negative_numbers = true)]
    Show(show::ShowArgs),
    /// Review a learning's MCAP log: its configuration and, per behaviour, the table of generations; `--plots`
    /// writes the figures, `--json` prints the review as one JSON document.
    #[command(allow_negative_numbers = true)]
    Review(review::ReviewArgs),
    /// Run the paper's simulated experiments over many seeds with baselines; write a results table, CSV files and
    /// figures. Alone it runs on this machine's cores; `plan`, `run-job` and `report` run the same experiment as a
    /// plan of independent jobs on a cluster.
    #[command(
        allow_negative_numbers = true,
        args_conflicts_with_subcommands = true,
        after_help = signals::EXIT_STATUS
    )]
    Experiment(Box<experiment::ExperimentCommand>),
    /// Run the transfer experiment: a simulation learning per seed, then on-line learnings at the paper's budget
    /// in a world that stands for the real robot, from scratch and seeded from the simulation.
    #[command(allow_negative_numbers = true, after_help = signals::EXIT_STATUS)]
    Transfer(transfer::TransferArgs),
    /// Run the calibration experiment: the calibrated learning on-line in target worlds (the robot fits its own
    /// motion model and learns in it), against the paper's GA, the hand-written FLC and the transfer's controllers.
    Calibration(calibration::CalibrationArgs),
    /// Generate shell completions or man pages from this binary's own flags.
    Generate(generate::GenerateArgs),
}

fn main() -> ExitCode {
    tracing_subscriber::fmt()
        .with_env_filter(tracing_subscriber::EnvFilter::from_default_env())
        .with_writer(std::io::stderr)
        // Colours for a person at a terminal, plain text for a pipe or a file.
        .with_ansi(std::io::stderr().is_terminal())
        .init();
    let cli = Cli::parse();
    match run(cli) {
        Ok(code) => code,
        Err(error) => {
            // The chain of causes on one line; no backtrace, whatever RUST_BACKTRACE says: a user's mistake is
            // not a crash.
            eprintln!("error: {error:#}");
            ExitCode::FAILURE
        }
    }
}

/// Runs the command the line asks for, and gives its exit status: success, or for a long command that stopped
/// cleanly on a signal the signal's status (130 for SIGINT, 143 for SIGTERM).
fn run(cli: Cli) -> Result<ExitCode> {
    let stopped = match cli.command {
        None => learn::run(&cli.learn)?,
        Some(Command::Learn(args)) => learn::run(&args)?,
        Some(Command::Test(args)) => test::run(&args).map(|()| None)?,
        Some(Command::Show(args)) => show::run(&args).map(|()| None)?,
        Some(Command::Review(args)) => review::run(&args).map(|()| None)?,
        Some(Command::Experiment(args)) => experiment::run(&args)?,
        Some(Command::Transfer(args)) => transfer::run(&args)?,
        Some(Command::Calibration(args)) => calibration::run(&args).map(|()| None)?,
        Some(Command::Generate(args)) => generate::run(&args).map(|()| None)?,
    };
    Ok(stopped.map_or(ExitCode::SUCCESS, |signal| {
        ExitCode::from(signal.exit_status())
    }))
}
