//! URDF: the refusals (the four broken files of `tests/fixtures/urdf_bad/` and the other
//! cases the reader names), the tip rule, and `export` then `import` giving the same arm.

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_io::Memory;
use trajeto_kin::urdf::to_urdf;
use trajeto_kin::{BodyShape, DOF, JointVector, KinError, Robot, UrdfProblem};

fn example(file: &str) -> String {
    format!("{}/../../examples/robots/{file}", env!("CARGO_MANIFEST_DIR"))
}

/// The robot a URDF text describes, read as `name.urdf` from memory.
fn read(text: &str, tip: Option<&str>) -> Result<Robot, KinError> {
    let source = Memory::new().with_file("arm.urdf", text);
    Robot::load_with_tip(&source, "arm.urdf", tip)
}

fn problem(e: KinError) -> UrdfProblem {
    match e {
        KinError::Urdf { problem, .. } => *problem,
        other => panic!("not a URDF refusal: {other:?}"),
    }
}

#[test]
fn broken_urdfs_are_refused_naming_what_is_wrong() {
    // The file's name, then the line of the joint named, where there is one.
    let cases: [(&str, &str, &[&str]); 4] = [
        ("prismatic_joint_in_chain.urdf", "NotRevolute", &[".urdf:25: joint `joint_3` is prismatic"]),
        ("seven_revolute_joints.urdf", "SeventhJoint", &[".urdf:54: joint `joint_7` is a seventh movable joint"]),
        (
            "missing_parent_link.urdf",
            "MissingLink",
            &[".urdf:32: joint `joint_4`", "parent link `link_3_missing` does not exist"],
        ),
        ("not_xml.urdf", "NotXml", &[".urdf: not a URDF robot (XML)"]),
    ];
    for (file, variant, pieces) in cases {
        let path = format!("{}/tests/fixtures/urdf_bad/{file}", env!("CARGO_MANIFEST_DIR"));
        let e = Robot::load(&path).unwrap_err();
        assert_eq!(e.kind(), trajeto_io::ErrorKind::BadInput, "{file}");
        let message = e.to_string();
        assert!(message.starts_with(&path), "{file}: {message}");
        for piece in pieces {
            assert!(message.contains(piece), "{file}: {message}");
        }
        assert!(format!("{:?}", problem(e)).starts_with(variant), "{file}");
    }
}

