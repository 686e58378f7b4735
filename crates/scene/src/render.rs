//! Orthographic drawings of a cell, an object or a robot as SVG (Obstáculo's and Simula's
//! views, Annexes VII–VIII), side by side in one picture.
//!
//! The world is right-handed with z up. The views (`forward` is the looking direction;
//! screen axes are given as world directions):
//! - plan: looking down −z; screen right +x, screen up +y;
//! - face: looking along +x; screen right −y, screen up +z;
//! - left: looking along −y; screen right −x, screen up +z;
//! - isometric: looking along (−1, 1, −1)/√3, from the +x, −y, +z side; screen right
//!   (1, 1, 0)/√2, screen up (−1, 1, 2)/√6.
//!
//! Solids are drawn as outlines: a box by its twelve edges, a cylinder by its two end circles
//! and the two lines of its silhouette, a sphere by its outline circle. A robot is drawn by
//! its body parts and by its points of interest joined in order.

use std::fmt::Write as _;
use std::str::FromStr;

use nalgebra::Vector3;
use trajeto_kin::{JointVector, Pose, Robot};

use crate::{Cell, Object, Role, SceneError, Shape};

/// One of the views of a drawing.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash)]
pub enum View {
    Plan,
    Face,
    Left,
    Isometric,
}

impl View {
    /// The thesis's three views and the isometric one.
    pub const ALL: [View; 4] = [View::Plan, View::Face, View::Left, View::Isometric];

    pub fn name(self) -> &'static str {
        match self {
            View::Plan => "plan",
            View::Face => "face",
            View::Left => "left",
            View::Isometric => "isometric",
        }
    }

    /// Looking direction, screen right and screen up, as world unit vectors.
    fn axes(self) -> [Vector3<f64>; 3] {
        let (s2, s3, s6) = (2f64.sqrt(), 3f64.sqrt(), 6f64.sqrt());
        match self {
            View::Plan => [-Vector3::z(), Vector3::x(), Vector3::y()],
            View::Face => [Vector3::x(), -Vector3::y(), Vector3::z()],
            View::Left => [-Vector3::y(), -Vector3::x(), Vector3::z()],
            View::Isometric => [
                Vector3::new(-1.0, 1.0, -1.0) / s3,
                Vector3::new(1.0, 1.0, 0.0) / s2,
                Vector3::new(-1.0, 1.0, 2.0) / s6,
            ],
        }
    }
}

impl FromStr for View {
    type Err = SceneError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        Self::ALL
            .into_iter()
            .find(|v| v.name().eq_ignore_ascii_case(s.trim()))
            .ok_or_else(|| SceneError::UnknownView { name: s.to_string(), valid: Self::ALL.map(View::name).join(", ") })
    }
}

/// Sizes of a drawing.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct RenderOptions {
    /// Width and height of each view, px. Default 400.
    pub view_size_px: f64,
    /// Blank border inside each view, px. Default 20.
    pub margin_px: f64,
    /// Line width, px. Default 1.
    pub stroke_px: f64,
}

impl Default for RenderOptions {
    fn default() -> Self {
        Self { view_size_px: 400.0, margin_px: 20.0, stroke_px: 1.0 }
    }
}

impl RenderOptions {
    /// A view from 10 to 10 000 px, a margin under half of it, a positive line width.
    pub fn validate(&self) -> Result<(), SceneError> {
        let bad = |option, range| Err(SceneError::BadRenderOption { option, range });
        if !(10.0..=10_000.0).contains(&self.view_size_px) {
            return bad("view size", "from 10 to 10000 px");
        }
        if !(0.0..self.view_size_px / 2.0).contains(&self.margin_px) {
            return bad("margin", "from 0 to under half the view size");
        }
        if !(self.stroke_px > 0.0 && self.stroke_px <= 100.0) {
            return bad("line width", "above 0 and at most 100 px");
        }
        Ok(())
    }
}

/// What a drawing holds: solids placed in the world and polylines.
#[derive(Debug, Clone, Default, PartialEq)]
pub struct Drawing {
    items: Vec<Item>,
}

