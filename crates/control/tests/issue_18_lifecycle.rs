//! Issue 18, item 4: the loop's lifecycle through a link that fails and recovers. A TCP proxy
//! between the Modbus client and the rig cuts every connection and, while unplugged, closes
//! each new one at once; the rig's own state says what the arm did meanwhile.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

mod common;

use std::net::{Shutdown, SocketAddr, TcpListener, TcpStream};
use std::sync::atomic::{AtomicBool, Ordering};
use std::sync::{Arc, Mutex};
use std::thread::JoinHandle;

use common::{Bench, kraft, project, rig_config};
use trajeto_control::ControllerConfig;
use trajeto_control::io::ModbusBoard;
use trajeto_control::state::{Event, Jog, Lifecycle, Mode, ModeStatus, StopReason};

/// A cable that the test can pull out and plug back in.
struct Proxy {
    address: SocketAddr,
    unplugged: Arc<AtomicBool>,
    /// Both ends of every connection it carries, to cut them.
    carried: Arc<Mutex<Vec<TcpStream>>>,
    stop: Arc<AtomicBool>,
    accepter: Option<JoinHandle<()>>,
}

impl Proxy {
    fn to(target: SocketAddr) -> Self {
        let listener = TcpListener::bind("127.0.0.1:0").unwrap();
        let address = listener.local_addr().unwrap();
        let unplugged = Arc::new(AtomicBool::new(false));
        let carried = Arc::new(Mutex::new(Vec::new()));
        let stop = Arc::new(AtomicBool::new(false));
        let (unplugged_, carried_, stop_) = (unplugged.clone(), carried.clone(), stop.clone());
        let accepter = std::thread::spawn(move || {
            for client in listener.incoming() {
                if stop_.load(Ordering::Acquire) {
                    break;
                }
                let Ok(client) = client else { continue };
                if unplugged_.load(Ordering::Acquire) {
                    continue; // dropped: closed at once
                }
                let Ok(device) = TcpStream::connect(target) else { continue };
                for (mut from, mut to) in [
                    (client.try_clone().unwrap(), device.try_clone().unwrap()),
                    (device.try_clone().unwrap(), client.try_clone().unwrap()),
                ] {
                    std::thread::spawn(move || {
                        let _ = std::io::copy(&mut from, &mut to);
                        let _ = to.shutdown(Shutdown::Both);
                    });
                }
                carried_.lock().unwrap().extend([client, device]);
            }
        });
        Self { address, unplugged, carried, stop, accepter: Some(accepter) }
    }

    fn unplug(&self) {
        self.unplugged.store(true, Ordering::Release);
        for stream in self.carried.lock().unwrap().drain(..) {
            let _ = stream.shutdown(Shutdown::Both);
        }
    }

    fn plug(&self) {
        self.unplugged.store(false, Ordering::Release);
    }
}

impl Drop for Proxy {
    fn drop(&mut self) {
        self.stop.store(true, Ordering::Release);
        let _ = TcpStream::connect(self.address); // wakes the accepter
        self.unplug();
        if let Some(accepter) = self.accepter.take() {
            let _ = accepter.join();
        }
    }
}

/// The next lifecycle change, which must be `from` → `to`.
fn changes(bench: &Bench, from: Lifecycle, to: Lifecycle) {
    let event = bench.event(10.0, |e| matches!(e, Event::Lifecycle { .. }));
    assert_eq!(event.event, Event::Lifecycle { from, to }, "at {:.2} s", event.time_s);
    bench.wait(2.0, |s| s.lifecycle == to);
}

#[test]
fn a_link_that_fails_and_recovers_goes_from_active_to_error_and_back_through_inactive() {
    let mut proxy = None;
    let bench =
        Bench::through(rig_config(&[]), project(None), ControllerConfig::for_robot(&kraft()), |rig, options| {
            let cable = Proxy::to(rig);
            let board = ModbusBoard::connect(cable.address, options).unwrap();
            proxy = Some(cable);
            Box::new(board)
        });
    let proxy = proxy.unwrap();

    // Connected: the board's first answer makes the loop inactive, outputs parked.
    let first = bench.event(5.0, |e| matches!(e, Event::Link { .. }));
    assert_eq!(first.event, Event::Link { connected: true, connections: 1 });
    changes(&bench, Lifecycle::Unconfigured, Lifecycle::Inactive);
    assert!(!bench.rig.state().pressurised, "inactive: pressure off");

    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    changes(&bench, Lifecycle::Inactive, Lifecycle::Active);
    bench.wait(5.0, |s| s.settled);

    // The cable is pulled while a mode drives: a stop, from active to error.
    proxy.unplug();
    let down = bench.event(5.0, |e| matches!(e, Event::Link { .. }));
    assert!(matches!(down.event, Event::Link { connected: false, .. }), "{down:?}");
    let stop = bench.wait(2.0, |s| s.stop.is_some()).stop.unwrap();
    assert!(matches!(stop.reason, StopReason::LinkLost { .. }), "{stop:?}");
    changes(&bench, Lifecycle::Active, Lifecycle::Error);
    // The arm: the rig dropped its coils when the controlling connection closed.
    let end = std::time::Instant::now() + std::time::Duration::from_secs(5);
    while bench.rig.state().pressurised {
        assert!(std::time::Instant::now() < end, "the rig stayed pressurised: {:?}", bench.rig.state());
        bench.hold(0.05);
    }

    // Not acknowledged while the link is down: the stop would come back with the next read.
    let refused = bench.supervisor.acknowledge(&bench.lock);
    assert!(refused.as_ref().is_err_and(|e| e.to_string().contains("no good sample")), "{refused:?}");
    bench.hold(0.3);
    assert_eq!(bench.supervisor.snapshot().unwrap().lifecycle, Lifecycle::Error);

    // Plugged back: a visible reconnect; acknowledged, inactive.
    proxy.plug();
    let up = bench.event(10.0, |e| matches!(e, Event::Link { connected: true, .. }));
    let Event::Link { connections, .. } = up.event else { unreachable!() };
    assert!(connections >= 2, "a reconnect is a new connection: {up:?}");
    bench.supervisor.acknowledge(&bench.lock).unwrap();
    changes(&bench, Lifecycle::Error, Lifecycle::Inactive);

    // And the arm can be driven again: the rig's true joint moves.
    bench.supervisor.set_mode(&bench.lock, Mode::Keyboard).unwrap();
    changes(&bench, Lifecycle::Inactive, Lifecycle::Active);
    bench.wait(5.0, |s| s.settled && s.status == ModeStatus::Keyboard);
    let before = bench.rig.state().slave_deg[0];
    bench.supervisor.jog(&bench.lock, Jog::Joint { joint: 0, step_deg: 5.0 }).unwrap();
    bench.wait(5.0, |_| (bench.rig.state().slave_deg[0] - before - 5.0).abs() < 0.5);
    bench.supervisor.set_mode(&bench.lock, Mode::Idle).unwrap();
    changes(&bench, Lifecycle::Active, Lifecycle::Inactive);
}
