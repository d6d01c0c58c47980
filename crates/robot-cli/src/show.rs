//! `show`: a controller's rules in words, its output at given inputs, and its FuzzyLite export.

use std::path::PathBuf;

use anyhow::{Context, Result};
use clap::Args;

use crate::numbers::parse_numbers;

#[derive(Debug, Args)]
pub(crate) struct ShowArgs {
    /// The controller file (fuzzy's JSON).
    controller: PathBuf,
    /// Evaluate the controller at these inputs, comma-separated in its input order (repeatable), e.g.
    /// `--at 1200,30,0` for ball-chasing (ball distance mm, ball angle deg, goal angle deg).
    #[arg(long, value_name = "V1,V2,...", allow_hyphen_values = true)]
    at: Vec<String>,
    /// Write the controller in the FuzzyLite Language to FILE (`-` for stdout).
    #[arg(long, value_name = "FILE")]
    fll: Option<PathBuf>,
}

/// Prints the controller's rules, evaluates it at the given inputs and exports it to FLL.
pub(crate) fn run(args: &ShowArgs) -> Result<()> {
    let text = robot_client::read_bounded(&args.controller, "a controller file")?;
    let controller = fuzzy::Controller::from_json(&text)
        .with_context(|| format!("{} is not a controller", args.controller.display()))?;
    let inputs: Vec<String> = controller
        .inputs()
        .iter()
        .map(|i| format!("{} [{}, {}]", i.name, i.min, i.max))
        .collect();
    outln!("inputs: {}", inputs.join(", "));
    for (m, rule) in controller.rules_in_words().iter().enumerate() {
        outln!("rule {:>2}: {rule}", m + 1);
    }
    for at in &args.at {
        let values = parse_numbers(at, controller.inputs().len()).map_err(anyhow::Error::msg)?;
        match controller.infer(&values) {
            Some(output) => {
                let singleton =
                    &controller.singletons()[controller.nearest_singleton(&output)].name;
                outln!(
                    "at {values:?}: crisp output {:?} → walking command {singleton}",
                    output.as_slice()
                );
            }
            None => outln!("at {values:?}: no rule fires → walking command stop"),
        }
    }
    if let Some(path) = &args.fll {
        let name = args
            .controller
            .file_stem()
            .and_then(|s| s.to_str())
            .unwrap_or("controller");
        let fll = controller.to_fll(name);
        if path.as_os_str() == "-" {
            out!("{fll}");
        } else {
            std::fs::write(path, fll)
                .with_context(|| format!("cannot write {}", path.display()))?;
            outln!("FLL written to {}", path.display());
        }
    }
    Ok(())
}
