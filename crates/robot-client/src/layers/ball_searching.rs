//! Ball-searching, a hand-written heuristic of the behaviour layer (paper 4.1: it "scans the playing field to find
//! the ball").
//!
//! The onboard camera sees the ball only within its range and field of regard, so turning on the spot is not
//! enough from far away. The search therefore first walks towards where the ball was last seen, then scans (turns
//! on the spot), then walks to the next vantage point (the centre, from which the whole of a standard pitch is in
//! range, then the middles of the four quarters, nearest first) and scans again, until the ball is seen. The robot
//! knows its own pose because it may ask the monitor at any time; without a pose it falls back to turning and
//! walking straight on. An obstacle met on the way is avoided with the obstacle-avoiding heuristic, and the way
//! resumed once it is clear.

use nalgebra::Point2;
use serde::{Deserialize, Serialize};
use sim::{OnboardReadings, Pitch, Pose, WalkingCommand};

use crate::layers::{AvoidConfig, ObstacleAvoiding, homing_command};

/// How the search scans and walks.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct SearchConfig {
    /// Periods of turning on the spot in one scan (default 30: 180° at 60°/s, which with the camera's ±120° of
    /// regard sweeps its blind side with room for a slow turn).
    pub scan_periods: u32,
    /// How near the robot walks to where the ball was last seen, in mm (default 1500: well inside the camera's
    /// 3000 mm, so that a ball still there is seen on the way).
    pub recall_mm: f64,
    /// How near a vantage point counts as there, in mm (default 300).
    pub arrival_mm: f64,
    /// Periods of walking towards one vantage point (or the remembered ball) before giving it up, e.g. when
    /// another robot is in the way (default 250: 25 s, more than the diagonal of a standard pitch takes).
    pub max_travel_periods: u32,
    /// Without a pose: periods of walking straight on after each scan (default 15).
    pub blind_walk_periods: u32,
}

impl Default for SearchConfig {
    fn default() -> Self {
        SearchConfig {
            scan_periods: 30,
            recall_mm: 1500.0,
            arrival_mm: 300.0,
            max_travel_periods: 250,
            blind_walk_periods: 15,
        }
    }
}

/// What the search is doing.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(tag = "phase", rename_all = "snake_case")]
enum Phase {
    /// Walking towards where the ball was last seen.
    Recall { periods: u32 },
    /// Turning on the spot.
    Scan { periods: u32 },
    /// Walking to a vantage point (by index into [`vantage_points`]).
    Travel { vantage: usize, periods: u32 },
    /// Without a pose: walking straight on.
    BlindWalk { periods: u32 },
}

/// The number of vantage points [`vantage_points`] gives.
const VANTAGE_POINTS: usize = 5;

/// Where the search scans from on `pitch`: its centre first (every point of a pitch whose half-diagonal is within
/// the camera's range is seen from there), then the middle of each quarter.
#[must_use]
pub fn vantage_points(pitch: &Pitch) -> [Point2<f64>; VANTAGE_POINTS] {
    let (x, y) = (pitch.length / 4.0, pitch.width / 4.0);
    [
        Point2::origin(),
        Point2::new(x, y),
        Point2::new(-x, y),
        Point2::new(-x, -y),
        Point2::new(x, -y),
    ]
}

/// The ball-searching heuristic and its memory of where the ball was last seen.
///
/// # Examples
///
/// ```
/// use nalgebra::Point2;
/// use robot_client::layers::{AvoidConfig, BallSearching, SearchConfig};
/// use sim::{OnboardReadings, Pitch, Pose, WalkingCommand};
///
/// let mut search = BallSearching::new(SearchConfig::default(), AvoidConfig::default());
/// let pitch = Pitch::default();
/// let lost = OnboardReadings { ball: None, goal_bearing: 0.0, infrared_range: None, bumped: false };
/// // The ball was last seen 2 m behind the robot: it turns back towards it first.
/// search.remember_ball(Point2::new(-2000.0, 0.0));
/// search.restart();
/// let pose = Pose::new(0.0, 0.0, 0.0);
/// assert_eq!(search.command(&lost, false, Some(pose), &pitch), WalkingCommand::LeftTurn);
/// ```
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
#[serde(default)]
pub struct BallSearching {
    config: SearchConfig,
    /// Whether the ball was last seen on the left (or never seen: left by default).
    last_seen_left: bool,
    /// Where the ball was last seen on the pitch, when the robot knew its pose at the time.
    remembered: Option<Point2<f64>>,
    phase: Phase,
    /// The vantage points scanned from in this search, one bit each.
    visited: u8,
    /// Avoiding an obstacle met while walking.
    avoiding: bool,
    avoid: ObstacleAvoiding,
}

