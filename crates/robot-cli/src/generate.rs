//! `robot-client generate`: shell completions and man pages, generated from the binary's own clap definitions,
//! so they cannot drift from `--help`.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::{Args, CommandFactory, Subcommand};
use clap_complete::Shell;

/// What to generate.
#[derive(Debug, Clone, Args)]
pub(crate) struct GenerateArgs {
    #[command(subcommand)]
    what: Generated,
}

#[derive(Debug, Clone, Subcommand)]
enum Generated {
    /// Print the completion script of SHELL (bash, zsh, fish, elvish or powershell) to stdout, e.g.
    /// `robot-client generate completions bash > ~/.local/share/bash-completion/completions/robot-client`.
    Completions {
        /// The shell the script is for.
        shell: Shell,
    },
    /// Write the man pages (robot-client.1, and robot-client-learn.1 and so on for every subcommand) into DIR,
    /// created if missing; pages of the same names there are replaced.
    Man {
        /// The directory the pages go into, e.g. ~/.local/share/man/man1.
        #[arg(long, value_name = "DIR")]
        out: PathBuf,
    },
}

/// Generates what `args` asks for.
pub(crate) fn run(args: &GenerateArgs) -> Result<()> {
    let mut command = crate::Cli::command();
    match &args.what {
        Generated::Completions { shell } => {
            // Into memory first: clap_complete panics on a write error, and a reader may stop early (`| head`).
            let mut script = Vec::new();
            clap_complete::generate(*shell, &mut command, "robot-client", &mut script);
            out!("{}", String::from_utf8_lossy(&script));
        }
        Generated::Man { out } => {
            std::fs::create_dir_all(out)
                .with_context(|| format!("cannot create {}", out.display()))?;
            clap_mangen::generate_to(command, out)
                .with_context(|| format!("cannot write the man pages into {}", out.display()))?;
            outln!("man pages written to {}", out.display());
        }
    }
    Ok(())
}