#[derive(Debug, Clone, PartialEq)]
enum Item {
    Solid { shape: Shape, pose: Pose, colour: &'static str },
    Polyline { points: Vec<Vector3<f64>>, colour: &'static str },
}

/// A line to draw, in the world: a polyline or a circle facing the viewer.
enum Stroke {
    Line(Vec<Vector3<f64>>),
    Circle(Vector3<f64>, f64),
}

const ROBOT_COLOUR: &str = "#e6550d";
const POINTS_COLOUR: &str = "#000000";
const CIRCLE_SEGMENTS: usize = 36;

fn role_colour(role: Option<Role>) -> &'static str {
    match role {
        Some(Role::Panel) => "#1f77b4",
        Some(Role::Module) => "#2ca02c",
        Some(Role::Obstacle) => "#636363",
        Some(Role::Tool) => "#d62728",
        Some(Role::MobileBase) => "#8c564b",
        None => "#3182bd",
    }
}

impl Drawing {
    pub fn new() -> Self {
        Self::default()
    }

    /// A cell's objects, and the robot with its tool when `robot_at` is given.
    pub fn of_cell(cell: &Cell, robot_at: Option<(&Robot, &JointVector)>) -> Self {
        let mut drawing = Self::new();
        for o in cell.objects.iter().filter(|o| o.role != Role::Tool) {
            drawing.add_object(&o.object, &o.mount, Some(o.role));
        }
        if let Some((robot, q)) = robot_at {
            drawing.add_robot(robot, q);
            if let Some(tool) = cell.tool() {
                drawing.add_object(&tool.object, &robot.flange_pose(q).compose(&tool.mount), Some(Role::Tool));
            }
        }
        drawing
    }

    /// Every primitive of `object`, its frame at `mount`.
    pub fn add_object(&mut self, object: &Object, mount: &Pose, role: Option<Role>) {
        let colour = role_colour(role);
        self.items.extend(object.parts(mount).into_iter().map(|p| Item::Solid {
            shape: p.shape,
            pose: p.pose,
            colour,
        }));
    }

    /// The robot's body parts and its points of interest joined in order (when its
    /// description gives any), at `q`.
    pub fn add_robot(&mut self, robot: &Robot, q: &JointVector) {
        let frames = robot.link_frames(q);
        for part in robot.body() {
            let pose = frames[part.frame.min(frames.len() - 1)].compose(&part.pose);
            self.items.push(Item::Solid { shape: part.shape.into(), pose, colour: ROBOT_COLOUR });
        }
        if !robot.points().is_empty() {
            self.items.push(Item::Polyline { points: robot.points_of_interest(q), colour: POINTS_COLOUR });
        }
    }

