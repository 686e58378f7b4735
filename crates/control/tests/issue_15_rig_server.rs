//! Issue 15, items 3 and 4: the virtual rig fails safe on its Modbus side, over real TCP on
//! 127.0.0.1. Only the controlling master feeds the watchdog (a poller cannot keep the coils on,
//! a second master is refused with exception 6, a closed controller drops every coil, a
//! reconnect takes control back), and nothing a client sends stops the server (malformed
//! frames, random bytes, connections past the cap).
//!
//! Every wait is on a state, bounded in time; every request loop is bounded in count.

#![allow(clippy::unwrap_used)] // a test whose setup fails should panic right there

use std::io::{Read, Write};
use std::net::{SocketAddr, TcpStream};
use std::sync::mpsc::Receiver;
use std::time::{Duration, Instant};

use trajeto_control::io::{IoBoard, ModbusBoard, ModbusOptions, OutputImage};
use trajeto_control::rig::{MAX_CONNECTIONS, Notice, Rig, RigConfig, RigState};
use trajeto_kin::Robot;

/// Bound on any single wait for an answer or a state: generous, for a loaded machine.
const PATIENCE: Duration = Duration::from_secs(5);

fn rig(watchdog_ms: u64) -> (Rig, Receiver<Notice>) {
    let robot = Robot::builtin("kraft").unwrap();
    let config = RigConfig { watchdog_ms, ..RigConfig::for_robot(&robot) };
    let rig = Rig::start("127.0.0.1:0".parse().unwrap(), &robot, config, None).unwrap();
    let notices = rig.take_notices().unwrap();
    (rig, notices)
}

/// The rig's state once `until` holds, within [`PATIENCE`].
fn wait_for(rig: &Rig, what: &str, until: impl Fn(&RigState) -> bool) -> RigState {
    let end = Instant::now() + PATIENCE;
    loop {
        let state = rig.state();
        if until(&state) {
            return state;
        }
        assert!(Instant::now() < end, "not within {PATIENCE:?}: {what}; last state: {state:?}");
        std::thread::sleep(Duration::from_millis(2));
    }
}

/// A bare Modbus TCP client: request PDUs out, answer PDUs back.
struct Client {
    stream: TcpStream,
    transaction: u16,
}

impl Client {
    fn connect(address: SocketAddr) -> Self {
        let stream = TcpStream::connect(address).unwrap();
        stream.set_read_timeout(Some(PATIENCE)).unwrap();
        stream.set_nodelay(true).unwrap();
        Self { stream, transaction: 0 }
    }

    fn address(&self) -> SocketAddr {
        self.stream.local_addr().unwrap()
    }

    fn send(&mut self, unit: u8, pdu: &[u8]) {
        self.transaction = self.transaction.wrapping_add(1);
        let mut frame = self.transaction.to_be_bytes().to_vec();
        frame.extend([0, 0]);
        frame.extend(u16::try_from(pdu.len() + 1).unwrap().to_be_bytes());
        frame.push(unit);
        frame.extend_from_slice(pdu);
        self.stream.write_all(&frame).unwrap();
    }

    /// The answer's PDU, after checking its header.
    fn receive(&mut self) -> Vec<u8> {
        let mut header = [0u8; 7];
        self.stream.read_exact(&mut header).unwrap();
        assert_eq!(header[..4], [self.transaction.to_be_bytes(), [0, 0]].concat(), "{header:?}");
        let mut pdu = vec![0u8; usize::from(u16::from_be_bytes([header[4], header[5]])) - 1];
        self.stream.read_exact(&mut pdu).unwrap();
        pdu
    }

    fn ask(&mut self, pdu: &[u8]) -> Vec<u8> {
        self.ask_unit(1, pdu)
    }

    fn ask_unit(&mut self, unit: u8, pdu: &[u8]) -> Vec<u8> {
        self.send(unit, pdu);
        self.receive()
    }

    /// Writes coils 0–15 (function 15).
    fn write_coils(&mut self, coils: u16) -> Vec<u8> {
        let [high, low] = coils.to_be_bytes();
        self.ask(&[0x0f, 0, 0, 0, 16, 2, low, high])
    }

