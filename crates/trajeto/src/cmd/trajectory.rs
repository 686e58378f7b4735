//! The trajectory file tools (Annex VIII.1): `interp`, `join`, `reduce`, `spatial`, `info`,
//! `edit`.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use miette::{IntoDiagnostic, Result, WrapErr, miette};
use trajeto_kin::Robot;
use trajeto_plan::interp::{Filter, InterpOptions, filter, interpolate};
use trajeto_plan::timing::JointLimits;
use trajeto_plan::trajectory::{self, Reduction, SpatialTrace, Trajectory, TrajectoryInfo};

use crate::Outcome;
use crate::format;

/// A `.ref` file, read with its name in any error.
pub fn read(path: &Path) -> Result<Trajectory> {
    Trajectory::read_ref(path).into_diagnostic()
}

/// Writes a trajectory under the output file's name (its stem becomes the header's name).
fn write(mut t: Trajectory, output: &Path) -> Result<()> {
    if let Some(stem) = output.file_stem() {
        t.header.name = Some(stem.to_string_lossy().into_owned());
    }
    t.write_ref(output).into_diagnostic()
}

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum FilterKind {
    None,
    Triangular,
    Rectangular,
}

#[derive(Debug, Args)]
pub struct InterpArgs {
    /// Via points (.ref).
    via: PathBuf,
    /// Speed setting V_it: 1 … 10 for 10 % … 100 %.
    #[arg(long, default_value_t = 10)]
    speed: u8,
    /// Step of the joint that moves most, per point, at speed 10, deg.
    #[arg(long, default_value_t = 10.0)]
    step_deg: f64,
    #[arg(long, value_enum, default_value_t = FilterKind::Triangular)]
    filter: FilterKind,
    /// Filter half-width a, in points.
    #[arg(long, default_value_t = 5)]
    window: usize,
    #[arg(short, long)]
    output: PathBuf,
}

#[allow(clippy::print_stdout)]
pub fn interp(args: InterpArgs) -> Result<Outcome> {
    let via = read(&args.via)?;
    let options = InterpOptions { speed: args.speed, full_speed_step_deg: args.step_deg };
    let window = match args.filter {
        FilterKind::None => Filter::None,
        FilterKind::Triangular => Filter::Triangular { a: args.window },
        FilterKind::Rectangular => Filter::Rectangular { a: args.window },
    };
    let at = |e| miette!("{}: {e}", args.via.display());
    let points = filter(&interpolate(via.points_deg(), &options).map_err(at)?, window).map_err(at)?;
    let count = points.len();
    let mut header = via.header.clone();
    header.previous = via.header.name.clone();
    write(Trajectory::new(header, points), &args.output)?;
    println!("{} via points -> {count} points: {}", via.len(), args.output.display());
    Ok(Outcome::Success)
}

#[derive(Debug, Args)]
pub struct JoinArgs {
    /// Trajectories to concatenate, in order.
    #[arg(required = true, num_args = 1..)]
    parts: Vec<PathBuf>,
    #[arg(short, long)]
    output: PathBuf,
}

#[allow(clippy::print_stdout)]
pub fn join(args: JoinArgs) -> Result<Outcome> {
    let parts: Vec<Trajectory> = args.parts.iter().map(|p| read(p)).collect::<Result<_>>()?;
    let joined = trajectory::join(&parts.iter().collect::<Vec<_>>()).into_diagnostic()?;
    let count = joined.len();
    write(joined, &args.output)?;
    println!("{} files -> {count} points: {}", parts.len(), args.output.display());
    Ok(Outcome::Success)
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("how").required(true).args(["keep", "every", "range"])))]
pub struct ReduceArgs {
    input: PathBuf,
    /// Keep N points evenly spaced, the first and last among them.
    #[arg(long)]
    keep: Option<usize>,
    /// Keep every K-th point and the last.
    #[arg(long)]
    every: Option<usize>,
    /// Keep only points FIRST..LAST (1-based, inclusive), e.g. one segment of a plan report.
    #[arg(long, value_parser = parse_range)]
    range: Option<(usize, usize)>,
    /// Output; `<input>sm.ref` beside the input by default, as the thesis names it.
    #[arg(short, long)]
    output: Option<PathBuf>,
}

fn parse_range(s: &str) -> Result<(usize, usize), String> {
    let (a, b) = s.split_once("..").ok_or("expected FIRST..LAST")?;
    let first: usize = a.trim().parse().map_err(|_| format!("`{a}` is not a point number"))?;
    let last: usize = b.trim().parse().map_err(|_| format!("`{b}` is not a point number"))?;
    if first == 0 || last < first {
        return Err("points count from 1 and FIRST must not exceed LAST".into());
    }
    Ok((first, last))
}