    /// The views side by side, as an SVG document.
    pub fn to_svg(&self, views: &[View], options: &RenderOptions) -> Result<String, SceneError> {
        options.validate()?;
        let size = options.view_size_px;
        let mut svg = String::new();
        let width = size * views.len().max(1) as f64;
        let _ = writeln!(
            svg,
            r#"<svg xmlns="http://www.w3.org/2000/svg" width="{width}" height="{size}" viewBox="0 0 {width} {size}">"#
        );
        let _ = writeln!(svg, r#"<rect width="{width}" height="{size}" fill="white"/>"#);
        for (i, view) in views.iter().enumerate() {
            self.write_view(&mut svg, *view, size * i as f64, options);
        }
        svg.push_str("</svg>\n");
        Ok(svg)
    }

    fn write_view(&self, svg: &mut String, view: View, x0: f64, options: &RenderOptions) {
        let [forward, right, up] = view.axes();
        let strokes: Vec<(Stroke, &'static str)> = self.items.iter().flat_map(|item| item.strokes(&forward)).collect();
        let project = |p: &Vector3<f64>| (p.dot(&right), p.dot(&up));
        let (mut lo, mut hi) = ((f64::INFINITY, f64::INFINITY), (f64::NEG_INFINITY, f64::NEG_INFINITY));
        let mut grow = |(a, b): (f64, f64), r: f64| {
            lo = (lo.0.min(a - r), lo.1.min(b - r));
            hi = (hi.0.max(a + r), hi.1.max(b + r));
        };
        for (stroke, _) in &strokes {
            match stroke {
                Stroke::Line(points) => points.iter().for_each(|p| grow(project(p), 0.0)),
                Stroke::Circle(c, r) => grow(project(c), *r),
            }
        }
        let (size, margin) = (options.view_size_px, options.margin_px);
        let span = (hi.0 - lo.0).max(hi.1 - lo.1);
        let scale = if span.is_finite() && span > 0.0 { (size - 2.0 * margin) / span } else { 1.0 };
        let (mid_a, mid_b) = if span.is_finite() { ((lo.0 + hi.0) / 2.0, (lo.1 + hi.1) / 2.0) } else { (0.0, 0.0) };
        let to_screen = |p: &Vector3<f64>| {
            let (a, b) = project(p);
            (x0 + size / 2.0 + (a - mid_a) * scale, size / 2.0 - (b - mid_b) * scale)
        };
        let _ = writeln!(svg, r#"<g class="view" data-view="{}">"#, view.name());
        let _ = writeln!(
            svg,
            r##"<rect x="{x0}" y="0" width="{size}" height="{size}" fill="none" stroke="#bdbdbd"/><text x="{:.1}" y="14" font-family="sans-serif" font-size="12">{}</text>"##,
            x0 + 4.0,
            view.name()
        );
        for (stroke, colour) in &strokes {
            match stroke {
                Stroke::Line(points) => {
                    let d: Vec<String> = points
                        .iter()
                        .enumerate()
                        .map(|(i, p)| {
                            let (x, y) = to_screen(p);
                            format!("{}{x:.2},{y:.2}", if i == 0 { 'M' } else { 'L' })
                        })
                        .collect();
                    let _ = writeln!(
                        svg,
                        r#"<path d="{}" fill="none" stroke="{colour}" stroke-width="{}"/>"#,
                        d.join(" "),
                        options.stroke_px
                    );
                }
                Stroke::Circle(c, r) => {
                    let (x, y) = to_screen(c);
                    let _ = writeln!(
                        svg,
                        r#"<circle cx="{x:.2}" cy="{y:.2}" r="{:.2}" fill="none" stroke="{colour}" stroke-width="{}"/>"#,
                        r * scale,
                        options.stroke_px
                    );
                }
            }
        }
        svg.push_str("</g>\n");
    }
}

impl Item {
    /// The item's outline for a viewer looking along `forward`.
    fn strokes(&self, forward: &Vector3<f64>) -> Vec<(Stroke, &'static str)> {
        match self {
            Item::Polyline { points, colour } => vec![(Stroke::Line(points.clone()), *colour)],
            Item::Solid { shape, pose, colour } => {
                solid_strokes(shape, pose, forward).into_iter().map(|s| (s, *colour)).collect()
            }
        }
    }
}

fn solid_strokes(shape: &Shape, pose: &Pose, forward: &Vector3<f64>) -> Vec<Stroke> {
    match *shape {
        Shape::Sphere { radius_mm } => vec![Stroke::Circle(pose.position_mm, radius_mm)],
        Shape::Box { x_mm, y_mm, z_mm } => {
            let corner = |i: usize, j: usize, k: usize| {
                pose.transform_point(&Vector3::new(x_mm * i as f64, y_mm * j as f64, z_mm * k as f64))
            };
            let ring = |k| vec![corner(0, 0, k), corner(1, 0, k), corner(1, 1, k), corner(0, 1, k), corner(0, 0, k)];
            let mut strokes = vec![Stroke::Line(ring(0)), Stroke::Line(ring(1))];
            strokes.extend(
                [(0, 0), (1, 0), (1, 1), (0, 1)].map(|(i, j)| Stroke::Line(vec![corner(i, j, 0), corner(i, j, 1)])),
            );
            strokes
        }
        Shape::Cylinder { radius_mm, height_mm } => {
            let circle = |z: f64| {
                (0..=CIRCLE_SEGMENTS)
                    .map(|i| {
                        let a = std::f64::consts::TAU * i as f64 / CIRCLE_SEGMENTS as f64;
                        pose.transform_point(&Vector3::new(radius_mm * a.cos(), radius_mm * a.sin(), z))
                    })
                    .collect()
            };
            let mut strokes = vec![Stroke::Line(circle(0.0)), Stroke::Line(circle(height_mm))];
            // The silhouette runs where the surface is edge-on: along ± (axis × forward).
            let axis = pose.rotation.column(2).into_owned();
            let side = axis.cross(forward);
            if side.norm() > 1e-9 && height_mm > 0.0 {
                let side = side.normalize() * radius_mm;
                let (base, top) = (pose.position_mm, pose.transform_point(&Vector3::new(0.0, 0.0, height_mm)));
                strokes.push(Stroke::Line(vec![base + side, top + side]));
                strokes.push(Stroke::Line(vec![base - side, top - side]));
            }
            strokes
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;
    use crate::Placement;

    #[test]
    fn views_are_right_handed_screens() {
        for view in View::ALL {
            let [forward, right, up] = view.axes();
            // Looking along `forward` with `up` up, `right` is on the right: right = forward × up.
            assert!((forward.cross(&up) - right).norm() < 1e-12, "{view:?}");
        }
    }

    #[test]
    fn plan_puts_x_right_and_y_up() {
        let mut d = Drawing::new();
        d.add_object(
            &Object::primitive(
                "a",
                Shape::Sphere { radius_mm: 1.0 },
                Placement::from_array([0.0, 0.0, 0.0, 0.0, 0.0, 0.0]),
            ),
            &Pose::IDENTITY,
            None,
        );
        d.add_object(
            &Object::primitive(
                "b",
                Shape::Sphere { radius_mm: 1.0 },
                Placement::from_array([100.0, 50.0, 0.0, 0.0, 0.0, 0.0]),
            ),
            &Pose::IDENTITY,
            None,
        );
        let svg = d.to_svg(&[View::Plan], &RenderOptions::default()).unwrap();
        let centres: Vec<(f64, f64)> = svg
            .lines()
            .filter(|l| l.starts_with("<circle"))
            .map(|l| {
                let num = |key: &str| l.split(key).nth(1).unwrap().split('"').next().unwrap().parse::<f64>().unwrap();
                (num("cx=\""), num("cy=\""))
            })
            .collect();
        assert_eq!(centres.len(), 2);
        assert!(centres[1].0 > centres[0].0 && centres[1].1 < centres[0].1, "{centres:?}");
    }

    #[test]
    fn cylinders_have_silhouettes_unless_seen_end_on() {
        let pose = Pose::IDENTITY;
        let shape = Shape::Cylinder { radius_mm: 10.0, height_mm: 50.0 };
        assert_eq!(solid_strokes(&shape, &pose, &View::Face.axes()[0]).len(), 4);
        assert_eq!(solid_strokes(&shape, &pose, &View::Plan.axes()[0]).len(), 2);
        assert_eq!(solid_strokes(&Shape::Box { x_mm: 1.0, y_mm: 2.0, z_mm: 3.0 }, &pose, &Vector3::x()).len(), 6);
    }

    #[test]
    fn a_robot_cell_renders_every_view() {
        let robot = Robot::builtin("manutec-r3").unwrap();
        let svg = Drawing::of_cell(&Cell::empty("manutec-r3"), Some((&robot, &[0.0; 6])))
            .to_svg(&View::ALL, &RenderOptions::default())
            .unwrap();
        assert!(svg.starts_with("<svg") && svg.trim_end().ends_with("</svg>"));
        assert_eq!(svg.matches("class=\"view\"").count(), 4);
        assert!(svg.contains(POINTS_COLOUR) && svg.contains(ROBOT_COLOUR));
        assert!(!svg.contains("NaN"));
    }
}
