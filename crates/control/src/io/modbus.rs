//! A Modbus TCP board: the client runs on a thread of its own with a single-threaded tokio
//! runtime, and the control loop exchanges fixed-size images with it through one shared slot.
//!
//! The pipeline, and why: under load a loopback round trip to another process often takes
//! longer than a control period, and a loop that waits for it misses its own deadline. So the
//! loop never waits on the network beyond a bounded slice of its period:
//!
//! - [`IoBoard::read`] asks for a sample and waits at most [`ModbusOptions::cycle_wait`] for
//!   it. An answer that comes later is not lost: it is kept, with the time it arrived, and the
//!   next cycle takes it if nothing newer came (so the loop judges each sample once, at its own
//!   time). No answer in the slice is [`LinkFault::Timeout`] for this cycle only: the loop holds
//!   its outputs and counts the cycle late.
//! - [`IoBoard::write`] leaves the outputs in the slot and waits at most `cycle_wait` for the
//!   client to have written them (so that, as long as the link keeps up, the safety layer's
//!   servo model starts the new demand when the rig has it); the client writes the newest
//!   outputs before its next read (an older set not yet written is replaced: only the last
//!   approved outputs matter).
//! - The client waits for each request up to [`ModbusOptions::request_timeout`] (the link
//!   budget): a late answer keeps the connection (a reconnect would drop the rig's coils), and
//!   only a request unanswered for the whole budget drops it and reconnects.
//! - A broken or refused connection is [`LinkFault::Disconnected`] at once, to both calls: the
//!   link is known down.
//!
//! So a cycle spends at most `cycle_wait` in each of `read` and `write` (35 % of the period
//! each, as [`crate::Connection::new`] sets it). The loop's side never allocates; the client's
//! side allocates what tokio-modbus needs.

use std::net::{SocketAddr, ToSocketAddrs};
use std::sync::{Arc, Condvar, Mutex, MutexGuard};
use std::thread::JoinHandle;
use std::time::{Duration, Instant};

use tokio::net::TcpStream;
use tokio_modbus::client::{Context, Reader, Writer, tcp};
use tokio_modbus::{ExceptionCode, Slave};

use super::map::{COILS, DISCRETE_INPUTS, HOLDING_REGISTERS, INPUT_REGISTERS, UNIT_ID};
use super::{
    ANALOG_INPUTS, DIGITAL_INPUTS, DIGITAL_OUTPUTS, InputImage, IoBoard, LinkFault, OutputImage, SampleTime, bit,
};
use crate::ControlError;
use crate::mutex::lock;

/// Timeouts of a [`ModbusBoard`].
#[derive(Debug, Clone, Copy, PartialEq)]
pub struct ModbusOptions {
    /// Longest wait for one request's answer, on the client's thread: the link budget. A
    /// request unanswered this long drops the connection. Default 100 ms.
    pub request_timeout: Duration,
    /// Longest the loop waits for a sample in one cycle (a later answer is the next cycle's
    /// sample), and for its write. Default 3.5 ms, 35 % of a 100 Hz period; [`crate::Connection::new`] sets it
    /// from the loop's rate.
    pub cycle_wait: Duration,
    /// Longest wait for a connection. Default 200 ms.
    pub connect_timeout: Duration,
    /// Least time between two connection attempts after a failure. Default 250 ms.
    pub reconnect_interval: Duration,
    /// The client thread's `SCHED_FIFO` priority (`None`: normal scheduling): the loop's own,
    /// when it has one, since a loop at real-time priority waits on a client that starves
    /// behind the machine's other work (measured: BENCHMARKS.md, "CMK under load").
    pub priority: Option<u8>,
}

impl Default for ModbusOptions {
    fn default() -> Self {
        Self {
            request_timeout: Duration::from_millis(100),
            cycle_wait: Duration::from_micros(3500),
            connect_timeout: Duration::from_millis(200),
            reconnect_interval: Duration::from_millis(250),
            priority: None,
        }
    }
}

/// `modbus://HOST:PORT` (or `HOST:PORT`) as a socket address.
pub fn parse_modbus_url(url: &str) -> Result<SocketAddr, ControlError> {
    let bad = |problem| ControlError::BadAddress { url: url.to_string(), problem };
    let rest = url.strip_prefix("modbus://").unwrap_or(url);
    if rest.is_empty() || !rest.contains(':') {
        return Err(bad("give modbus://HOST:PORT"));
    }
    rest.to_socket_addrs()
        .map_err(|_| bad("the host or port is not valid"))?
        .next()
        .ok_or(bad("the host has no address"))
}

