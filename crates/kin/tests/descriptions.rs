//! Description files: minimal ones load with the documented defaults, general chains read
//! and write, one chain keeps one form, and what `to_toml` writes (what `robot import`
//! writes) loads back as the same arm.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{DEFAULT_ACCEL_DEG_S2, DEFAULT_SPEED_DEG_S, DOF, Invalid, JointVector, KinError, Pose, Robot};

fn example(file: &str) -> String {
    format!("{}/../../examples/robots/{file}", env!("CARGO_MANIFEST_DIR"))
}

const EXAMPLES: [&str; 11] = [
    "puma560.toml",
    "ur5.toml",
    "ur10.toml",
    "kr5.toml",
    "irb140.toml",
    "random-mdh.toml",
    "urdf/kr16_2.urdf",
    "urdf/kr120r2500pro.urdf",
    "urdf/kr6r900sixx.urdf",
    "urdf/ur5.urdf",
    "urdf/random-6r.urdf",
];

/// Six joints of `joint` (with `{n}` its number) after `head`.
fn description(head: &str, joint: &str) -> String {
    let mut text = format!("name = \"t\"\n{head}\n");
    for n in 1..=DOF {
        text.push_str(&format!("\n[[joint]]\nname = \"J{n}\"\n{}\n", joint.replace("{n}", &n.to_string())));
    }
    text
}

const DH_JOINT: &str = "d_mm = 100.0\na_mm = 50.0\nalpha_deg = 90.0\nmin_deg = -170\nmax_deg = 170";
const GENERAL_JOINT: &str = "origin = [10, 0, 100, 0, 30, {n}0]\naxis = [0, 0.6, 0.8]\nmin_deg = -170\nmax_deg = 170";

#[test]
fn minimal_descriptions_take_the_documented_defaults() {
    let robot = Robot::load(&example("puma560.toml")).unwrap();
    for joint in robot.joints() {
        assert_eq!(joint.max_speed_rad_s, DEFAULT_SPEED_DEG_S.to_radians());
        assert_eq!(joint.max_accel_rad_s2, DEFAULT_ACCEL_DEG_S2.to_radians());
    }
    assert_eq!(DEFAULT_SPEED_DEG_S, 90.0);
    assert_eq!(DEFAULT_ACCEL_DEG_S2, 180.0);
    assert_eq!(robot.home(), [0.0; DOF]);
    assert_eq!(robot.mounting().base, Pose::IDENTITY);
    assert_eq!(robot.mounting().tool, Pose::IDENTITY);
    assert!(robot.points().is_empty());
    assert!(robot.body_generated() && !robot.body().is_empty());
    assert!(robot.closed_form_refusal().is_none(), "the Puma has a spherical wrist");
    // The axes come from the table: joint 1 turns about the base's z.
    assert!((robot.axes()[0] - nalgebra::Vector3::z()).norm() < 1e-15);
    // A joint whose range excludes 0 starts at the nearest limit.
    let text = description("", DH_JOINT).replacen("min_deg = -170", "min_deg = 20", 1);
    let robot = Robot::from_toml_str(&text, "t.toml").unwrap();
    assert_eq!(robot.home()[0], 20f64.to_radians());
}

#[test]
fn every_example_robot_loads() {
    for file in EXAMPLES {
        let robot = Robot::load(&example(file)).unwrap_or_else(|e| panic!("{file}: {e}"));
        assert!(!robot.body().is_empty(), "{file}");
    }
}

