//! The control loop: a fixed-rate cycle on its own thread — read the I/O, convert it through the
//! calibration, forward kinematics, the active mode, the safety layer, write the outputs — that
//! publishes a [`Snapshot`] per cycle. Inside a cycle nothing allocates, nothing is freed and
//! nothing waits but the one exchange with the board: commands arrive through a bounded queue
//! (each with the channel its verdict goes back on: done, or the [`Refusal`]), snapshots leave
//! through [`Latest`], events and records through bounded queues that drop (and count) rather
//! than block, and what the loop is done with (a finished mode, a refused run) goes back to the
//! supervisor's janitor to be freed ([`Leftovers`]). `controller/no_alloc.rs` proves it.
//!
//! Tolerance: a cycle without a fresh sample (the board's answer is late or lost) is *held*:
//! the safety layer does not judge it (an old reading would look like a joint standing still),
//! the mode does not advance, and the outputs last approved are written again (which feeds the
//! rig's watchdog). The arm stops when no valid sample has come for the link budget
//! (`SafetyConfig::max_sample_age_ms`), and at once on a link known down (disconnected, an
//! exception). The next fresh cycle moves the mode on by the wall-clock time since the last
//! one (up to five periods), so the trajectory catches up within the speed limits; what a
//! longer gap leaves uncredited is reported as the run's `slowed_s`.

#[cfg(test)]
mod no_alloc;

use std::sync::Arc;
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::mpsc::{Receiver, SyncSender, TryRecvError};
use std::time::{Duration, Instant};

use trajeto_kin::{DOF, Robot};

use crate::access::LockWord;
use crate::calibration::Calibration;
use crate::io::map::DA_RANGES;
use crate::io::{InputImage, IoBoard, LinkFault, OutputImage, SampleTime};
use crate::latest::Latest;
use crate::leftovers::{Leftover, Leftovers};
use crate::modes::{Active, Automatic, Context, Keyboard, ModeConfig, SpaceMouse};
use crate::recorder::{Clock, Feed, Record};
use crate::safety::{Approved, CycleFacts, Drive, Measured, SafetyConfig, SafetyLayer};
use crate::selftest::SelfTest;
use crate::state::{
    EstopSource, Event, GripperAction, Jog, Lifecycle, Mode, Refusal, RunEnd, Snapshot, StopReason, TimedEvent,
    Velocity,
};

/// The master arm's A/D channels, as bits.
const MASTER_CHANNELS: u16 = 0xff00;

/// Commands taken per cycle at most, so a flood cannot stretch a cycle.
const COMMANDS_PER_CYCLE: usize = 8;

/// A period longer than this many nominal ones makes the cycle late.
const LATE_PERIOD: f64 = 1.5;

/// The loop's timing figures, over the loop's life or over a run.
#[derive(Debug, Clone, Copy, Default)]
struct Timing {
    late_cycles: u64,
    missed_cycles: u64,
    max_period_s: f64,
    slowed_s: f64,
}

/// What the loop answers a command with: carried out, or why not.
pub(crate) type Verdict = Result<(), Refusal>;

/// A command in the queue, with where its verdict goes (none: nobody waits for it). The
/// caller makes the channel; the loop only sends on it, which does not allocate.
#[derive(Debug)]
pub(crate) struct Queued {
    pub command: LoopCommand,
    pub reply: Option<SyncSender<Verdict>>,
}

/// What the supervisor asks of the loop.
#[derive(Debug)]
pub(crate) enum LoopCommand {
    /// Idle, master-slave, keyboard, space mouse or animation.
    SetMode(Mode),
    Run(Box<Automatic>),
    Jog(Jog),
    Velocity(Velocity),
    Gripper(GripperAction),
    SelfTest(Box<SelfTest>),
    SetCalibration(Box<Calibration>),
    SetSafety(SafetyConfig),
    SetRecorder(Option<SyncSender<Record>>),
    ResetEmergency,
    Acknowledge,
    Shutdown,
}

