//! The collision tests of Simula (Annex VIII.2.4) for a robot in its cell, by name.
//!
//! A [`Checker`] is built once from the robot and the cell: it places every static
//! primitive in the world, computes its envelope and refinement, and files the envelopes in
//! one tree per role group. Checking a configuration then poses the arm (DH link frames,
//! the tool on frame 6) into a [`PosedBody`] and runs the tests asked for. The checker holds
//! no mutable state, so one checker can serve many threads, each with its own `PosedBody`.
//!
//! What each test pairs up:
//! - `limits`: every joint against its range;
//! - `robot/robot`: body parts of different links, except the robot's `ignore_pairs`;
//! - `robot/tool`: body parts against the tool, except the links the robot's `ignore_pairs`
//!   pair with `tool` (the flange that carries it, and links held clear of it by design);
//! - `robot/panel`, `robot/module`, `robot/environment` (obstacles and mobile base): body
//!   parts against those objects (the base's parts stand on the mobile base and are not
//!   tested against it);
//! - `tool/panel`, `tool/module`, `tool/environment`: the tool against those objects;
//! - `all`: every test above.
//!
//! With the thesis's engine a planar box (a panel's plate) is tested by the distance of the
//! arm's points to its plane (§6.5), every other pair by envelopes and refinement (§6.3–6.4).

use std::ops::ControlFlow;
use std::str::FromStr;

use serde::{Deserialize, Deserializer, Serialize, Serializer};
use trajeto_kin::{DOF, JointVector, Pose, Robot};

use crate::body::{MovingSolid, robot_solids, tool_solids};
use crate::collide::Solid;
use crate::collide::plane::Plate;
use crate::envelope_tree::EnvelopeTree;
use crate::{Cell, Engine, Envelope, Role, SceneError, Shape};

/// A collision test of Annex VIII.2.4.
#[derive(Debug, Clone, Copy, PartialEq, Eq, Hash, PartialOrd, Ord)]
pub enum CollisionTest {
    /// "Fim de curso": joint limits.
    Limits,
    RobotRobot,
    RobotTool,
    RobotPanel,
    RobotModule,
    /// Obstacles and mobile base.
    RobotEnvironment,
    ToolPanel,
    ToolModule,
    ToolEnvironment,
    /// Every test.
    All,
}

impl CollisionTest {
    /// Every test, in the thesis's menu order.
    pub const EVERY: [CollisionTest; 10] = [
        CollisionTest::Limits,
        CollisionTest::RobotRobot,
        CollisionTest::RobotTool,
        CollisionTest::RobotPanel,
        CollisionTest::RobotModule,
        CollisionTest::RobotEnvironment,
        CollisionTest::ToolPanel,
        CollisionTest::ToolModule,
        CollisionTest::ToolEnvironment,
        CollisionTest::All,
    ];

    /// True for the tests against the cell's objects (tool, panels, module, environment):
    /// every test but `limits`, `robot/robot` and `all`.
    pub fn involves_cell(self) -> bool {
        !matches!(self, CollisionTest::Limits | CollisionTest::RobotRobot | CollisionTest::All)
    }

    pub fn name(self) -> &'static str {
        match self {
            CollisionTest::Limits => "limits",
            CollisionTest::RobotRobot => "robot/robot",
            CollisionTest::RobotTool => "robot/tool",
            CollisionTest::RobotPanel => "robot/panel",
            CollisionTest::RobotModule => "robot/module",
            CollisionTest::RobotEnvironment => "robot/environment",
            CollisionTest::ToolPanel => "tool/panel",
            CollisionTest::ToolModule => "tool/module",
            CollisionTest::ToolEnvironment => "tool/environment",
            CollisionTest::All => "all",
        }
    }

    /// Parses a comma-separated list such as `robot/robot,tool/panel`.
    pub fn parse_list(list: &str) -> Result<Vec<CollisionTest>, SceneError> {
        list.split(',').filter(|s| !s.trim().is_empty()).map(str::parse).collect()
    }

    fn bit(self) -> u16 {
        match self {
            CollisionTest::All => u16::MAX,
            test => 1 << (test as u16),
        }
    }
}

