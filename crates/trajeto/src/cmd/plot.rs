//! `trajeto plot A.ref -o joints.svg|.png` (joint evolution),
//! `trajeto plot A.ref --spatial xy|xz|yz -o p.svg` (the TCP trace projected) and
//! `trajeto plot A.esp --spatial xz -o p.svg` (a spatial trace as it is). Points flagged
//! colliding are drawn red.

use std::io::Write;
use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use plotters::coord::Shift;
use plotters::prelude::*;
use trajeto_io::write_atomically;
use trajeto_plan::trajectory::{SpatialTrace, Trajectory};

use crate::Outcome;
use crate::args::RobotChoice;
use crate::error::{CliError, CliResult};
use crate::output::Out;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Projection {
    Xy,
    Xz,
    Yz,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    /// A joint trajectory (.ref), or a spatial trace (.esp) with --spatial.
    #[arg(value_name = "IN.ref|IN.esp")]
    input: PathBuf,
    /// Plot the TCP trace projected on this plane instead of the joints.
    #[arg(long, value_enum)]
    spatial: Option<Projection>,
    #[command(flatten)]
    robot: RobotChoice,
    /// Output image: .svg or .png.
    #[arg(short, long, value_name = "OUT.svg|OUT.png")]
    output: PathBuf,
}

const SIZE: (u32, u32) = (1200, 700);
const FONT: &[u8] = include_bytes!("../../assets/DejaVuSans.ttf");
const JOINT_COLOURS: [RGBColor; 6] = [
    RGBColor(31, 119, 180),
    RGBColor(255, 127, 14),
    RGBColor(44, 160, 44),
    RGBColor(148, 103, 189),
    RGBColor(140, 86, 75),
    RGBColor(23, 190, 207),
];

/// The image formats, from the output's extension.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
enum Format {
    Svg,
    Png,
}

/// What is drawn: the lines, their labels, and which points collide.
struct Figure {
    title: String,
    x_label: String,
    y_label: String,
    series: Vec<Series>,
    colliding: Vec<bool>,
    /// Same scale on both axes (a spatial trace keeps its shape).
    equal_axes: bool,
}

/// One polyline of the figure; runs of colliding points are drawn over it in red.
struct Series {
    label: String,
    colour: RGBColor,
    points: Vec<(f64, f64)>,
}

fn is_esp(path: &Path) -> bool {
    path.extension().is_some_and(|e| e.eq_ignore_ascii_case("esp"))
}

pub fn run(args: PlotArgs, out: &mut Out) -> CliResult<Outcome> {
    let format = match args.output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase).as_deref() {
        Some("svg") => Format::Svg,
        Some("png") => Format::Png,
        _ => return Err(CliError::usage(format!("{}: the image must end in .svg or .png", args.output.display()))),
    };
    let mut outputs = trajeto_io::Outputs::new();
    outputs.input("input", &args.input);
    outputs.claim("image", &args.output)?;
    let figure = match (args.spatial, is_esp(&args.input)) {
        (None, true) => return Err(CliError::usage("a spatial trace (.esp) is plotted with --spatial xy|xz|yz")),
        (None, false) => joints_figure(&Trajectory::read_ref(&args.input)?, &args.input)?,
        (Some(p), true) => spatial_figure(&SpatialTrace::read_esp(&args.input)?, p, &args.input)?,
        (Some(p), false) => {
            let source = std::sync::Arc::new(trajeto_io::Disk::unbounded());
            let t = Trajectory::read_ref_from(source.as_ref(), &args.input)?;
            let given = trajeto_app::Given {
                robot: args.robot.robot.as_deref(),
                tip: args.robot.tip.as_deref(),
                cell: None,
                needs_cell: false,
            };
            let project = trajeto_app::Project::for_trajectory(source, &t, &args.input, given)?;
            spatial_figure(&SpatialTrace::of(&t, project.robot()), p, &args.input)?
        }
    };
    let bytes = render(&figure, format)?;
    write_atomically(&args.output, |w| w.write_all(&bytes))?;
    writeln!(out, "{}", args.output.display())?;
    Ok(Outcome::Success)
}

fn joints_figure(t: &Trajectory, input: &Path) -> CliResult<Figure> {
    if t.is_empty() {
        return Err(CliError::message(format!("{}: no points to plot", input.display())));
    }
    let series = (0..6)
        .map(|j| Series {
            label: format!("R{}", j + 1),
            colour: JOINT_COLOURS[j],
            points: t.points_deg().iter().enumerate().map(|(i, q)| ((i + 1) as f64, q[j])).collect(),
        })
        .collect();
    Ok(Figure {
        title: format!("{} — joint evolution", input.display()),
        x_label: "point".into(),
        y_label: "angle (deg)".into(),
        series,
        colliding: t.colliding().to_vec(),
        equal_axes: false,
    })
}