impl LoopCommand {
    /// The op's snake_case name, as events and errors say it.
    fn name(&self) -> &'static str {
        match self {
            LoopCommand::SetMode(_) => "set_mode",
            LoopCommand::Run(_) => "run",
            LoopCommand::Jog(_) => "jog",
            LoopCommand::Velocity(_) => "velocity",
            LoopCommand::Gripper(_) => "gripper",
            LoopCommand::SelfTest(_) => "self_test",
            LoopCommand::SetCalibration(_) => "set_calibration",
            LoopCommand::SetSafety(_) => "set_safety",
            LoopCommand::SetRecorder(_) => "set_recorder",
            LoopCommand::ResetEmergency => "reset_emergency",
            LoopCommand::Acknowledge => "acknowledge",
            LoopCommand::Shutdown => "shutdown",
        }
    }
}

/// The loop's state. Only [`Controller::cycle`] touches the board, and it writes nothing but
/// what the safety layer approved.
pub(crate) struct Controller {
    board: Box<dyn IoBoard>,
    robot: Robot,
    modes: ModeConfig,
    safety: SafetyLayer,
    active: Active,
    commands: Receiver<Queued>,
    /// Set by any operator's emergency stop: checked every cycle, ahead of the queue.
    estop: Arc<AtomicBool>,
    events: SyncSender<TimedEvent>,
    latest: Arc<Latest<Snapshot>>,
    leftovers: Leftovers,
    recording: Feed,
    /// What the mode asked for this cycle, before the safety layer, for the recording.
    demand: Option<Drive>,
    lock: Arc<LockWord>,
    clock: Clock,
    nominal_dt_s: f64,
    cycle: u64,
    last_start: Option<Instant>,
    overruns: u64,
    /// Since the loop started, and since the current run began.
    timing: Timing,
    run_timing: Timing,
    /// When the last valid sample was asked for (the loop's start before the first).
    last_sample: Instant,
    /// When the mode last moved on, s: the next step covers the time since.
    last_update_s: Option<f64>,
    /// What the last fresh cycle wrote: a held cycle writes it again.
    held: Option<Approved>,
    /// Outputs written but not yet taken by the device when the write returned.
    on_its_way: Option<OutputImage>,
    inputs: InputImage,
    last_good: Option<Measured>,
    dropped_events: u64,
    running: bool,
    /// The board answers (the last exchange was not refused for a link known down).
    connected: bool,
    /// The board's connections as the last cycle saw them.
    connections: u64,
    lifecycle: Lifecycle,
}

impl std::fmt::Debug for Controller {
    fn fmt(&self, f: &mut std::fmt::Formatter<'_>) -> std::fmt::Result {
        f.debug_struct("Controller")
            .field("cycle", &self.cycle)
            .field("mode", &self.active.mode())
            .finish_non_exhaustive()
    }
}

/// The channels the controller talks through.
pub(crate) struct Wiring {
    pub commands: Receiver<Queued>,
    pub estop: Arc<AtomicBool>,
    pub events: SyncSender<TimedEvent>,
    pub latest: Arc<Latest<Snapshot>>,
    pub lock: Arc<LockWord>,
    /// The loop's time and its recordings' (the supervisor stamps commands by it).
    pub clock: Clock,
    /// Where what the loop is done with goes to be freed.
    pub leftovers: Leftovers,
}

impl Controller {
    pub fn new(board: Box<dyn IoBoard>, safety: SafetyLayer, modes: ModeConfig, rate_hz: f64, wiring: Wiring) -> Self {
        Self {
            board,
            robot: safety.robot().clone(),
            modes,
            safety,
            active: Active::Idle,
            commands: wiring.commands,
            estop: wiring.estop,
            events: wiring.events,
            latest: wiring.latest,
            leftovers: wiring.leftovers,
            recording: Feed::default(),
            demand: None,
            lock: wiring.lock,
            clock: wiring.clock,
            nominal_dt_s: 1.0 / rate_hz,
            cycle: 0,
            last_start: None,
            overruns: 0,
            timing: Timing::default(),
            run_timing: Timing::default(),
            last_sample: Instant::now(),
            last_update_s: None,
            held: None,
            on_its_way: None,
            inputs: InputImage::default(),
            last_good: None,
            dropped_events: 0,
            running: true,
            connected: false,
            connections: 0,
            lifecycle: Lifecycle::Unconfigured,
        }
    }