impl Default for BallSearching {
    fn default() -> Self {
        BallSearching::new(SearchConfig::default(), AvoidConfig::default())
    }
}

impl BallSearching {
    /// A search that has never seen the ball (it scans to the left first), avoiding obstacles with `avoid`.
    #[must_use]
    pub fn new(config: SearchConfig, avoid: AvoidConfig) -> BallSearching {
        BallSearching {
            config,
            last_seen_left: true,
            remembered: None,
            phase: Phase::Scan { periods: 0 },
            visited: 0,
            avoiding: false,
            avoid: ObstacleAvoiding::new(avoid),
        }
    }

    /// Remembers the side of the ball if it is seen, and where it is when `pose` (the robot's, from the monitor
    /// this period) is known; called every period, whatever behaviour runs.
    pub fn observe(&mut self, readings: &OnboardReadings, pose: Option<Pose>) {
        if let Some(ball) = readings.ball {
            self.last_seen_left = ball.bearing >= 0.0;
            if let Some(pose) = pose {
                let direction = pose.heading + ball.bearing;
                let offset = nalgebra::Vector2::new(direction.cos(), direction.sin());
                self.remember_ball(pose.position + offset * ball.distance);
            }
        }
    }

    /// Remembers where the ball is on the pitch (e.g. as the monitor reported it at the end of a run).
    pub fn remember_ball(&mut self, position: Point2<f64>) {
        if position.x.is_finite() && position.y.is_finite() {
            self.remembered = Some(position);
        }
    }

    /// Where the ball was last seen on the pitch, if known.
    #[must_use]
    pub fn remembered_ball(&self) -> Option<Point2<f64>> {
        self.remembered
    }

    /// Whether the ball was last seen on the left (true when never seen).
    #[must_use]
    pub fn last_seen_left(&self) -> bool {
        self.last_seen_left
    }

    /// Starts a new search: towards where the ball was last seen, if known, else a scan.
    pub fn restart(&mut self) {
        self.phase = if self.remembered.is_some() {
            Phase::Recall { periods: 0 }
        } else {
            Phase::Scan { periods: 0 }
        };
        self.visited = 0;
        self.avoiding = false;
    }

    /// Whether the next command needs the robot's pose (walking somewhere, or about to): the caller asks the
    /// monitor then, and passes the answer to [`BallSearching::command`].
    #[must_use]
    pub fn needs_pose(&self) -> bool {
        match self.phase {
            Phase::Recall { .. } | Phase::Travel { .. } => true,
            Phase::Scan { periods } => periods + 1 >= self.config.scan_periods,
            Phase::BlindWalk { .. } => false,
        }
    }

    /// The walking command for the next period. `obstacle` is p2; `pose` is the robot's latest pose (from the
    /// monitor, `None` if it never answered); `pitch` gives the vantage points.
    pub fn command(
        &mut self,
        readings: &OnboardReadings,
        obstacle: bool,
        pose: Option<Pose>,
        pitch: &Pitch,
    ) -> WalkingCommand {
        if self.avoiding {
            let command = self.avoid.command(readings);
            self.avoiding = !self.avoid.is_clear();
            return command;
        }
        let command = self.next_command(pose, pitch);
        let walks_on = matches!(
            command,
            WalkingCommand::MoveForward
                | WalkingCommand::LeftForward
                | WalkingCommand::RightForward
        );
        if !(obstacle && walks_on) {
            return command;
        }
        // Turn away towards the side the search is heading for, and walk on once the way is clear.
        let left = match (self.destination(pitch), pose) {
            (Some(target), Some(pose)) => pose.bearing_to(target) >= 0.0,
            _ => self.last_seen_left,
        };
        self.avoid.start(left);
        let command = self.avoid.command(readings);
        self.avoiding = !self.avoid.is_clear();
        command
    }

    /// Where the search is walking to now, if anywhere.
    fn destination(&self, pitch: &Pitch) -> Option<Point2<f64>> {
        match self.phase {
            Phase::Recall { .. } => self.remembered,
            Phase::Travel { vantage, .. } => Some(vantage_points(pitch)[vantage]),
            Phase::Scan { .. } | Phase::BlindWalk { .. } => None,
        }
    }

