//! The supervisor's figures for BENCHMARKS.md, on the virtual rig over loopback Modbus TCP.
//!
//!     cargo run --release -p trajeto-control --example supervisor_bench -- jitter 100 60 [SPIN_US [RT_PRIORITY]]
//!     cargo run --release -p trajeto-control --example supervisor_bench -- faults 20
//!     cargo run --release -p trajeto-control --example supervisor_bench -- tracking 50 [ideal]
//!
//! `jitter RATE SECONDS [SPIN_US [RT_PRIORITY]]`: the loop at RATE Hz for SECONDS (its thread and
//! its Modbus client's under SCHED_FIFO at RT_PRIORITY if given and not 0, as `run
//! --rt-priority`), every cycle recorded (MCAP) and read back: the period's deviation from
//! nominal (p50, p99, max), the Modbus exchanges' times, the cycles lost and whether the loop
//! reported each, and how long a command waited for the loop's verdict (scripts/cmk-load runs
//! it under load). `faults N`: N link drops and N emergency stops, the time from each to the
//! stop command and to the rig's coils dropping. `tracking SPEED [SERVO]`: the Chapter 8 rectangle
//! planned for the Kraft, sent at SPEED %, its tracking error per joint, on the rig's servo
//! model SERVO (`hydraulic`, the default, or `ideal`).

// A measuring program: its output is its result.
#![allow(clippy::print_stdout)]

use std::path::PathBuf;
use std::sync::Arc;
use std::time::{Duration, Instant};

use trajeto_app::Project;
use trajeto_control::access::{AccessControl, LockToken};
use trajeto_control::io::{ModbusBoard, ModbusOptions};
use trajeto_control::rig::{Fault, Rig, RigConfig, Servo};
use trajeto_control::state::{Event, Jog, Mode, ModeStatus, StopReason};
use trajeto_control::{ControllerConfig, Realtime, RunItem, RunOptions, Supervisor};
use trajeto_io::Disk;
use trajeto_kin::Robot;
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};
use trajeto_scene::Cell;

type Error = Box<dyn std::error::Error>;

struct Bench {
    rig: Rig,
    supervisor: Supervisor,
    lock: LockToken,
    operator: trajeto_control::access::OperatorToken,
}

/// A rig and a supervisor at `rate_hz`; `realtime` schedules the loop's thread and, at the same
/// priority, the Modbus client's (the loop waits on it), as `run` does.
fn start(faults: Vec<Fault>, servo: Servo, rate_hz: f64, spin_us: u64, realtime: Realtime) -> Result<Bench, Error> {
    let robot = Robot::builtin("kraft")?;
    let rig =
        Rig::start("127.0.0.1:0".parse()?, &robot, RigConfig { faults, servo, ..RigConfig::for_robot(&robot) }, None)?;
    let priority = realtime.priority.filter(|&p| p > 0);
    let board = ModbusBoard::connect(rig.address(), ModbusOptions { priority, ..ModbusOptions::default() })?;
    let access = AccessControl::new(Duration::from_secs(2));
    let operator = access.add_operator("bench")?;
    let lock = access.acquire(&operator)?;
    let project = Project::new(Arc::new(Disk::unbounded()), "kraft", robot.clone(), Cell::empty("kraft"));
    let config = ControllerConfig { rate_hz, spin_us, realtime, ..ControllerConfig::for_robot(&robot) };
    let supervisor = Supervisor::start(project, Box::new(board), config, access)?;
    supervisor.wait_snapshot(0, Duration::from_secs(5)).ok_or("no first snapshot")?;
    Ok(Bench { rig, supervisor, lock, operator })
}

impl Bench {
    fn hold(&self, seconds: f64) -> Result<(), Error> {
        let end = Instant::now() + Duration::from_secs_f64(seconds);
        while Instant::now() < end {
            self.supervisor.access().heartbeat(&self.lock)?;
            std::thread::sleep(Duration::from_millis(100));
        }
        Ok(())
    }
}

fn percentile(sorted: &[f64], p: f64) -> f64 {
    sorted[((sorted.len() - 1) as f64 * p).round() as usize]
}