impl FromStr for CollisionTest {
    type Err = SceneError;
    fn from_str(s: &str) -> Result<Self, Self::Err> {
        let wanted = s.trim();
        Self::EVERY.into_iter().find(|t| t.name().eq_ignore_ascii_case(wanted)).ok_or_else(|| SceneError::UnknownTest {
            name: wanted.to_string(),
            valid: Self::EVERY.map(CollisionTest::name).join(", "),
        })
    }
}

impl std::fmt::Display for CollisionTest {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.write_str(self.name())
    }
}

impl Serialize for CollisionTest {
    fn serialize<S: Serializer>(&self, serializer: S) -> Result<S::Ok, S::Error> {
        serializer.serialize_str(self.name())
    }
}

impl<'de> Deserialize<'de> for CollisionTest {
    fn deserialize<D: Deserializer<'de>>(deserializer: D) -> Result<Self, D::Error> {
        let name = String::deserialize(deserializer)?;
        name.parse().map_err(serde::de::Error::custom)
    }
}

/// A set of tests as bits.
#[derive(Debug, Clone, Copy)]
struct TestSet(u16);

impl TestSet {
    fn of(tests: &[CollisionTest]) -> Self {
        Self(tests.iter().fold(0, |bits, t| bits | t.bit()))
    }
    fn has(self, test: CollisionTest) -> bool {
        self.0 & test.bit() != 0
    }
}

/// A contact found by a test.
#[derive(Debug, Clone, PartialEq, Serialize, Deserialize)]
pub struct Contact {
    pub test: CollisionTest,
    /// What touches what: link names (`link3`), object part paths (`Painel5p/Painel_Vertical`);
    /// for `limits`, the joint and `min limit`, `max limit` or `not a number`.
    pub parts: [String; 2],
    /// The exact distance between the parts, mm (0 when they overlap); `None` for `limits`.
    /// With the exact engine it is within the safety margin. With the thesis's engine it is
    /// the exact verdict beside the envelopes' one: above the margin, the contact is the
    /// envelopes' conservative alarm, not a real one.
    pub distance_mm: Option<f64>,
}

impl Contact {
    /// True when the exact geometry confirms the contact within `safety_mm` (always for
    /// `limits`).
    pub fn is_real(&self, safety_mm: f64) -> bool {
        self.distance_mm.is_none_or(|d| d <= safety_mm)
    }
}

/// A [`Contact`] whose names are borrowed from the checker.
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ContactRef<'a> {
    pub test: CollisionTest,
    pub parts: [&'a str; 2],
    pub distance_mm: Option<f64>,
}

/// A static primitive of the cell, placed in the world.
#[derive(Debug, Clone)]
struct StaticSolid {
    name: String,
    role: Role,
    pose: Pose,
    shape: Shape,
    solid: Solid,
    /// Set for planar boxes, which the thesis's engine tests by §6.5.
    plate: Option<Plate>,
    /// Part of the mobile base, on which the robot's base stands.
    under_robot: bool,
}

/// A solid the checker tests, as a viewer draws it: the name contacts give it, its shape, and
/// its role (`None` for the robot's own body).
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ScenePart<'a> {
    pub name: &'a str,
    pub shape: Shape,
    pub role: Option<Role>,
}

/// The name `ignore_pairs` use for the cell's tool.
pub const TOOL: &str = "tool";

/// The role groups the static tests are made against.
const GROUPS: [(Role, CollisionTest, CollisionTest); 3] = [
    (Role::Panel, CollisionTest::RobotPanel, CollisionTest::ToolPanel),
    (Role::Module, CollisionTest::RobotModule, CollisionTest::ToolModule),
    (Role::Obstacle, CollisionTest::RobotEnvironment, CollisionTest::ToolEnvironment),
];

fn group_of(role: Role) -> Option<usize> {
    match role {
        Role::Panel => Some(0),
        Role::Module => Some(1),
        Role::Obstacle | Role::MobileBase => Some(2),
        Role::Tool => None,
    }
}

