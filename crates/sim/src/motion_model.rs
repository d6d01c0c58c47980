//! The statistical motion model of the walking layer: what one walking command does to the body
//! in one control period, as data, and how to build it from recorded samples (paper 4.3: the
//! simulator "is constructed from statistical samples of real robot motion").

use std::time::Duration;

use rand::Rng;
use rand_distr::StandardNormal;
use serde::{Deserialize, Serialize};

use crate::{SimError, WalkingCommand};

/// The mean and spread (standard deviation) of one axis of a displacement per control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct AxisMotion {
    /// The mean displacement per control period (mm, or rad for turning).
    pub mean: f64,
    /// The standard deviation of the displacement per control period (same unit as `mean`).
    pub std: f64,
}

impl AxisMotion {
    /// Builds an axis from its mean and standard deviation.
    #[must_use]
    pub const fn new(mean: f64, std: f64) -> Self {
        Self { mean, std }
    }
}

/// What one walking command does in one control period, in the body frame.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct CommandMotion {
    /// Displacement along the heading, in mm per period.
    pub forward: AxisMotion,
    /// Displacement to the left of the heading, in mm per period.
    pub sideways: AxisMotion,
    /// Change of heading, counter-clockwise, in rad per period.
    pub turning: AxisMotion,
}

/// Occasional slips: with `probability` per period, the period's whole displacement is scaled by
/// a factor drawn uniformly in `[min_factor, max_factor]` (the paper's "the robot could slip").
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Slip {
    /// The probability per control period that the robot slips (*assumed* default 0.02).
    pub probability: f64,
    /// The smallest scale factor of a slipping period's displacement (default 0).
    pub min_factor: f64,
    /// The largest scale factor of a slipping period's displacement (default 0.5).
    pub max_factor: f64,
}

impl Default for Slip {
    fn default() -> Self {
        Self {
            probability: 0.02,
            min_factor: 0.0,
            max_factor: 0.5,
        }
    }
}

/// One drawn body-frame displacement for one control period.
#[derive(Debug, Clone, Copy, PartialEq, Serialize, Deserialize)]
pub struct Displacement {
    /// Along the heading, in mm.
    pub forward: f64,
    /// To the left of the heading, in mm.
    pub sideways: f64,
    /// Change of heading, counter-clockwise, in rad.
    pub turning: f64,
}

/// The motion model: per walking command, the mean and spread of its displacement per control
/// period, plus slips.
///
/// The defaults (PAPER-NOTES, *assumed*) are, per second: forward 150 mm/s; left/right forward
/// 120 mm/s with ±30°/s; left/right turn ±60°/s on the spot; stop 0 with a tiny spread (1 mm/s,
/// 0.01°/s). The spreads of the walking commands are 10 % of the forward speed, 10 mm/s
/// sideways, and 10 % of the turn rate but at least 5°/s; all scale linearly with the period
/// (at 100 ms: forward 15 ± 1.5 mm, sideways 0 ± 1 mm). Slips as in [`Slip::default`].
///
/// # Examples
/// ```
/// use std::time::Duration;
/// use sim::{MotionModel, WalkingCommand};
/// let model = MotionModel::for_period(Duration::from_millis(100));
/// assert_eq!(model.command(WalkingCommand::MoveForward).forward.mean, 15.0);
/// ```
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct MotionModel {
    /// The control period the displacements refer to, in nanoseconds; must equal the world's.
    pub control_period_ns: u64,
    /// What [`WalkingCommand::MoveForward`] does per period.
    pub move_forward: CommandMotion,
    /// What [`WalkingCommand::LeftForward`] does per period.
    pub left_forward: CommandMotion,
    /// What [`WalkingCommand::RightForward`] does per period.
    pub right_forward: CommandMotion,
    /// What [`WalkingCommand::LeftTurn`] does per period.
    pub left_turn: CommandMotion,
    /// What [`WalkingCommand::RightTurn`] does per period.
    pub right_turn: CommandMotion,
    /// What [`WalkingCommand::Stop`] does per period.
    pub stop: CommandMotion,
    /// The slips every command is subject to.
    pub slip: Slip,
}

