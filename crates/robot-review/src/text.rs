//! The review as text: the configuration and provenance, per behaviour the table of generations, the refits and
//! the attachments, as `robot-client review` prints them.

use std::fmt;

use robot_client::layers::behaviour::LearnedBehaviour;
use robot_client::learning::{EpisodeStarts, Schedule};

use crate::review::{Readable, Review};

/// A behaviour as the command line names it (`ball-chasing`).
fn behaviour_words(behaviour: LearnedBehaviour) -> String {
    behaviour.name().replace('_', "-")
}

/// A schedule in the words of `learn --schedule`, for a reader rather than as the log's JSON.
pub(crate) fn schedule_words(schedule: Schedule) -> String {
    let other = |behaviour| {
        LearnedBehaviour::ALL
            .into_iter()
            .find(|other| *other != behaviour)
            .map_or_else(String::new, behaviour_words)
    };
    match schedule {
        Schedule::Alternating => {
            "alternating: ball-chasing and position-reaching runs alternate, both learned"
                .to_owned()
        }
        Schedule::Alone { behaviour } => format!(
            "alone: {} learned, {} runs driven by a hand-written heuristic",
            behaviour_words(behaviour),
            other(behaviour)
        ),
        Schedule::Episodic { behaviour } => format!(
            "episodic: robot and ball placed at random before each run, {} learned",
            behaviour.map_or_else(|| "both behaviours".to_owned(), behaviour_words)
        ),
    }
}

impl fmt::Display for Review {
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write_heading(f, self)?;
        write_generations(f, self)?;
        write_refits(f, self)?;
        write_attachments(f, self)
    }
}

/// The file, the configuration, the provenance and how much of the file was read.
fn write_heading(f: &mut fmt::Formatter<'_>, review: &Review) -> fmt::Result {
    let field = |key: &str| review.metadata.get(key).map_or("-", String::as_str);
    writeln!(f, "{}", review.path.display())?;
    writeln!(
        f,
        "  program       {} {}",
        field("program"),
        field("version")
    )?;
    writeln!(f, "  seed          {}", field("seed"))?;
    writeln!(f, "  generations   {}", field("generations"))?;
    writeln!(
        f,
        "  GA            population {}, p_c {}, p_m {}, elite {}",
        field("population_size"),
        field("crossover_probability"),
        field("mutation_probability"),
        field("elite_count")
    )?;
    match review.schedule() {
        Some(schedule) => writeln!(f, "  schedule      {}", schedule_words(schedule))?,
        None => writeln!(f, "  schedule      {}", field("schedule"))?,
    }
    if let Some(config) = &review.config {
        writeln!(f, "  max run time  {} s", config.max_run_time_s)?;
        writeln!(
            f,
            "  evaluation    {} run(s) per individual, {} episode starts",
            config.runs_per_individual,
            match config.episode_starts {
                EpisodeStarts::Independent => "independent",
                EpisodeStarts::Shared => "shared",
            }
        )?;
    }
    writeln!(
        f,
        "  runs          {} scored, {} messages",
        review.runs.len(),
        review.messages
    )?;
    writeln!(f, "  commit        {}", field("commit"))?;
    let command_line = review
        .command_line()
        .map_or_else(|| "-".to_owned(), |words| words.join(" "));
    writeln!(f, "  command line  {command_line}")?;
    writeln!(
        f,
        "  behaviours    FNV-1a 64 {}",
        field("behaviours_fnv1a64")
    )?;
    if let Readable::Sequential { stopped } = &review.readable {
        writeln!(f, "  note          read sequentially, not whole: {stopped}")?;
    }
    Ok(())
}

/// Per behaviour, the table of generations.
fn write_generations(f: &mut fmt::Formatter<'_>, review: &Review) -> fmt::Result {
    for behaviour in review.behaviours() {
        writeln!(f)?;
        writeln!(f, "{behaviour}")?;
        writeln!(
            f,
            "{:>10} {:>7} {:>7} {:>7} {:>7}  best individual and chromosome",
            "generation", "mean", "std", "min", "max"
        )?;
        for g in review.generations_of(behaviour) {
            let genes: String = g
                .best_chromosome
                .iter()
                .map(|gene| char::from_digit(*gene as u32 % 36, 36).unwrap_or('?'))
                .collect();
            writeln!(
                f,
                "{:>10} {:>7.3} {:>7.3} {:>7.3} {:>7.3}  #{} {genes}",
                g.generation, g.mean, g.std_dev, g.min, g.max, g.best_index
            )?;
        }
    }
    Ok(())
}

/// The calibrated learning's last fitted model and every refit (nothing for the paper's GA).
fn write_refits(f: &mut fmt::Formatter<'_>, review: &Review) -> fmt::Result {
    if let Some(last) = review.refits.last() {
        writeln!(f)?;
        writeln!(
            f,
            "motion model fitted by the robot ({} refits; the last, for {} after {} generations, from {} windows; \
             the monitor's noise {:.1} mm, {:.1}°)",
            review.refits.len(),
            last.behaviour,
            last.generation,
            last.windows,
            last.camera_position_std_mm,
            last.camera_heading_std_deg
        )?;
        writeln!(
            f,
            "{:<14} {:>8} {:>16} {:>16} {:>16}",
            "command", "periods", "forward mm/s", "sideways mm/s", "turn °/s"
        )?;
        for c in &last.commands {
            writeln!(
                f,
                "{:<14} {:>8} {:>9.1} ± {:<4.1} {:>9.1} ± {:<4.1} {:>9.1} ± {:<4.1}",
                c.command,
                c.periods,
                c.forward_mm_s,
                c.forward_se_mm_s,
                c.sideways_mm_s,
                c.sideways_se_mm_s,
                c.turn_deg_s,
                c.turn_se_deg_s
            )?;
        }
        writeln!(
            f,
            "{:>10} {:<18} {:>8} {:>12} {:>11}  found",
            "generation", "behaviour", "windows", "model runs", "in model"
        )?;
        for r in &review.refits {
            writeln!(
                f,
                "{:>10} {:<18} {:>8} {:>12} {:>10.1}%  {}",
                r.generation,
                r.behaviour,
                r.windows,
                r.model_runs,
                100.0 * r.model_success,
                if r.challenger {
                    "a challenger"
                } else {
                    "no change"
                }
            )?;
        }
    }
    Ok(())
}

/// The attachments.
fn write_attachments(f: &mut fmt::Formatter<'_>, review: &Review) -> fmt::Result {
    writeln!(f)?;
    writeln!(
        f,
        "attachments ({}; `review FILE --extract NAME` writes one out)",
        review.attachments.len()
    )?;
    if !review.attachments.is_empty() {
        writeln!(
            f,
            "{:<36} {:<17} {:>8} {:>12}",
            "name", "media type", "bytes", "log time (s)"
        )?;
    }
    for attachment in &review.attachments {
        writeln!(
            f,
            "{:<36} {:<17} {:>8} {:>12.3}",
            attachment.name,
            attachment.media_type,
            attachment.data.len(),
            attachment.log_time as f64 * 1e-9
        )?;
    }
    Ok(())
}