/// A six-joint URDF whose joint 3 is `joint3` (XML) and whose `tool0` is `tip_links`.
fn arm(joint3: &str, tip_links: &str) -> String {
    let revolute = |n: usize, parent: &str, child: &str| {
        format!(
            r#"<joint name="j{n}" type="revolute"><parent link="{parent}"/><child link="{child}"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="0" velocity="1"/></joint>"#
        )
    };
    let mut text = String::from(r#"<robot name="test"><link name="l0"/>"#);
    for n in 1..=6 {
        text.push_str(&format!(r#"<link name="l{n}"/>"#));
        text.push_str(&if n == 3 { joint3.to_string() } else { revolute(n, &format!("l{}", n - 1), &format!("l{n}")) });
    }
    text.push_str(tip_links);
    text.push_str("</robot>");
    text
}

fn fixed(name: &str) -> String {
    format!(
        r#"<link name="{name}"/><joint name="to_{name}" type="fixed"><parent link="l6"/><child link="{name}"/><origin xyz="0.05 0 0"/></joint>"#
    )
}

const J3: &str = r#"<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0.3 0 0"/><axis xyz="0 0 1"/><limit lower="-2" upper="2" effort="0" velocity="1"/></joint>"#;

#[test]
fn other_refusals_name_the_joint() {
    let continuous =
        r#"<joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/></joint>"#;
    let e = problem(read(&arm(continuous, ""), None).unwrap_err());
    assert_eq!(e, UrdfProblem::ContinuousWithoutLimits { joint: "j3".into() });
    let mimic = r#"<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/><limit lower="-1" upper="1" effort="0" velocity="1"/><mimic joint="j2"/></joint>"#;
    let e = problem(read(&arm(mimic, ""), None).unwrap_err());
    assert_eq!(e, UrdfProblem::Mimic { joint: "j3".into(), leader: "j2".into() });
    let unlimited =
        r#"<joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/></joint>"#;
    assert_eq!(problem(read(&arm(unlimited, ""), None).unwrap_err()), UrdfProblem::NoLimits { joint: "j3".into() });
    let e = problem(read(&arm(J3, ""), Some("l4")).unwrap_err());
    assert!(matches!(e, UrdfProblem::TooFewJoints { found: 4, .. }), "{e:?}");
    let e = problem(read(&arm(J3, ""), Some("nowhere")).unwrap_err());
    assert!(matches!(e, UrdfProblem::UnknownTip { .. }), "{e:?}");
    // A continuous joint with limits is taken as revolute.
    let limited = r#"<joint name="j3" type="continuous"><parent link="l2"/><child link="l3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="0" velocity="1"/></joint>"#;
    assert!(read(&arm(limited, ""), None).is_ok());
    let e = Robot::load_with_tip(&trajeto_io::Disk::unbounded(), "manutec-r3", Some("tool0")).unwrap_err();
    assert!(matches!(e, KinError::TipOfNonUrdf { .. }), "{e:?}");
}

#[test]
fn the_tip_is_the_deepest_leaf_and_tool0_on_a_tie() {
    let tip_x = |robot: &Robot| robot.flange_pose(&[0.0; DOF]).position_mm.x;
    // l6 alone is the only leaf.
    let bare = read(&arm(J3, ""), None).unwrap();
    // Two leaves at six joints: tool0 wins, whichever comes first.
    let both = format!("{}{}", fixed("ee_link"), fixed("tool0"));
    let robot = read(&arm(J3, &both), None).unwrap();
    assert!((tip_x(&robot) - tip_x(&bare) - 50.0).abs() < 1e-9);
    assert!(robot.description().ends_with("l0 to tool0"), "{}", robot.description());
    // Without tool0 the tie is an error that asks for the tip, and the tip settles it.
    let tie = format!("{}{}", fixed("ee_link"), fixed("camera"));
    let e = problem(read(&arm(J3, &tie), None).unwrap_err());
    assert_eq!(e, UrdfProblem::AmbiguousTip { candidates: vec!["camera".into(), "ee_link".into()], joints: 6 });
    assert!(read(&arm(J3, &tie), Some("camera")).unwrap().description().ends_with("l0 to camera"));
}

/// The same kind of solid with the same dimensions to 1e-9 mm (metres and back move the last
/// digit of a 17-digit value).
fn same_size(a: &BodyShape, b: &BodyShape) -> bool {
    let dims = |s: &BodyShape| match *s {
        BodyShape::Sphere { radius_mm } => vec![radius_mm],
        BodyShape::Cylinder { radius_mm, height_mm } => vec![radius_mm, height_mm, -1.0],
        BodyShape::Box { x_mm, y_mm, z_mm } => vec![x_mm, y_mm, z_mm, -2.0],
    };
    let (a, b) = (dims(a), dims(b));
    a.len() == b.len() && a.iter().zip(&b).all(|(x, y)| (x - y).abs() < 1e-9)
}

/// Every robot in trajeto's files, exported as URDF and read back: the same flange to 1e-9 mm
/// on 200 random configurations within the limits, the same limits and speeds, the same body.
#[test]
fn export_then_import_is_the_same_arm() {
    let mut robots: Vec<Robot> = Robot::builtin_names().map(|n| Robot::builtin(n).unwrap()).collect();
    for file in ["puma560.toml", "ur5.toml", "ur10.toml", "kr5.toml", "irb140.toml", "random-mdh.toml"] {
        robots.push(Robot::load(&example(file)).unwrap());
    }
    for file in ["kr16_2", "kr120r2500pro", "kr6r900sixx", "ur5", "random-6r"] {
        robots.push(Robot::load(&example(&format!("urdf/{file}.urdf"))).unwrap());
    }
    let mut rng = ChaCha8Rng::seed_from_u64(77);
    for robot in robots {
        let name = robot.name().to_string();
        let back = read(&to_urdf(&robot), None).unwrap_or_else(|e| panic!("{name}: {e}"));
        for (a, b) in robot.joints().iter().zip(back.joints()) {
            assert_eq!(a.name, b.name, "{name}");
            assert!(
                (a.min_rad - b.min_rad).abs() < 1e-12 && (a.max_rad - b.max_rad).abs() < 1e-12,
                "{name} {}",
                a.name
            );
            assert!((a.max_speed_rad_s - b.max_speed_rad_s).abs() < 1e-12, "{name} {}", a.name);
        }
        assert_eq!(back.body().len(), robot.body().len(), "{name}: body parts");
        for (a, b) in robot.body().iter().zip(back.body()) {
            assert!(same_size(&a.shape, &b.shape), "{name}: body part of {}: {:?} {:?}", a.link, a.shape, b.shape);
        }
        for _ in 0..200 {
            let q: JointVector =
                std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad));
            let (a, b) = (robot.base_from_flange(&q), back.base_from_flange(&q));
            assert!((a.position_mm - b.position_mm).norm() < 1e-9, "{name} {q:?}");
            assert!((a.rotation - b.rotation).abs().max() < 1e-12, "{name} {q:?}");
            let (fa, fb) = (robot.link_frames(&q), back.link_frames(&q));
            for (part_a, part_b) in robot.body().iter().zip(back.body()) {
                let pa = fa[part_a.frame].compose(&part_a.pose).transform_point(&nalgebra::Vector3::new(1.0, 2.0, 3.0));
                let pb = fb[part_b.frame].compose(&part_b.pose).transform_point(&nalgebra::Vector3::new(1.0, 2.0, 3.0));
                assert!((pa - pb).norm() < 1e-9, "{name}: body part of {}", part_a.link);
            }
        }
        eprintln!("{name}: {} → {}", robot.chain().form_name(), back.chain().form_name());
    }
}
