//! The robot's own motion model, fitted from its [`Window`]s: per walking command, the mean and spread of its
//! forward, sideways and turning displacement per control period, in the shape `sim::MotionModel` has.
//!
//! Two linear least-squares fits, each with the robot's prior model (the nominal simulator's) as a pseudo-window of
//! [`PRIOR_PERIODS`] periods per command, so that a command it never walked keeps its prior:
//! 1. turning: a window's heading change is the sum of its commands' turns;
//! 2. translation: given those turns, a window's displacement is the sum of its periods' body-frame steps rotated
//!    by the heading of each period, which is linear in the per-command steps.
//!
//! The spreads come from the windows' squared residuals, regressed on how many periods of each command they hold
//! plus a constant: the monitor's own noise, which the robot learns on the way. Windows whose residual is far out
//! (a push of the ball, a slip against a goal post) are dropped and the fit done again. Slips are not modelled
//! apart: their mean loss is in the fitted means and their scatter in the spreads.

use nalgebra::{DMatrix, DVector};
use serde::{Deserialize, Serialize};
use sim::{AxisMotion, CommandMotion, MotionModel, WalkingCommand, normalise_angle};

use super::Window;

/// How many periods of the prior model count as observed for every command.
pub const PRIOR_PERIODS: f64 = 10.0;

/// A window whose residual is more than this many robust standard deviations out is dropped.
const OUTLIER_SCALE: f64 = 4.0;

/// How well one walking command's motion is known.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CommandFit {
    /// The command.
    pub command: WalkingCommand,
    /// The control periods of it in the windows used.
    pub periods: u64,
    /// The standard error of the fitted mean forward step, in mm per period.
    pub forward_se: f64,
    /// The standard error of the fitted mean sideways step, in mm per period.
    pub sideways_se: f64,
    /// The standard error of the fitted mean turn, in rad per period.
    pub turning_se: f64,
}

/// A motion model fitted from the robot's own walking, with how sure it is of each command.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct FittedMotion {
    /// The fitted model (no slips: their effect is in the means and spreads).
    pub model: MotionModel,
    /// Per command, in [`WalkingCommand::ALL`]'s order.
    pub commands: Vec<CommandFit>,
    /// The windows the fit used.
    pub windows: usize,
    /// The windows dropped as outliers.
    pub dropped: usize,
    /// The monitor's position noise per axis the fit found, in mm.
    pub camera_position_std_mm: f64,
    /// The monitor's heading noise the fit found, in rad.
    pub camera_heading_std: f64,
}

impl FittedMotion {
    /// How sure the fit is of `command`.
    #[must_use]
    pub fn command(&self, command: WalkingCommand) -> &CommandFit {
        &self.commands[command.index()]
    }
}

/// Fits the motion model of `windows`, starting from `prior` (the model the robot believed before it walked).
///
/// # Examples
///
/// With no windows the fit is the prior, slips folded away:
///
/// ```
/// use robot_client::calibration::fit_motion;
/// use sim::{MotionModel, WalkingCommand};
///
/// let prior = MotionModel::default();
/// let fitted = fit_motion(&[], &prior);
/// let forward = fitted.model.command(WalkingCommand::MoveForward).forward.mean;
/// assert!((forward - 15.0).abs() < 1e-9);
/// assert_eq!(fitted.model.slip.probability, 0.0);
/// ```
#[must_use]
pub fn fit_motion(windows: &[Window], prior: &MotionModel) -> FittedMotion {
    let first = fit_once(windows, prior, None);
    let Some(first) = first else {
        return prior_only(prior);
    };
    let keep: Vec<bool> = first.outliers.iter().map(|&out| !out).collect();
    let dropped = keep.iter().filter(|&&k| !k).count();
    let kept: Vec<Window> = windows
        .iter()
        .zip(&keep)
        .filter(|&(_, &k)| k)
        .map(|(w, _)| w.clone())
        .collect();
    let mut fitted = fit_once(&kept, prior, Some(&first.fitted.model))
        .map_or(first.fitted, |second| second.fitted);
    fitted.dropped = dropped;
    fitted
}

/// The prior as a fit of nothing.
fn prior_only(prior: &MotionModel) -> FittedMotion {
    let mut model = prior.clone();
    model.slip.probability = 0.0;
    FittedMotion {
        model,
        commands: WalkingCommand::ALL
            .iter()
            .map(|&command| CommandFit {
                command,
                periods: 0,
                forward_se: f64::INFINITY,
                sideways_se: f64::INFINITY,
                turning_se: f64::INFINITY,
            })
            .collect(),
        windows: 0,
        dropped: 0,
        camera_position_std_mm: 0.0,
        camera_heading_std: 0.0,
    }
}

struct Pass {
    fitted: FittedMotion,
    outliers: Vec<bool>,
}