    /// The phase's command, moving on to the next phase when this one is done.
    fn next_command(&mut self, pose: Option<Pose>, pitch: &Pitch) -> WalkingCommand {
        let scan = if self.last_seen_left {
            WalkingCommand::LeftTurn
        } else {
            WalkingCommand::RightTurn
        };
        // At most one pass through each phase per period: a phase that is done hands over to the next, which
        // commands at once.
        for _ in 0..4 {
            match self.phase {
                Phase::Recall { periods } => {
                    match (self.remembered, pose) {
                        (Some(ball), Some(pose))
                            if pose.distance_to(ball) > self.config.recall_mm
                                && periods < self.config.max_travel_periods =>
                        {
                            self.phase = Phase::Recall {
                                periods: periods + 1,
                            };
                            return homing_command(pose.bearing_to(ball).to_degrees());
                        }
                        // No pose yet (the monitor is asked from now on): turn meanwhile.
                        (Some(_), None) if periods < self.config.max_travel_periods => {
                            self.phase = Phase::Recall {
                                periods: periods + 1,
                            };
                            return scan;
                        }
                        // Near enough to have seen it, or no way to get there: it is not where it was.
                        _ => {
                            self.remembered = None;
                            self.phase = Phase::Scan { periods: 0 };
                        }
                    }
                }
                Phase::Scan { periods } => {
                    if periods < self.config.scan_periods {
                        self.phase = Phase::Scan {
                            periods: periods + 1,
                        };
                        return scan;
                    }
                    self.phase = match pose {
                        Some(pose) => Phase::Travel {
                            vantage: self.next_vantage(pose, pitch),
                            periods: 0,
                        },
                        None => Phase::BlindWalk { periods: 0 },
                    };
                }
                Phase::Travel { vantage, periods } => {
                    let target = vantage_points(pitch)[vantage];
                    match pose {
                        Some(pose)
                            if pose.distance_to(target) > self.config.arrival_mm
                                && periods < self.config.max_travel_periods =>
                        {
                            self.phase = Phase::Travel {
                                vantage,
                                periods: periods + 1,
                            };
                            return homing_command(pose.bearing_to(target).to_degrees());
                        }
                        _ => {
                            // There (or given up): scan from here.
                            self.visited |= 1 << vantage;
                            self.phase = Phase::Scan { periods: 0 };
                        }
                    }
                }
                Phase::BlindWalk { periods } => {
                    if periods < self.config.blind_walk_periods {
                        self.phase = Phase::BlindWalk {
                            periods: periods + 1,
                        };
                        return WalkingCommand::MoveForward;
                    }
                    self.phase = Phase::Scan { periods: 0 };
                }
            }
        }
        scan
    }

    /// The vantage point to walk to next from `pose`: the centre unless scanned from already (or the robot is
    /// there), else the nearest not yet scanned from; once all were, they are all visited again.
    fn next_vantage(&mut self, pose: Pose, pitch: &Pitch) -> usize {
        let points = vantage_points(pitch);
        let all = (1u8 << VANTAGE_POINTS) - 1;
        if pose.distance_to(points[0]) <= self.config.arrival_mm {
            self.visited |= 1;
        }
        if self.visited & all == all {
            self.visited = 0;
        }
        if self.visited & 1 == 0 {
            return 0;
        }
        (1..VANTAGE_POINTS)
            .filter(|&i| self.visited & (1 << i) == 0)
            .min_by(|&a, &b| {
                pose.distance_to(points[a])
                    .total_cmp(&pose.distance_to(points[b]))
            })
            .unwrap_or(0)
    }
}

#[cfg(test)]
mod tests {
    use sim::BallSighting;

    use super::*;

    fn readings(ball_bearing: Option<f64>) -> OnboardReadings {
        OnboardReadings {
            ball: ball_bearing.map(|bearing| BallSighting {
                distance: 1000.0,
                bearing,
            }),
            goal_bearing: 0.0,
            infrared_range: None,
            bumped: false,
        }
    }

    fn search() -> BallSearching {
        BallSearching::new(SearchConfig::default(), AvoidConfig::default())
    }

    #[test]
    fn scans_towards_the_side_the_ball_was_last_seen() {
        let pitch = Pitch::default();
        let mut search = search();
        let lost = readings(None);
        assert_eq!(
            search.command(&lost, false, None, &pitch),
            WalkingCommand::LeftTurn,
            "left when never seen"
        );
        search.observe(&readings(Some(-0.3)), None);
        search.observe(&lost, None);
        assert_eq!(
            search.command(&lost, false, None, &pitch),
            WalkingCommand::RightTurn
        );
        assert_eq!(search.remembered_ball(), None, "no pose, no position");
    }

