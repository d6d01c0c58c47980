//! What the robot records of its own walking for calibration: stretches of control periods between two poses the
//! monitor reported, with the walking commands it sent in between.
//!
//! One period moves the dog about 14 mm, and the target world's monitor is off by 25 mm and 5° in every frame, so a
//! single period's difference of two frames is noise. A [`Window`] spans [`WINDOW_PERIODS`] periods or more, so
//! the frames' errors shrink against the distance walked, and a least-squares fit over many windows averages them
//! out (the noise of a window's two ends does not grow with its length).

use serde::{Deserialize, Serialize};
use sim::{Pose, WalkingCommand};

/// The fewest control periods a window spans (1 s at the default period).
pub const WINDOW_PERIODS: u32 = 10;

/// The most periods a window may span without a pose in between: longer gaps (a behaviour that does not ask the
/// monitor, many missed frames in a row) are dropped, since a heading that turned by more than half a turn
/// between two frames cannot be unwrapped.
pub const MAX_WINDOW_PERIODS: u32 = 20;

/// A stretch of walking between two poses the monitor reported: the commands sent in between, in order, as runs
/// of equal commands.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Window {
    /// The monitor's pose before the first command.
    pub start: Pose,
    /// The monitor's pose after the last command.
    pub end: Pose,
    /// The commands, in order: each with the number of consecutive periods it was sent.
    pub commands: Vec<(WalkingCommand, u32)>,
}

impl Window {
    /// The number of control periods the window spans.
    #[must_use]
    pub fn periods(&self) -> u32 {
        self.commands.iter().map(|&(_, n)| n).sum()
    }

    /// How many of its periods sent `command`.
    #[must_use]
    pub fn periods_of(&self, command: WalkingCommand) -> u32 {
        self.commands
            .iter()
            .filter(|&&(c, _)| c == command)
            .map(|&(_, n)| n)
            .sum()
    }
}

/// The window being recorded.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
struct OpenWindow {
    start: Pose,
    commands: Vec<(WalkingCommand, u32)>,
    periods: u32,
}

/// Cuts the robot's walking into [`Window`]s as it goes: told every period's command and the pose the monitor
/// reported after it (if the robot asked and the monitor saw it), it closes a window at the first pose at least
/// [`WINDOW_PERIODS`] after the last one.
///
/// A bump, a placement or a gap over [`MAX_WINDOW_PERIODS`] drops the open window: a wall or a hand moved the
/// body, not the walk.
#[derive(Debug, Clone, Default, PartialEq, Serialize, Deserialize)]
pub struct WindowRecorder {
    open: Option<OpenWindow>,
}

impl WindowRecorder {
    /// Records one control period: `command` was walked, `bumped` says whether the body touched something, and
    /// `pose` is what the monitor reported after it (`None` when the robot did not ask or the monitor missed it).
    /// Returns the window this period closed, if any.
    pub fn period(
        &mut self,
        command: WalkingCommand,
        bumped: bool,
        pose: Option<Pose>,
    ) -> Option<Window> {
        if bumped {
            self.open = None;
            return None;
        }
        let mut closed = None;
        if let Some(open) = &mut self.open {
            match open.commands.last_mut() {
                Some((last, n)) if *last == command => *n += 1,
                _ => open.commands.push((command, 1)),
            }
            open.periods += 1;
            if let Some(end) = pose
                && open.periods >= WINDOW_PERIODS
            {
                closed = Some(Window {
                    start: open.start,
                    end,
                    commands: std::mem::take(&mut open.commands),
                });
            } else if open.periods >= MAX_WINDOW_PERIODS {
                self.open = None;
            }
        }
        if let Some(pose) = pose
            && (closed.is_some() || self.open.is_none())
        {
            self.open = Some(OpenWindow {
                start: pose,
                commands: Vec::new(),
                periods: 0,
            });
        }
        closed
    }

    /// Whether a pose after the next period would be used: it would open a window or close one. The robot need not
    /// ask the monitor after the other periods.
    #[must_use]
    pub fn wants_pose(&self) -> bool {
        self.open
            .as_ref()
            .is_none_or(|open| open.periods + 1 >= WINDOW_PERIODS)
    }

    /// Drops the open window: the body was moved by something other than its walk (a placement).
    pub fn interrupt(&mut self) {
        self.open = None;
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    fn pose(x: f64) -> Option<Pose> {
        Some(Pose::new(x, 0.0, 0.0))
    }

    #[test]
    fn a_window_closes_at_the_first_pose_after_enough_periods_and_the_next_starts_there() {
        let mut recorder = WindowRecorder::default();
        assert_eq!(
            recorder.period(WalkingCommand::Stop, false, pose(0.0)),
            None
        );
        let mut closed = Vec::new();
        for k in 1..=25 {
            let command = if k <= 4 {
                WalkingCommand::MoveForward
            } else {
                WalkingCommand::LeftTurn
            };
            // The monitor misses periods 10 and 11.
            let seen = if k == 10 || k == 11 {
                None
            } else {
                pose(k as f64)
            };
            closed.extend(recorder.period(command, false, seen));
        }
        assert_eq!(closed.len(), 2);
        assert_eq!(closed[0].start.position.x, 0.0);
        assert_eq!(closed[0].end.position.x, 12.0);
        assert_eq!(
            closed[0].commands,
            vec![
                (WalkingCommand::MoveForward, 4),
                (WalkingCommand::LeftTurn, 8)
            ]
        );
        assert_eq!(closed[1].start.position.x, 12.0);
        assert_eq!(closed[1].end.position.x, 22.0);
        assert_eq!(closed[1].periods(), 10);
        assert_eq!(closed[1].periods_of(WalkingCommand::LeftTurn), 10);
    }

    #[test]
    fn a_bump_a_placement_or_a_long_gap_drops_the_open_window() {
        let mut recorder = WindowRecorder::default();
        recorder.period(WalkingCommand::Stop, false, pose(0.0));
        for k in 1..=9 {
            assert_eq!(
                recorder.period(WalkingCommand::MoveForward, false, pose(k as f64)),
                None
            );
        }
        assert_eq!(
            recorder.period(WalkingCommand::MoveForward, true, pose(10.0)),
            None
        );
        // The bump dropped the window: the next pose opens a new one.
        assert_eq!(
            recorder.period(WalkingCommand::MoveForward, false, pose(11.0)),
            None
        );
        recorder.interrupt();
        for k in 0..(MAX_WINDOW_PERIODS + 5) {
            assert_eq!(
                recorder.period(WalkingCommand::MoveForward, false, None),
                None,
                "{k}"
            );
        }
        recorder.period(WalkingCommand::Stop, false, pose(0.0));
        for _ in 0..MAX_WINDOW_PERIODS {
            assert_eq!(
                recorder.period(WalkingCommand::MoveForward, false, None),
                None
            );
        }
        assert_eq!(
            recorder.period(WalkingCommand::MoveForward, false, pose(1.0)),
            None
        );
    }
}
