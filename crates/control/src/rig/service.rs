//! The rig as a Modbus device: who may write the outputs, and the answers to the register map
//! of [`crate::io::map`] and the rig's own registers.
//!
//! Only a write to the outputs (holding registers 0–7, coils 0–15) from the connection that
//! controls them feeds the watchdog; reads never do, and writes to the rig's own registers
//! (the simulated operator's hand) neither feed it nor need control. The first connection to
//! write the outputs while no master is live controls them until its connection closes (every
//! coil drops) or the watchdog trips; another connection's output write meanwhile is refused
//! with exception 6 and changes nothing.

use std::net::{SocketAddr, TcpStream};
use std::sync::Arc;

use tokio_modbus::prelude::{ExceptionCode, Request, Response};
use trajeto_kin::DOF;

use super::{Core, Notice};
use crate::io::map::{COILS, DISCRETE_INPUTS, HOLDING_REGISTERS, INPUT_REGISTERS, UNIT_ID, rig};
use crate::io::{MAX_COUNT, bit, with_bit};

/// One connection as the device sees it.
#[derive(Debug)]
pub(super) struct Peer {
    pub id: u64,
    pub address: SocketAddr,
    /// The same socket, to look at from other connections: has its client closed it?
    pub probe: Arc<TcpStream>,
    /// Its refusal as a second master was reported.
    pub refusal_said: bool,
}

/// The connection that controls the outputs.
#[derive(Debug)]
pub(super) struct Controller {
    id: u64,
    pub address: SocketAddr,
    probe: Arc<TcpStream>,
}

/// What became of a request.
#[derive(Debug)]
pub(super) enum Handled {
    Answer(Result<Response, ExceptionCode>),
    /// The link is cut: the request never reached the device.
    Unheard,
    /// An output write while the controller's connection still has requests unread: it may be
    /// closing (a client that timed out and reconnected); ask again once they are read.
    OwnerBusy,
}

/// How the controller's connection looks from outside its task.
enum Liveness {
    Open,
    Closed,
    /// Requests wait unread: whether a close follows them is not known yet.
    Pending,
}

/// The state of the socket itself, not of its task, which may not have run since its client
/// closed it.
fn liveness(probe: &TcpStream) -> Liveness {
    match probe.peek(&mut [0u8; 1]) {
        Ok(0) => Liveness::Closed,
        Ok(_) => Liveness::Pending,
        Err(e) if matches!(e.kind(), std::io::ErrorKind::WouldBlock | std::io::ErrorKind::Interrupted) => {
            Liveness::Open
        }
        Err(_) => Liveness::Closed,
    }
}

/// A write to the board's outputs, which needs control.
fn writes_outputs(request: &Request<'_>) -> bool {
    let (first, count, table) = match request {
        Request::WriteSingleRegister(first, _) => (*first, 1, HOLDING_REGISTERS),
        Request::WriteMultipleRegisters(first, words) => (*first, words.len(), HOLDING_REGISTERS),
        Request::WriteSingleCoil(first, _) => (*first, 1, COILS),
        Request::WriteMultipleCoils(first, values) => (*first, values.len(), COILS),
        _ => return false,
    };
    u16::try_from(count).is_ok_and(|count| within(first, count, table).is_some())
}

