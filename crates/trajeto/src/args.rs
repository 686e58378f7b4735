//! Arguments several commands share, parsed and checked in one place: clap refuses a bad
//! value with the valid ones listed, and exits 2.

use std::path::{Path, PathBuf};
use std::sync::Arc;

use clap::Args;
use clap::builder::{PossibleValuesParser, TypedValueParser};
use trajeto_app::{AppError, Given, Project};
use trajeto_io::Disk;
use trajeto_kin::{KinError, Robot};
use trajeto_plan::DEFAULT_SAFETY_MM;
use trajeto_plan::check::MAX_SAFETY_MM;
use trajeto_plan::trajectory::Trajectory;
use trajeto_scene::{CollisionTest, Engine, View};

use crate::error::{CliError, CliResult};

/// How the control loop's thread is scheduled (ros2_control's `thread_priority`,
/// `lock_memory`, `cpu_affinity`). A request the system refuses stops the command with the
/// reason and how to allow it; nothing falls back to normal priority unasked.
#[derive(Debug, Clone, Args)]
pub struct RealtimeArgs {
    /// Run the control loop under SCHED_FIFO at this priority (1 … 99); 0 keeps normal
    /// scheduling. Needs `ulimit -r` at least N, or CAP_SYS_NICE.
    #[arg(long, value_name = "N", value_parser = clap::value_parser!(u8).range(0..=i64::from(trajeto_control::MAX_RT_PRIORITY)))]
    pub rt_priority: Option<u8>,
    /// Lock the process's memory (mlockall), so that no cycle waits for a page. Needs a
    /// locked-memory limit (`ulimit -l`) large enough, or CAP_IPC_LOCK.
    #[arg(long)]
    pub lock_memory: bool,
    /// Pin the control loop to this CPU (0, 1, …).
    #[arg(long, value_name = "K")]
    pub cpu: Option<usize>,
    /// End each control period with a busy wait of this long, µs (at most the period): a
    /// steadier period on a kernel without full preemption, for the CPU it takes. Default
    /// with `--rt-priority` N > 0: 2000; without: 0.
    #[arg(long, value_name = "US", value_parser = clap::value_parser!(u64).range(0..=1_000_000))]
    pub spin_us: Option<u64>,
}

/// The busy wait `--rt-priority` comes with: at 100 Hz beside a build it took the period's
/// p99 deviation from 0.9 ms to 71 µs (BENCHMARKS.md, "CMK under load").
const RT_SPIN_US: u64 = 2000;

impl RealtimeArgs {
    pub fn realtime(&self) -> trajeto_control::Realtime {
        trajeto_control::Realtime { priority: self.rt_priority, lock_memory: self.lock_memory, cpu: self.cpu }
    }

    /// The busy wait at the end of each period of a loop at `rate_hz`, µs.
    pub fn spin_us(&self, rate_hz: f64) -> u64 {
        let asked = self.spin_us.unwrap_or(match self.rt_priority {
            Some(p) if p > 0 => RT_SPIN_US,
            _ => 0,
        });
        asked.min((1e6 / rate_hz.max(1.0)) as u64)
    }
}

/// The collision engine and safety margin.
#[derive(Debug, Clone, Args)]
pub struct Margin {
    /// Safety margin added to every collision test, mm (the thesis's "variável de
    /// segurança"; its Trajeto used 0.05).
    #[arg(long, value_name = "MM", default_value_t = DEFAULT_SAFETY_MM, value_parser = safety)]
    pub safety: f64,
    /// Collision engine: the thesis's spherical envelopes (fast, conservative) or exact
    /// geometry (the true distance).
    #[arg(long, default_value = "thesis", value_parser = engine())]
    pub engine: Engine,
}

/// The collision tests to run, with the margin.
#[derive(Debug, Clone, Args)]
pub struct Tests {
    /// Comma-separated collision tests (Annex VIII.2.4).
    #[arg(long, value_delimiter = ',', default_value = "all", value_parser = test())]
    pub tests: Vec<CollisionTest>,
    #[command(flatten)]
    pub margin: Margin,
}