/// A robot in its cell, ready for collision tests. `Send + Sync`, immutable, deterministic.
#[derive(Debug, Clone)]
pub struct Checker {
    robot: Robot,
    /// The robot's body parts, then the tool's.
    moving: Vec<MovingSolid>,
    tool_start: usize,
    /// Body part pairs the robot/robot test makes.
    self_pairs: Vec<(usize, usize)>,
    /// Body parts the robot/tool test makes.
    tool_partners: Vec<usize>,
    statics: Vec<StaticSolid>,
    /// One tree per entry of [`GROUPS`].
    trees: [EnvelopeTree; 3],
}

/// The arm and tool posed at one configuration: the per-call data of a [`Checker`], kept
/// apart so that repeated checks allocate nothing.
#[derive(Debug, Clone, Default)]
pub struct PosedBody {
    poses: Vec<Pose>,
    envelopes: Vec<Envelope>,
}

impl PosedBody {
    pub fn new() -> Self {
        Self::default()
    }
}

/// Something a hit names, without building strings.
#[derive(Debug, Clone, Copy)]
enum Subject {
    Joint(usize),
    /// How a joint is outside its limits.
    Limit(&'static str),
    Moving(usize),
    Static(usize),
}

#[derive(Debug, Clone, Copy)]
struct Hit {
    test: CollisionTest,
    parts: [Subject; 2],
    distance_mm: Option<f64>,
}

impl Checker {
    /// A checker for `robot` (with its base and tool as the cell sets them: see
    /// [`Cell::robot`]) in `cell`.
    pub fn new(robot: &Robot, cell: &Cell) -> Checker {
        let mut moving = robot_solids(robot);
        let tool_start = moving.len();
        if let Some(tool) = cell.tool() {
            moving.extend(tool_solids(tool));
        }
        let ignored =
            |a: &str, b: &str| robot.ignore_pairs().iter().any(|(x, y)| (x == a && y == b) || (x == b && y == a));
        let self_pairs = (0..tool_start)
            .flat_map(|i| (i + 1..tool_start).map(move |j| (i, j)))
            .filter(|&(i, j)| moving[i].name != moving[j].name && !ignored(&moving[i].name, &moving[j].name))
            .collect();
        let tool_partners = (0..tool_start).filter(|&i| !ignored(&moving[i].name, TOOL)).collect();
        let mut statics = Vec::new();
        let mut grouped: [Vec<(usize, Envelope)>; 3] = Default::default();
        for o in &cell.objects {
            let Some(group) = group_of(o.role) else { continue };
            for part in o.object.parts(&o.mount) {
                let solid = Solid::new(&part.shape);
                grouped[group].push((statics.len(), solid.envelope.placed(&part.pose)));
                statics.push(StaticSolid {
                    plate: Plate::of(&part.shape, &part.pose),
                    name: part.path,
                    role: o.role,
                    pose: part.pose,
                    shape: part.shape,
                    solid,
                    under_robot: o.role == Role::MobileBase,
                });
            }
        }
        Checker {
            robot: robot.clone(),
            moving,
            tool_start,
            self_pairs,
            tool_partners,
            statics,
            trees: grouped.map(EnvelopeTree::new),
        }
    }

    /// The robot as the checker poses it.
    pub fn robot(&self) -> &Robot {
        &self.robot
    }

    /// Every solid that moves with the arm (the robot's body parts, then the tool's), in
    /// the order [`Checker::moving_poses`] places them. Their names are those contacts use.
    pub fn moving_parts(&self) -> impl ExactSizeIterator<Item = ScenePart<'_>> {
        self.moving.iter().enumerate().map(|(i, m)| ScenePart {
            name: &m.name,
            shape: m.shape,
            role: (i >= self.tool_start).then_some(Role::Tool),
        })
    }

    /// Where each of [`Checker::moving_parts`] is at `q`, in the world.
    pub fn moving_poses(&self, q: &JointVector) -> Vec<Pose> {
        let mut body = PosedBody::new();
        self.pose(&mut body, q);
        body.poses
    }

    /// Every static primitive of the cell, with its world pose.
    pub fn static_parts(&self) -> impl ExactSizeIterator<Item = (ScenePart<'_>, &Pose)> {
        self.statics.iter().map(|s| (ScenePart { name: &s.name, shape: s.shape, role: Some(s.role) }, &s.pose))
    }