impl Core {
    /// Answers `request` for unit `unit` from `peer`. With `wait_for_owner`, an output write
    /// while the controller's connection has requests unread is [`Handled::OwnerBusy`];
    /// without, it is refused.
    pub(super) fn handle(&mut self, peer: &mut Peer, unit: u8, request: &Request<'_>, wait_for_owner: bool) -> Handled {
        self.advance(std::time::Instant::now());
        if self.model.link_down() {
            return Handled::Unheard;
        }
        let answer = if unit != UNIT_ID {
            Err(ExceptionCode::GatewayTargetDevice)
        } else if writes_outputs(request) {
            self.check_watchdog();
            match self.controller.as_ref().filter(|c| c.id != peer.id).map(|c| (liveness(&c.probe), c.address)) {
                Some((Liveness::Pending, _)) if wait_for_owner => return Handled::OwnerBusy,
                Some((Liveness::Open | Liveness::Pending, controller)) => {
                    self.refused_writes += 1;
                    if !peer.refusal_said {
                        peer.refusal_said = true;
                        self.notify(Notice::SecondMasterRefused { peer: peer.address, controller });
                    }
                    Err(ExceptionCode::ServerDeviceBusy)
                }
                owner => {
                    if let Some((_, gone)) = owner {
                        self.drop_control(Notice::ControllerGone { peer: gone });
                    }
                    let answer = answer(self, request);
                    if answer.is_ok() {
                        self.feed(peer);
                    }
                    answer
                }
            }
        } else {
            answer(self, request)
        };
        self.model.count_request();
        self.log_request(unit, request, &answer);
        Handled::Answer(answer)
    }

    /// `peer` wrote the outputs: it controls them, and the watchdog is fed.
    fn feed(&mut self, peer: &Peer) {
        if self.controller.as_ref().is_none_or(|c| c.id != peer.id) {
            self.controller = Some(Controller { id: peer.id, address: peer.address, probe: peer.probe.clone() });
            self.notify(Notice::ControlTaken { peer: peer.address });
        }
        self.model.feed_watchdog();
    }

    /// Every coil off and control free, saying why.
    fn drop_control(&mut self, why: Notice) {
        self.model.set_coils(0);
        self.controller = None;
        self.notify(why);
    }

    /// Trips the watchdog when its time has passed, and frees control.
    pub(super) fn check_watchdog(&mut self) {
        self.model.trip_watchdog();
        if let Some(controller) = &self.controller
            && self.model.watchdog_expired()
        {
            let notice = Notice::WatchdogTripped {
                controller: controller.address,
                watchdog_ms: self.model.config().watchdog_ms,
            };
            self.drop_control(notice);
        }
    }

    /// Connection `id` closed. A cut cable carries no close: then only the watchdog frees control.
    pub(super) fn connection_closed(&mut self, id: u64) {
        self.connections = self.connections.saturating_sub(1);
        if let Some(controller) = &self.controller
            && controller.id == id
            && !self.model.link_down()
        {
            let notice = Notice::ControllerGone { peer: controller.address };
            self.drop_control(notice);
        }
    }
}

/// `first..first + count` lies within the table `(start, len)`: the offset into it.
fn within(first: u16, count: u16, (start, len): (u16, u16)) -> Option<usize> {
    let end = u32::from(first) + u32::from(count);
    (first >= start && end <= u32::from(start) + u32::from(len)).then(|| usize::from(first - start))
}

/// A signed 16-bit register of hundredths.
fn hundredths(value: f64) -> u16 {
    ((value * 100.0).round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16) as u16
}

fn from_hundredths(word: u16) -> f64 {
    f64::from(word as i16) / 100.0
}