    /// Reads coils 0–15 (function 1).
    fn read_coils(&mut self) -> u16 {
        let pdu = self.ask(&[0x01, 0, 0, 0, 16]);
        assert_eq!(pdu[..2], [0x01, 2], "{pdu:?}");
        u16::from_le_bytes([pdu[2], pdu[3]])
    }

    /// The rig closed the connection (within [`PATIENCE`]) without answering: end of stream,
    /// or a reset when it left bytes unread.
    fn closed_by_the_rig(&mut self) -> bool {
        match self.stream.read(&mut [0u8; 1]) {
            Ok(n) => n == 0,
            Err(e) => matches!(e.kind(), std::io::ErrorKind::ConnectionReset | std::io::ErrorKind::ConnectionAborted),
        }
    }
}

const WROTE_COILS: [u8; 5] = [0x0f, 0, 0, 0, 16];
const KMC_AND_PRESSURE: u16 = 0b11;

fn notices(notices: &Receiver<Notice>) -> Vec<Notice> {
    notices.try_iter().collect()
}

#[test]
fn neither_reads_nor_the_rigs_own_registers_feed_the_watchdog() {
    let (rig, notices_rx) = rig(300);
    let mut controller = Client::connect(rig.address());
    assert_eq!(controller.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    let wrote = Instant::now();
    assert_eq!(rig.state().controller, Some(controller.address()));
    // A SCADA poller and the console's master panel keep talking; the controller is silent
    // (but connected).
    let mut poller = Client::connect(rig.address());
    let mut coils = KMC_AND_PRESSURE;
    for _ in 0..500 {
        coils = poller.read_coils();
        assert_eq!(poller.ask(&[0x06, 0, 100, 0x03, 0xe8])[0], 0x06, "the master target is taken");
        assert_eq!(poller.ask(&[0x05, 0, 100, 0, 0])[0], 0x05, "and the master's pressure cut");
        if coils == 0 {
            break;
        }
        std::thread::sleep(Duration::from_millis(10));
    }
    let dropped_after = wrote.elapsed();
    assert_eq!(coils, 0, "the poller kept the coils on");
    assert!(dropped_after >= Duration::from_millis(300), "dropped before the watchdog time: {dropped_after:?}");
    let state = rig.state();
    assert!(state.watchdog_tripped && state.controller.is_none() && !state.pressurised, "{state:?}");
    let tripped = Notice::WatchdogTripped { controller: controller.address(), watchdog_ms: 300 };
    assert!(notices(&notices_rx).contains(&tripped));
}

#[test]
fn a_second_master_is_refused_with_exception_6_and_changes_nothing() {
    let (rig, notices_rx) = rig(5000);
    let mut first = Client::connect(rig.address());
    assert_eq!(first.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    assert_eq!(first.ask(&[0x06, 0, 3, 0x07, 0xd0])[0], 0x06);
    let mut second = Client::connect(rig.address());
    assert_eq!(second.write_coils(0), [0x8f, 0x06]);
    assert_eq!(second.ask(&[0x06, 0, 3, 0, 1]), [0x86, 0x06]);
    assert_eq!(second.ask(&[0x10, 0, 0, 0, 1, 2, 0, 1]), [0x90, 0x06]);
    assert_eq!(second.ask(&[0x05, 0, 1, 0, 0]), [0x85, 0x06]);
    let state = rig.state();
    assert_eq!((state.coils, state.da_counts[3]), (KMC_AND_PRESSURE, 2000), "the refused writes changed nothing");
    assert_eq!((state.refused_writes, state.controller), (4, Some(first.address())));
    // Reads and the rig's own registers are open to anyone.
    assert_eq!(second.read_coils(), KMC_AND_PRESSURE);
    assert_eq!(second.ask(&[0x10, 0, 100, 0, 1, 2, 0x03, 0xe8])[0], 0x10);
    // The controller still controls.
    assert_eq!(first.write_coils(1), WROTE_COILS);
    assert_eq!(rig.state().coils, 1);
    let said: Vec<Notice> =
        notices(&notices_rx).into_iter().filter(|n| matches!(n, Notice::SecondMasterRefused { .. })).collect();
    assert_eq!(said, [Notice::SecondMasterRefused { peer: second.address(), controller: first.address() }], "once");
}

#[test]
fn the_controllers_closed_connection_drops_every_coil_and_frees_control() {
    let (rig, notices_rx) = rig(5000);
    let mut first = Client::connect(rig.address());
    assert_eq!(first.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    let gone = first.address();
    drop(first);
    // Long before the 5 s watchdog.
    let state = wait_for(&rig, "the coils drop", |s| s.coils == 0 && s.controller.is_none());
    assert!(!state.watchdog_tripped, "the close, not the watchdog: {state:?}");
    let mut next = Client::connect(rig.address());
    assert_eq!(next.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    assert_eq!(rig.state().controller, Some(next.address()));
    let said = notices(&notices_rx);
    assert!(said.contains(&Notice::ControllerGone { peer: gone }), "{said:?}");
    assert!(said.contains(&Notice::ControlTaken { peer: next.address() }), "{said:?}");
}

/// A client that timed out closes its connection and writes on a new one at once: the rig's
/// tasks may notice the old one's end after the new one's first write, whichever order they run.
#[test]
fn a_reconnecting_controller_takes_control_back_whatever_the_rig_noticed_first() {
    let (rig, _notices) = rig(5000);
    let mut old = Client::connect(rig.address());
    assert_eq!(old.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    for round in 0..100 {
        if round % 2 == 1 {
            // A write still unread when the client gives up on it.
            old.send(1, &[0x0f, 0, 0, 0, 16, 2, 3, 0]);
        }
        drop(old);
        let mut new = Client::connect(rig.address());
        assert_eq!(new.write_coils(KMC_AND_PRESSURE), WROTE_COILS, "round {round}");
        old = new;
    }
    let state = rig.state();
    assert_eq!((state.refused_writes, state.controller), (0, Some(old.address())), "{state:?}");

    // The same with the supervisor's own client: a new board after the old one is gone.
    drop(old);
    let outputs = OutputImage { analog_counts: [2048; 8], digital: KMC_AND_PRESSURE };
    for _ in 0..10 {
        let mut board = ModbusBoard::connect(rig.address(), ModbusOptions::default()).unwrap();
        board.write(&outputs).unwrap();
    }
    assert_eq!(rig.state().refused_writes, 0);
}

#[test]
fn the_watchdog_frees_control_for_the_next_writer() {
    let (rig, _notices) = rig(500);
    let mut first = Client::connect(rig.address());
    assert_eq!(first.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    let mut second = Client::connect(rig.address());
    assert_eq!(second.write_coils(KMC_AND_PRESSURE), [0x8f, 0x06]);
    wait_for(&rig, "the watchdog frees control", |s| s.controller.is_none() && s.coils == 0);
    assert_eq!(second.write_coils(KMC_AND_PRESSURE), WROTE_COILS);
    assert_eq!(rig.state().controller, Some(second.address()));
    // The first, silent for the watchdog time, is now the second master.
    assert_eq!(first.write_coils(0), [0x8f, 0x06]);
}

/// `hex` as bytes.
fn hex(text: &str) -> Vec<u8> {
    text.split_whitespace().map(|b| u8::from_str_radix(b, 16).unwrap()).collect()
}

/// The rig still answers a well-formed request on a new connection (once it has closed
/// enough of the earlier ones to be under its cap).
fn still_answers(rig: &Rig) {
    wait_for(rig, "room under the cap", |s| s.connections < MAX_CONNECTIONS);
    let mut client = Client::connect(rig.address());
    assert_eq!(client.ask(&[0x04, 0, 0, 0, 16]).len(), 2 + 32);
}

#[test]
fn malformed_frames_are_answered_or_closed_and_the_rig_answers_the_next_request() {
    let (rig, notices_rx) = rig(5000);
    let mut client = Client::connect(rig.address());
    // Requests that panic tokio-modbus 0.17's decoder, then the same connection goes on.
    client.stream.write_all(&hex("00 01 00 00 00 08 01 0f 00 00 00 64 01 00")).unwrap();
    client.transaction = 1;
    assert_eq!(client.receive(), [0x8f, 0x03]);
    assert_eq!(client.ask(&hex("10 00 00 9c 40 00")), [0x90, 0x03], "function 16, quantity 40000");
    assert_eq!(client.ask(&hex("0f 00 00 00 10 01 ff")), [0x8f, 0x03], "16 coils in 1 byte");
    assert_eq!(client.ask(&hex("2b 0e 01 00")), [0xab, 0x01], "an unknown function");
    assert_eq!(client.ask(&hex("03 00 00 00 00")), [0x83, 0x03], "quantity 0");
    assert_eq!(client.ask_unit(2, &hex("04 00 00 00 10")), [0x84, 0x0b], "another unit");
    assert_eq!(client.ask(&hex("04 00 00 00 10")).len(), 2 + 32);
    assert_eq!(rig.state().coils, 0, "nothing was written");

    // Broken headers close their connection.
    for broken in
        ["00 01 00 07 00 06 01 04 00 00 00 10", "00 01 00 00 00 00 01", "00 01 00 00 00 01 01", "00 01 00 00 00 ff 01"]
    {
        let mut client = Client::connect(rig.address());
        client.stream.write_all(&hex(broken)).unwrap();
        assert!(client.closed_by_the_rig(), "{broken}");
    }
    // A truncated frame: the rest never comes, and the rig gives up on it.
    let mut truncated = Client::connect(rig.address());
    truncated.stream.write_all(&hex("00 01 00 00 00 06 01 04 00")).unwrap();
    assert!(truncated.closed_by_the_rig());
    drop((client, truncated));
    still_answers(&rig);

    // Random bytes, each burst on a connection of its own.
    let mut state = 0x2545_F491_4F6C_DD1D_u64;
    let mut next = move || {
        state ^= state << 13;
        state ^= state >> 7;
        state ^= state << 17;
        state
    };
    for burst in 0..200 {
        let mut client = Client::connect(rig.address());
        let len = 1 + (next() % 300) as usize;
        let mut bytes: Vec<u8> = (0..len).map(|_| next() as u8).collect();
        if burst % 2 == 0 && len > 7 {
            // A valid header over a random PDU, where the PDU checks are.
            bytes[2..4].fill(0);
            let pdu_len = 1 + (next() % 253) as usize;
            bytes[4..6].copy_from_slice(&u16::try_from(pdu_len + 1).unwrap().to_be_bytes());
            bytes[7] = [1, 2, 3, 4, 5, 6, 15, 16][(next() % 8) as usize];
        }
        // The rig may close the connection before it has all of them.
        let _ = client.stream.write_all(&bytes);
        if burst % 20 == 19 {
            still_answers(&rig);
        }
    }
    still_answers(&rig);
    let said = notices(&notices_rx);
    assert!(said.iter().any(|n| matches!(n, Notice::MalformedRequest { function: 15, exception: 3, .. })), "{said:?}");
    assert!(said.iter().any(|n| matches!(n, Notice::BrokenFrame { .. })), "{said:?}");
}

#[test]
fn connections_past_the_cap_are_closed_at_once_and_the_rig_serves_on() {
    let (rig, notices_rx) = rig(5000);
    let mut open: Vec<Client> = (0..MAX_CONNECTIONS).map(|_| Client::connect(rig.address())).collect();
    wait_for(&rig, "every connection is served", |s| s.connections == MAX_CONNECTIONS);
    let mut extra: Vec<Client> = (0..8).map(|_| Client::connect(rig.address())).collect();
    for client in &mut extra {
        assert!(client.closed_by_the_rig());
    }
    let said = notices(&notices_rx);
    assert_eq!(said.iter().filter(|n| matches!(n, Notice::OverCapacity { .. })).count(), 8, "{said:?}");
    // The ones served still are, and a place freed is taken again.
    assert_eq!(open[0].ask(&[0x04, 0, 0, 0, 16]).len(), 2 + 32);
    open.truncate(MAX_CONNECTIONS - 1);
    wait_for(&rig, "a connection closed", |s| s.connections == MAX_CONNECTIONS - 1);
    still_answers(&rig);
    drop(open);
    wait_for(&rig, "every connection closed", |s| s.connections == 0);
}