    fn emit(&mut self, mut event: Event, time_s: f64) {
        if let Event::RunFinished { summary } = &mut event {
            summary.late_cycles = self.run_timing.late_cycles;
            summary.missed_cycles = self.run_timing.missed_cycles;
            summary.max_period_ms = self.run_timing.max_period_s * 1e3;
            summary.slowed_s = self.run_timing.slowed_s;
        }
        let timed = TimedEvent { cycle: self.cycle, time_s, unix_time_ns: self.clock.unix_ns(time_s), event };
        if self.events.try_send(timed).is_err() {
            self.dropped_events += 1;
        }
        self.recording.record(Record::Event(timed));
    }

    /// Replaces the active mode; a run it interrupts ends as interrupted.
    fn switch(&mut self, next: Active, time_s: f64) {
        if let Active::Automatic(run) = &self.active
            && !matches!(next, Active::Automatic(_))
        {
            let summary = run.summary(RunEnd::Interrupted);
            self.emit(Event::RunFinished { summary }, time_s);
        }
        self.hand_over(next, time_s);
    }

    /// Replaces the active mode, which ended by itself and said how (a completed run is not
    /// also an interrupted one).
    fn hand_over(&mut self, next: Active, time_s: f64) {
        let from = self.active.mode();
        let done = std::mem::replace(&mut self.active, next);
        self.leftovers.give(Leftover::Mode(done));
        let to = self.active.mode();
        if from != to {
            self.emit(Event::ModeChanged { from, to }, time_s);
        }
    }

    /// Stops the arm for `reason`: the mode falls back to idle.
    fn stop(&mut self, reason: StopReason, time_s: f64) {
        if !self.safety.trip(reason, self.cycle, time_s) {
            return;
        }
        if let Some(stop) = self.safety.stop() {
            self.emit(Event::Stopped { stop }, time_s);
        }
        if let Active::Automatic(run) = &self.active {
            let summary = run.summary(RunEnd::Stopped { reason });
            self.emit(Event::RunFinished { summary }, time_s);
            self.hand_over(Active::Idle, time_s);
        } else {
            self.switch(Active::Idle, time_s);
        }
    }

    /// Carries out one command, with `measured` the freshest plausible sample; a refusal is
    /// also an event.
    fn apply(&mut self, command: LoopCommand, measured: Option<Measured>, time_s: f64) -> Verdict {
        let command_name = command.name();
        let verdict = self.carry_out(command, measured, time_s);
        match verdict {
            Ok(()) => {}
            Err(Refusal::Unreachable) => self.emit(Event::Unreachable, time_s),
            Err(reason) => self.emit(Event::Refused { command: command_name, reason }, time_s),
        }
        verdict
    }