fn jitter(rate_hz: f64, seconds: f64, spin_us: u64, realtime: Realtime) -> Result<(), Error> {
    let bench = start(Vec::new(), Servo::default(), rate_hz, spin_us, realtime)?;
    let path = std::env::temp_dir().join(format!("trajeto-jitter-{}.mcap", std::process::id()));
    bench.supervisor.start_recording(&bench.lock, &path)?;
    // A loaded machine takes a while over the first cycles, in which the sensors are checked.
    bench.supervisor.wait_ready(Duration::from_secs(5)).ok_or("the sensors were not checked")?;
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard)?;
    // Keep the arm moving: a joint jogged back and forth, each jog's wait for the loop's
    // verdict timed (a supervisor gives up after a second: "no verdict").
    let end = Instant::now() + Duration::from_secs_f64(seconds);
    let (mut sign, mut verdict_ms) = (1.0, Vec::new());
    while Instant::now() < end {
        let asked = Instant::now();
        bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 10.0 * sign })?;
        verdict_ms.push(asked.elapsed().as_secs_f64() * 1e3);
        sign = -sign;
        bench.hold(1.0)?;
    }
    verdict_ms.sort_by(f64::total_cmp);
    let summary = bench.supervisor.stop_recording(&bench.lock)?;
    let bytes = std::fs::read(&path)?;
    std::fs::remove_file(&path)?;
    let nominal_s = 1.0 / rate_hz;
    let (mut deviation_us, mut read_us, mut write_us) = (Vec::new(), Vec::new(), Vec::new());
    let (mut dropped, mut overruns, mut first, mut last) = (0, 0, None, 0);
    // Cycles the loop never ran (a period of n nominal ones skips n − 1), the periods that
    // skipped any, the cycles late by the loop's own rule (a period over 1.5 nominal ones, or
    // no fresh sample) and the loop's count of them (its first and last over the recording).
    let (mut skipped, mut long_periods, mut late_seen, mut counted) = (0, 0, 0, None);
    for message in mcap::MessageStream::new(&bytes)? {
        let message = message?;
        if message.channel.topic != "/cmk/state" {
            continue;
        }
        let s: serde_json::Value = serde_json::from_slice(&message.data)?;
        let cycle = s["cycle"].as_u64().unwrap_or(0);
        let late_cycles = s["late_cycles"].as_u64().unwrap_or(0);
        // The first cycle's period reaches back before the recording.
        if first.is_some() {
            let period_s = s["period_s"].as_f64().unwrap_or(0.0);
            deviation_us.push((period_s - nominal_s).abs() * 1e6);
            let slots = (period_s / nominal_s).round() as u64;
            skipped += slots.saturating_sub(1);
            long_periods += u64::from(slots > 1);
            late_seen += u64::from(period_s > 1.5 * nominal_s || s["measured"] == false);
        }
        first.get_or_insert(cycle);
        counted = Some((counted.map_or(late_cycles, |(from, _)| from), late_cycles));
        last = cycle;
        read_us.push(s["io_read_us"].as_f64().unwrap_or(0.0));
        write_us.push(s["io_write_us"].as_f64().unwrap_or(0.0));
        dropped = s["dropped_records"].as_u64().unwrap_or(0);
        overruns = s["overruns"].as_u64().unwrap_or(0);
    }
    for v in [&mut deviation_us, &mut read_us, &mut write_us] {
        v.sort_by(f64::total_cmp);
    }
    let cycles = last - first.unwrap_or(0) + 1;
    let priority = realtime.priority.map_or("none".to_string(), |p| p.to_string());
    println!(
        "{rate_hz} Hz, {seconds} s, spin {spin_us} µs, rt priority {priority}: {} cycles recorded of {cycles} ({dropped} dropped by the recorder), {overruns} overruns",
        summary.states
    );
    println!(
        "  period deviation µs: p50 {:.0}  p99 {:.0}  max {:.0}",
        percentile(&deviation_us, 0.5),
        percentile(&deviation_us, 0.99),
        deviation_us.last().unwrap_or(&0.0)
    );
    for (what, v) in [("read (2 requests)", &read_us), ("write (2 requests)", &write_us)] {
        println!(
            "  {what} µs: p50 {:.0}  p99 {:.0}  max {:.0}",
            percentile(v, 0.5),
            percentile(v, 0.99),
            v.last().unwrap_or(&0.0)
        );
    }
    println!(
        "  a command's verdict ms: p50 {:.1}  max {:.1} over {}",
        percentile(&verdict_ms, 0.5),
        verdict_ms.last().unwrap_or(&0.0),
        verdict_ms.len()
    );
    // Each period that skipped a cycle is over 1.5 nominal ones, which the loop counts as late:
    // every missed cycle is reported when its count covers them.
    let counted = counted.map_or(0, |(from, to)| to - from);
    let verdict = if counted >= long_periods { "every missed cycle reported" } else { "MISSED CYCLES UNREPORTED" };
    println!(
        "  missed cycles: {skipped} never ran, in {long_periods} long periods; late cycles in the recording {late_seen}, counted by the loop {counted}: {verdict}"
    );
    Ok(())
}

fn summary(name: &str, mut ms: Vec<f64>) {
    ms.sort_by(f64::total_cmp);
    println!(
        "  {name}: median {:.1} ms, max {:.1} ms over {}",
        percentile(&ms, 0.5),
        ms.last().unwrap_or(&0.0),
        ms.len()
    );
}