    /// Every contact the tests find at `q`, each pair of names once.
    pub fn check(&self, q: &JointVector, tests: &[CollisionTest], safety_mm: f64, engine: Engine) -> Vec<Contact> {
        let mut contacts = Vec::new();
        self.check_with(&mut PosedBody::new(), q, tests, safety_mm, engine, &mut contacts);
        contacts
    }

    /// True when any test finds a contact at `q`; stops at the first.
    pub fn any_contact(&self, q: &JointVector, tests: &[CollisionTest], safety_mm: f64, engine: Engine) -> bool {
        self.any_contact_with(&mut PosedBody::new(), q, tests, safety_mm, engine)
    }

    /// [`Checker::check`] into `contacts` (cleared first), reusing `body`'s buffers.
    pub fn check_with(
        &self,
        body: &mut PosedBody,
        q: &JointVector,
        tests: &[CollisionTest],
        safety_mm: f64,
        engine: Engine,
        contacts: &mut Vec<Contact>,
    ) {
        contacts.clear();
        self.pose(body, q);
        let _ = self.run(body, q, TestSet::of(tests), safety_mm, engine, &mut |hit| {
            let parts = hit.parts.map(|s| self.name_of(s).to_string());
            match contacts.iter_mut().find(|c| c.test == hit.test && c.parts == parts) {
                Some(c) => c.distance_mm = min_distance(c.distance_mm, hit.distance_mm),
                None => contacts.push(Contact { test: hit.test, parts, distance_mm: hit.distance_mm }),
            }
            ControlFlow::Continue(())
        });
    }

    /// [`Checker::any_contact`] reusing `body`'s buffers: allocation-free once `body` has
    /// been used with this checker, or was made by [`Checker::posed_body`].
    pub fn any_contact_with(
        &self,
        body: &mut PosedBody,
        q: &JointVector,
        tests: &[CollisionTest],
        safety_mm: f64,
        engine: Engine,
    ) -> bool {
        self.first_contact_with(body, q, tests, safety_mm, engine).is_some()
    }