    fn carry_out(&mut self, command: LoopCommand, measured: Option<Measured>, time_s: f64) -> Verdict {
        let stopped = self.safety.stop();
        let checked = self.safety.channels_checked();
        let needs_arm = || -> Result<Measured, Refusal> {
            if stopped.is_some() {
                return Err(Refusal::ArmStopped);
            }
            if !checked {
                return Err(Refusal::SensorsChecking);
            }
            measured.ok_or(Refusal::NoSample)
        };
        match command {
            LoopCommand::SetMode(Mode::Idle) => self.switch(Active::Idle, time_s),
            LoopCommand::SetMode(mode) => {
                let m = needs_arm()?;
                let gripper_percent = self.safety.gripper_hold(&m);
                let next = match mode {
                    Mode::MasterSlave if self.safety.faulty_channels() & MASTER_CHANNELS != 0 => {
                        return Err(Refusal::MasterFaulty);
                    }
                    Mode::MasterSlave => Active::MasterSlave { aligned: false, hold_deg: m.slave_deg, gripper_percent },
                    Mode::Keyboard => Active::Keyboard(Keyboard::new(&m, gripper_percent)),
                    Mode::SpaceMouse => Active::SpaceMouse(SpaceMouse::new(gripper_percent)),
                    Mode::Animation => Active::Animation {
                        hold_deg: m.slave_deg,
                        gripper: crate::modes::Gripper::holding(gripper_percent),
                    },
                    // Run and self-test have commands of their own (the supervisor refuses
                    // these before they are queued).
                    Mode::Idle | Mode::Automatic | Mode::SelfTest => return Err(Refusal::WrongMode { needs: mode }),
                };
                self.switch(next, time_s);
            }
            LoopCommand::Run(mut automatic) => {
                let begun = needs_arm().and_then(|m| {
                    let gripper_percent = self.safety.gripper_hold(&m);
                    match automatic.begin(&m, self.modes.start_tolerance_deg, gripper_percent) {
                        true => Ok(()),
                        false => Err(Refusal::ArmMoved),
                    }
                });
                if let Err(refusal) = begun {
                    self.leftovers.give(Leftover::Mode(Active::Automatic(automatic)));
                    return Err(refusal);
                }
                self.run_timing = Timing::default();
                self.switch(Active::Automatic(automatic), time_s);
            }
            LoopCommand::Jog(jog) => match &mut self.active {
                Active::Keyboard(k) => k.jog(&self.robot, jog)?,
                _ => return Err(Refusal::WrongMode { needs: Mode::Keyboard }),
            },
            LoopCommand::Velocity(v) => match &mut self.active {
                Active::SpaceMouse(s) => s.set_velocity(v, time_s),
                _ => return Err(Refusal::WrongMode { needs: Mode::SpaceMouse }),
            },
            LoopCommand::Gripper(action) => match &mut self.active {
                Active::Keyboard(k) => k.gripper(action, time_s),
                _ => return Err(Refusal::WrongMode { needs: Mode::Keyboard }),
            },
            LoopCommand::SelfTest(test) => {
                // The loopback disconnects the arm, so a protective stop (a broken channel, say)
                // does not keep the test from finding its cause; an emergency stop does.
                if stopped.is_some_and(|s| s.reason.is_emergency()) {
                    self.leftovers.give(Leftover::Mode(Active::SelfTest(test)));
                    return Err(Refusal::EmergencyLatched);
                }
                if self.safety.acknowledge() {
                    self.emit(Event::StopCleared, time_s);
                }
                self.switch(Active::SelfTest(test), time_s);
            }
            LoopCommand::SetCalibration(calibration) => {
                self.safety.set_calibration(*calibration);
                self.leftovers.give(Leftover::Command(LoopCommand::SetCalibration(calibration)));
            }
            LoopCommand::SetSafety(config) => self.safety.set_config(config),
            LoopCommand::SetRecorder(recorder) => {
                if let Some(done) = self.recording.set(recorder, time_s) {
                    self.leftovers.give(Leftover::Recording(done));
                }
            }
            // Not while the link is down: the stop would come back with the next cycle's read.
            LoopCommand::ResetEmergency | LoopCommand::Acknowledge if !self.connected => return Err(Refusal::NoSample),
            LoopCommand::ResetEmergency => {
                if self.safety.reset_emergency() {
                    self.emit(Event::StopCleared, time_s);
                }
            }
            LoopCommand::Acknowledge => {
                if self.safety.acknowledge() {
                    self.emit(Event::StopCleared, time_s);
                }
            }
            LoopCommand::Shutdown => self.running = false,
        }
        Ok(())
    }

