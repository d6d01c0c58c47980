//! Progress for a person: live bars on a terminal (per behaviour: generation, individual, best and mean
//! fitness), plain lines otherwise, nothing when quiet. It is a [`LearningObserver`] like any other.

use std::io::IsTerminal;

use ga::GenerationStats;
use indicatif::{MultiProgress, ProgressBar, ProgressStyle};
use monitor_server::protocol::SessionFacts;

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
    bars: Vec<(LearnedBehaviour, ProgressBar)>,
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
        Progress {
            mode,
            multi: MultiProgress::new(),
            bars: Vec::new(),
            generations: 0,
            population: 0,
            runs_per_individual: 1,
            figures: [(0.0, None); 2],
        }
    }

    fn bar(&self, behaviour: LearnedBehaviour) -> Option<&ProgressBar> {
        self.bars
            .iter()
            .find(|(b, _)| *b == behaviour)
            .map(|(_, bar)| bar)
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

impl LearningObserver for Progress {
    fn on_session(&mut self, _facts: &SessionFacts, config: &LearningConfig) {
        self.generations = config.generations;
        self.population = config.ga.population_size;
        self.runs_per_individual = config.runs_per_individual;
        if self.mode != ProgressMode::Bars || !self.bars.is_empty() {
            return;
        }
        let style = ProgressStyle::with_template("{prefix:>18} [{bar:30}] {pos}/{len} runs  {msg}")
            .unwrap_or_else(|_| ProgressStyle::default_bar())
            .progress_chars("=> ");
        for behaviour in config.schedule.learned() {
            let total = (config.generations
                * config.ga.population_size
                * config.runs_per_individual) as u64;
            let bar = self
                .multi
                .add(ProgressBar::new(total).with_style(style.clone()));
            bar.set_prefix(behaviour.name());
            self.bars.push((behaviour, bar));
        }
    }

    fn on_run(&mut self, record: &RunRecord) {
        // The best fitness the GA was told: a single run's with one run per individual, else a mean over runs.
        if let Some(told) = record.individual_fitness {
            let best = &mut self.figures[record.behaviour.index()].0;
            *best = best.max(told);
        }
        let message = self.message(record);
        if let Some(bar) = self.bar(record.behaviour) {
            let individuals = record.generation * self.population + record.individual;
            bar.set_position((individuals * self.runs_per_individual + record.trial + 1) as u64);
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

    fn on_finish(&mut self, _summary: &LearningSummary) {
        for (_, bar) in &self.bars {
            bar.finish();
        }
    }
}