const N: usize = WalkingCommand::ALL.len();

/// One fit of `windows`; `unwrap_with` is the model that unwraps the windows' heading changes (the prior's on the
/// first pass). `None` for no windows.
fn fit_once(
    windows: &[Window],
    prior: &MotionModel,
    unwrap_with: Option<&MotionModel>,
) -> Option<Pass> {
    if windows.is_empty() {
        return None;
    }
    let unwrap_model = unwrap_with.unwrap_or(prior);
    // 1. Turning.
    let mut a = DMatrix::<f64>::zeros(windows.len() + N, N);
    let mut b = DVector::<f64>::zeros(windows.len() + N);
    let mut turns = Vec::with_capacity(windows.len());
    for (row, w) in windows.iter().enumerate() {
        let mut predicted = 0.0;
        for command in WalkingCommand::ALL {
            let n = f64::from(w.periods_of(command));
            a[(row, command.index())] = n;
            predicted += n * unwrap_model.command(command).turning.mean;
        }
        let observed = predicted + normalise_angle(w.end.heading - w.start.heading - predicted);
        b[row] = observed;
        turns.push(observed);
    }
    for command in WalkingCommand::ALL {
        let row = windows.len() + command.index();
        a[(row, command.index())] = PRIOR_PERIODS;
        b[row] = PRIOR_PERIODS * prior.command(command).turning.mean;
    }
    let (omega, omega_cov) = least_squares(&a, &b, windows.len())?;
    // 2. Translation, given the turns: columns 2c (forward of command c) and 2c + 1 (sideways).
    let mut a2 = DMatrix::<f64>::zeros(2 * windows.len() + 2 * N, 2 * N);
    let mut b2 = DVector::<f64>::zeros(2 * windows.len() + 2 * N);
    let mut headings = Vec::with_capacity(windows.len());
    for (i, w) in windows.iter().enumerate() {
        let total: f64 = w
            .commands
            .iter()
            .map(|&(c, n)| f64::from(n) * omega[c.index()])
            .sum();
        // The heading change the fit does not explain is spread over the window, so both ends' frames count.
        let error = turns[i] - total;
        let periods = f64::from(w.periods());
        let mut heading = w.start.heading;
        let mut k = 0.0;
        for &(command, n) in &w.commands {
            let c = command.index();
            for _ in 0..n {
                let mid = heading + 0.5 * omega[c] + (k + 0.5) / periods * error;
                let (sin, cos) = mid.sin_cos();
                a2[(2 * i, 2 * c)] += cos;
                a2[(2 * i, 2 * c + 1)] -= sin;
                a2[(2 * i + 1, 2 * c)] += sin;
                a2[(2 * i + 1, 2 * c + 1)] += cos;
                heading += omega[c];
                k += 1.0;
            }
        }
        headings.push(w.start.heading + 0.5 * turns[i]);
        b2[2 * i] = w.end.position.x - w.start.position.x;
        b2[2 * i + 1] = w.end.position.y - w.start.position.y;
    }
    for command in WalkingCommand::ALL {
        let c = command.index();
        let row = 2 * windows.len() + 2 * c;
        a2[(row, 2 * c)] = PRIOR_PERIODS;
        b2[row] = PRIOR_PERIODS * prior.command(command).forward.mean;
        a2[(row + 1, 2 * c + 1)] = PRIOR_PERIODS;
        b2[row + 1] = PRIOR_PERIODS * prior.command(command).sideways.mean;
    }
    let (step, step_cov) = least_squares(&a2, &b2, 2 * windows.len())?;
    // 3. Spreads from the squared residuals: along the window's mean heading, across it, and of the heading.
    let mut along = Vec::with_capacity(windows.len());
    let mut across = Vec::with_capacity(windows.len());
    let mut turn = Vec::with_capacity(windows.len());
    for (i, _) in windows.iter().enumerate() {
        let rt = turns[i] - (a.row(i) * &omega)[0];
        let rx = b2[2 * i] - (a2.row(2 * i) * &step)[0];
        let ry = b2[2 * i + 1] - (a2.row(2 * i + 1) * &step)[0];
        let (sin, cos) = headings[i].sin_cos();
        along.push(rx * cos + ry * sin);
        across.push(-rx * sin + ry * cos);
        turn.push(rt);
    }
    let outliers = flag_outliers(&[&along, &across, &turn]);
    let counts = |i: usize| -> [f64; N] {
        let mut row = [0.0; N];
        for command in WalkingCommand::ALL {
            row[command.index()] = f64::from(windows[i].periods_of(command));
        }
        row
    };
    let prior_var = |axis: fn(&CommandMotion) -> AxisMotion| -> [f64; N] {
        WalkingCommand::ALL.map(|c| axis(prior.command(c)).std.powi(2))
    };
    let (forward_var, pos_noise_a) = spreads(&along, &outliers, counts, prior_var(|m| m.forward));
    let (sideways_var, pos_noise_b) =
        spreads(&across, &outliers, counts, prior_var(|m| m.sideways));
    let (turning_var, heading_noise) = spreads(&turn, &outliers, counts, prior_var(|m| m.turning));
    let mut model = prior.clone();
    model.slip.probability = 0.0;
    let mut commands = Vec::with_capacity(N);
    for command in WalkingCommand::ALL {
        let c = command.index();
        let m = model.command_mut(command);
        m.forward = AxisMotion::new(step[2 * c], forward_var[c].sqrt());
        m.sideways = AxisMotion::new(step[2 * c + 1], sideways_var[c].sqrt());
        m.turning = AxisMotion::new(omega[c], turning_var[c].sqrt());
        commands.push(CommandFit {
            command,
            periods: windows
                .iter()
                .map(|w| u64::from(w.periods_of(command)))
                .sum(),
            forward_se: step_cov[(2 * c, 2 * c)].sqrt(),
            sideways_se: step_cov[(2 * c + 1, 2 * c + 1)].sqrt(),
            turning_se: omega_cov[(c, c)].sqrt(),
        });
    }
    Some(Pass {
        fitted: FittedMotion {
            model,
            commands,
            windows: windows.len(),
            dropped: 0,
            camera_position_std_mm: (0.5 * (pos_noise_a + pos_noise_b)).sqrt(),
            camera_heading_std: heading_noise.sqrt(),
        },
        outliers,
    })
}