    /// One cycle starting at `start`. False once the loop is told to end (after it parked the
    /// outputs).
    pub fn cycle(&mut self, start: Instant) -> bool {
        let time_s = self.seconds(start);
        let period_s = self.last_start.map_or(self.nominal_dt_s, |t| start.duration_since(t).as_secs_f64());
        if period_s > 2.0 * self.nominal_dt_s && self.last_start.is_some() {
            self.overruns += 1;
        }
        let slow = self.last_start.is_some() && period_s > LATE_PERIOD * self.nominal_dt_s;
        self.last_start = Some(start);

        let read = self.board.read(&mut self.inputs);
        let read_done = Instant::now();
        let read_us = read_done.duration_since(start).as_secs_f64() * 1e6;
        let sampled =
            read.is_ok().then(|| self.board.sample_time().unwrap_or(SampleTime { asked: start, answered: read_done }));
        if let Some(at) = sampled {
            self.last_sample = at.asked;
        }
        let budget_ms = self.safety.config().max_sample_age_ms;
        let sample_age_ms = start.saturating_duration_since(self.last_sample).as_secs_f64() * 1e3;
        let late = sampled.is_none() || slow;
        // The deadlines a long period passed without a cycle (the loop starts over from now
        // rather than rush them: see `run_loop`).
        let missed = match slow {
            true => ((period_s / self.nominal_dt_s).round().max(1.0) as u64) - 1,
            false => 0,
        };
        for timing in [&mut self.timing, &mut self.run_timing] {
            timing.late_cycles += u64::from(late);
            timing.missed_cycles += missed;
            timing.max_period_s = timing.max_period_s.max(period_s);
        }

        self.watch_link(&read, time_s);
        let measured = match read {
            Ok(()) => sampled.and_then(|at| self.judge(at)),
            // Late or lost: held, until the budget runs out.
            Err(LinkFault::Timeout | LinkFault::Busy) => {
                let age_ms = read_done.saturating_duration_since(self.last_sample).as_secs_f64() * 1e3;
                if age_ms > budget_ms {
                    self.stop(StopReason::StaleSample { age_ms }, time_s);
                }
                None
            }
            Err(fault) => {
                self.stop(StopReason::LinkLost { fault }, time_s);
                None
            }
        };

        if self.estop.swap(false, Ordering::AcqRel) {
            self.stop(StopReason::EmergencyStop { from: EstopSource::Operator }, time_s);
        }
        for _ in 0..COMMANDS_PER_CYCLE {
            match self.commands.try_recv() {
                Ok(Queued { command, reply }) => {
                    let verdict = self.apply(command, self.last_good, time_s);
                    // The caller may have stopped waiting: then nobody needs the verdict.
                    if let Some(reply) = reply {
                        let _ = reply.try_send(verdict);
                        self.leftovers.give(Leftover::Verdict(reply));
                    }
                }
                Err(TryRecvError::Empty) => break,
                Err(TryRecvError::Disconnected) => {
                    // The supervisor is gone: nobody can command or watch the arm.
                    self.running = false;
                    break;
                }
            }
        }

        let from_deg = self.safety.computer_reference();
        self.demand = None;
        let approved = if !self.running {
            self.safety.parked_outputs()
        } else if self.safety.stop().is_some() {
            // The mode starts afresh after the stop: no gap to cover.
            self.last_update_s = None;
            self.safety.stopped_outputs()
        } else if measured.is_some() {
            let dt_s = self.step_s(time_s);
            let approved = self.approve(measured.as_ref(), dt_s, time_s);
            self.held = Some(approved);
            approved
        } else {
            self.held.unwrap_or_else(|| self.safety.stopped_outputs())
        };
        let write = self.board.write(approved.outputs());
        // The servo model starts a demand when the device has it. A write still on its way (a
        // starved device) leaves the model on the one before, which the device has by the next
        // cycle: one cycle behind, never without a demand.
        let outputs = *approved.outputs();
        let taken = if write.is_ok() && self.board.written() {
            self.on_its_way = None;
            Some(outputs)
        } else {
            self.on_its_way.replace(outputs)
        };
        if let Some(taken) = taken {
            self.safety.wrote(&taken);
        }
        let write_us = Instant::now().duration_since(read_done).as_secs_f64() * 1e6;
        match write {
            Ok(()) | Err(LinkFault::Timeout | LinkFault::Busy) => {}
            Err(fault) => self.stop(StopReason::LinkLost { fault }, time_s),
        }

        let lifecycle = Lifecycle::of(self.connected, self.safety.stop().is_some(), self.active.mode());
        if lifecycle != self.lifecycle {
            self.emit(Event::Lifecycle { from: self.lifecycle, to: lifecycle }, time_s);
            self.lifecycle = lifecycle;
        }

        // Before the snapshot reads the holder: see `Feed::watch_lock`.
        let heartbeat_age_ms = self.lock.heartbeat_age_ms();
        let snapshot = self.snapshot(SnapshotParts {
            time_s,
            period_s,
            read_us,
            write_us,
            sample_age_ms,
            read_fault: read.err(),
            measured,
            approved: &approved,
            from_deg,
        });
        self.latest.publish(&snapshot);
        let at = (self.cycle, time_s, snapshot.unix_time_ns);
        self.recording.watch_lock(at, snapshot.lock_holder, heartbeat_age_ms, &self.lock);
        self.recording.record(Record::State { snapshot, demand: self.demand });
        if let Some(done) = self.recording.end_cycle(time_s) {
            self.leftovers.give(Leftover::Recording(done));
        }
        self.cycle += 1;
        self.running
    }