impl Default for MotionModel {
    /// The default model for the default 100 ms control period.
    fn default() -> Self {
        Self::for_period(Duration::from_millis(100))
    }
}

/// The CSV header [`MotionModel::from_samples_csv`] expects.
const SAMPLE_HEADER: [&str; 5] = ["command", "duration_s", "dx_mm", "dy_mm", "dtheta_rad"];

impl MotionModel {
    /// The default model (see the type docs) for a control period of `period`; means and spreads
    /// scale linearly with the period.
    ///
    /// # Panics
    /// Panics if `period` does not fit in `u64` nanoseconds (over 584 years).
    #[must_use]
    pub fn for_period(period: Duration) -> Self {
        let s = period.as_secs_f64();
        let deg = std::f64::consts::PI / 180.0;
        let motion = |forward: f64, turn_deg: f64| CommandMotion {
            forward: AxisMotion::new(forward * s, 0.1 * forward * s),
            sideways: AxisMotion::new(0.0, 10.0 * s),
            turning: AxisMotion::new(
                turn_deg * deg * s,
                (0.1 * turn_deg.abs()).max(5.0) * deg * s,
            ),
        };
        let still = AxisMotion::new(0.0, 1.0 * s);
        Self {
            control_period_ns: u64::try_from(period.as_nanos()).expect("period fits in u64 ns"),
            move_forward: motion(150.0, 0.0),
            left_forward: motion(120.0, 30.0),
            right_forward: motion(120.0, -30.0),
            left_turn: motion(0.0, 60.0),
            right_turn: motion(0.0, -60.0),
            stop: CommandMotion {
                forward: still,
                sideways: still,
                turning: AxisMotion::new(0.0, 0.01 * deg * s),
            },
            slip: Slip::default(),
        }
    }

    /// What `command` does per period.
    #[must_use]
    pub fn command(&self, command: WalkingCommand) -> &CommandMotion {
        match command {
            WalkingCommand::MoveForward => &self.move_forward,
            WalkingCommand::LeftForward => &self.left_forward,
            WalkingCommand::RightForward => &self.right_forward,
            WalkingCommand::LeftTurn => &self.left_turn,
            WalkingCommand::RightTurn => &self.right_turn,
            WalkingCommand::Stop => &self.stop,
        }
    }

    /// What `command` does per period, for editing.
    pub fn command_mut(&mut self, command: WalkingCommand) -> &mut CommandMotion {
        match command {
            WalkingCommand::MoveForward => &mut self.move_forward,
            WalkingCommand::LeftForward => &mut self.left_forward,
            WalkingCommand::RightForward => &mut self.right_forward,
            WalkingCommand::LeftTurn => &mut self.left_turn,
            WalkingCommand::RightTurn => &mut self.right_turn,
            WalkingCommand::Stop => &mut self.stop,
        }
    }

    /// This model with every spread and the slip probability set to zero: each command then
    /// moves the body by exactly its means.
    #[must_use]
    pub fn noiseless(mut self) -> Self {
        for command in WalkingCommand::ALL {
            let m = self.command_mut(command);
            m.forward.std = 0.0;
            m.sideways.std = 0.0;
            m.turning.std = 0.0;
        }
        self.slip.probability = 0.0;
        self
    }

    /// Draws the displacement of one control period of `command` from `rng`.
    ///
    /// Always draws the same number of values (three normals and two uniforms), slip or not, so
    /// the random stream does not depend on the outcome.
    pub fn sample<R: Rng + ?Sized>(&self, command: WalkingCommand, rng: &mut R) -> Displacement {
        let m = self.command(command);
        let mut draw = |a: &AxisMotion| a.mean + a.std * rng.sample::<f64, _>(StandardNormal);
        let (forward, sideways, turning) = (draw(&m.forward), draw(&m.sideways), draw(&m.turning));
        let slip_draw: f64 = rng.random();
        let factor_draw: f64 = rng.random();
        let scale = if slip_draw < self.slip.probability {
            self.slip.min_factor + (self.slip.max_factor - self.slip.min_factor) * factor_draw
        } else {
            1.0
        };
        Displacement {
            forward: forward * scale,
            sideways: sideways * scale,
            turning: turning * scale,
        }
    }