fn faults(n: usize) -> Result<(), Error> {
    let (mut to_stop, mut to_coils) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let bench =
            start(vec![Fault::LinkDropAfter { after_s: 1.0 }], Servo::default(), 100.0, 0, Realtime::default())?;
        let dropped_at = loop {
            if bench.rig.state().link_dropped {
                break Instant::now();
            }
            std::thread::sleep(Duration::from_micros(200));
        };
        let stop = bench.supervisor.wait_until(Duration::from_secs(2), |s| s.stop.is_some()).ok_or("no stop")?;
        assert!(matches!(stop.stop.map(|s| s.reason), Some(StopReason::LinkLost { .. })));
        to_stop.push(dropped_at.elapsed().as_secs_f64() * 1e3);
        while bench.rig.state().coils != 0 {
            std::thread::sleep(Duration::from_micros(200));
        }
        to_coils.push(dropped_at.elapsed().as_secs_f64() * 1e3);
    }
    println!("link drop (watchdog 500 ms, request timeout 50 ms), {n} runs:");
    summary("to the stop (the loop's read fails)", to_stop);
    summary("to the rig's coils off (its watchdog)", to_coils);
    let (mut to_command, mut to_coils) = (Vec::new(), Vec::new());
    for _ in 0..n {
        let bench = start(Vec::new(), Servo::default(), 100.0, 0, Realtime::default())?;
        bench.supervisor.set_mode(&bench.lock, Mode::Keyboard)?;
        bench.supervisor.wait_until(Duration::from_secs(2), |s| s.status == ModeStatus::Keyboard).ok_or("no mode")?;
        bench.hold(0.2)?;
        let pressed = Instant::now();
        bench.supervisor.emergency_stop(Some(&bench.operator));
        bench.supervisor.wait_until(Duration::from_secs(2), |s| s.stop.is_some()).ok_or("no stop")?;
        to_command.push(pressed.elapsed().as_secs_f64() * 1e3);
        while bench.rig.state().coils != 0 {
            std::thread::sleep(Duration::from_micros(100));
        }
        to_coils.push(pressed.elapsed().as_secs_f64() * 1e3);
    }
    println!("emergency stop at 100 Hz, {n} runs:");
    summary("to the stop command published", to_command);
    summary("to the rig's coils off", to_coils);
    Ok(())
}

fn tracking(speed_percent: f64, servo_name: &str) -> Result<(), Error> {
    let servo = Servo::named(servo_name).ok_or("the servo model is hydraulic or ideal")?;
    let robot = Robot::builtin("kraft")?;
    let root = PathBuf::from(env!("CARGO_MANIFEST_DIR")).join("../../examples/chapter8/kraft_rectangle.toml");
    let task = Task::from_file(root)?;
    let planned = plan(&robot, &task, &PlanOptions::default(), &mut Job::unattended())?;
    let trajectory = Trajectory::from_radians(Header::named("rectangle"), &planned.points);
    let bench = start(Vec::new(), servo, 100.0, 0, Realtime::default())?;
    // The loop refuses a run until it has checked the sensors.
    bench.supervisor.wait_ready(Duration::from_secs(5)).ok_or("the sensors were not checked")?;
    let items = vec![RunItem::new("rectangle", &trajectory, None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent })?;
    loop {
        bench.supervisor.access().heartbeat(&bench.lock)?;
        if let Some(e) = bench.supervisor.next_event(Duration::from_millis(100))
            && let Event::RunFinished { summary } = e.event
        {
            let errors: Vec<String> = summary.max_tracking_error_deg.iter().map(|e| format!("{e:.2}")).collect();
            println!(
                "rectangle at {speed_percent} % ({servo_name} servo): {:?} after {:.2} s, {} points; max tracking error J1…J6 {} °",
                summary.end,
                summary.duration_s,
                summary.points,
                errors.join(" ")
            );
            return Ok(());
        }
    }
}

fn main() -> Result<(), Error> {
    let args: Vec<String> = std::env::args().skip(1).collect();
    let number = |i: usize, default: f64| args.get(i).and_then(|a| a.parse().ok()).unwrap_or(default);
    match args.first().map(String::as_str) {
        Some("jitter") => {
            let priority = args.get(4).map(|a| a.parse::<u8>()).transpose()?;
            jitter(
                number(1, 100.0),
                number(2, 60.0),
                number(3, 0.0) as u64,
                Realtime { priority, ..Realtime::default() },
            )
        }
        Some("faults") => faults(number(1, 20.0) as usize),
        Some("tracking") => tracking(number(1, 50.0), args.get(2).map_or("hydraulic", String::as_str)),
        _ => {
            Err("give jitter RATE SECONDS [SPIN_US [RT_PRIORITY]], faults N or tracking SPEED [hydraulic|ideal]".into())
        }
    }
}