/// A read's answer: the number of the loop's request it answers, and when it was made.
#[derive(Debug, Clone, Copy)]
struct Answer {
    seq: u64,
    result: Result<InputImage, LinkFault>,
    time: SampleTime,
}

/// What the loop and the client thread share (fixed size: the loop's side never allocates).
#[derive(Debug, Default)]
struct Slot {
    /// Outputs the client has not written yet (the newest only).
    outputs: Option<OutputImage>,
    /// Output sets the loop left so far, and the number of the last the client wrote.
    writes: u64,
    written: u64,
    /// Reads the loop asked for so far.
    asked: u64,
    /// The newest answered read.
    sample: Option<Answer>,
    /// The last exchange's fault when it says the link is down or refuses us (not a timeout):
    /// both calls report it at once. Cleared by the next exchange that succeeds.
    known_fault: Option<LinkFault>,
    /// Connections the client made so far: one more is a reconnect.
    connections: u64,
    /// The board is gone: the client ends.
    closed: bool,
}

#[derive(Debug, Default)]
struct Shared {
    slot: Mutex<Slot>,
    changed: Condvar,
}

impl Shared {
    fn wait<'a>(&self, slot: MutexGuard<'a, Slot>, timeout: Option<Duration>) -> MutexGuard<'a, Slot> {
        match timeout {
            None => self.changed.wait(slot).unwrap_or_else(|p| p.into_inner()),
            Some(t) => self.changed.wait_timeout(slot, t).map_or_else(|p| p.into_inner().0, |(g, _)| g),
        }
    }
}

/// A remote I/O module (or the rig) over Modbus TCP.
#[derive(Debug)]
pub struct ModbusBoard {
    address: SocketAddr,
    shared: Arc<Shared>,
    cycle_wait: Duration,
    /// The number of the last answer the loop took (each is judged once).
    taken: u64,
    /// When the last sample taken was asked for and answered.
    last_sample: Option<SampleTime>,
    /// The client's connections as the last read saw them.
    connections: u64,
    /// The last write was written within its call.
    written: bool,
    thread: Option<JoinHandle<()>>,
}

impl ModbusBoard {
    /// Connects to the device at `address` (the first connection is made before this returns,
    /// so a wrong address fails here rather than as a link fault in the first cycle).
    pub fn connect(address: SocketAddr, options: ModbusOptions) -> Result<Self, ControlError> {
        let shared = Arc::new(Shared::default());
        let (ready_tx, ready_rx) = std::sync::mpsc::sync_channel::<std::io::Result<()>>(1);
        let client = shared.clone();
        let thread = std::thread::Builder::new()
            .name("trajeto-modbus".into())
            .spawn(move || client_thread(address, options, &client, ready_tx))
            .map_err(ControlError::Thread)?;
        let connected = ready_rx.recv().unwrap_or_else(|_| Err(std::io::ErrorKind::BrokenPipe.into()));
        let cycle_wait = options.cycle_wait;
        let board = Self {
            address,
            shared,
            cycle_wait,
            taken: 0,
            last_sample: None,
            connections: 1,
            written: false,
            thread: Some(thread),
        };
        connected.map_err(|source| ControlError::Connect { address: address.to_string(), source })?;
        Ok(board)
    }

    pub fn address(&self) -> SocketAddr {
        self.address
    }
}

impl IoBoard for ModbusBoard {
    /// Asks for a sample and waits up to `cycle_wait` for it; without it, takes a late answer
    /// that came since the last call, or gives [`LinkFault::Timeout`] for this cycle.
    fn read(&mut self, inputs: &mut InputImage) -> Result<(), LinkFault> {
        let deadline = Instant::now() + self.cycle_wait;
        let mut slot = lock(&self.shared.slot);
        slot.asked += 1;
        let wanted = slot.asked;
        self.shared.changed.notify_all();
        loop {
            self.connections = slot.connections;
            if let Some(fault) = slot.known_fault {
                return Err(fault);
            }
            if slot.sample.is_some_and(|a| a.seq >= wanted) {
                break;
            }
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            slot = self.shared.wait(slot, Some(left));
        }
        let answer = slot.sample.filter(|a| a.seq > self.taken).ok_or(LinkFault::Timeout)?;
        self.taken = answer.seq;
        *inputs = answer.result?;
        self.last_sample = Some(answer.time);
        Ok(())
    }

