//! A run of one individual, as the command line names it (`ball-chasing:29:3`): which trajectory to draw.

use std::fmt;
use std::str::FromStr;

use robot_client::layers::behaviour::LearnedBehaviour;

/// One run of one individual, named by behaviour, generation and individual.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct RunChoice {
    /// The behaviour.
    pub behaviour: LearnedBehaviour,
    /// The generation, from 0.
    pub generation: usize,
    /// The individual's index in its population.
    pub individual: usize,
}

impl fmt::Display for RunChoice {
    /// Writes `BEHAVIOUR:GENERATION:INDIVIDUAL`, as [`RunChoice::from_str`] reads it.
    fn fmt(&self, f: &mut fmt::Formatter<'_>) -> fmt::Result {
        write!(
            f,
            "{}:{}:{}",
            self.behaviour, self.generation, self.individual
        )
    }
}

impl FromStr for RunChoice {
    type Err = String;

    /// Parses `BEHAVIOUR:GENERATION:INDIVIDUAL`, e.g. `ball-chasing:29:3`.
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let parts: Vec<&str> = s.split(':').collect();
        let [behaviour, generation, individual] = parts[..] else {
            return Err(format!("`{s}` is not BEHAVIOUR:GENERATION:INDIVIDUAL"));
        };
        let number = |text: &str, what: &str| {
            text.parse::<usize>()
                .map_err(|_| format!("`{text}` is not a {what}"))
        };
        Ok(RunChoice {
            behaviour: behaviour.parse()?,
            generation: number(generation, "generation number")?,
            individual: number(individual, "individual index")?,
        })
    }
}