/// The answer of the device; the request's quantities are within Modbus's limits
/// ([`super::frame::decode`] checked them).
fn answer(core: &mut Core, request: &Request<'_>) -> Result<Response, ExceptionCode> {
    let model = &mut core.model;
    match request {
        Request::ReadInputRegisters(first, count) => {
            let n = usize::from(*count);
            if let Some(offset) = within(*first, *count, INPUT_REGISTERS) {
                let inputs = model.sample();
                return Ok(Response::ReadInputRegisters(inputs.analog_counts[offset..offset + n].to_vec()));
            }
            let offset = within(*first, *count, rig::SLAVE_TRUTH).ok_or(ExceptionCode::IllegalDataAddress)?;
            let s = model.state();
            let mut words: Vec<u16> = s.slave_deg.iter().map(|&d| hundredths(d)).collect();
            words.push(hundredths(s.gripper_percent));
            words.push(hundredths(s.rotation_deg));
            Ok(Response::ReadInputRegisters(words[offset..offset + n].to_vec()))
        }
        Request::ReadDiscreteInputs(first, count) => {
            let offset = within(*first, *count, DISCRETE_INPUTS).ok_or(ExceptionCode::IllegalDataAddress)?;
            let lines = model.sample().digital;
            Ok(Response::ReadDiscreteInputs((offset..offset + usize::from(*count)).map(|i| bit(lines, i)).collect()))
        }
        Request::ReadHoldingRegisters(first, count) => {
            let n = usize::from(*count);
            if let Some(offset) = within(*first, *count, HOLDING_REGISTERS) {
                return Ok(Response::ReadHoldingRegisters(model.holding()[offset..offset + n].to_vec()));
            }
            let offset = within(*first, *count, rig::MASTER_TARGETS).ok_or(ExceptionCode::IllegalDataAddress)?;
            let mut words: Vec<u16> = model.master_target().iter().map(|&d| hundredths(d)).collect();
            words.push(hundredths(model.master_gripper_target()));
            words.push(hundredths(model.master_knob() * 100.0));
            Ok(Response::ReadHoldingRegisters(words[offset..offset + n].to_vec()))
        }
        Request::WriteSingleRegister(address, word) => {
            write_registers(core, *address, std::slice::from_ref(word))?;
            Ok(Response::WriteSingleRegister(*address, *word))
        }
        Request::WriteMultipleRegisters(first, words) => {
            let count = u16::try_from(words.len()).map_err(|_| ExceptionCode::IllegalDataValue)?;
            write_registers(core, *first, words)?;
            Ok(Response::WriteMultipleRegisters(*first, count))
        }
        Request::ReadCoils(first, count) => {
            if *first == rig::MASTER_PRESSURE_CUT && *count == 1 {
                return Ok(Response::ReadCoils(vec![model.state().master_cut]));
            }
            let offset = within(*first, *count, COILS).ok_or(ExceptionCode::IllegalDataAddress)?;
            let coils = model.coils();
            Ok(Response::ReadCoils((offset..offset + usize::from(*count)).map(|i| bit(coils, i)).collect()))
        }
        Request::WriteSingleCoil(address, on) => {
            write_coils(core, *address, std::slice::from_ref(on))?;
            Ok(Response::WriteSingleCoil(*address, *on))
        }
        Request::WriteMultipleCoils(first, values) => {
            let count = u16::try_from(values.len()).map_err(|_| ExceptionCode::IllegalDataValue)?;
            write_coils(core, *first, values)?;
            Ok(Response::WriteMultipleCoils(*first, count))
        }
        _ => Err(ExceptionCode::IllegalFunction),
    }
}

fn write_registers(core: &mut Core, first: u16, words: &[u16]) -> Result<(), ExceptionCode> {
    let count = u16::try_from(words.len()).map_err(|_| ExceptionCode::IllegalDataValue)?;
    let model = &mut core.model;
    if let Some(offset) = within(first, count, HOLDING_REGISTERS) {
        // The whole write or none of it.
        if words.iter().any(|&w| w > MAX_COUNT) {
            return Err(ExceptionCode::IllegalDataValue);
        }
        for (i, &w) in words.iter().enumerate() {
            model.set_holding(offset + i, w);
        }
        return Ok(());
    }
    let offset = within(first, count, rig::MASTER_TARGETS).ok_or(ExceptionCode::IllegalDataAddress)?;
    let mut target = model.master_target();
    for (i, &w) in words.iter().enumerate() {
        match offset + i {
            j if j < DOF => target[j] = from_hundredths(w),
            6 => model.set_master_gripper(from_hundredths(w)),
            _ => model.set_master_knob(from_hundredths(w) / 100.0),
        }
    }
    model.set_master_target(target);
    Ok(())
}

