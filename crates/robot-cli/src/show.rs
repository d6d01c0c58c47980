//! `show`: a controller's rules in words, its output at given inputs, and its FuzzyLite export; with `--json` the
//! controller as data.

use std::path::{Path, PathBuf};

use anyhow::{Context, Result, bail};
use clap::Args;
use fuzzy::{Controller, InputVariable, Singleton, TNorm};
use robot_client::layers::behaviour::{Behaviours, LearnedBehaviour};
use serde::Serialize;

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
    /// Print the controller as one JSON document instead of text, for scripts: its behaviour, inputs with their
    /// fuzzy sets, singletons, every rule's antecedents and consequent, each `--at` evaluation and the `--fll` file
    /// written (docs/robot-client.md gives the shape). Not with `--fll -`: standard output holds the document.
    #[arg(long)]
    json: bool,
}

/// One `--at`: the inputs, the crisp output and the walking command it gives.
#[derive(Serialize)]
struct Evaluation {
    /// The inputs, in the controller's input order.
    inputs: Vec<f64>,
    /// The crisp output, one value per output dimension; `None` when no rule fires.
    output: Option<Vec<f64>>,
    /// The sum of the firing strengths of the rules that fired; `None` when none does.
    firing_strength: Option<f64>,
    /// The nearest singleton's name (a walking command), `stop` when no rule fires.
    command: String,
}

/// Evaluates `controller` at the comma-separated inputs `at`.
fn evaluate(controller: &Controller, at: &str) -> Result<Evaluation> {
    let inputs = parse_numbers(at, controller.inputs().len()).map_err(anyhow::Error::msg)?;
    Ok(match controller.infer(&inputs) {
        Some(output) => Evaluation {
            command: controller.singletons()[controller.nearest_singleton(&output)]
                .name
                .clone(),
            output: Some(output.as_slice().to_vec()),
            firing_strength: Some(output.firing_strength()),
            inputs,
        },
        // The walking layer stops a robot whose controller has nothing to say.
        None => Evaluation {
            inputs,
            output: None,
            firing_strength: None,
            command: "stop".to_owned(),
        },
    })
}

/// `show --json`: the controller as data (docs/robot-client.md, "A controller as JSON"). `inputs`, `singletons`
/// and `t_norm` are the controller file's own objects; the rest is what the file leaves implicit (the behaviour, the
/// grid of rules) or what `show` computes.
#[derive(Serialize)]
struct ControllerDocument<'a> {
    /// The controller file read.
    controller: &'a Path,
    /// The learned behaviour its inputs are, `null` for neither.
    behaviour: Option<LearnedBehaviour>,
    t_norm: TNorm,
    inputs: &'a [InputVariable],
    output_dimensions: &'a [String],
    singletons: &'a [Singleton],
    /// Every rule, in the grid order (a chromosome's gene order).
    rules: Vec<Rule<'a>>,
    /// With `--at`: each evaluation, in the order asked.
    #[serde(skip_serializing_if = "Option::is_none")]
    at: Option<Vec<Evaluation>>,
    /// With `--fll FILE`: the file written.
    #[serde(skip_serializing_if = "Option::is_none")]
    fll: Option<&'a Path>,
}

/// One rule: IF each input IS its set THEN the consequent.
#[derive(Serialize)]
struct Rule<'a> {
    /// Its place in the grid, from 0 (the text's rule numbers count from 1).
    index: usize,
    antecedents: Vec<Antecedent<'a>>,
    /// The singleton (walking command) it chooses.
    consequent: &'a str,
}

/// One input's part of a rule.
#[derive(Serialize)]
struct Antecedent<'a> {
    input: &'a str,
    set: &'a str,
}

/// Every rule of `controller` as data.
fn rules(controller: &Controller) -> Vec<Rule<'_>> {
    (0..controller.rule_count())
        .map(|index| Rule {
            index,
            antecedents: controller
                .inputs()
                .iter()
                .zip(controller.antecedents(index).unwrap_or_default())
                .map(|(input, set)| Antecedent {
                    input: &input.name,
                    set: &input.sets[set].name,
                })
                .collect(),
            consequent: &controller.singletons()[controller.consequents()[index]].name,
        })
        .collect()
}

/// Prints the controller's rules, evaluates it at the given inputs and exports it to FLL.
pub(crate) fn run(args: &ShowArgs) -> Result<()> {
    let to_stdout = |path: &Path| path.as_os_str() == "-";
    if args.json && args.fll.as_deref().is_some_and(to_stdout) {
        bail!(
            "--fll - writes the FLL to standard output, where --json writes its document: give --fll a file"
        );
    }
    let text = robot_client::read_bounded(&args.controller, "a controller file")?;
    let controller = fuzzy::Controller::from_json(&text)
        .with_context(|| format!("{} is not a controller", args.controller.display()))?;
    // Every `--at` is read before anything is printed, so that a bad one leaves stdout empty.
    let evaluations = args
        .at
        .iter()
        .map(|at| evaluate(&controller, at))
        .collect::<Result<Vec<_>>>()?;
    // The FLL engine is named after the file.
    let engine = args
        .controller
        .file_stem()
        .and_then(|s| s.to_str())
        .unwrap_or("controller");
    let fll = match &args.fll {
        Some(path) if !to_stdout(path) => {
            std::fs::write(path, controller.to_fll(engine))
                .with_context(|| format!("cannot write {}", path.display()))?;
            Some(path.as_path())
        }
        _ => None,
    };
    if args.json {
        let document = ControllerDocument {
            controller: &args.controller,
            behaviour: Behaviours::behaviour_of(&controller),
            t_norm: controller.t_norm(),
            inputs: controller.inputs(),
            output_dimensions: controller.output_dimensions(),
            singletons: controller.singletons(),
            rules: rules(&controller),
            at: (!args.at.is_empty()).then_some(evaluations),
            fll,
        };
        outln!("{}", serde_json::to_string_pretty(&document)?);
        return Ok(());
    }
    let inputs: Vec<String> = controller
        .inputs()
        .iter()
        .map(|i| format!("{} [{}, {}]", i.name, i.min, i.max))
        .collect();
    outln!("inputs: {}", inputs.join(", "));
    for (m, rule) in controller.rules_in_words().iter().enumerate() {
        outln!("rule {:>2}: {rule}", m + 1);
    }
    for evaluation in &evaluations {
        let values = &evaluation.inputs;
        match &evaluation.output {
            Some(output) => outln!(
                "at {values:?}: crisp output {output:?} → walking command {}",
                evaluation.command
            ),
            None => outln!("at {values:?}: no rule fires → walking command stop"),
        }
    }
    match (&args.fll, fll) {
        (_, Some(path)) => outln!("FLL written to {}", path.display()),
        (Some(_), None) => out!("{}", controller.to_fll(engine)),
        (None, None) => {}
    }
    Ok(())
}