#[allow(clippy::print_stdout)]
pub fn reduce(args: ReduceArgs) -> Result<Outcome> {
    let input = read(&args.input)?;
    let reduced = match (args.keep, args.every, args.range) {
        (Some(n), _, _) => trajectory::reduce(&input, Reduction::Keep(n)).into_diagnostic()?,
        (_, Some(k), _) => trajectory::reduce(&input, Reduction::Every(k)).into_diagnostic()?,
        (_, _, Some((first, last))) => {
            if last > input.len() {
                return Err(miette!(
                    "{}: point {last} does not exist: the trajectory has {} points",
                    args.input.display(),
                    input.len()
                ));
            }
            let points = input.points_deg()[first - 1..last].to_vec();
            let colliding = input.colliding()[first - 1..last].to_vec();
            Trajectory::with_colliding(input.header.clone(), points, colliding)
                .ok_or_else(|| miette!("internal: points and flags differ in length"))?
        }
        _ => return Err(miette!("give one of --keep N, --every K or --range FIRST..LAST")),
    };
    let output = args.output.unwrap_or_else(|| trajectory::simula_path(&args.input));
    let count = reduced.len();
    write(reduced, &output)?;
    println!("{} points -> {count} points: {}", input.len(), output.display());
    Ok(Outcome::Success)
}

#[derive(Debug, Args)]
pub struct SpatialArgs {
    input: PathBuf,
    /// Robot the trajectory is for (a .ref file does not name it).
    #[arg(long, default_value = "manutec-r3")]
    robot: String,
    #[arg(short, long)]
    output: PathBuf,
}

#[allow(clippy::print_stdout)]
pub fn spatial(args: SpatialArgs) -> Result<Outcome> {
    let robot = Robot::load(&args.robot).into_diagnostic()?;
    let t = read(&args.input)?;
    SpatialTrace::of(&t, &robot).write_esp(&args.output).into_diagnostic()?;
    println!("{} points: {}", t.len(), args.output.display());
    Ok(Outcome::Success)
}

#[derive(Debug, Args)]
pub struct InfoArgs {
    input: PathBuf,
    /// Robot whose joint speeds time the trajectory.
    #[arg(long, default_value = "manutec-r3")]
    robot: String,
    #[arg(long)]
    json: bool,
}

#[allow(clippy::print_stdout)]
pub fn info(args: InfoArgs) -> Result<Outcome> {
    let robot = Robot::load(&args.robot).into_diagnostic()?;
    let t = read(&args.input)?;
    let limits = JointLimits::of(&robot).into_diagnostic()?;
    let info =
        TrajectoryInfo::of(&t, Some(&limits)).into_diagnostic().wrap_err_with(|| args.input.display().to_string())?;
    if args.json {
        println!("{}", serde_json::to_string(&info).into_diagnostic()?);
        return Ok(Outcome::Success);
    }
    let h = &info.header;
    let show = |v: &Option<String>| v.clone().unwrap_or_else(|| "-".into());
    println!(
        "name        {}{}",
        show(&h.name),
        if h.incomplete { "  (INCOMPLETE: planning stopped early)" } else { "" }
    );
    println!("previous    {}", show(&h.previous));
    println!(
        "correction  {}   module {}   panel {}",
        show(&h.positioning_correction),
        show(&h.actuation_module),
        show(&h.panel)
    );
    println!("obstacles   {}   tool {}   mobile base {}", show(&h.obstacles), show(&h.tool), show(&h.mobile_base));
    println!("points      {} ({} flagged colliding)", info.points, info.colliding_points);
    if let Some(d) = info.duration_s {
        println!("duration    {d:.3} s for {} (synchronised trapezoidal timing)", robot.name);
    }
    for (j, r) in info.ranges.iter().enumerate() {
        println!("joint {}     {:>10.4} … {:>10.4} °", j + 1, r.min_deg, r.max_deg);
    }
    Ok(Outcome::Success)
}

#[derive(Debug, Args)]
#[command(group(clap::ArgGroup::new("what").required(true).args(["delete", "insert_after"])))]
pub struct EditArgs {
    input: PathBuf,
    /// Delete point I (1-based).
    #[arg(long, value_name = "I")]
    delete: Option<usize>,
    /// Insert, after point I, the joints that follow (deg): `--insert-after I q1 … q6`.
    #[arg(long, value_name = "I")]
    insert_after: Option<usize>,
    /// The joints to insert.
    #[arg(allow_negative_numbers = true, requires = "insert_after")]
    q_deg: Vec<f64>,
    #[arg(short, long)]
    output: PathBuf,
}

#[allow(clippy::print_stdout)]
pub fn edit(args: EditArgs) -> Result<Outcome> {
    let input = read(&args.input)?;
    let edited = match (args.delete, args.insert_after) {
        (Some(i), _) => trajectory::delete_point(&input, i).into_diagnostic()?,
        (_, Some(i)) => {
            let q: [f64; 6] = args
                .q_deg
                .as_slice()
                .try_into()
                .map_err(|_| miette!("--insert-after needs 6 joint values, got {}", args.q_deg.len()))?;
            trajectory::insert_after(&input, i, q).into_diagnostic()?
        }
        _ => return Err(miette!("give --delete I or --insert-after I q1 … q6")),
    };
    let count = edited.len();
    write(edited, &args.output)?;
    println!("{} points -> {count} points: {}", input.len(), args.output.display());
    if let Some(i) = args.insert_after {
        println!("inserted after point {i}: {}", format::joints_line(&args.q_deg));
    }
    Ok(Outcome::Success)
}
