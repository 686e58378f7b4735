//! Nothing in a cycle allocates or frees (issue 18, item 3). A counting allocator
//! (`allocation-counter`, per thread) counts each [`Controller::cycle`] while the controller,
//! on the test's thread, goes through every mode and command on the rig's physics in process:
//! the arm really moves, a run and a self-test really finish, and the guard checks the Kraft's
//! cell. Commands are made (and their boxes allocated) off the cycle, as the supervisor does.

use std::collections::BTreeMap;
use std::sync::Arc;
use std::sync::atomic::AtomicBool;
use std::sync::mpsc::{Receiver, TryRecvError, sync_channel};
use std::sync::{Mutex, MutexGuard};
use std::time::{Duration, Instant};

use allocation_counter::{AllocationInfo, measure};
use trajeto_app::Project;
use trajeto_io::Disk;
use trajeto_kin::{JogFrame, Robot};

use super::{Controller, LoopCommand, Queued, Wiring};
use crate::access::{AccessControl, LockToken};
use crate::calibration::Calibration;
use crate::io::{InputImage, IoBoard, LinkFault, OutputImage};
use crate::latest::Latest;
use crate::leftovers::{Leftover, Leftovers};
use crate::modes::{ModeConfig, RunItem, RunOptions, prepare};
use crate::recorder::{Clock, Record};
use crate::rig::{Model, RigConfig};
use crate::safety::{SafetyConfig, SafetyLayer};
use crate::selftest::{SelfTest, SelfTestOptions};
use crate::state::{Event, GripperAction, Jog, Mode, ModeStatus, Refusal, Snapshot, TimedEvent, Velocity};

const RATE_HZ: f64 = 100.0;

/// The rig's physics as a board (the test moves the master through it): each read steps it by
/// the time since the last.
#[derive(Debug)]
struct ModelBoard {
    model: Arc<Mutex<Model>>,
    stepped: Instant,
}

impl ModelBoard {
    fn model(&self) -> MutexGuard<'_, Model> {
        crate::mutex::lock(&self.model)
    }
}

impl IoBoard for ModelBoard {
    fn read(&mut self, inputs: &mut InputImage) -> Result<(), LinkFault> {
        let now = Instant::now();
        let mut left_s = now.duration_since(self.stepped).as_secs_f64();
        self.stepped = now;
        let mut model = self.model();
        while left_s > 0.0 {
            let dt_s = left_s.min(1e-3);
            model.step(dt_s);
            left_s -= dt_s;
        }
        *inputs = model.sample();
        Ok(())
    }

    fn write(&mut self, outputs: &OutputImage) -> Result<(), LinkFault> {
        let mut model = self.model();
        for (channel, &count) in outputs.analog_counts.iter().enumerate() {
            model.set_holding(channel, count);
        }
        model.set_coils(outputs.digital);
        model.feed_watchdog();
        Ok(())
    }
}

/// A controller on the in-process rig, and the test's ends of its channels.
struct Loop {
    controller: Controller,
    commands: std::sync::mpsc::SyncSender<Queued>,
    events: Receiver<TimedEvent>,
    latest: Arc<Latest<Snapshot>>,
    bin: Receiver<Leftover>,
    model: Arc<Mutex<Model>>,
    access: AccessControl,
    lock: LockToken,
    robot: Robot,
    /// When the next cycle starts.
    next: Instant,
    /// What each phase's cycles allocated, by phase.
    counted: BTreeMap<&'static str, (u64, AllocationInfo)>,
    seen: Vec<Event>,
    leftovers: usize,
}