    /// Follows the link from the read's outcome: an answer means connected, a link known down
    /// (refused, reset, the driver between reconnects) not; a late answer says nothing.
    fn watch_link(&mut self, read: &Result<(), LinkFault>, time_s: f64) {
        let connected = match read {
            Ok(()) => true,
            Err(LinkFault::Disconnected) => false,
            Err(_) => self.connected,
        };
        let connections = self.board.connections();
        if connected != self.connected || (connected && connections != self.connections) {
            (self.connected, self.connections) = (connected, connections);
            if !connected {
                // Where the arm was is no place to start a mode from once the link is down.
                self.last_good = None;
            }
            self.emit(Event::Link { connected, connections }, time_s);
        }
    }

    /// `at` on the loop's clock, s.
    fn seconds(&self, at: Instant) -> f64 {
        at.saturating_duration_since(self.clock.epoch()).as_secs_f64()
    }

    /// Judges a fresh sample at the time it was taken; the readings to go on with.
    fn judge(&mut self, at: SampleTime) -> Option<Measured> {
        let facts = CycleFacts {
            time_s: self.seconds(at.answered),
            asked_s: self.seconds(at.asked),
            read_ms: at.answered.saturating_duration_since(at.asked).as_secs_f64() * 1e3,
            mode: self.active.mode(),
            heartbeat_lapsed_ms: self.lock.live_holder().is_none().then(|| self.lock.heartbeat_age_ms()),
        };
        // The sample is judged before anything uses it: a command acts on checked readings.
        let inspection = self.safety.inspect(Ok(&self.inputs), &facts);
        if let Some(reason) = inspection.stop {
            self.stop(reason, facts.time_s);
        } else {
            self.last_good = inspection.measured;
        }
        if let Some((channel, fault)) = inspection.notice {
            self.emit(Event::ChannelFault { channel, fault }, facts.time_s);
        }
        inspection.measured
    }

    /// The time the mode's next step covers: the wall-clock time since its last, within reason
    /// (at least a tenth of a period, at most five periods: a longer catch-up step makes the
    /// servo model of the follow check expect more than a starved rig shows); what is cut off
    /// the top slowed the run.
    fn step_s(&mut self, time_s: f64) -> f64 {
        let since_s = self.last_update_s.map_or(self.nominal_dt_s, |t| time_s - t);
        self.last_update_s = Some(time_s);
        let top_s = 5.0 * self.nominal_dt_s;
        if since_s > top_s {
            self.run_timing.slowed_s += since_s - top_s;
            self.timing.slowed_s += since_s - top_s;
        }
        since_s.clamp(0.1 * self.nominal_dt_s, top_s)
    }