    /// Leaves `outputs` for the client to write next, and waits up to `cycle_wait` for it to
    /// have written them (a slower write still goes out, after this returns).
    fn write(&mut self, outputs: &OutputImage) -> Result<(), LinkFault> {
        let deadline = Instant::now() + self.cycle_wait;
        let mut slot = lock(&self.shared.slot);
        if let Some(fault) = slot.known_fault {
            return Err(fault);
        }
        slot.outputs = Some(*outputs);
        slot.writes += 1;
        let wanted = slot.writes;
        self.shared.changed.notify_all();
        while slot.written < wanted && slot.known_fault.is_none() {
            let left = deadline.saturating_duration_since(Instant::now());
            if left.is_zero() {
                break;
            }
            slot = self.shared.wait(slot, Some(left));
        }
        self.written = slot.written >= wanted;
        Ok(())
    }

    fn sample_time(&self) -> Option<SampleTime> {
        self.last_sample
    }

    fn connections(&self) -> u64 {
        self.connections
    }

    fn written(&self) -> bool {
        self.written
    }
}

impl Drop for ModbusBoard {
    fn drop(&mut self) {
        lock(&self.shared.slot).closed = true;
        self.shared.changed.notify_all();
        if let Some(thread) = self.thread.take() {
            let _ = thread.join();
        }
    }
}

/// The client's connection, kept across jobs and dropped after any failure.
struct Link {
    address: SocketAddr,
    options: ModbusOptions,
    context: Option<Context>,
    last_attempt: Option<Instant>,
    /// Connections made so far.
    connections: u64,
}

impl Link {
    async fn connect(&mut self) -> std::io::Result<()> {
        self.last_attempt = Some(Instant::now());
        let stream = tokio::time::timeout(self.options.connect_timeout, TcpStream::connect(self.address))
            .await
            .map_err(|_| std::io::Error::from(std::io::ErrorKind::TimedOut))??;
        // Small requests back to back: Nagle's algorithm would hold each one for an ACK.
        stream.set_nodelay(true)?;
        self.context = Some(tcp::attach_slave(stream, Slave(UNIT_ID)));
        self.connections += 1;
        Ok(())
    }

    async fn context(&mut self) -> Result<&mut Context, LinkFault> {
        if self.context.is_none() {
            let too_soon = self.last_attempt.is_some_and(|t| t.elapsed() < self.options.reconnect_interval);
            if too_soon || self.connect().await.is_err() {
                return Err(LinkFault::Disconnected);
            }
        }
        self.context.as_mut().ok_or(LinkFault::Disconnected)
    }

    /// Writes `outputs` (`Some`) or reads the inputs (`None`).
    async fn run(&mut self, outputs: Option<OutputImage>) -> Result<InputImage, LinkFault> {
        let timeout = self.options.request_timeout;
        let result = async {
            let context = self.context().await?;
            match outputs {
                None => {
                    let (first, count) = INPUT_REGISTERS;
                    let registers = answer(timeout, context.read_input_registers(first, count)).await?;
                    let (first, count) = DISCRETE_INPUTS;
                    let lines = answer(timeout, context.read_discrete_inputs(first, count)).await?;
                    image(&registers, &lines)
                }
                Some(outputs) => {
                    let (first, _) = HOLDING_REGISTERS;
                    answer(timeout, context.write_multiple_registers(first, &outputs.analog_counts)).await?;
                    let coils: [bool; DIGITAL_OUTPUTS] = std::array::from_fn(|i| bit(outputs.digital, i));
                    answer(timeout, context.write_multiple_coils(COILS.0, &coils)).await?;
                    Ok(InputImage::default())
                }
            }
        }
        .await;
        // After a timeout or a broken connection, a late answer could be taken for the next
        // request's: start over on a new connection.
        if matches!(result, Err(LinkFault::Timeout | LinkFault::Disconnected | LinkFault::Malformed)) {
            self.context = None;
        }
        result
    }
}

/// One request's answer within `timeout`.
async fn answer<T>(
    timeout: Duration,
    request: impl std::future::Future<Output = tokio_modbus::Result<T>>,
) -> Result<T, LinkFault> {
    match tokio::time::timeout(timeout, request).await {
        Err(_) => Err(LinkFault::Timeout),
        Ok(Err(_)) => Err(LinkFault::Disconnected),
        Ok(Ok(Err(code))) => Err(LinkFault::Exception { code: exception_code(code) }),
        Ok(Ok(Ok(value))) => Ok(value),
    }
}