impl Loop {
    fn new() -> Self {
        let robot = Robot::builtin("kraft").expect("the Kraft is built in");
        let cell = trajeto_app::kraft_cell().expect("the Kraft's cell is built in");
        let project = Project::new(Arc::new(Disk::unbounded()), "kraft", robot.clone(), cell);
        let model = Arc::new(Mutex::new(Model::new(&robot, RigConfig::for_robot(&robot))));
        let board = ModelBoard { model: model.clone(), stepped: Instant::now() };
        let safety = SafetyLayer::new(
            SafetyConfig::default(),
            Calibration::nominal(&robot),
            project.checker().clone(),
            project.automatic_tests(),
        );
        let (commands, command_rx) = sync_channel(64);
        let (event_tx, events) = sync_channel(1024);
        let latest = Arc::new(Latest::new());
        let (leftovers, bin) = Leftovers::new();
        let access = AccessControl::new(Duration::from_secs(1));
        let operator = access.add_operator("tester").expect("an operator");
        let lock = access.acquire(&operator).expect("the lock");
        let wiring = Wiring {
            commands: command_rx,
            estop: Arc::new(AtomicBool::new(false)),
            events: event_tx,
            latest: latest.clone(),
            lock: access.word(),
            clock: Clock::start(),
            leftovers,
        };
        let controller = Controller::new(Box::new(board), safety, ModeConfig::default(), RATE_HZ, wiring);
        Self {
            controller,
            commands,
            events,
            latest,
            bin,
            model,
            access,
            lock,
            robot,
            next: Instant::now(),
            counted: BTreeMap::new(),
            seen: Vec::new(),
            leftovers: 0,
        }
    }

    /// Cycles at the loop's rate, each counted under `phase`, until `until` holds of a snapshot
    /// (or `limit_s` passes: then the test fails, naming the phase).
    fn cycles(&mut self, phase: &'static str, limit_s: f64, mut until: impl FnMut(&Snapshot) -> bool) -> Snapshot {
        let period = Duration::from_secs_f64(1.0 / RATE_HZ);
        let began = Instant::now();
        loop {
            std::thread::sleep(self.next.saturating_duration_since(Instant::now()));
            self.next = Instant::now().max(self.next + period);
            let start = Instant::now();
            let controller = &mut self.controller;
            let counted = measure(|| {
                controller.cycle(start);
            });
            let (cycles, total) = self.counted.entry(phase).or_default();
            *cycles += 1;
            *total += counted;
            // Off the cycle: what the supervisor's side does.
            self.seen.extend(self.events.try_iter().map(|e| e.event));
            self.leftovers += self.bin.try_iter().count();
            self.access.heartbeat(&self.lock).expect("the operator holds the lock");
            let (_, snapshot) = self.latest.get().expect("a cycle publishes its snapshot");
            assert!(snapshot.stop.is_none(), "{phase}: the arm stopped: {:?}", snapshot.stop);
            if until(&snapshot) {
                return snapshot;
            }
            assert!(began.elapsed().as_secs_f64() < limit_s, "{phase}: not done in {limit_s} s; {snapshot:?}");
        }
    }

    fn send(&self, command: LoopCommand) {
        self.commands.try_send(Queued { command, reply: Some(sync_channel(1).0) }).expect("the queue has room");
    }

    fn set_mode(&mut self, mode: Mode, status: ModeStatus) {
        self.send(LoopCommand::SetMode(mode));
        let name = mode.name();
        self.cycles(name, 3.0, |s| s.status == status);
    }

    fn finished(&self, what: impl Fn(&Event) -> bool) -> bool {
        self.seen.iter().any(what)
    }
}