    /// The mode's demand through the safety layer, or the stop's outputs.
    fn approve(&mut self, measured: Option<&Measured>, dt_s: f64, time_s: f64) -> Approved {
        let Some(m) = measured.filter(|_| self.safety.stop().is_none()) else {
            return self.safety.stopped_outputs();
        };
        let ctx = Context {
            robot: &self.robot,
            config: &self.modes,
            measured: m,
            inputs: &self.inputs,
            from_deg: self.safety.computer_reference().unwrap_or(m.slave_deg),
            settled: self.safety.settled(),
            dt_s,
            time_s,
        };
        let step = match self.active.update(&ctx) {
            Ok(step) => step,
            Err(reason) => {
                self.stop(reason, time_s);
                return self.safety.stopped_outputs();
            }
        };
        self.demand = Some(step.drive);
        if let Some(event) = step.event {
            self.emit(event, time_s);
        }
        if let Some(next) = step.then {
            self.hand_over(next, time_s);
        }
        match self.safety.approve(step.drive, m, dt_s) {
            Ok(approved) => approved,
            Err(reason) => {
                self.stop(reason, time_s);
                self.safety.stopped_outputs()
            }
        }
    }

    fn snapshot(&self, p: SnapshotParts) -> Snapshot {
        // A held cycle shows the last valid sample (flagged as not measured).
        let m = &p.measured.or(self.last_good).unwrap_or_default();
        let out: &OutputImage = p.approved.outputs();
        let tcp = self.robot.tcp_pose(&m.slave_deg.map(f64::to_radians)).to_array();
        let tracking = p.from_deg.map_or([0.0; DOF], |r| std::array::from_fn(|i| r[i] - m.slave_deg[i]));
        Snapshot {
            cycle: self.cycle,
            time_s: p.time_s,
            unix_time_ns: self.clock.unix_ns(p.time_s),
            period_s: p.period_s,
            io_read_us: p.read_us,
            io_write_us: p.write_us,
            overruns: self.overruns,
            late_cycles: self.timing.late_cycles,
            missed_cycles: self.timing.missed_cycles,
            max_period_ms: self.timing.max_period_s * 1e3,
            sample_age_ms: p.sample_age_ms,
            link_fault: p.read_fault,
            measured: p.measured.is_some(),
            slave_deg: m.slave_deg,
            master_deg: m.master_deg,
            gripper_percent: m.gripper_percent,
            rotation_deg: m.rotation_deg,
            tcp,
            reference_deg: p.approved.reference_deg(),
            tracking_error_deg: tracking,
            analog_in_v: m.volts,
            analog_out_v: std::array::from_fn(|c| DA_RANGES[c].volts(out.analog_counts[c])),
            digital_in: m.digital,
            digital_out: out.digital,
            status: self.active.status(),
            lock_holder: self.lock.live_holder(),
            stop: self.safety.stop(),
            lifecycle: self.lifecycle,
            faulty_channels: self.safety.faulty_channels(),
            sensors_checked: self.safety.channels_checked(),
            settled: self.safety.settled(),
            dropped_records: self.recording.dropped(),
            dropped_events: self.dropped_events,
        }
    }
}

/// What a snapshot is made of beside the controller's own state.
struct SnapshotParts<'a> {
    time_s: f64,
    period_s: f64,
    read_us: f64,
    write_us: f64,
    sample_age_ms: f64,
    read_fault: Option<crate::io::LinkFault>,
    measured: Option<Measured>,
    approved: &'a Approved,
    from_deg: Option<[f64; DOF]>,
}

/// Runs `controller` every `period` until it is told to end. The last `spin` of each wait is a
/// busy wait, which trades a little CPU for a steadier period than the OS timer gives.
pub(crate) fn run_loop(mut controller: Controller, period: Duration, spin: Duration) {
    let mut deadline = Instant::now();
    loop {
        if !controller.cycle(Instant::now()) {
            break;
        }
        deadline += period;
        let now = Instant::now();
        if deadline < now {
            // Late by more than a cycle: start over from now rather than rush to catch up.
            deadline = now;
            continue;
        }
        if deadline - now > spin {
            std::thread::sleep(deadline - now - spin);
        }
        while Instant::now() < deadline {
            std::hint::spin_loop();
        }
    }
}
