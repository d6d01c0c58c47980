//! How much of a learning the log holds: its levels of detail, and which control periods each one writes.

use robot_client::learning::ControlPeriodRecord;

/// How much of a learning the MCAP log holds.
///
/// Every level holds the scene (`/pitch`, `/bodies`), the runs, the generations, `/log` and the metadata; they
/// differ only in the topics of every control period (`/tf`, `/monitor/robot`, `/monitor/ball`,
/// `/learning/control_period`), which are nearly all of a log's size, and mostly outside scored runs.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Default)]
pub enum LogDetail {
    /// No per-period topic: generations, runs, the log and the scene only.
    Summary,
    /// In the periods of a learned behaviour (ball-chasing, position-reaching: the scored runs) the frames and the
    /// period's message, and the monitor's reports of the periods in which the robot asked the monitor (the
    /// reports the learning used); elsewhere (the searches, the obstacle avoiding) a pose trail of one `/tf`
    /// message per simulated second.
    Runs,
    /// Every per-period topic of every period.
    #[default]
    Full,
}

/// Which of a control period's topics a level writes.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub(crate) struct PeriodTopics {
    /// `/learning/control_period`.
    pub(crate) period: bool,
    /// `/monitor/robot` and `/monitor/ball`.
    pub(crate) monitor: bool,
    /// `/tf`.
    pub(crate) frames: bool,
}

impl LogDetail {
    /// The level's name, as the metadata and the command line spell it.
    #[must_use]
    pub fn name(self) -> &'static str {
        match self {
            LogDetail::Summary => "summary",
            LogDetail::Runs => "runs",
            LogDetail::Full => "full",
        }
    }

    /// What this level writes of `record`, a period ending at log time `time_ns`, when the last `/tf` written was
    /// at `last_frames_ns`.
    pub(crate) fn topics(
        self,
        record: &ControlPeriodRecord,
        time_ns: u64,
        last_frames_ns: Option<u64>,
    ) -> PeriodTopics {
        match self {
            LogDetail::Summary => PeriodTopics {
                period: false,
                monitor: false,
                frames: false,
            },
            LogDetail::Full => PeriodTopics {
                period: true,
                monitor: true,
                frames: true,
            },
            // The camera's report of every period is mostly the truth with noise, and half the messages of a
            // run: the level keeps those the robot was given.
            LogDetail::Runs if record.behaviour.learned().is_some() => PeriodTopics {
                period: true,
                monitor: record.monitor_pose.is_some(),
                frames: true,
            },
            LogDetail::Runs => {
                // The trail: the first period of every simulated second that has none yet.
                const SECOND_NS: u64 = 1_000_000_000;
                let due = last_frames_ns.is_none_or(|last| last / SECOND_NS != time_ns / SECOND_NS);
                PeriodTopics {
                    period: false,
                    monitor: false,
                    frames: due,
                }
            }
        }
    }
}

#[cfg(test)]
mod tests {
    use sim::{OnboardReadings, WalkingCommand};

    use super::*;
    use robot_client::layers::behaviour::Behaviour;

    fn period(behaviour: Behaviour, time_ns: u64) -> ControlPeriodRecord {
        ControlPeriodRecord {
            step: time_ns / 100_000_000,
            time_ns,
            behaviour,
            inputs: Vec::new(),
            command: WalkingCommand::Stop,
            readings: OnboardReadings {
                ball: None,
                goal_bearing: 0.0,
                infrared_range: None,
                bumped: false,
            },
            monitor_pose: None,
        }
    }

    #[test]
    fn runs_keeps_the_learned_behaviours_periods_the_reports_asked_for_and_a_trail_elsewhere() {
        let detail = LogDetail::Runs;
        let chasing = period(Behaviour::BallChasing, 1_300_000_000);
        let run = |monitor| PeriodTopics {
            period: true,
            monitor,
            frames: true,
        };
        assert_eq!(
            detail.topics(&chasing, 1_300_000_000, Some(1_200_000_000)),
            run(false)
        );
        let asked = ControlPeriodRecord {
            monitor_pose: Some(sim::Pose::new(0.0, 0.0, 0.0)),
            ..period(Behaviour::PositionReaching, 1_300_000_000)
        };
        assert_eq!(
            detail.topics(&asked, 1_300_000_000, Some(1_200_000_000)),
            run(true)
        );
        let searching = period(Behaviour::BallSearching, 1_400_000_000);
        let trail = |frames| PeriodTopics {
            period: false,
            monitor: false,
            frames,
        };
        assert_eq!(detail.topics(&searching, 1_400_000_000, None), trail(true));
        assert_eq!(
            detail.topics(&searching, 1_400_000_000, Some(1_000_000_000)),
            trail(false)
        );
        assert_eq!(
            detail.topics(&searching, 2_000_000_000, Some(1_900_000_000)),
            trail(true)
        );
        let avoiding = period(Behaviour::ObstacleAvoiding, 2_100_000_000);
        assert_eq!(
            detail.topics(&avoiding, 2_100_000_000, Some(2_000_000_000)),
            trail(false)
        );
    }

    #[test]
    fn summary_writes_no_period_and_full_every_one() {
        for behaviour in [Behaviour::BallSearching, Behaviour::PositionReaching] {
            let record = period(behaviour, 500_000_000);
            let none = PeriodTopics {
                period: false,
                monitor: false,
                frames: false,
            };
            assert_eq!(LogDetail::Summary.topics(&record, 500_000_000, None), none);
            let all = PeriodTopics {
                period: true,
                monitor: true,
                frames: true,
            };
            assert_eq!(
                LogDetail::Full.topics(&record, 500_000_000, Some(400_000_000)),
                all
            );
        }
        let names: Vec<_> = [LogDetail::Summary, LogDetail::Runs, LogDetail::Full]
            .map(LogDetail::name)
            .to_vec();
        assert_eq!(names, ["summary", "runs", "full"]);
    }
}
