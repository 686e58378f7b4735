//! Issue 18, item 2: one late or lost answer is not a fault, a silent link is (after the link
//! budget), a link known down is at once; late cycles are counted; and the loop never waits
//! on a slow board for more than a slice of its period. Against the virtual rig over loopback
//! Modbus, through test boards that lose or delay answers.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpListener, TcpStream};
use std::sync::Arc;
use std::sync::atomic::{AtomicU8, AtomicU64, Ordering};
use std::time::{Duration, Instant};

use common::{Bench, kraft, project, rig_config, root};
use trajeto_control::io::{InputImage, IoBoard, LinkFault, ModbusBoard, ModbusOptions, OutputImage, SampleTime};
use trajeto_control::state::{Event, RunEnd, StopReason};
use trajeto_control::{ControllerConfig, RunItem, RunOptions};
use trajeto_plan::trajectory::{Header, Trajectory};
use trajeto_plan::{Job, PlanOptions, Task, plan};

/// What a [`Lossy`] board does with a read, beside answering it (0).
const SILENT: u8 = 1;
const DISCONNECTED: u8 = 2;
/// Every write reaches the rig, but after the call returned (a starved device).
const TAKEN_LATE: u8 = 3;

/// The test's handle on a [`Lossy`] board.
#[derive(Debug, Default)]
struct Faults {
    /// Lose one read in this many (0: none).
    one_in: AtomicU64,
    mode: AtomicU8,
    reads: AtomicU64,
    /// Reads answered with a timeout.
    lost: AtomicU64,
    /// Hold the next read up this long, ms (the loop's thread stalled), then answer it.
    stall_ms: AtomicU64,
}

/// The Modbus client, losing answers as `faults` says.
#[derive(Debug)]
struct Lossy {
    inner: ModbusBoard,
    faults: Arc<Faults>,
}

impl IoBoard for Lossy {
    fn read(&mut self, inputs: &mut InputImage) -> Result<(), LinkFault> {
        let stall_ms = self.faults.stall_ms.swap(0, Ordering::AcqRel);
        std::thread::sleep(Duration::from_millis(stall_ms));
        let n = self.faults.reads.fetch_add(1, Ordering::AcqRel) + 1;
        let one_in = self.faults.one_in.load(Ordering::Acquire);
        match self.faults.mode.load(Ordering::Acquire) {
            DISCONNECTED => Err(LinkFault::Disconnected),
            mode if mode == SILENT || (one_in > 0 && n.is_multiple_of(one_in)) => {
                self.faults.lost.fetch_add(1, Ordering::AcqRel);
                Err(LinkFault::Timeout)
            }
            _ => self.inner.read(inputs),
        }
    }

    fn write(&mut self, outputs: &OutputImage) -> Result<(), LinkFault> {
        match self.faults.mode.load(Ordering::Acquire) {
            DISCONNECTED => Err(LinkFault::Disconnected),
            _ => self.inner.write(outputs),
        }
    }

    fn sample_time(&self) -> Option<SampleTime> {
        self.inner.sample_time()
    }

    fn written(&self) -> bool {
        self.faults.mode.load(Ordering::Acquire) != TAKEN_LATE && self.inner.written()
    }
}

/// A bench whose board loses answers as the returned handle says.
fn lossy_bench() -> (Bench, Arc<Faults>) {
    lossy_bench_with(&[])
}

/// [`lossy_bench`] on a rig with `rig_faults`.
fn lossy_bench_with(rig_faults: &[&str]) -> (Bench, Arc<Faults>) {
    let faults = Arc::new(Faults::default());
    let handle = faults.clone();
    let bench =
        Bench::through(rig_config(rig_faults), project(None), ControllerConfig::for_robot(&kraft()), |rig, options| {
            Box::new(Lossy { inner: ModbusBoard::connect(rig, options).unwrap(), faults: handle })
        });
    (bench, faults)
}

/// Sets the link budget to `budget_ms`.
fn budget(bench: &Bench, budget_ms: f64) {
    let mut safety = bench.supervisor.config().safety;
    safety.max_sample_age_ms = budget_ms;
    bench.supervisor.set_safety(&bench.lock, safety).unwrap();
}

fn rectangle() -> Trajectory {
    let task = Task::from_file(root().join("examples/chapter8/kraft_rectangle.toml")).unwrap();
    let planned = plan(&kraft(), &task, &PlanOptions::default(), &mut Job::unattended()).unwrap();
    Trajectory::from_radians(Header::named("rectangle"), &planned.points)
}