fn spatial_figure(trace: &SpatialTrace, projection: Projection, input: &Path) -> CliResult<Figure> {
    if trace.is_empty() {
        return Err(CliError::message(format!("{}: no points to plot", input.display())));
    }
    let (a, b, names) = match projection {
        Projection::Xy => (0, 1, ("x", "y")),
        Projection::Xz => (0, 2, ("x", "z")),
        Projection::Yz => (1, 2, ("y", "z")),
    };
    let points = trace.points_mm().iter().map(|v| (v[a], v[b])).collect();
    Ok(Figure {
        title: format!("{} — spatial trace, {}-{} plane", input.display(), names.0, names.1),
        x_label: format!("{} (mm)", names.0),
        y_label: format!("{} (mm)", names.1),
        series: vec![Series { label: "TCP".into(), colour: JOINT_COLOURS[0], points }],
        colliding: trace.colliding().to_vec(),
        equal_axes: true,
    })
}

/// The figure as SVG text or PNG bytes.
fn render(figure: &Figure, format: Format) -> CliResult<Vec<u8>> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| CliError::message("the embedded font is unreadable"))?;
    match format {
        Format::Svg => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
                draw(&root, figure)?;
                root.present().map_err(|e| CliError::message(format!("drawing failed: {e}")))?;
            }
            Ok(svg.into_bytes())
        }
        Format::Png => {
            let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
                draw(&root, figure)?;
                root.present().map_err(|e| CliError::message(format!("drawing failed: {e}")))?;
            }
            let mut bytes = Vec::new();
            let mut encoder = png::Encoder::new(&mut bytes, SIZE.0, SIZE.1);
            encoder.set_color(png::ColorType::Rgb);
            encoder.set_depth(png::BitDepth::Eight);
            let mut writer = encoder.write_header().map_err(|e| CliError::message(format!("PNG: {e}")))?;
            writer.write_image_data(&rgb).map_err(|e| CliError::message(format!("PNG: {e}")))?;
            writer.finish().map_err(|e| CliError::message(format!("PNG: {e}")))?;
            Ok(bytes)
        }
    }
}

fn draw<B: DrawingBackend>(root: &DrawingArea<B, Shift>, figure: &Figure) -> CliResult<()> {
    let Figure { title, x_label, y_label, series, colliding, equal_axes } = figure;
    let err = |e: DrawingAreaErrorKind<B::ErrorType>| CliError::message(format!("drawing failed: {e}"));
    root.fill(&WHITE).map_err(err)?;
    // The plot on the left, the legend in its own column on the right, so it never covers a
    // curve.
    let (plot_area, legend_area) = root.split_horizontally(SIZE.0 - 110);
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = all
        .fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |(a, b, c, d), &(x, y)| {
            (a.min(x), b.max(x), c.min(y), d.max(y))
        });
    if *equal_axes {
        let half = 0.5 * (x1 - x0).max(y1 - y0).max(1.0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
    }
    let pad = |a: f64, b: f64| 0.05 * (b - a).max(1e-6);
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let mut chart = ChartBuilder::on(&plot_area)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(err)?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).label_style(("sans-serif", 14)).draw().map_err(err)?;
    for s in series {
        chart.draw_series(LineSeries::new(s.points.iter().copied(), s.colour.stroke_width(2))).map_err(err)?;
        // Red over every run of colliding points (and the step into it).
        let mut run: Vec<(f64, f64)> = Vec::new();
        for (i, p) in s.points.iter().enumerate() {
            if colliding.get(i).copied().unwrap_or(false) {
                if run.is_empty() && i > 0 {
                    run.push(s.points[i - 1]);
                }
                run.push(*p);
            } else if !run.is_empty() {
                chart.draw_series(LineSeries::new(std::mem::take(&mut run), RED.stroke_width(3))).map_err(err)?;
            }
        }
        if !run.is_empty() {
            chart.draw_series(LineSeries::new(run, RED.stroke_width(3))).map_err(err)?;
        }
    }
    let labels = series
        .iter()
        .map(|s| (s.label.as_str(), s.colour))
        .chain(colliding.iter().any(|&c| c).then_some(("colliding", RED)));
    for (row, (label, colour)) in labels.enumerate() {
        let y = 60 + 24 * row as i32;
        legend_area.draw(&PathElement::new(vec![(5, y), (30, y)], colour.stroke_width(3))).map_err(err)?;
        legend_area.draw(&Text::new(label.to_string(), (36, y - 8), ("sans-serif", 15))).map_err(err)?;
    }
    Ok(())
}
