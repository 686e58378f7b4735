//! `trajeto plot A.ref -o joints.svg|.png` (joint evolution) and
//! `trajeto plot A.ref --spatial xy|xz|yz -o p.svg` (the TCP trace projected). Points flagged
//! colliding are drawn red.

use std::path::{Path, PathBuf};

use clap::{Args, ValueEnum};
use miette::{IntoDiagnostic, Result, miette};
use plotters::coord::Shift;
use plotters::prelude::*;
use trajeto_kin::Robot;
use trajeto_plan::trajectory::{SpatialTrace, write_atomically};

use crate::Outcome;
use crate::cmd::trajectory::read;

#[derive(Debug, Clone, Copy, PartialEq, Eq, ValueEnum)]
enum Projection {
    Xy,
    Xz,
    Yz,
}

#[derive(Debug, Args)]
pub struct PlotArgs {
    input: PathBuf,
    /// Plot the TCP trace projected on a plane instead of the joints.
    #[arg(long, value_enum)]
    spatial: Option<Projection>,
    /// Robot for the spatial trace (a .ref file does not name it).
    #[arg(long, default_value = "manutec-r3")]
    robot: String,
    /// Output image: .svg or .png.
    #[arg(short, long)]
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

#[allow(clippy::print_stdout)]
pub fn run(args: PlotArgs) -> Result<Outcome> {
    let t = read(&args.input)?;
    if t.is_empty() {
        return Err(miette!("{}: no points to plot", args.input.display()));
    }
    let colliding = t.colliding().to_vec();
    let (title, x_label, y_label, series) = match args.spatial {
        None => {
            let series = (0..6)
                .map(|j| Series {
                    label: format!("R{}", j + 1),
                    colour: JOINT_COLOURS[j],
                    points: t.points_deg().iter().enumerate().map(|(i, q)| ((i + 1) as f64, q[j])).collect(),
                })
                .collect();
            ("joint evolution".to_string(), "point".to_string(), "angle (deg)".to_string(), series)
        }
        Some(p) => {
            let robot = Robot::load(&args.robot).into_diagnostic()?;
            let trace = SpatialTrace::of(&t, &robot);
            let (a, b, names) = match p {
                Projection::Xy => (0, 1, ("x", "y")),
                Projection::Xz => (0, 2, ("x", "z")),
                Projection::Yz => (1, 2, ("y", "z")),
            };
            let points = trace.points_mm().iter().map(|v| (v[a], v[b])).collect();
            let series = vec![Series { label: "TCP".into(), colour: JOINT_COLOURS[0], points }];
            (
                format!("spatial trace, {}-{} plane", names.0, names.1),
                format!("{} (mm)", names.0),
                format!("{} (mm)", names.1),
                series,
            )
        }
    };
    let figure = Figure {
        title: format!("{} — {title}", args.input.display()),
        x_label,
        y_label,
        series,
        colliding,
        equal_axes: args.spatial.is_some(),
    };
    render(&args.output, &figure)?;
    println!("{}", args.output.display());
    Ok(Outcome::Success)
}

fn render(output: &Path, figure: &Figure) -> Result<()> {
    plotters::style::register_font("sans-serif", FontStyle::Normal, FONT)
        .map_err(|_| miette!("embedded font is unreadable"))?;
    let extension = output.extension().and_then(|e| e.to_str()).map(str::to_ascii_lowercase);
    match extension.as_deref() {
        Some("svg") => {
            let mut svg = String::new();
            {
                let root = SVGBackend::with_string(&mut svg, SIZE).into_drawing_area();
                draw(&root, figure)?;
            }
            write_atomically(output, |w| w.write_all(svg.as_bytes())).map_err(|e| miette!("{}: {e}", output.display()))
        }
        Some("png") => {
            let mut rgb = vec![0u8; (SIZE.0 * SIZE.1 * 3) as usize];
            {
                let root = BitMapBackend::with_buffer(&mut rgb, SIZE).into_drawing_area();
                draw(&root, figure)?;
                root.present().map_err(|e| miette!("{}: {e}", output.display()))?;
            }
            write_atomically(output, |w| {
                use image::ImageEncoder;
                image::codecs::png::PngEncoder::new(w)
                    .write_image(&rgb, SIZE.0, SIZE.1, image::ColorType::Rgb8)
                    .map_err(std::io::Error::other)
            })
            .map_err(|e| miette!("{}: {e}", output.display()))
        }
        _ => Err(miette!("{}: the image must end in .svg or .png", output.display())),
    }
}

fn draw<B: DrawingBackend>(root: &DrawingArea<B, Shift>, figure: &Figure) -> Result<()> {
    let Figure { title, x_label, y_label, series, colliding, equal_axes } = figure;
    let err = |e: DrawingAreaErrorKind<B::ErrorType>| miette!("drawing failed: {e}");
    root.fill(&WHITE).map_err(err)?;
    let all = series.iter().flat_map(|s| s.points.iter());
    let (mut x0, mut x1, mut y0, mut y1) = all
        .fold((f64::MAX, f64::MIN, f64::MAX, f64::MIN), |(a, b, c, d), &(x, y)| {
            (a.min(x), b.max(x), c.min(y), d.max(y))
        });
    if *equal_axes {
        // Same scale on both axes so the trace keeps its shape.
        let half = 0.5 * (x1 - x0).max(y1 - y0).max(1.0);
        let (cx, cy) = (0.5 * (x0 + x1), 0.5 * (y0 + y1));
        (x0, x1, y0, y1) = (cx - half, cx + half, cy - half, cy + half);
    }
    let pad = |a: f64, b: f64| 0.05 * (b - a).max(1e-6);
    let (px, py) = (pad(x0, x1), pad(y0, y1));
    let mut chart = ChartBuilder::on(root)
        .caption(title, ("sans-serif", 22))
        .margin(15)
        .x_label_area_size(45)
        .y_label_area_size(65)
        .build_cartesian_2d((x0 - px)..(x1 + px), (y0 - py)..(y1 + py))
        .map_err(err)?;
    chart.configure_mesh().x_desc(x_label).y_desc(y_label).label_style(("sans-serif", 14)).draw().map_err(err)?;
    for s in series {
        let colour = s.colour;
        chart
            .draw_series(LineSeries::new(s.points.iter().copied(), colour.stroke_width(2)))
            .map_err(err)?
            .label(s.label.clone())
            .legend(move |(x, y)| PathElement::new(vec![(x, y), (x + 20, y)], colour.stroke_width(2)));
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
    chart
        .configure_series_labels()
        .background_style(WHITE.mix(0.8))
        .border_style(BLACK)
        .label_font(("sans-serif", 14))
        .draw()
        .map_err(err)?;
    Ok(())
}