fn write_coils(core: &mut Core, first: u16, values: &[bool]) -> Result<(), ExceptionCode> {
    let count = u16::try_from(values.len()).map_err(|_| ExceptionCode::IllegalDataValue)?;
    let model = &mut core.model;
    if first == rig::MASTER_PRESSURE_CUT && count == 1 {
        model.set_master_cut(values[0]);
        return Ok(());
    }
    let offset = within(first, count, COILS).ok_or(ExceptionCode::IllegalDataAddress)?;
    let coils = values.iter().enumerate().fold(model.coils(), |w, (i, &on)| with_bit(w, offset + i, on));
    model.set_coils(coils);
    Ok(())
}

#[cfg(test)]
mod tests {
    use std::io::{Read, Write};

    use trajeto_kin::Robot;

    use super::*;
    use crate::rig::{Model, RigConfig};

    /// The rig's tasks may run in any order: an output write from a new connection finds the
    /// controller's socket closed before that connection's own task has seen it.
    #[test]
    fn control_passes_on_when_the_controllers_socket_closed_whatever_its_task_saw() {
        let robot = Robot::builtin("kraft").unwrap();
        let (tx, notices) = std::sync::mpsc::sync_channel(16);
        let mut core = Core::new(Model::new(&robot, RigConfig::for_robot(&robot)), None, tx);
        let listener = std::net::TcpListener::bind("127.0.0.1:0").unwrap();
        let connect = |id| {
            let client = TcpStream::connect(listener.local_addr().unwrap()).unwrap();
            let (server, address) = listener.accept().unwrap();
            server.set_nonblocking(true).unwrap();
            (client, Peer { id, address, probe: Arc::new(server), refusal_said: false })
        };
        let ((mut a_client, mut a), (_b_client, mut b)) = (connect(1), connect(2));
        let write = Request::WriteSingleCoil(1, true);
        let answered = |handled| match handled {
            Handled::Answer(answer) => answer.map(|_| ()),
            other => panic!("{other:?}"),
        };
        assert_eq!(answered(core.handle(&mut a, UNIT_ID, &write, true)), Ok(()));
        assert_eq!(answered(core.handle(&mut b, UNIT_ID, &write, true)), Err(ExceptionCode::ServerDeviceBusy));
        // The controller's request not read yet: wait for it, then refuse.
        a_client.write_all(&[0; 12]).unwrap();
        assert!(matches!(core.handle(&mut b, UNIT_ID, &write, true), Handled::OwnerBusy));
        assert_eq!(answered(core.handle(&mut b, UNIT_ID, &write, false)), Err(ExceptionCode::ServerDeviceBusy));
        (&*a.probe).read_exact(&mut [0; 12]).unwrap();
        drop(a_client);
        let closed = (0..1000).any(|_| {
            std::thread::sleep(std::time::Duration::from_millis(1));
            matches!(liveness(&a.probe), Liveness::Closed)
        });
        assert!(closed, "the close reaches the socket");
        assert_eq!(answered(core.handle(&mut b, UNIT_ID, &write, true)), Ok(()));
        assert_eq!((core.state().controller, core.state().refused_writes), (Some(b.address), 2));
        let said: Vec<Notice> = notices.try_iter().collect();
        assert!(said.contains(&Notice::ControllerGone { peer: a.address }), "{said:?}");
        // Its task's late news of the close changes nothing.
        core.connection_closed(a.id);
        assert_eq!((core.state().controller, core.model.coils()), (Some(b.address), 1 << 1));
    }

    #[test]
    fn ranges_and_hundredths() {
        assert_eq!(within(0, 16, INPUT_REGISTERS), Some(0));
        assert_eq!(within(15, 1, INPUT_REGISTERS), Some(15));
        assert_eq!(within(15, 2, INPUT_REGISTERS), None);
        assert_eq!(within(104, 4, rig::SLAVE_TRUTH), Some(4));
        assert_eq!(within(65535, 2, INPUT_REGISTERS), None);
        assert_eq!(from_hundredths(hundredths(-123.456)), -123.46);
        assert_eq!(from_hundredths(hundredths(1e9)), 327.67);
    }
}