    #[test]
    fn remembers_where_the_ball_was_seen_with_the_pose() {
        let mut search = search();
        let pose = Pose::new(1000.0, 500.0, std::f64::consts::FRAC_PI_2);
        search.observe(&readings(Some(std::f64::consts::FRAC_PI_2)), Some(pose));
        let ball = search.remembered_ball().unwrap();
        assert!((ball - Point2::new(0.0, 500.0)).norm() < 1e-9, "{ball}");
    }

    #[test]
    fn scans_then_walks_to_the_centre_then_to_the_nearest_quarter() {
        let pitch = Pitch::default();
        let config = SearchConfig {
            scan_periods: 2,
            ..SearchConfig::default()
        };
        let mut search = BallSearching::new(config, AvoidConfig::default());
        let lost = readings(None);
        let corner = Pose::new(1500.0, 1000.0, std::f64::consts::PI + 0.64);
        let commands: Vec<_> = (0..3)
            .map(|_| search.command(&lost, false, Some(corner), &pitch))
            .collect();
        use WalkingCommand::{LeftTurn as T, MoveForward as F};
        assert_eq!(commands, [T, T, F], "scan, then straight to the centre");
        // At the centre it scans, then heads for the nearest quarter's middle, here (1000, −750).
        let centre = Pose::new(50.0, -50.0, 0.0);
        let commands: Vec<_> = (0..3)
            .map(|_| search.command(&lost, false, Some(centre), &pitch))
            .collect();
        assert_eq!(commands, [T, T, WalkingCommand::RightForward]);
        assert_eq!(
            search.phase,
            Phase::Travel {
                vantage: 4,
                periods: 1
            }
        );
    }

    #[test]
    fn goes_to_where_the_ball_was_last_seen_first_and_forgets_it_once_near() {
        let pitch = Pitch::default();
        let mut search = search();
        search.remember_ball(Point2::new(1800.0, 0.0));
        search.restart();
        let lost = readings(None);
        let far = Pose::new(-1000.0, 0.0, 0.0);
        assert_eq!(
            search.command(&lost, false, Some(far), &pitch),
            WalkingCommand::MoveForward
        );
        let near = Pose::new(500.0, 0.0, 0.0);
        assert_eq!(
            search.command(&lost, false, Some(near), &pitch),
            WalkingCommand::LeftTurn,
            "within recall_mm and not seen: scan"
        );
        assert_eq!(search.remembered_ball(), None);
    }

    #[test]
    fn without_a_pose_it_turns_and_walks_on() {
        let pitch = Pitch::default();
        let config = SearchConfig {
            scan_periods: 3,
            blind_walk_periods: 2,
            ..SearchConfig::default()
        };
        let mut search = BallSearching::new(config, AvoidConfig::default());
        let commands: Vec<_> = (0..7)
            .map(|_| search.command(&readings(None), false, None, &pitch))
            .collect();
        use WalkingCommand::{LeftTurn as T, MoveForward as F};
        assert_eq!(commands, [T, T, T, F, F, T, T]);
    }

    #[test]
    fn an_obstacle_on_the_way_is_avoided_then_the_way_resumed() {
        let pitch = Pitch::default();
        let avoid = AvoidConfig {
            min_turn_periods: 1,
            forward_periods: 1,
            ..AvoidConfig::default()
        };
        let config = SearchConfig {
            scan_periods: 0,
            ..SearchConfig::default()
        };
        let mut search = BallSearching::new(config, avoid);
        let pose = Pose::new(-1000.0, 0.0, 0.0);
        let wall = OnboardReadings {
            infrared_range: Some(150.0),
            bumped: true,
            ..readings(None)
        };
        // Heading for the centre (straight ahead), but blocked: the avoidance turns.
        assert_ne!(
            search.command(&wall, true, Some(pose), &pitch),
            WalkingCommand::MoveForward
        );
        assert!(search.avoiding);
        let open = readings(None);
        assert_eq!(
            search.command(&open, false, Some(pose), &pitch),
            WalkingCommand::MoveForward,
            "the avoidance walks on once clear"
        );
        assert!(!search.avoiding);
        assert_eq!(
            search.command(&open, false, Some(pose), &pitch),
            WalkingCommand::MoveForward,
            "and the way to the centre resumes"
        );
        assert!(matches!(search.phase, Phase::Travel { vantage: 0, .. }));
    }
}