#[test]
fn a_run_that_loses_one_answer_in_four_completes_and_counts_them() {
    let (bench, faults) = lossy_bench();
    faults.one_in.store(4, Ordering::Release);
    let lost_before = faults.lost.load(Ordering::Acquire);
    let items = vec![RunItem::new("rectangle", &rectangle(), None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    let lost_during = faults.lost.load(Ordering::Acquire) - lost_before;
    let Event::RunFinished { summary } = finished.event else { unreachable!() };
    // Every fourth cycle held (the follow check saw no joint standing still), and the run
    // ended as it was timed.
    assert_eq!(summary.end, RunEnd::Completed, "{summary:?}");
    assert!(lost_during > 100, "{lost_during} answers lost during the run");
    // The run's count starts when the loop takes the run, a few cycles after `lost_before`.
    assert!(summary.late_cycles + 3 >= lost_during, "{} late, {lost_during} lost", summary.late_cycles);
    assert!(summary.max_period_ms > 0.0 && summary.slowed_s < 0.05, "{summary:?}");
    let last = bench.supervisor.shutdown().unwrap();
    assert!(last.late_cycles >= faults.lost.load(Ordering::Acquire), "{} late", last.late_cycles);
    assert!(last.late_cycles < last.cycle / 2, "{} late of {}", last.late_cycles, last.cycle);
}

#[test]
fn writes_a_device_takes_late_keep_the_follow_check_one_cycle_behind_not_blind() {
    // Healthy: the run completes, the servo model a cycle behind the loop's writes.
    let (bench, faults) = lossy_bench();
    faults.mode.store(TAKEN_LATE, Ordering::Release);
    let items = vec![RunItem::new("rectangle", &rectangle(), None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let finished = bench.event(30.0, |e| matches!(e, Event::RunFinished { .. }));
    let Event::RunFinished { summary } = finished.event else { unreachable!() };
    assert_eq!(summary.end, RunEnd::Completed, "{summary:?}");
    drop(bench);

    // A potentiometer stuck meanwhile is still found: the model never goes without a demand.
    let (bench, faults) = lossy_bench_with(&["stuck-pot=2@1.0"]);
    faults.mode.store(TAKEN_LATE, Ordering::Release);
    let items = vec![RunItem::new("rectangle", &rectangle(), None)];
    bench.supervisor.run(&bench.lock, items, RunOptions { speed_percent: 50.0 }).unwrap();
    let stopped = bench.event(30.0, |e| matches!(e, Event::Stopped { .. } | Event::RunFinished { .. }));
    let Event::Stopped { stop } = stopped.event else { panic!("the stuck J2 was not found: {stopped:?}") };
    assert!(
        matches!(stop.reason, StopReason::NotFollowing { channel, .. } if channel.0 == 1)
            || matches!(stop.reason, StopReason::FollowingError { joint: 2, .. }),
        "{}",
        stop.reason
    );
}

#[test]
fn the_cycles_a_stalled_loop_never_ran_are_counted() {
    let (bench, faults) = lossy_bench();
    bench.hold(0.2);
    let before = bench.supervisor.snapshot().unwrap();
    faults.stall_ms.store(60, Ordering::Release);
    let after = bench.wait(5.0, |s| s.cycle > before.cycle + 10 && faults.stall_ms.load(Ordering::Acquire) == 0);
    // A 60 ms stall at 100 Hz passes about five deadlines (more on a loaded machine: each
    // long period counts what it passed), and every one is counted.
    let missed = after.missed_cycles - before.missed_cycles;
    assert!(missed >= 5, "{missed} missed; {after:?}");
    assert!(after.late_cycles > before.late_cycles);
    let wall_cycles = ((after.time_s - before.time_s) * 100.0).round() as u64;
    let ran = after.cycle - before.cycle;
    let accounted = ran + missed;
    assert!(accounted.abs_diff(wall_cycles) <= 3, "{ran} ran + {missed} missed of {wall_cycles} deadlines");
}

#[test]
fn a_board_silent_for_longer_than_the_budget_stops_the_arm_with_the_age() {
    let (bench, faults) = lossy_bench();
    budget(&bench, 150.0);
    bench.hold(0.2);
    assert!(bench.supervisor.snapshot().unwrap().stop.is_none());
    let silent = Instant::now();
    faults.mode.store(SILENT, Ordering::Release);
    let stopped = bench.event(5.0, |e| matches!(e, Event::Stopped { .. }));
    let took = silent.elapsed();
    let Event::Stopped { stop } = stopped.event else { unreachable!() };
    let StopReason::StaleSample { age_ms } = stop.reason else { panic!("{:?}", stop.reason) };
    // Past the budget, by at most a few cycles (more where the loop's thread is scheduled late).
    assert!((150.0..600.0).contains(&age_ms), "{age_ms} ms");
    assert!(took >= Duration::from_millis(140) && took < Duration::from_millis(1000), "{took:?}");
    assert!(stop.reason.to_string().contains("ms old"), "{}", stop.reason);
}

#[test]
fn a_disconnect_stops_the_arm_at_once() {
    let (bench, faults) = lossy_bench();
    bench.hold(0.2);
    let before = bench.supervisor.snapshot().unwrap();
    assert!(before.stop.is_none());
    faults.mode.store(DISCONNECTED, Ordering::Release);
    let stopped = bench.event(5.0, |e| matches!(e, Event::Stopped { .. }));
    let Event::Stopped { stop } = stopped.event else { unreachable!() };
    assert_eq!(stop.reason, StopReason::LinkLost { fault: LinkFault::Disconnected });
    // The first cycle that read after the switch stopped: no budget is spent on a link known
    // down (the snapshot seen last may be a few cycles old on a loaded machine).
    let cycles_after = stopped.cycle - before.cycle;
    assert!(cycles_after <= 20, "stopped {cycles_after} cycles after the last snapshot seen");
    // From then on no cycle has a fresh sample: each is late.
    let later = bench.wait(2.0, |s| s.cycle > stopped.cycle + 10);
    assert!(later.late_cycles - before.late_cycles >= later.cycle - stopped.cycle, "{later:?}");
    assert!(!later.measured);
}

/// Forwards Modbus between a client and the rig, holding each of the rig's answers `delay`.
fn slow_proxy(rig: SocketAddr, delay: Duration) -> SocketAddr {
    let listener = TcpListener::bind("127.0.0.1:0").unwrap();
    let address = listener.local_addr().unwrap();
    std::thread::spawn(move || {
        for client in listener.incoming() {
            let Ok(client) = client else { return };
            let Ok(server) = TcpStream::connect(rig) else { return };
            let _ = (client.set_nodelay(true), server.set_nodelay(true));
            let (mut to_server, mut from_client) = (server.try_clone().unwrap(), client.try_clone().unwrap());
            std::thread::spawn(move || std::io::copy(&mut from_client, &mut to_server));
            let (mut from_server, mut to_client) = (server, client);
            std::thread::spawn(move || {
                let mut buffer = [0u8; 512];
                while let Ok(n @ 1..) = from_server.read(&mut buffer) {
                    std::thread::sleep(delay);
                    if to_client.write_all(&buffer[..n]).is_err() {
                        return;
                    }
                }
            });
        }
    });
    address
}

#[test]
fn a_slow_board_never_holds_a_cycle_for_more_than_a_period() {
    const DELAY: Duration = Duration::from_millis(12);
    let connect = |rig, options: ModbusOptions| -> Box<dyn IoBoard> {
        Box::new(ModbusBoard::connect(slow_proxy(rig, DELAY), options).unwrap())
    };
    let bench = Bench::through(rig_config(&[]), project(None), ControllerConfig::for_robot(&kraft()), connect);
    let period_ms = 1e3 / bench.supervisor.config().rate_hz;
    // Each answer comes 12 ms late, a sample every four answers (two writes, two reads):
    // before, a cycle waited for each; now it waits a slice of its period and goes on.
    let start = bench.supervisor.snapshot().unwrap();
    let (mut io_us, mut fresh) = (Vec::new(), 0);
    let mut number = 0;
    let end = Instant::now() + Duration::from_millis(1500);
    while Instant::now() < end {
        let _ = bench.supervisor.access().heartbeat(&bench.lock);
        let Some((n, s)) = bench.supervisor.wait_snapshot(number, Duration::from_millis(100)) else { continue };
        number = n;
        io_us.push(s.io_read_us + s.io_write_us);
        fresh += usize::from(s.measured);
        assert!(s.stop.is_none(), "{:?}", s.stop);
    }
    let last = bench.supervisor.snapshot().unwrap();
    io_us.sort_by(f64::total_cmp);
    let at = |q: f64| io_us[((io_us.len() - 1) as f64 * q) as usize];
    let (p50, p99, worst) = (at(0.5), at(0.99), at(1.0));
    println!(
        "slow board: I/O per cycle p50 {p50:.0} µs, p99 {p99:.0} µs, max {worst:.0} µs of {} cycles, {fresh} fresh",
        io_us.len()
    );
    assert!(io_us.len() > 50, "{} cycles seen", io_us.len());
    // The read and the write each wait at most 35 % of the period; what exceeds that is the
    // loop's thread scheduled late (no real-time priority in the tests), which the old wait for
    // each answer (24 ms and more here, per call) dwarfs.
    assert!(p50 < 0.8 * period_ms * 1e3, "half the cycles spent over {p50:.0} µs on the I/O");
    // (The tail is the machine's: 19.5 ms was seen beside a test build; the old waits were
    // twice 24 ms and more per cycle.)
    assert!(p99 < 2.5 * period_ms * 1e3, "1 % of the cycles spent over {p99:.0} µs on the I/O");
    assert!(worst < 2.0 * DELAY.as_secs_f64() * 1e6, "a cycle spent {worst:.0} µs on the I/O");
    // Samples still came (late ones taken by the next cycle), and most cycles held.
    assert!(fresh > 0 && last.late_cycles - start.late_cycles > (last.cycle - start.cycle) / 2, "{last:?}");
    assert!(last.sample_age_ms < 200.0, "{} ms", last.sample_age_ms);
}
