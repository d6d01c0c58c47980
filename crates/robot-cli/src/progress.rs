//! Progress for a person: live bars on a terminal (per behaviour: runs done, time elapsed and the estimated time
//! left, generation, individual, best and mean fitness), plain lines otherwise, nothing when quiet. It is a
//! [`LearningObserver`] like any other.

use std::io::IsTerminal;

use ga::GenerationStats;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use protocol::SessionFacts;

use robot_client::{
    LearnedBehaviour, LearningConfig, LearningObserver, LearningSummary, RunRecord,
};

/// How progress is shown.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) enum ProgressMode {
    /// Live progress bars (on stderr).
    Bars,
    /// One plain line per closed generation (on stderr).
    Lines,
    /// Nothing.
    Quiet,
}

impl ProgressMode {
    /// Bars when stderr is a terminal, lines otherwise, nothing when `quiet`.
    #[must_use]
    pub(crate) fn detect(quiet: bool) -> ProgressMode {
        if quiet {
            ProgressMode::Quiet
        } else if std::io::stderr().is_terminal() {
            ProgressMode::Bars
        } else {
            ProgressMode::Lines
        }
    }
}

/// Shows the learning's progress.
#[derive(Debug)]
pub(crate) struct Progress {
    mode: ProgressMode,
    multi: MultiProgress,
    /// Per learned behaviour its bar, and whether it has shown a run of this process yet.
    bars: Vec<(LearnedBehaviour, ProgressBar, bool)>,
    generations: usize,
    population: usize,
    runs_per_individual: usize,
    /// Per behaviour: the best fitness so far and the last generation's mean.
    figures: [(f64, Option<f64>); 2],
}

impl Progress {
    /// A progress display in `mode`.
    #[must_use]
    pub(crate) fn new(mode: ProgressMode) -> Progress {
        Progress::drawn_by(mode, MultiProgress::new())
    }

    /// A progress display in `mode` whose bars are drawn by `multi` (on stderr, or elsewhere in tests).
    fn drawn_by(mode: ProgressMode, multi: MultiProgress) -> Progress {
        Progress {
            mode,
            multi,
            bars: Vec::new(),
            generations: 0,
            population: 0,
            runs_per_individual: 1,
            figures: [(0.0, None); 2],
        }
    }

    fn message(&self, record: &RunRecord) -> String {
        let (best, mean) = self.figures[record.behaviour.index()];
        let mean = mean.map_or_else(|| "-".to_owned(), |mean| format!("{mean:.3}"));
        let run = if self.runs_per_individual > 1 {
            format!(" run {}/{}", record.trial + 1, self.runs_per_individual)
        } else {
            String::new()
        };
        format!(
            "generation {}/{} individual {}/{}{run} best {best:.3} mean {mean}",
            (record.generation + 1).min(self.generations),
            self.generations,
            record.individual + 1,
            self.population
        )
    }
}

/// A behaviour's bar: its runs done of all it will run, the time elapsed and the estimated time left, then the
/// message (generation, individual, fitness).
fn bar_style() -> ProgressStyle {
    ProgressStyle::with_template(
        "{prefix:>18} [{bar:30}] {pos}/{len} runs {elapsed_precise} (ETA {eta_precise})  {msg}",
    )
    .unwrap_or_else(|_| ProgressStyle::default_bar())
    .progress_chars("=> ")
}

impl LearningObserver for Progress {
    fn on_session(&mut self, _facts: &SessionFacts, config: &LearningConfig) {
        self.generations = config.generations;
        self.population = config.ga.population_size;
        self.runs_per_individual = config.runs_per_individual;
        if self.mode != ProgressMode::Bars || !self.bars.is_empty() {
            return;
        }
        let style = bar_style();
        for behaviour in config.schedule.learned() {
            let total = (config.generations
                * config.ga.population_size
                * config.runs_per_individual) as u64;
            let bar = self
                .multi
                .add(ProgressBar::new(total).with_style(style.clone()));
            bar.set_prefix(behaviour.name());
            self.bars.push((behaviour, bar, false));
        }
    }

    fn on_run(&mut self, record: &RunRecord) {
        // The best fitness the GA was told: a single run's with one run per individual, else a mean over runs.
        if let Some(told) = record.individual_fitness {
            let best = &mut self.figures[record.behaviour.index()].0;
            *best = best.max(told);
        }
        let message = self.message(record);
        let individuals = record.generation * self.population + record.individual;
        let position = (individuals * self.runs_per_individual + record.trial + 1) as u64;
        if let Some((_, bar, shown)) = self.bars.iter_mut().find(|(b, ..)| *b == record.behaviour) {
            if !*shown {
                // A resumed learning starts further on: the estimate counts from there, not from a jump of
                // all the earlier runs in the first second.
                bar.set_position(position - 1);
                bar.reset_eta();
                *shown = true;
            }
            bar.set_position(position);
            bar.set_message(message);
        }
    }

    fn on_generation(&mut self, behaviour: LearnedBehaviour, stats: &GenerationStats) {
        self.figures[behaviour.index()].1 = Some(stats.mean);
        if self.mode == ProgressMode::Lines {
            eprintln!(
                "{behaviour} generation {}/{}: best {:.3} mean {:.3} std {:.3}",
                stats.generation + 1,
                self.generations,
                stats.max,
                stats.mean,
                stats.std_dev
            );
        }
    }

    fn on_finish(&mut self, summary: &LearningSummary) {
        for (_, bar, _) in &self.bars {
            if summary.finished {
                bar.finish();
            } else {
                // Stopped early (--stop-after-runs): the bar stays where the learning is.
                bar.abandon();
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use std::io;
    use std::sync::{Arc, Mutex};

    use indicatif::{ProgressDrawTarget, TermLike};

    use super::*;

    /// A terminal that keeps what is written to it.
    #[derive(Debug, Clone, Default)]
    struct Screen(Arc<Mutex<String>>);

    impl TermLike for Screen {
        fn width(&self) -> u16 {
            200
        }
        fn move_cursor_up(&self, _n: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_down(&self, _n: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_right(&self, _n: usize) -> io::Result<()> {
            Ok(())
        }
        fn move_cursor_left(&self, _n: usize) -> io::Result<()> {
            Ok(())
        }
        fn write_line(&self, s: &str) -> io::Result<()> {
            self.write_str(s)?;
            self.write_str("\n")
        }
        fn write_str(&self, s: &str) -> io::Result<()> {
            self.0.lock().unwrap().push_str(s);
            Ok(())
        }
        fn clear_line(&self) -> io::Result<()> {
            Ok(())
        }
        fn flush(&self) -> io::Result<()> {
            Ok(())
        }
    }

    #[test]
    fn a_bar_shows_the_time_elapsed_and_the_time_left() {
        let screen = Screen::default();
        let target = ProgressDrawTarget::term_like(Box::new(screen.clone()));
        let bar = ProgressBar::with_draw_target(Some(300), target).with_style(bar_style());
        bar.set_prefix("ball_chasing");
        bar.set_position(120);
        bar.finish();
        let shown = screen.0.lock().unwrap().clone();
        assert!(shown.contains("120/300 runs 00:00:00 (ETA "), "{shown}");
    }
}
