//! Any robot as a URDF (see the module's documentation for the layout).

use std::fmt::Write;

use nalgebra::Vector3;

use super::m_from_mm;
use crate::robot::BodyShape;
use crate::{DOF, Pose, Robot};

/// Link names of an exported robot: the base, the six links (`link_6` turns with joint 6),
/// and the flange.
fn link_name(k: usize) -> String {
    match k {
        0 => "base_link".to_string(),
        k if k <= DOF => format!("link_{k}"),
        _ => "tool0".to_string(),
    }
}

/// The robot as a URDF document: its chain (as joint origins and axes), limits and speeds,
/// and its body as collision and visual geometry.
pub fn to_urdf(robot: &Robot) -> String {
    let general = robot.chain().to_general();
    let ours = robot.chain().zero_geometry().frames;
    // The URDF's link frames at q = 0; frame 6, the flange, is `tool0`.
    let mut links = [Pose::IDENTITY; DOF + 1];
    for k in 1..=DOF {
        links[k] = links[k - 1].compose(&general.joints()[k - 1].origin);
    }
    let mut solids: Vec<Vec<String>> = vec![Vec::new(); DOF + 2];
    for part in robot.body() {
        // Frame 6 is the flange: tool0 itself. Other frames relate to their URDF link at q = 0.
        let (link, in_link) = if part.frame == DOF {
            (DOF + 1, part.pose)
        } else {
            (part.frame, links[part.frame].inverse().compose(&ours[part.frame]).compose(&part.pose))
        };
        solids[link].push(geometry(&part.shape, &in_link));
    }
    let mut out = String::new();
    let _ = writeln!(out, r#"<?xml version="1.0"?>"#);
    let _ = writeln!(
        out,
        "<!-- {} written by trajeto: base_link is the robot's base frame, tool0 its flange; the {} became one origin and axis per joint. -->",
        comment(robot.name()),
        robot.chain().form_name()
    );
    let _ = writeln!(out, r#"<robot name="{}">"#, escape(robot.name()));
    let _ = writeln!(out, r#"  <material name="trajeto_body"><color rgba="0.75 0.75 0.78 1"/></material>"#);
    for (k, link_solids) in solids.iter().enumerate() {
        let _ = writeln!(out, r#"  <link name="{}">"#, link_name(k));
        for solid in link_solids {
            let _ = writeln!(out, "    <visual>{solid}<material name=\"trajeto_body\"/></visual>");
            let _ = writeln!(out, "    <collision>{solid}</collision>");
        }
        let _ = writeln!(out, "  </link>");
    }
    for (k, (joint, limits)) in general.joints().iter().zip(robot.joints()).enumerate() {
        let _ = writeln!(out, r#"  <joint name="{}" type="revolute">"#, escape(&limits.name));
        let _ = writeln!(out, r#"    <parent link="{}"/><child link="{}"/>"#, link_name(k), link_name(k + 1));
        let _ = writeln!(out, "    {}", origin(&joint.origin));
        let _ = writeln!(out, r#"    <axis xyz="{}"/>"#, triple(&joint.axis, |v| v));
        let _ = writeln!(
            out,
            r#"    <limit lower="{}" upper="{}" effort="0" velocity="{}"/>"#,
            limits.min_rad, limits.max_rad, limits.max_speed_rad_s
        );
        let _ = writeln!(out, "  </joint>");
    }
    let _ = writeln!(out, r#"  <joint name="{}-tool0" type="fixed">"#, link_name(DOF));
    let _ = writeln!(out, r#"    <parent link="{}"/><child link="tool0"/>"#, link_name(DOF));
    let _ = writeln!(out, "    {}", origin(general.flange()));
    let _ = writeln!(out, "  </joint>");
    out.push_str("</robot>\n");
    out
}

/// A solid's `<origin>` and `<geometry>`: URDF centres boxes and cylinders where trajeto
/// starts them at a corner and at the base circle.
fn geometry(shape: &BodyShape, pose: &Pose) -> String {
    let centred = |x: f64, y: f64, z: f64| pose.compose(&Pose::from_translation(x, y, z));
    let (centre, element) = match *shape {
        BodyShape::Sphere { radius_mm } => (*pose, format!(r#"<sphere radius="{}"/>"#, m_from_mm(radius_mm))),
        BodyShape::Cylinder { radius_mm, height_mm } => (
            centred(0.0, 0.0, height_mm / 2.0),
            format!(r#"<cylinder radius="{}" length="{}"/>"#, m_from_mm(radius_mm), m_from_mm(height_mm)),
        ),
        BodyShape::Box { x_mm, y_mm, z_mm } => (
            centred(x_mm / 2.0, y_mm / 2.0, z_mm / 2.0),
            format!(r#"<box size="{}"/>"#, triple(&Vector3::new(x_mm, y_mm, z_mm), m_from_mm)),
        ),
    };
    format!("{}<geometry>{element}</geometry>", origin(&centre))
}

/// `<origin xyz rpy>` of a pose in mm: metres, and roll pitch yaw in radians.
fn origin(pose: &Pose) -> String {
    let [roll, pitch, yaw] = crate::rpy_from_matrix(&pose.rotation).map(|a| quiet(a, 1e-14));
    let xyz = triple(&pose.position_mm, |mm| quiet(m_from_mm(mm), 1e-14));
    format!(r#"<origin xyz="{xyz}" rpy="{roll} {pitch} {yaw}"/>"#)
}

fn triple(v: &Vector3<f64>, unit: impl Fn(f64) -> f64) -> String {
    format!("{} {} {}", unit(v.x) + 0.0, unit(v.y) + 0.0, unit(v.z) + 0.0)
}

/// `v`, or 0 when it is rounding noise below `tiny` (an offset of 1e-14 m, a turn of 1e-14
/// rad: far below what the round trip keeps, 1e-9 mm), so `0.0000000000000000126` reads `0`.
fn quiet(v: f64, tiny: f64) -> f64 {
    if v.abs() < tiny { 0.0 } else { v + 0.0 }
}

/// Text for an XML attribute.
fn escape(text: &str) -> String {
    text.replace('&', "&amp;").replace('<', "&lt;").replace('>', "&gt;").replace('"', "&quot;")
}

/// Text for an XML comment, which may not hold `--`.
fn comment(text: &str) -> String {
    escape(text).replace("--", "- -")
}
