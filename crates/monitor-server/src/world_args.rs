//! The binary's flags that shape the simulated world (the embedded server of the robot client takes a `WorldConfig`).

use std::path::{Path, PathBuf};
use std::time::Duration;

use sim::{MotionModel, RobotsConfig, WorldConfig};

/// Flags for the hosted world: robot count, noise, motion model; each overrides the defaults or a config file.
#[derive(Debug, Clone, Default, clap::Args)]
pub(crate) struct WorldArgs {
    /// A whole world configuration (JSON, the `sim::WorldConfig` shape) to start from instead of the defaults.
    #[arg(long, value_name = "FILE")]
    world_config: Option<PathBuf>,
    /// How many robot bodies the world holds (each robot client owns one).
    #[arg(long, value_name = "N")]
    robots: Option<usize>,
    /// Sets every noise, slip and missed-detection probability to zero (applied before the flags below).
    #[arg(long)]
    noiseless: bool,
    /// Standard deviation of the overhead camera's position readings, in mm (default 10).
    #[arg(long, value_name = "MM")]
    monitor_noise_mm: Option<f64>,
    /// Standard deviation of the overhead camera's heading readings, in degrees (default 2).
    #[arg(long, value_name = "DEG")]
    monitor_heading_noise_deg: Option<f64>,
    /// Probability per frame per object that the overhead camera misses it (tracking failure; default 0.02).
    #[arg(long, value_name = "P")]
    miss_probability: Option<f64>,
    /// Probability per control period that a robot's own camera misses a ball in view (default 0.05).
    #[arg(long, value_name = "P")]
    ball_miss_probability: Option<f64>,
    /// Probability per control period that the walking robot slips (default 0.02).
    #[arg(long, value_name = "P")]
    slip_probability: Option<f64>,
    /// A motion model file (JSON, the `sim::MotionModel` shape).
    #[arg(long, value_name = "FILE", conflicts_with = "motion_samples")]
    motion_model: Option<PathBuf>,
    /// Recorded samples of real robot motion (CSV: command,duration_s,dx_mm,dy_mm,dtheta_rad) to build the
    /// motion model from, as the paper built its simulator.
    #[arg(long, value_name = "FILE")]
    motion_samples: Option<PathBuf>,
}

impl WorldArgs {
    /// Builds the world configuration these flags describe (reading the files they name), and validates it.
    ///
    /// # Errors
    ///
    /// A file cannot be read or parsed, or the resulting configuration is invalid; the message names which.
    pub(crate) fn world_config(&self) -> anyhow::Result<WorldConfig> {
        use anyhow::Context as _;
        let mut config = match &self.world_config {
            Some(path) => {
                let text = read_bounded(path, "a world file")?;
                serde_json::from_str(&text).with_context(|| {
                    format!("parsing the world configuration {}", path.display())
                })?
            }
            None => WorldConfig::default(),
        };
        if let Some(count) = self.robots {
            config.robots = RobotsConfig {
                ..RobotsConfig::in_a_row(count)
            };
        }
        if let Some(path) = &self.motion_model {
            let text = read_bounded(path, "a motion model")?;
            config.motion = serde_json::from_str::<MotionModel>(&text)
                .with_context(|| format!("parsing the motion model {}", path.display()))?;
        }
        if let Some(path) = &self.motion_samples {
            let text = read_bounded(path, "a motion samples file")?;
            let period = Duration::from_nanos(config.timing.control_period_ns);
            config.motion = MotionModel::from_samples_csv(&text, period)
                .with_context(|| format!("building the motion model from {}", path.display()))?;
        }
        if self.noiseless {
            config = config.without_noise();
        }
        if let Some(mm) = self.monitor_noise_mm {
            config.camera.position_std_mm = mm;
        }
        if let Some(degrees) = self.monitor_heading_noise_deg {
            config.camera.heading_std = degrees.to_radians();
        }
        if let Some(p) = self.miss_probability {
            config.camera.miss_probability = p;
        }
        if let Some(p) = self.ball_miss_probability {
            config.onboard.ball_miss_probability = p;
        }
        if let Some(p) = self.slip_probability {
            config.motion.slip.probability = p;
        }
        config.validate().context("invalid world configuration")?;
        Ok(config)
    }
}

/// The most bytes [`read_bounded`] reads: 64 MiB, far above any world, motion model or samples file (a few
/// kilobytes) and far below what would exhaust a machine.
const MAX_FILE_BYTES: u64 = 64 << 20;

/// Reads the UTF-8 text of the file at `path`, `what` it is said as in the error (`"a world file"`), reading at most
/// [`MAX_FILE_BYTES`]: a device such as `/dev/zero` or a pipe that never ends is refused with the bound instead of
/// read until memory runs out, and a larger regular file before it is read. The robot client's own is
/// `robot_client::read_bounded`, which does the same: the server must not depend on the robot's crate, and no crate
/// both use does IO.
///
/// # Errors
///
/// The file cannot be opened or read, is not UTF-8, or holds more than [`MAX_FILE_BYTES`]; the message names it.
fn read_bounded(path: &Path, what: &str) -> anyhow::Result<String> {
    use anyhow::Context as _;
    use std::io::Read as _;
    let too_large = || {
        anyhow::anyhow!(
            "{} is larger than {} MiB, the most {what} takes",
            path.display(),
            MAX_FILE_BYTES >> 20
        )
    };
    let file = std::fs::File::open(path).with_context(|| format!("reading {}", path.display()))?;
    let metadata = file
        .metadata()
        .with_context(|| format!("reading {}", path.display()))?;
    if metadata.is_file() && metadata.len() > MAX_FILE_BYTES {
        return Err(too_large());
    }
    let mut bytes = Vec::new();
    // One byte past the bound tells a file of exactly the bound from a longer one.
    file.take(MAX_FILE_BYTES + 1)
        .read_to_end(&mut bytes)
        .with_context(|| format!("reading {}", path.display()))?;
    if bytes.len() as u64 > MAX_FILE_BYTES {
        return Err(too_large());
    }
    String::from_utf8(bytes).with_context(|| format!("{} is not UTF-8 text", path.display()))
}