    /// Builds a model from recorded motion samples, as the paper built its simulator.
    ///
    /// `text` is CSV with the header `command,duration_s,dx_mm,dy_mm,dtheta_rad` and one row per
    /// recorded walk: the command's snake_case name, how long it ran (s), and the body-frame
    /// displacement it produced (forward mm, left mm, counter-clockwise rad). Each row is scaled
    /// to one `control_period` (displacement × period / duration); the model's mean and spread
    /// per command and axis are the sample mean and the sample standard deviation (n − 1; 0 for a
    /// single row) of the scaled rows. Blank lines are skipped. The samples already carry the
    /// real slips in their spread, so the built model's slip probability is 0.
    ///
    /// # Errors
    /// [`SimError::EmptySamples`] if there is no sample row; [`SimError::BadSample`] naming the
    /// line and field of a malformed header or row (wrong field count, unknown command,
    /// non-numeric or non-finite value, duration not positive); [`SimError::MissingSamples`]
    /// for a walking command with no row; [`SimError::InvalidConfig`] for a zero period.
    ///
    /// # Panics
    /// Panics if `control_period` does not fit in `u64` nanoseconds.
    ///
    /// # Examples
    /// ```
    /// use std::time::Duration;
    /// use sim::{MotionModel, WalkingCommand};
    /// let csv = "command,duration_s,dx_mm,dy_mm,dtheta_rad\n\
    ///            move_forward,1.0,150,0,0\nmove_forward,1.0,170,0,0\n\
    ///            left_forward,1.0,120,0,0.5\nright_forward,1.0,120,0,-0.5\n\
    ///            left_turn,0.5,0,0,0.5\nright_turn,0.5,0,0,-0.5\nstop,1.0,0,0,0\n";
    /// let model = MotionModel::from_samples_csv(csv, Duration::from_millis(100)).unwrap();
    /// let forward = model.command(WalkingCommand::MoveForward).forward;
    /// assert!((forward.mean - 16.0).abs() < 1e-9);
    /// assert!((model.command(WalkingCommand::LeftTurn).turning.mean - 0.1).abs() < 1e-9);
    /// ```
    pub fn from_samples_csv(text: &str, control_period: Duration) -> Result<Self, SimError> {
        let period_ns = u64::try_from(control_period.as_nanos()).expect("period fits in u64 ns");
        if period_ns == 0 {
            return Err(SimError::InvalidConfig {
                field: "control_period".into(),
                reason: "must be positive".into(),
            });
        }
        let period_s = control_period.as_secs_f64();
        let mut rows: [Vec<[f64; 3]>; 6] = Default::default();
        let mut header_seen = false;
        for (i, raw) in text.lines().enumerate() {
            let line = i + 1;
            let raw = raw.trim();
            if raw.is_empty() {
                continue;
            }
            let fields: Vec<&str> = raw.split(',').map(str::trim).collect();
            if !header_seen {
                if fields != SAMPLE_HEADER {
                    return Err(SimError::BadSample {
                        line,
                        field: "header".into(),
                        reason: format!("expected `{}`, found `{raw}`", SAMPLE_HEADER.join(",")),
                    });
                }
                header_seen = true;
                continue;
            }
            let (command, motion) = sample_row(line, &fields, period_s)?;
            rows[command.index()].push(motion);
        }
        if rows.iter().all(Vec::is_empty) {
            return Err(SimError::EmptySamples);
        }
        let mut model = Self::for_period(control_period);
        model.slip.probability = 0.0;
        for command in WalkingCommand::ALL {
            let samples = &rows[command.index()];
            if samples.is_empty() {
                return Err(SimError::MissingSamples { command });
            }
            let axis = |k: usize| {
                let n = samples.len() as f64;
                let mean = samples.iter().map(|r| r[k]).sum::<f64>() / n;
                let std = if samples.len() > 1 {
                    (samples.iter().map(|r| (r[k] - mean).powi(2)).sum::<f64>() / (n - 1.0)).sqrt()
                } else {
                    0.0
                };
                AxisMotion::new(mean, std)
            };
            *model.command_mut(command) = CommandMotion {
                forward: axis(0),
                sideways: axis(1),
                turning: axis(2),
            };
        }
        Ok(model)
    }

