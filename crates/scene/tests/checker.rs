//! The collision tests by name over a robot in its cell.

use std::path::Path;

use rand::{RngExt, SeedableRng};
use rand_chacha::ChaCha8Rng;
use trajeto_kin::{JointVector, Robot};
use trajeto_scene::{
    Cell, Checker, CollisionTest, Engine, Object, Placement, PosedBody, SceneError, Shape, collide_objects, read_def,
};

fn examples() -> std::path::PathBuf {
    Path::new(env!("CARGO_MANIFEST_DIR")).join("../../examples/cells")
}

fn random_q(rng: &mut ChaCha8Rng, robot: &Robot) -> JointVector {
    std::array::from_fn(|i| rng.random_range(robot.joints()[i].min_rad..=robot.joints()[i].max_rad))
}

#[test]
fn tests_parse_by_their_thesis_names() {
    assert_eq!("robot/robot".parse::<CollisionTest>().unwrap(), CollisionTest::RobotRobot);
    assert_eq!(" Tool/Environment ".parse::<CollisionTest>().unwrap(), CollisionTest::ToolEnvironment);
    assert_eq!(
        CollisionTest::parse_list("limits,robot/panel").unwrap(),
        [CollisionTest::Limits, CollisionTest::RobotPanel]
    );
    let e = "robot/floor".parse::<CollisionTest>().unwrap_err();
    assert!(matches!(&e, SceneError::UnknownTest { name, .. } if name == "robot/floor"));
    let text = e.to_string();
    for t in CollisionTest::EVERY {
        assert!(text.contains(t.name()), "{text}");
        assert_eq!(t.name().parse::<CollisionTest>().unwrap(), t);
    }
    assert_eq!("exact".parse::<Engine>().unwrap(), Engine::Exact);
    assert!("gjk".parse::<Engine>().is_err());
}

#[test]
fn checker_is_shareable_between_threads() {
    fn shareable<T: Send + Sync>() {}
    shareable::<Checker>();
}