/// Solves `a x ≈ b` by least squares; gives `x` and its covariance, scaled by the residual variance of the first
/// `observed` rows (the rest are the prior's).
fn least_squares(
    a: &DMatrix<f64>,
    b: &DVector<f64>,
    observed: usize,
) -> Option<(DVector<f64>, DMatrix<f64>)> {
    let normal = a.transpose() * a;
    let cholesky = normal.clone().cholesky()?;
    let x = cholesky.solve(&(a.transpose() * b));
    let residual = b - a * &x;
    let dof = observed.saturating_sub(a.ncols()).max(1) as f64;
    let variance = residual.rows(0, observed).norm_squared() / dof;
    Some((x, cholesky.inverse() * variance))
}

/// Flags the windows whose residual on any axis is more than [`OUTLIER_SCALE`] robust standard deviations (1.4826
/// median absolute deviations) out.
fn flag_outliers(axes: &[&Vec<f64>]) -> Vec<bool> {
    let len = axes.first().map_or(0, |a| a.len());
    let mut flags = vec![false; len];
    for axis in axes {
        let mut abs: Vec<f64> = axis.iter().map(|r| r.abs()).collect();
        abs.sort_by(f64::total_cmp);
        let mad = abs.get(abs.len() / 2).copied().unwrap_or(0.0);
        let limit = OUTLIER_SCALE * 1.4826 * mad;
        if limit > 0.0 {
            for (flag, r) in flags.iter_mut().zip(axis.iter()) {
                *flag |= r.abs() > limit;
            }
        }
    }
    flags
}

/// The per-command variances and the constant (the monitor's noise, twice: both ends of a window) that explain the
/// squared residuals `r` of the windows not flagged, each window's expected square being its periods of each
/// command times that command's variance plus the constant; each variance is held near `prior` by one window's
/// worth of pseudo-observation and kept positive.
fn spreads(
    residuals: &[f64],
    outliers: &[bool],
    counts: impl Fn(usize) -> [f64; N],
    prior: [f64; N],
) -> ([f64; N], f64) {
    let rows: Vec<usize> = (0..residuals.len()).filter(|&i| !outliers[i]).collect();
    let mut a = DMatrix::<f64>::zeros(rows.len() + N, N + 1);
    let mut b = DVector::<f64>::zeros(rows.len() + N);
    for (row, &i) in rows.iter().enumerate() {
        for (c, n) in counts(i).into_iter().enumerate() {
            a[(row, c)] = n;
        }
        a[(row, N)] = 2.0;
        b[row] = residuals[i].powi(2);
    }
    for c in 0..N {
        a[(rows.len() + c, c)] = PRIOR_PERIODS;
        b[rows.len() + c] = PRIOR_PERIODS * prior[c];
    }
    let Some((x, _)) = least_squares(&a, &b, rows.len()) else {
        return (prior, 0.0);
    };
    let mut variances = prior;
    for c in 0..N {
        // A variance the data push below zero is within its noise of zero: keep a tenth of the prior's.
        variances[c] = x[c].max(0.1 * prior[c]);
    }
    (variances, x[N].max(0.0))
}

#[cfg(test)]
mod tests {
    use rand::{Rng, SeedableRng};
    use rand_chacha::ChaCha8Rng;
    use sim::{RobotId, World, WorldConfig};