/// The robot a command works with.
#[derive(Debug, Clone, Args)]
pub struct RobotArg {
    /// Robot: a built-in name (manutec-r3, kraft), a description file (.toml) or a URDF (.urdf).
    #[arg(long, value_name = "NAME|FILE")]
    pub robot: String,
    /// A URDF's last link, instead of the leaf reached through the most movable joints
    /// (`tool0` on a tie).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
}

impl RobotArg {
    pub fn load(&self) -> Result<Robot, KinError> {
        Robot::load_with_tip(&Disk::unbounded(), &self.robot, self.tip.as_deref())
    }
}

/// The robot, where a file may not name it.
#[derive(Debug, Clone, Args)]
pub struct RobotChoice {
    /// Robot: a built-in name (manutec-r3, kraft), a description file or a URDF. Needed only
    /// where the trajectory names none (its header names its cell or robot when trajeto
    /// planned it).
    #[arg(long, value_name = "NAME|FILE")]
    pub robot: Option<String>,
    /// A URDF's last link, instead of the leaf reached through the most movable joints
    /// (`tool0` on a tie).
    #[arg(long, value_name = "LINK")]
    pub tip: Option<String>,
}

impl RobotChoice {
    /// Reads the trajectory at `path` and the project its header names: the cell it names
    /// (or `cell`, read only when `needs_cell`), with this robot where it names none. A
    /// trajectory that names no robot, opened without `--robot`, is a usage error.
    pub fn open(&self, path: &Path, cell: Option<&Path>, needs_cell: bool) -> CliResult<(Trajectory, Project)> {
        let source = Arc::new(Disk::unbounded());
        let trajectory = Trajectory::read_ref_from(source.as_ref(), path)?;
        let given = Given { robot: self.robot.as_deref(), tip: self.tip.as_deref(), cell, needs_cell };
        match Project::for_trajectory(source, &trajectory, path, given) {
            Ok(project) => Ok((trajectory, project)),
            Err(e @ AppError::NoRobot { .. }) => Err(CliError::usage(format!("{e} with --robot NAME|FILE"))),
            // The way on: another cell, or the robot alone when the cell's objects are not needed.
            Err(e @ AppError::HeaderCell { .. }) if cell.is_none() => {
                let instead =
                    if needs_cell { "the cell with --cell CELL.toml" } else { "the robot with --robot NAME|FILE" };
                Err(CliError::message(format!("{}; give {instead}", CliError::from(e).text())))
            }
            Err(e) => Err(e.into()),
        }
    }
}

/// A trajectory to read.
#[derive(Debug, Clone, Args)]
pub struct TrajectoryInput {
    /// The joint trajectory (.ref).
    #[arg(value_name = "TRAJECTORY.ref")]
    pub trajectory: PathBuf,
}

fn safety(text: &str) -> Result<f64, String> {
    let value: f64 = text.parse().map_err(|_| format!("`{text}` is not a number"))?;
    if (0.0..=MAX_SAFETY_MM).contains(&value) {
        Ok(value)
    } else {
        Err(format!("the margin is from 0 to {MAX_SAFETY_MM} mm"))
    }
}

fn engine() -> impl TypedValueParser<Value = Engine> {
    PossibleValuesParser::new(["thesis", "exact"]).try_map(|name| name.parse::<Engine>())
}

fn test() -> impl TypedValueParser<Value = CollisionTest> {
    PossibleValuesParser::new(CollisionTest::EVERY.map(CollisionTest::name))
        .try_map(|name| name.parse::<CollisionTest>())
}

/// A drawing's view: plan, face, left or iso (isometric).
pub fn view() -> impl TypedValueParser<Value = View> {
    PossibleValuesParser::new(["plan", "face", "left", "iso", "isometric"])
        .try_map(|name| if name == "iso" { Ok(View::Isometric) } else { name.parse::<View>() })
}