#[test]
fn limits_name_the_joint() {
    let robot = Robot::builtin("manutec-r3").unwrap();
    let checker = Checker::new(&robot, &Cell::empty("manutec-r3"));
    let q = [0.0, 0.0, 0.0, 0.0, 121f64.to_radians(), -266f64.to_radians()];
    let contacts = checker.check(&q, &[CollisionTest::Limits], 0.0, Engine::Thesis);
    let parts: Vec<[String; 2]> = contacts.iter().map(|c| c.parts.clone()).collect();
    assert_eq!(parts, [["R5".to_string(), "max limit".into()], ["R6".to_string(), "min limit".into()]]);
    assert!(contacts.iter().all(|c| c.distance_mm.is_none() && c.test == CollisionTest::Limits));
    assert!(checker.check(&[0.0; 6], &[CollisionTest::All], 0.0, Engine::Thesis).is_empty());
    let json = serde_json::to_string(&contacts[0]).unwrap();
    assert_eq!(json, r#"{"test":"limits","parts":["R5","max limit"],"distance_mm":null}"#);
}

/// On random configurations of the Simulation 3 cell: every contact the exact engine finds,
/// the thesis's finds too; `any_contact` agrees with `check`; results repeat.
#[test]
fn thesis_checker_covers_the_exact_one_on_random_configurations() {
    let cell = Cell::load(examples().join("simulation3.toml")).unwrap();
    let robot = cell.robot().unwrap();
    let checker = Checker::new(&robot, &cell);
    let mut rng = ChaCha8Rng::seed_from_u64(42);
    let mut body = PosedBody::new();
    let mut out = Vec::new();
    let (mut with_contacts, mut exact_contacts) = (0, 0);
    for _ in 0..500 {
        let q = random_q(&mut rng, &robot);
        for safety in [0.0, 10.0] {
            let thesis = checker.check(&q, &[CollisionTest::All], safety, Engine::Thesis);
            let exact = checker.check(&q, &[CollisionTest::All], safety, Engine::Exact);
            exact_contacts += exact.len();
            for c in &exact {
                assert!(c.distance_mm.is_some_and(|d| d <= safety), "{c:?}");
                assert!(
                    thesis.iter().any(|t| t.test == c.test && t.parts == c.parts),
                    "{q:?} safety {safety}: {c:?} not in {thesis:?}"
                );
            }
            for (engine, contacts) in [(Engine::Thesis, &thesis), (Engine::Exact, &exact)] {
                assert_eq!(
                    checker.any_contact_with(&mut body, &q, &[CollisionTest::All], safety, engine),
                    !contacts.is_empty()
                );
                checker.check_with(&mut body, &q, &[CollisionTest::All], safety, engine, &mut out);
                assert_eq!(&out, contacts);
            }
            with_contacts += usize::from(!thesis.is_empty());
        }
    }
    assert!(with_contacts > 50 && exact_contacts > 50, "{with_contacts} {exact_contacts}");
}

#[test]
fn a_margin_only_adds_contacts() {
    let cell = Cell::load(examples().join("simulation4.toml")).unwrap();
    let robot = cell.robot().unwrap();
    let checker = Checker::new(&robot, &cell);
    let mut rng = ChaCha8Rng::seed_from_u64(7);
    for _ in 0..200 {
        let q = random_q(&mut rng, &robot);
        for engine in [Engine::Thesis, Engine::Exact] {
            let tight = checker.check(&q, &[CollisionTest::All], 0.0, engine);
            let wide = checker.check(&q, &[CollisionTest::All], 25.0, engine);
            for c in &tight {
                assert!(wide.iter().any(|w| w.test == c.test && w.parts == c.parts), "{engine}: {c:?}");
            }
        }
    }
}

#[test]
fn mobile_base_carries_the_robot_and_obstacles_are_the_environment() {
    let text = r#"
robot = "manutec-r3"
[mobile_base]
name = "Carro"
shape = { box = { x_mm = 1000, y_mm = 800, z_mm = 300 } }
pose = [-500, -400, -300, 0, 0, 0]
[[obstacle]]
name = "Coluna"
shape = { cylinder = { radius_mm = 100, height_mm = 2000 } }
pose = [800, 0, 0, 0, 0, 0]
"#;
    let cell = Cell::from_toml_str(text, "c.toml").unwrap();
    let robot = cell.robot().unwrap();
    let checker = Checker::new(&robot, &cell);
    let tests = [CollisionTest::RobotEnvironment];
    // Standing on the cart is no collision; reaching into the column is.
    for engine in [Engine::Thesis, Engine::Exact] {
        assert!(checker.check(&robot.home(), &tests, 0.0, engine).is_empty(), "{engine}");
        let contacts = checker.check(&robot.home(), &tests, 150.0, engine);
        assert!(contacts.iter().any(|c| c.parts[1] == "Coluna"), "{engine}: {contacts:?}");
        assert!(contacts.iter().all(|c| c.parts[0] != "base"), "{engine}: {contacts:?}");
    }
    // The arm bent down into the cart.
    let q = [0.0, 100f64.to_radians(), 90f64.to_radians(), 0.0, 0.0, 0.0];
    let contacts = checker.check(&q, &tests, 0.0, Engine::Exact);
    assert!(contacts.iter().any(|c| c.parts[1] == "Carro"), "{contacts:?}");
}

#[test]
fn two_objects_collide_part_by_part() {
    let panel = read_def(examples().join("thesis/PAINEL5P.DEF")).unwrap();
    // A ball at the middle hole's mouth, and one a metre away.
    let at_hole = Object::primitive(
        "bola",
        Shape::Sphere { radius_mm: 10.0 },
        Placement::from_array([928.0, 60.0, 1100.0, 0.0, 0.0, 0.0]),
    );
    let far = Object::primitive(
        "bola",
        Shape::Sphere { radius_mm: 10.0 },
        Placement::from_array([1925.0, 60.0, 1100.0, 0.0, 0.0, 0.0]),
    );
    for engine in [Engine::Thesis, Engine::Exact] {
        let hit = collide_objects(&panel, &at_hole, 0.0, engine);
        assert!(hit.collide, "{engine}");
        assert_eq!(
            hit.pairs,
            [["Painel5p/Cilindros Horizontais/Cilindro Meio".to_string(), "bola".into()]],
            "{engine}"
        );
        assert!(!collide_objects(&panel, &far, 0.0, engine).collide);
    }
    let miss = collide_objects(&panel, &far, 0.0, Engine::Exact);
    assert!((miss.distance_mm.unwrap() - (1925.0 - 10.0 - 920.0)).abs() < 1e-6, "{miss:?}");
    assert_eq!(
        serde_json::to_string(&collide_objects(&panel, &far, 0.0, Engine::Thesis)).unwrap(),
        r#"{"collide":false,"distance_mm":null,"pairs":[]}"#
    );
}