    use super::*;
    use crate::calibration::WindowRecorder;

    /// A dog unlike the prior: slower, drifting right, turning unevenly; the monitor as noisy as the target world's.
    fn drifting_world() -> WorldConfig {
        let mut world = WorldConfig::default();
        let deg = std::f64::consts::PI / 180.0;
        let set = |m: &mut CommandMotion, forward: f64, sideways: f64, turn_deg_s: f64| {
            m.forward.mean = forward;
            m.sideways.mean = sideways;
            m.turning.mean = turn_deg_s * deg * 0.1;
        };
        set(
            world.motion.command_mut(WalkingCommand::MoveForward),
            13.0,
            -1.0,
            -10.0,
        );
        set(
            world.motion.command_mut(WalkingCommand::LeftForward),
            11.0,
            -0.5,
            2.0,
        );
        set(
            world.motion.command_mut(WalkingCommand::RightForward),
            11.0,
            -1.0,
            -50.0,
        );
        set(
            world.motion.command_mut(WalkingCommand::LeftTurn),
            0.5,
            0.0,
            45.0,
        );
        set(
            world.motion.command_mut(WalkingCommand::RightTurn),
            0.5,
            0.0,
            -55.0,
        );
        world.motion.slip.probability = 0.0;
        world.camera.position_std_mm = 25.0;
        world.camera.heading_std = 5.0 * deg;
        world
    }

    /// A random walk of `periods` in the middle of the pitch, the monitor asked after every period.
    fn walk(world: WorldConfig, periods: usize) -> Vec<Window> {
        let mut world = World::new(world, 3).unwrap();
        let mut rng = ChaCha8Rng::seed_from_u64(5);
        let mut recorder = WindowRecorder::default();
        let mut windows = Vec::new();
        let (mut command, mut hold) = (WalkingCommand::Stop, 0);
        for _ in 0..periods {
            let pose = world.robot_pose(RobotId(0)).unwrap();
            if hold == 0 {
                command = WalkingCommand::ALL[rng.random_range(0..6)];
                hold = rng.random_range(3..15);
                let to_centre = pose.bearing_to(nalgebra::Point2::origin());
                if (pose.position.x.abs() > 1500.0 || pose.position.y.abs() > 1000.0)
                    && to_centre.abs() > 1.0
                {
                    command = if to_centre > 0.0 {
                        WalkingCommand::LeftTurn
                    } else {
                        WalkingCommand::RightTurn
                    };
                    hold = 3;
                }
            }
            hold -= 1;
            world.set_command(RobotId(0), command).unwrap();
            world.step();
            let bumped = world.onboard_readings(RobotId(0)).unwrap().bumped;
            let seen = world.overhead_observation().robots[0].pose;
            windows.extend(recorder.period(command, bumped, seen));
        }
        windows
    }

    #[test]
    fn the_fit_finds_a_drifting_dogs_steps_and_turns_through_a_noisy_monitor() {
        let truth = drifting_world();
        let windows = walk(truth.clone(), 12_000);
        let fitted = fit_motion(&windows, &MotionModel::default());
        assert!(fitted.windows > 1000, "{} windows", fitted.windows);
        for command in WalkingCommand::ALL {
            let (t, f) = (truth.motion.command(command), fitted.model.command(command));
            let turn_error = (f.turning.mean - t.turning.mean).to_degrees() * 10.0;
            assert!(
                turn_error.abs() < 3.0,
                "{command}: turn off by {turn_error:.2} deg/s"
            );
            assert!(
                (f.forward.mean - t.forward.mean).abs() < 0.05 * t.forward.mean.abs().max(10.0),
                "{command}: forward {:.2} against {:.2}",
                f.forward.mean,
                t.forward.mean
            );
            assert!(fitted.command(command).periods > 500, "{command}");
        }
        // The monitor's noise is found too (25 mm, 5°).
        assert!(
            (fitted.camera_position_std_mm - 25.0).abs() < 5.0,
            "{}",
            fitted.camera_position_std_mm
        );
        assert!((fitted.camera_heading_std.to_degrees() - 5.0).abs() < 1.5);
    }

    #[test]
    fn a_command_never_walked_keeps_the_prior() {
        let windows: Vec<Window> = walk(drifting_world(), 3000)
            .into_iter()
            .filter(|w| w.periods_of(WalkingCommand::LeftTurn) == 0)
            .collect();
        let prior = MotionModel::default();
        let fitted = fit_motion(&windows, &prior);
        let left = fitted.model.command(WalkingCommand::LeftTurn);
        assert_eq!(fitted.command(WalkingCommand::LeftTurn).periods, 0);
        assert!((left.turning.mean - prior.left_turn.turning.mean).abs() < 1e-9);
        assert!((left.forward.mean - prior.left_turn.forward.mean).abs() < 1e-9);
    }
}