fn exception_code(code: ExceptionCode) -> u8 {
    u8::from(code)
}

fn image(registers: &[u16], lines: &[bool]) -> Result<InputImage, LinkFault> {
    if registers.len() != ANALOG_INPUTS || lines.len() < DIGITAL_INPUTS {
        return Err(LinkFault::Malformed);
    }
    let mut inputs = InputImage::default();
    inputs.analog_counts.copy_from_slice(registers);
    inputs.digital = lines.iter().take(DIGITAL_INPUTS).enumerate().fold(0, |w, (i, &on)| super::with_bit(w, i, on));
    Ok(inputs)
}

/// What the client does next: the newest outputs (with their number), then a read if one was
/// asked for since the last it made (one read answers every request made while it was busy).
#[allow(clippy::type_complexity)]
fn next_work(shared: &Shared, read_so_far: u64) -> Option<(Option<(OutputImage, u64)>, Option<u64>)> {
    let mut slot = lock(&shared.slot);
    loop {
        if slot.closed {
            return None;
        }
        if slot.outputs.is_some() || slot.asked > read_so_far {
            let read = (slot.asked > read_so_far).then_some(slot.asked);
            return Some((slot.outputs.take().map(|o| (o, slot.writes)), read));
        }
        slot = shared.wait(slot, None);
    }
}

/// Notes an exchange's outcome on `link`: a fault other than a timeout is known to both calls.
fn note(slot: &mut Slot, link: &Link, result: Result<(), LinkFault>) {
    slot.connections = link.connections;
    slot.known_fault = match result {
        Ok(()) | Err(LinkFault::Timeout) => None,
        Err(fault) => Some(fault),
    };
}

fn client_thread(
    address: SocketAddr,
    options: ModbusOptions,
    shared: &Shared,
    ready: std::sync::mpsc::SyncSender<std::io::Result<()>>,
) {
    let runtime = match tokio::runtime::Builder::new_current_thread().enable_all().build() {
        Ok(runtime) => runtime,
        Err(e) => {
            let _ = ready.send(Err(e));
            return;
        }
    };
    let realtime = crate::Realtime { priority: options.priority, ..crate::Realtime::default() };
    if let Err(e) = realtime.apply_to_thread() {
        let _ = ready.send(Err(std::io::Error::other(format!("the Modbus client's thread: {e}"))));
        return;
    }
    let mut link = Link { address, options, context: None, last_attempt: None, connections: 0 };
    let _ = ready.send(runtime.block_on(link.connect()));
    let mut read_so_far = 0;
    while let Some((outputs, read)) = next_work(shared, read_so_far) {
        if let Some((outputs, number)) = outputs {
            let result = runtime.block_on(link.run(Some(outputs)));
            let mut slot = lock(&shared.slot);
            note(&mut slot, &link, result.map(|_| ()));
            slot.written = number;
            drop(slot);
            shared.changed.notify_all();
        }
        if let Some(seq) = read {
            read_so_far = seq;
            let asked = Instant::now();
            let result = runtime.block_on(link.run(None));
            let time = SampleTime { asked, answered: Instant::now() };
            let mut slot = lock(&shared.slot);
            note(&mut slot, &link, result.map(|_| ()));
            slot.sample = Some(Answer { seq, result, time });
            drop(slot);
            shared.changed.notify_all();
        }
    }
}

#[cfg(test)]
mod tests {
    use super::*;

    #[test]
    fn urls() {
        assert_eq!(parse_modbus_url("modbus://127.0.0.1:1502").unwrap(), "127.0.0.1:1502".parse().unwrap());
        assert_eq!(parse_modbus_url("127.0.0.1:502").unwrap().port(), 502);
        for bad in ["modbus://", "modbus://127.0.0.1", "http://x:80", "modbus://127.0.0.1:99999"] {
            assert!(parse_modbus_url(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn a_missing_device_fails_to_connect() {
        // A port nothing listens on: bind one, learn it, close it.
        let port = std::net::TcpListener::bind("127.0.0.1:0").unwrap().local_addr().unwrap().port();
        let address = SocketAddr::from(([127, 0, 0, 1], port));
        let e = ModbusBoard::connect(address, ModbusOptions::default()).unwrap_err();
        assert!(matches!(e, ControlError::Connect { .. }), "{e:?}");
    }
}