    /// The first contact any test finds at `q`, its parts named by borrowed names (a control
    /// loop's collision guard says what would touch without allocating).
    pub fn first_contact_with(
        &self,
        body: &mut PosedBody,
        q: &JointVector,
        tests: &[CollisionTest],
        safety_mm: f64,
        engine: Engine,
    ) -> Option<ContactRef<'_>> {
        self.pose(body, q);
        let mut first = None;
        let _ = self.run(body, q, TestSet::of(tests), safety_mm, engine, &mut |hit| {
            first = Some(hit);
            ControlFlow::Break(())
        });
        first.map(|hit| ContactRef {
            test: hit.test,
            parts: hit.parts.map(|s| self.name_of(s)),
            distance_mm: hit.distance_mm,
        })
    }

    /// A body with its buffers sized for this checker, so that even the first check with it
    /// allocates nothing (a control loop's first cycle in a mode).
    pub fn posed_body(&self) -> PosedBody {
        let n = self.moving.len();
        PosedBody { poses: vec![Pose::IDENTITY; n], envelopes: vec![Envelope::new(Default::default(), 0.0); n] }
    }

    fn pose(&self, body: &mut PosedBody, q: &JointVector) {
        let frames = self.robot.link_frames(q);
        body.poses.resize(self.moving.len(), Pose::IDENTITY);
        body.envelopes.resize(self.moving.len(), Envelope::new(Default::default(), 0.0));
        for ((m, pose), envelope) in self.moving.iter().zip(&mut body.poses).zip(&mut body.envelopes) {
            *pose = frames[m.frame].compose(&m.local);
            *envelope = m.solid.envelope.placed(pose);
        }
    }

    fn name_of(&self, subject: Subject) -> &str {
        match subject {
            Subject::Joint(index) => &self.robot.joints()[index].name,
            Subject::Limit(what) => what,
            Subject::Moving(i) => &self.moving[i].name,
            Subject::Static(i) => &self.statics[i].name,
        }
    }

    fn run(
        &self,
        body: &PosedBody,
        q: &JointVector,
        tests: TestSet,
        safety_mm: f64,
        engine: Engine,
        sink: &mut impl FnMut(Hit) -> ControlFlow<()>,
    ) -> ControlFlow<()> {
        if tests.has(CollisionTest::Limits) {
            for (index, (joint, &v)) in self.robot.joints().iter().zip(q).enumerate().take(DOF) {
                let what = if v.is_nan() {
                    "not a number"
                } else if v < joint.min_rad {
                    "min limit"
                } else if v > joint.max_rad {
                    "max limit"
                } else {
                    continue;
                };
                let parts = [Subject::Joint(index), Subject::Limit(what)];
                sink(Hit { test: CollisionTest::Limits, parts, distance_mm: None })?;
            }
        }
        if tests.has(CollisionTest::RobotRobot) {
            for &(i, j) in &self.self_pairs {
                if let Some(distance_mm) = self.moving_pair(body, i, j, safety_mm, engine) {
                    sink(Hit {
                        test: CollisionTest::RobotRobot,
                        parts: [Subject::Moving(i), Subject::Moving(j)],
                        distance_mm,
                    })?;
                }
            }
        }
        if tests.has(CollisionTest::RobotTool) {
            for &i in &self.tool_partners {
                for j in self.tool_start..self.moving.len() {
                    if let Some(distance_mm) = self.moving_pair(body, i, j, safety_mm, engine) {
                        sink(Hit {
                            test: CollisionTest::RobotTool,
                            parts: [Subject::Moving(i), Subject::Moving(j)],
                            distance_mm,
                        })?;
                    }
                }
            }
        }
        for ((_, robot_test, tool_test), tree) in GROUPS.iter().zip(&self.trees) {
            for m in 0..self.moving.len() {
                let is_tool = m >= self.tool_start;
                let test = if is_tool { *tool_test } else { *robot_test };
                if !tests.has(test) {
                    continue;
                }
                let stands_on = !is_tool && self.moving[m].frame == 0;
                tree.visit(&body.envelopes[m], safety_mm, |s| {
                    if stands_on && self.statics[s].under_robot {
                        return ControlFlow::Continue(());
                    }
                    match self.static_pair(body, m, s, safety_mm, engine) {
                        Some(distance_mm) => {
                            sink(Hit { test, parts: [Subject::Moving(m), Subject::Static(s)], distance_mm })
                        }
                        None => ControlFlow::Continue(()),
                    }
                })?;
            }
        }
        ControlFlow::Continue(())
    }

    /// `Some(exact distance)` when moving solids `i` and `j` are in contact.
    fn moving_pair(&self, body: &PosedBody, i: usize, j: usize, safety_mm: f64, engine: Engine) -> Option<Option<f64>> {
        if !body.envelopes[i].meets(&body.envelopes[j], safety_mm) {
            return None;
        }
        let (a, b) = (&self.moving[i].solid, &self.moving[j].solid);
        let (pa, pb) = (&body.poses[i], &body.poses[j]);
        let exact = || a.distance_mm(pa, b, pb);
        match engine {
            Engine::Thesis => a.meets_thesis(pa, b, pb, safety_mm).then(|| Some(exact())),
            Engine::Exact => Some(exact()).filter(|d| *d <= safety_mm).map(Some),
        }
    }

    /// `Some(exact distance)` when moving solid `m` is in contact with static solid `s`.
    fn static_pair(&self, body: &PosedBody, m: usize, s: usize, safety_mm: f64, engine: Engine) -> Option<Option<f64>> {
        let (mover, pose, fixed) = (&self.moving[m], &body.poses[m], &self.statics[s]);
        let exact = || mover.solid.distance_mm(pose, &fixed.solid, &fixed.pose);
        let thesis_contact = match (engine, &fixed.plate) {
            (Engine::Exact, _) => return Some(exact()).filter(|d| *d <= safety_mm).map(Some),
            (Engine::Thesis, Some(plate)) => {
                let points = mover.probes_mm.iter().map(|p| pose.transform_point(p));
                plate.touches(points, mover.surface_mm, safety_mm)
            }
            (Engine::Thesis, None) => mover.solid.meets_thesis(pose, &fixed.solid, &fixed.pose, safety_mm),
        };
        thesis_contact.then(|| Some(exact()))
    }
}

fn min_distance(a: Option<f64>, b: Option<f64>) -> Option<f64> {
    match (a, b) {
        (Some(a), Some(b)) => Some(a.min(b)),
        (a, b) => a.or(b),
    }
}