#[test]
fn no_cycle_allocates_or_frees_in_any_mode() {
    let mut rig = Loop::new();
    rig.cycles("start: sensors checked", 10.0, |s| s.sensors_checked);

    rig.set_mode(Mode::Keyboard, ModeStatus::Keyboard);
    let start = rig.latest.get().expect("a snapshot").1.slave_deg;
    rig.send(LoopCommand::Jog(Jog::Joint { joint: 0, step_deg: 4.0 }));
    rig.send(LoopCommand::Jog(Jog::Cartesian { axis: 2, step: -20.0, frame: JogFrame::World }));
    rig.send(LoopCommand::Gripper(GripperAction::Rotate));
    rig.cycles("keyboard: jogs and a rotation", 8.0, |s| (s.slave_deg[0] - start[0] - 4.0).abs() < 0.5);

    rig.set_mode(Mode::SpaceMouse, ModeStatus::SpaceMouse);
    let velocity = Velocity { linear_mm_s: [0.0, 30.0, 0.0], angular_deg_s: [0.0, 0.0, 5.0], frame: JogFrame::Tool };
    let from = rig.latest.get().expect("a snapshot").1.tcp;
    // Sent every cycle, as a space mouse does, until the tool has moved.
    let mut moved = false;
    for _ in 0..300 {
        rig.send(LoopCommand::Velocity(velocity));
        let s = rig.cycles("space mouse: a velocity", 5.0, |_| true);
        if (s.tcp[0] - from[0]).hypot(s.tcp[1] - from[1]) > 10.0 {
            moved = true;
            break;
        }
    }
    assert!(moved, "the space mouse moved the tool");

    rig.set_mode(Mode::Animation, ModeStatus::Animation);
    rig.cycles("animation", 1.0, |s| s.cycle % 20 == 0);

    // Master-slave: the master put where the slave is, so it takes over.
    let here = rig.latest.get().expect("a snapshot").1.slave_deg;
    crate::mutex::lock(&rig.model).set_master_target(here);
    rig.set_mode(Mode::MasterSlave, ModeStatus::MasterSlave { aligned: true });
    rig.cycles("master-slave", 1.0, |s| s.cycle % 20 == 0);

    // A short run (prepared off the loop), which hands over to the keyboard when it is done.
    rig.set_mode(Mode::Idle, ModeStatus::Idle);
    let at = rig.latest.get().expect("a snapshot").1.slave_deg;
    let mut to = at;
    to[0] += 3.0;
    let item = RunItem { name: "nudge".into(), points_deg: vec![at, to], gripper_after: Some(GripperAction::Rotate) };
    let run = prepare(&rig.robot, vec![item], RunOptions::default(), at).expect("a run prepared");
    rig.send(LoopCommand::Run(run));
    rig.cycles("automatic: a run to its end", 15.0, |s| s.status == ModeStatus::Keyboard);
    assert!(rig.finished(|e| matches!(e, Event::RunFinished { .. })), "the run finished");

    // A run refused (the arm is not where it was prepared from): its box goes back too.
    let mut elsewhere = at;
    elsewhere[0] += 10.0;
    let item = RunItem { name: "elsewhere".into(), points_deg: vec![elsewhere], gripper_after: None };
    let run = prepare(&rig.robot, vec![item], RunOptions::default(), elsewhere).expect("a run prepared");
    rig.send(LoopCommand::Run(run));
    rig.cycles("automatic: a refused run", 1.0, |s| s.cycle % 5 == 0);

    rig.send(LoopCommand::SetCalibration(Box::new(Calibration::nominal(&rig.robot))));
    rig.send(LoopCommand::SetSafety(SafetyConfig::default()));
    let (records, recorded) = sync_channel::<Record>(crate::recorder::QUEUE);
    rig.send(LoopCommand::SetRecorder(Some(records)));
    rig.cycles("settings and a recording", 1.0, |s| s.cycle % 20 == 0);
    rig.send(LoopCommand::SetRecorder(None));
    rig.cycles("a recording's end", 3.0, |_| {
        recorded.try_iter().for_each(drop);
        // The loop let go of the queue; the janitor (here, the test) freed it.
        matches!(recorded.try_recv(), Err(TryRecvError::Disconnected))
    });

    rig.send(LoopCommand::SelfTest(Box::new(SelfTest::new(SelfTestOptions::default()))));
    rig.cycles("self-test to its end", 20.0, |s| s.status == ModeStatus::Idle);
    assert!(rig.finished(|e| matches!(e, Event::SelfTestFinished { .. })), "the self-test finished");

    rig.send(LoopCommand::Acknowledge);
    rig.send(LoopCommand::ResetEmergency);
    rig.cycles("acknowledge", 1.0, |s| s.cycle % 5 == 0);

    let refused: Vec<_> = rig.seen.iter().filter(|e| matches!(e, Event::Refused { .. } | Event::Unreachable)).collect();
    let arm_moved = Event::Refused { command: "run", reason: Refusal::ArmMoved };
    assert_eq!(refused, [&arm_moved], "only the run meant to be refused was");
    assert!(rig.leftovers >= 8, "modes, verdict channels and boxes went to the janitor: {}", rig.leftovers);
    let spent: Vec<_> =
        rig.counted.iter().filter(|(_, (_, info))| info.count_total > 0 || info.count_current != 0).collect();
    assert!(spent.is_empty(), "cycles that allocated or freed: {spent:#?}");
    let cycles: u64 = rig.counted.values().map(|(n, _)| n).sum();
    assert!(cycles > 500, "{cycles} cycles counted");
}
