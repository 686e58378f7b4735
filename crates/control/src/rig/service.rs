//! The rig as a Modbus TCP device: a tokio-modbus [`Service`] over the shared model, answering
//! the register map of [`crate::io::map`] and the rig's own registers.

use std::future::{Ready, ready};
use std::sync::{Arc, Mutex, MutexGuard};

use tokio_modbus::prelude::{ExceptionCode, Request, Response, SlaveRequest};
use tokio_modbus::server::Service;
use trajeto_kin::DOF;

use super::Core;
use crate::io::map::{COILS, DISCRETE_INPUTS, HOLDING_REGISTERS, INPUT_REGISTERS, UNIT_ID, rig};
use crate::io::{MAX_COUNT, bit, with_bit};

/// Largest number of registers one read may ask for (Modbus: 125), and of coils (2000).
const MAX_READ_REGISTERS: u16 = 125;
const MAX_READ_BITS: u16 = 2000;

/// The device side of one connection; clones share the rig.
#[derive(Debug, Clone)]
pub(super) struct RigService {
    pub core: Arc<Mutex<Core>>,
}

impl RigService {
    fn core(&self) -> MutexGuard<'_, Core> {
        self.core.lock().unwrap_or_else(|p| p.into_inner())
    }
}

impl Service for RigService {
    type Request = SlaveRequest<'static>;
    type Response = Option<Response>;
    type Exception = ExceptionCode;
    type Future = Ready<Result<Option<Response>, ExceptionCode>>;

    fn call(&self, request: Self::Request) -> Self::Future {
        let mut core = self.core();
        if core.model.link_down() {
            // The cable is cut: the request never reaches the device.
            return ready(Ok(None));
        }
        core.model.note_request();
        let answer = if request.slave == UNIT_ID {
            answer(&mut core, &request.request)
        } else {
            Err(ExceptionCode::GatewayTargetDevice)
        };
        core.log_request(request.slave, &request.request, &answer);
        ready(answer.map(Some))
    }
}

/// `first..first + count` lies within the table `(start, len)`: the offset into it.
fn within(first: u16, count: u16, (start, len): (u16, u16)) -> Option<usize> {
    let end = u32::from(first) + u32::from(count);
    (first >= start && end <= u32::from(start) + u32::from(len)).then(|| usize::from(first - start))
}

fn quantity(count: u16, max: u16) -> Result<(), ExceptionCode> {
    if count == 0 || count > max { Err(ExceptionCode::IllegalDataValue) } else { Ok(()) }
}

/// A signed 16-bit register of hundredths.
fn hundredths(value: f64) -> u16 {
    ((value * 100.0).round().clamp(f64::from(i16::MIN), f64::from(i16::MAX)) as i16) as u16
}

fn from_hundredths(word: u16) -> f64 {
    f64::from(word as i16) / 100.0
}

fn answer(core: &mut Core, request: &Request<'_>) -> Result<Response, ExceptionCode> {
    let model = &mut core.model;
    match request {
        Request::ReadInputRegisters(first, count) => {
            quantity(*count, MAX_READ_REGISTERS)?;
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
            quantity(*count, MAX_READ_BITS)?;
            let offset = within(*first, *count, DISCRETE_INPUTS).ok_or(ExceptionCode::IllegalDataAddress)?;
            let lines = model.sample().digital;
            Ok(Response::ReadDiscreteInputs((offset..offset + usize::from(*count)).map(|i| bit(lines, i)).collect()))
        }
        Request::ReadHoldingRegisters(first, count) => {
            quantity(*count, MAX_READ_REGISTERS)?;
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
            quantity(count, 123)?;
            write_registers(core, *first, words)?;
            Ok(Response::WriteMultipleRegisters(*first, count))
        }
        Request::ReadCoils(first, count) => {
            quantity(*count, MAX_READ_BITS)?;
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
            quantity(count, 1968)?;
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
    use super::*;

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