/// What `robot import` writes loads back as the same arm: the same chain form, limits and
/// speeds, and the same flange to 1e-9 mm.
#[test]
fn written_descriptions_load_back_as_the_same_arm() {
    let mut robots: Vec<Robot> = EXAMPLES.iter().map(|f| Robot::load(&example(f)).unwrap()).collect();
    robots.extend(Robot::builtin_names().map(|n| Robot::builtin(n).unwrap()));
    robots.push(Robot::from_toml_str(&description("flange = [0, 0, 80, 0, 90, 0]", GENERAL_JOINT), "g.toml").unwrap());
    let mut rng = ChaCha8Rng::seed_from_u64(5);
    for robot in robots {
        let name = robot.name().to_string();
        let text = robot.to_toml().unwrap();
        let back = Robot::from_toml_str(&text, "back.toml").unwrap_or_else(|e| panic!("{name}: {e}\n{text}"));
        assert_eq!(back.chain().form_name(), robot.chain().form_name(), "{name}");
        assert_eq!(back.body_generated(), robot.body_generated(), "{name}");
        assert_eq!(back.body().len(), robot.body().len(), "{name}");
        assert_eq!(back.ignore_pairs(), robot.ignore_pairs(), "{name}");
        for (a, b) in robot.joints().iter().zip(back.joints()) {
            assert!(
                (a.min_rad - b.min_rad).abs() < 1e-12 && (a.max_speed_rad_s - b.max_speed_rad_s).abs() < 1e-12,
                "{name}"
            );
        }
        for _ in 0..100 {
            let q: JointVector =
                std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad));
            let (a, b) = (robot.tcp_pose(&q), back.tcp_pose(&q));
            assert!((a.position_mm - b.position_mm).norm() < 1e-9, "{name}");
            assert!((a.rotation - b.rotation).abs().max() < 1e-12, "{name}");
        }
    }
}

fn invalid(text: &str) -> Invalid {
    match Robot::from_toml_str(text, "t.toml").expect_err("refused") {
        KinError::Invalid { problem, .. } => problem,
        other => panic!("{other}"),
    }
}

#[test]
fn a_chain_has_one_form() {
    // Both forms in one joint: refused where the joint is, naming it.
    let text =
        description("", DH_JOINT).replacen("alpha_deg = 90.0", "alpha_deg = 90.0\norigin = [0, 0, 0, 0, 0, 0]", 1);
    let e = Robot::from_toml_str(&text, "t.toml").unwrap_err();
    let KinError::Description { line, message, .. } = &e else { panic!("{e:?}") };
    assert!(*line > 1 && message.contains("J1") && message.contains("d_mm") && message.contains("origin"), "{e}");
    // DH rows and general joints in one file.
    let text = description("", DH_JOINT);
    let mixed = text.replacen(DH_JOINT, &GENERAL_JOINT.replace("{n}", "4"), 1);
    assert!(matches!(invalid(&mixed), Invalid::MixedForms { joint: 2, .. }), "{}", invalid(&mixed));
    assert_eq!(invalid(&description("convention = \"modified\"", GENERAL_JOINT)), Invalid::ConventionOfGeneralChain);
    assert_eq!(invalid(&description("flange = [0, 0, 1, 0, 0, 0]", DH_JOINT)), Invalid::FlangeOfDhTable);
    let no_axis = description("", &GENERAL_JOINT.replace("axis = [0, 0.6, 0.8]\n", ""));
    let e = Robot::from_toml_str(&no_axis, "t.toml").unwrap_err().to_string();
    assert!(e.contains("needs `axis`"), "{e}");
    let zero_axis = description("", &GENERAL_JOINT.replace("[0, 0.6, 0.8]", "[0, 0, 0]"));
    assert!(matches!(invalid(&zero_axis), Invalid::ZeroAxis { joint: 1, .. }));
}

/// Given axes and points are what the chain says, or the description is refused.
#[test]
fn local_vector_data_must_agree_with_the_chain() {
    let manutec = include_str!("../../../robots/manutec-r3.toml");
    let wrong_axis = manutec.replacen("axis = [0.0, 1.0, 0.0]", "axis = [1.0, 0.0, 0.0]", 1);
    assert_ne!(wrong_axis, manutec);
    assert!(matches!(invalid(&wrong_axis), Invalid::AxisDisagrees { joint: 2, .. }), "{}", invalid(&wrong_axis));
    // O7 (D43 = 610 up the forearm) 20 mm too long: the points end off the flange.
    let wrong_point = manutec.replacen("vector_mm = [0.0, 0.0, 610.0]", "vector_mm = [0.0, 0.0, 630.0]", 1);
    assert_ne!(wrong_point, manutec);
    assert!(matches!(invalid(&wrong_point), Invalid::PointsMissTheFlange { .. }), "{}", invalid(&wrong_point));
    let mut in_point = false;
    let without_points: String = manutec
        .lines()
        .filter(|line| {
            if line.starts_with("[[") {
                in_point = line.starts_with("[[point]]");
            }
            !in_point
        })
        .map(|line| format!("{line}\n"))
        .collect();
    let robot = Robot::from_toml_str(&without_points, "m.toml").unwrap();
    assert!(robot.points().is_empty() && !robot.body_generated());
}