    /// Checks every value; `prefix` is the field path of this model in its config.
    pub(crate) fn validate(&self, prefix: &str) -> Result<(), SimError> {
        let bad = |field: String, reason: &str| SimError::InvalidConfig {
            field,
            reason: reason.into(),
        };
        if self.control_period_ns == 0 {
            return Err(bad(
                format!("{prefix}.control_period_ns"),
                "must be positive",
            ));
        }
        for command in WalkingCommand::ALL {
            let m = self.command(command);
            for (axis, a) in [
                ("forward", m.forward),
                ("sideways", m.sideways),
                ("turning", m.turning),
            ] {
                let field = format!("{prefix}.{command}.{axis}");
                // Per-period motion far beyond any pitch would overflow the physics' f32.
                let limit = crate::world_config::MAX_QUANTITY;
                if !(a.mean.is_finite() && a.mean.abs() <= limit) {
                    return Err(bad(format!("{field}.mean"), "must be a number within ±1e6"));
                }
                if !(a.std.is_finite() && (0.0..=limit).contains(&a.std)) {
                    return Err(bad(format!("{field}.std"), "must be a number in [0, 1e6]"));
                }
            }
        }
        let s = &self.slip;
        if !(0.0..=1.0).contains(&s.probability) {
            return Err(bad(
                format!("{prefix}.slip.probability"),
                "must be in [0, 1]",
            ));
        }
        if !(s.min_factor.is_finite() && s.min_factor >= 0.0) {
            return Err(bad(
                format!("{prefix}.slip.min_factor"),
                "must be finite and not negative",
            ));
        }
        if !(s.max_factor.is_finite() && s.max_factor >= s.min_factor) {
            return Err(bad(
                format!("{prefix}.slip.max_factor"),
                "must be finite and at least min_factor",
            ));
        }
        Ok(())
    }
}

/// One sample row (the fields after the header, on line `line`): its walking command and its motion scaled to one
/// control period of `period_s` seconds (forward mm, left mm, counter-clockwise rad).
fn sample_row(
    line: usize,
    fields: &[&str],
    period_s: f64,
) -> Result<(WalkingCommand, [f64; 3]), SimError> {
    if fields.len() != SAMPLE_HEADER.len() {
        return Err(SimError::BadSample {
            line,
            field: "row".into(),
            reason: format!("expected 5 fields, found {}", fields.len()),
        });
    }
    let command: WalkingCommand = fields[0].parse().map_err(|_| SimError::BadSample {
        line,
        field: SAMPLE_HEADER[0].into(),
        reason: format!("`{}` is not a walking command", fields[0]),
    })?;
    let number = |k: usize| -> Result<f64, SimError> {
        let bad = |reason: String| SimError::BadSample {
            line,
            field: SAMPLE_HEADER[k].into(),
            reason,
        };
        let v: f64 = fields[k]
            .parse()
            .map_err(|_| bad(format!("`{}` is not a number", fields[k])))?;
        if v.is_finite() {
            Ok(v)
        } else {
            Err(bad(format!("`{}` is not finite", fields[k])))
        }
    };
    let duration = number(1)?;
    if duration <= 0.0 {
        return Err(SimError::BadSample {
            line,
            field: SAMPLE_HEADER[1].into(),
            reason: format!("duration must be positive, found {duration}"),
        });
    }
    let scale = period_s / duration;
    Ok((
        command,
        [number(2)? * scale, number(3)? * scale, number(4)? * scale],
    ))
}

#[cfg(test)]
mod tests;
