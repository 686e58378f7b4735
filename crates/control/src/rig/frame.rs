//! Modbus TCP frames, read and checked here before anything decodes them: tokio-modbus 0.17's
//! request decoder panics on some malformed frames (function 15 with a quantity beyond its
//! byte count indexes out of bounds; function 16's `quantity * 2` overflows from 32768), and
//! its response encoder is private. The rig answers functions 1–6, 15 and 16; each PDU's length,
//! byte count and quantity are checked against the Modbus limits and decoded here into
//! tokio-modbus's [`Request`] (for the shared answers and the log), and answers are encoded here.

use std::borrow::Cow;

use tokio_modbus::prelude::{ExceptionCode, Request, Response};

/// The MBAP header: transaction id, protocol id, length, unit id.
pub const HEADER_LEN: usize = 7;
/// Largest PDU (function code and data) of Modbus TCP: the length field counts the unit id too
/// and is at most 254.
pub const MAX_PDU_LEN: usize = 253;

/// Modbus's limits on one request's quantity.
const MAX_READ_BITS: u16 = 2000;
const MAX_READ_REGISTERS: u16 = 125;
const MAX_WRITE_BITS: u16 = 1968;
const MAX_WRITE_REGISTERS: u16 = 123;

/// A checked MBAP header.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Header {
    pub transaction: u16,
    pub unit: u8,
    /// Bytes of the PDU that follows (1 … [`MAX_PDU_LEN`]).
    pub pdu_len: usize,
}

/// Why a header is refused: the stream cannot be framed after it, so the connection closes.
pub fn header(bytes: &[u8; HEADER_LEN]) -> Result<Header, &'static str> {
    let word = |i: usize| u16::from_be_bytes([bytes[i], bytes[i + 1]]);
    if word(2) != 0 {
        return Err("the protocol id is not 0 (Modbus)");
    }
    let length = usize::from(word(4));
    if !(2..=MAX_PDU_LEN + 1).contains(&length) {
        return Err("the length is outside 2 … 254");
    }
    Ok(Header { transaction: word(0), unit: bytes[6], pdu_len: length - 1 })
}

/// A request PDU that is not answered: the exception code and why.
#[derive(Debug, Clone, Copy, PartialEq, Eq)]
pub struct Refused {
    pub code: ExceptionCode,
    pub problem: &'static str,
}

const fn malformed(problem: &'static str) -> Refused {
    Refused { code: ExceptionCode::IllegalDataValue, problem }
}

/// Decodes a PDU of the functions the rig answers, every field checked.
pub fn decode(pdu: &[u8]) -> Result<Request<'static>, Refused> {
    let Some((&function, data)) = pdu.split_first() else {
        return Err(malformed("the PDU is empty"));
    };
    let word = |i: usize| data.get(i..i + 2).map(|b| u16::from_be_bytes([b[0], b[1]]));
    let fixed = || match (data.len(), word(0), word(2)) {
        (4, Some(address), Some(value)) => Ok((address, value)),
        _ => Err(malformed("the PDU is not 5 bytes long")),
    };
    let quantity = |count: u16, max: u16| {
        if (1..=max).contains(&count) { Ok(count) } else { Err(malformed("the quantity is 0 or beyond the limit")) }
    };
    match function {
        0x01..=0x04 => {
            let (address, count) = fixed()?;
            let max = if function <= 0x02 { MAX_READ_BITS } else { MAX_READ_REGISTERS };
            let count = quantity(count, max)?;
            Ok(match function {
                0x01 => Request::ReadCoils(address, count),
                0x02 => Request::ReadDiscreteInputs(address, count),
                0x03 => Request::ReadHoldingRegisters(address, count),
                _ => Request::ReadInputRegisters(address, count),
            })
        }
        0x05 => match fixed()? {
            (address, 0xFF00) => Ok(Request::WriteSingleCoil(address, true)),
            (address, 0x0000) => Ok(Request::WriteSingleCoil(address, false)),
            _ => Err(malformed("a coil's value is 0xFF00 or 0x0000")),
        },
        0x06 => fixed().map(|(address, value)| Request::WriteSingleRegister(address, value)),
        0x0F | 0x10 => {
            let (Some(address), Some(count), Some(&byte_count)) = (word(0), word(2), data.get(4)) else {
                return Err(malformed("the PDU is shorter than its header"));
            };
            let values = &data[5..];
            if values.len() != usize::from(byte_count) {
                return Err(malformed("the byte count is not the number of bytes that follow"));
            }
            if function == 0x0F {
                let count = quantity(count, MAX_WRITE_BITS)?;
                if usize::from(byte_count) != usize::from(count).div_ceil(8) {
                    return Err(malformed("the byte count does not match the quantity of coils"));
                }
                let coils = (0..usize::from(count)).map(|i| values[i / 8] & (1 << (i % 8)) != 0).collect();
                Ok(Request::WriteMultipleCoils(address, Cow::Owned(coils)))
            } else {
                let count = quantity(count, MAX_WRITE_REGISTERS)?;
                if usize::from(byte_count) != 2 * usize::from(count) {
                    return Err(malformed("the byte count is not twice the quantity of registers"));
                }
                let words = values.chunks_exact(2).map(|b| u16::from_be_bytes([b[0], b[1]])).collect();
                Ok(Request::WriteMultipleRegisters(address, Cow::Owned(words)))
            }
        }
        _ => Err(Refused { code: ExceptionCode::IllegalFunction, problem: "the rig does not answer this function" }),
    }
}

/// The PDU answering `function`: the response, or the exception.
pub fn answer_pdu(function: u8, answer: &Result<Response, ExceptionCode>) -> Vec<u8> {
    let mut pdu = vec![function];
    let bits = |pdu: &mut Vec<u8>, bits: &[bool]| {
        let bytes = bits.chunks(8).map(|byte| byte.iter().rev().fold(0u8, |b, &on| (b << 1) | u8::from(on)));
        pdu.push(u8::try_from(bits.len().div_ceil(8)).unwrap_or(u8::MAX));
        pdu.extend(bytes);
    };
    let words = |pdu: &mut Vec<u8>, words: &[u16]| {
        pdu.push(u8::try_from(2 * words.len()).unwrap_or(u8::MAX));
        pdu.extend(words.iter().flat_map(|w| w.to_be_bytes()));
    };
    let pair = |pdu: &mut Vec<u8>, a: u16, b: u16| pdu.extend(a.to_be_bytes().into_iter().chain(b.to_be_bytes()));
    match answer {
        Ok(Response::ReadCoils(values) | Response::ReadDiscreteInputs(values)) => bits(&mut pdu, values),
        Ok(Response::ReadHoldingRegisters(values) | Response::ReadInputRegisters(values)) => words(&mut pdu, values),
        Ok(Response::WriteSingleCoil(address, on)) => pair(&mut pdu, *address, if *on { 0xFF00 } else { 0 }),
        Ok(
            Response::WriteSingleRegister(address, value)
            | Response::WriteMultipleCoils(address, value)
            | Response::WriteMultipleRegisters(address, value),
        ) => pair(&mut pdu, *address, *value),
        // The answers of `service` are the responses above; any other would be a device failure.
        Ok(_) => return answer_pdu(function, &Err(ExceptionCode::ServerDeviceFailure)),
        Err(code) => {
            pdu[0] = function | 0x80;
            pdu.push(u8::from(*code));
        }
    }
    pdu
}

/// `pdu` framed as the answer to the request with `header`.
pub fn frame(header: &Header, pdu: &[u8]) -> Vec<u8> {
    let length = u16::try_from(pdu.len() + 1).unwrap_or(u16::MAX);
    let mut frame = Vec::with_capacity(HEADER_LEN + pdu.len());
    frame.extend(header.transaction.to_be_bytes());
    frame.extend([0, 0]);
    frame.extend(length.to_be_bytes());
    frame.push(header.unit);
    frame.extend_from_slice(pdu);
    frame
}

#[cfg(test)]
mod tests {
    use super::*;

    fn hex(text: &str) -> Vec<u8> {
        text.split_whitespace().map(|b| u8::from_str_radix(b, 16).unwrap()).collect()
    }

    #[test]
    fn headers_are_checked() {
        let h = |text: &str| header(&hex(text).try_into().unwrap());
        assert_eq!(h("12 34 00 00 00 06 01"), Ok(Header { transaction: 0x1234, unit: 1, pdu_len: 5 }));
        assert_eq!(h("00 01 00 00 00 fe 01").map(|h| h.pdu_len), Ok(MAX_PDU_LEN));
        for bad in ["00 01 00 01 00 06 01", "00 01 00 00 00 00 01", "00 01 00 00 00 01 01", "00 01 00 00 00 ff 01"] {
            assert!(h(bad).is_err(), "{bad}");
        }
    }

    #[test]
    fn the_frames_that_panic_tokio_modbus_are_refused_with_exception_3() {
        // Function 15, 100 coils in 1 byte (tokio-modbus 0.17: index out of bounds).
        let fc15 = decode(&hex("0f 00 00 00 64 01 00")).unwrap_err();
        assert_eq!(fc15.code, ExceptionCode::IllegalDataValue);
        // Function 16, quantity 40000 (`quantity * 2` overflows 16 bits).
        let fc16 = decode(&hex("10 00 00 9c 40 00")).unwrap_err();
        assert_eq!(fc16.code, ExceptionCode::IllegalDataValue);
    }

    #[test]
    fn each_function_decodes_and_its_bad_forms_are_refused() {
        assert_eq!(decode(&hex("01 00 00 00 10")), Ok(Request::ReadCoils(0, 16)));
        assert_eq!(decode(&hex("02 00 00 07 d0")), Ok(Request::ReadDiscreteInputs(0, 2000)));
        assert_eq!(decode(&hex("03 00 64 00 08")), Ok(Request::ReadHoldingRegisters(100, 8)));
        assert_eq!(decode(&hex("04 00 00 00 7d")), Ok(Request::ReadInputRegisters(0, 125)));
        assert_eq!(decode(&hex("05 00 01 ff 00")), Ok(Request::WriteSingleCoil(1, true)));
        assert_eq!(decode(&hex("06 00 03 0f ff")), Ok(Request::WriteSingleRegister(3, 4095)));
        let coils = decode(&hex("0f 00 00 00 0a 02 05 02")).unwrap();
        let want = [true, false, true, false, false, false, false, false, false, true];
        assert_eq!(coils, Request::WriteMultipleCoils(0, Cow::Owned(want.to_vec())));
        let words = decode(&hex("10 00 00 00 02 04 00 01 0f ff")).unwrap();
        assert_eq!(words, Request::WriteMultipleRegisters(0, Cow::Owned(vec![1, 4095])));
        for bad in [
            "",
            "01 00 00 00 00",
            "02 00 00 07 d1",
            "03 00 00 00 7e",
            "04 00 00",
            "04 00 00 00 01 00",
            "05 00 01 00 01",
            "06 00 01",
            "0f 00 00 07 b1 f7",
            "0f 00 00 00 09 01 ff",
            "0f 00 00 00 08 02 ff",
            "0f 00 00 00 08 01",
            "10 00 00 00 7c f8",
            "10 00 00 00 02 04 00 01",
            "10 00 00 00 02 03 00 01 02",
            "10 00 00",
        ] {
            assert_eq!(decode(&hex(bad)).map_err(|r| r.code), Err(ExceptionCode::IllegalDataValue), "{bad}");
        }
        for unknown in ["07", "2b 0e 01 00", "81 00 00 00 01", "17 00 00 00 01 00 00 00 01 02 00 00"] {
            assert_eq!(decode(&hex(unknown)).map_err(|r| r.code), Err(ExceptionCode::IllegalFunction), "{unknown}");
        }
    }

    #[test]
    fn answers_encode_as_modbus_lays_them_out() {
        let bits = Ok(Response::ReadCoils(vec![true, false, true, false, false, false, false, false, false, true]));
        assert_eq!(answer_pdu(1, &bits), hex("01 02 05 02"));
        assert_eq!(answer_pdu(4, &Ok(Response::ReadInputRegisters(vec![1, 0x0fff]))), hex("04 04 00 01 0f ff"));
        assert_eq!(answer_pdu(5, &Ok(Response::WriteSingleCoil(1, true))), hex("05 00 01 ff 00"));
        assert_eq!(answer_pdu(15, &Ok(Response::WriteMultipleCoils(0, 16))), hex("0f 00 00 00 10"));
        assert_eq!(answer_pdu(16, &Err(ExceptionCode::ServerDeviceBusy)), hex("90 06"));
        assert_eq!(answer_pdu(17, &Ok(Response::ReportServerId(1, true, vec![]))), hex("91 04"));
        let h = Header { transaction: 0xabcd, unit: 1, pdu_len: 0 };
        assert_eq!(frame(&h, &hex("90 06")), hex("ab cd 00 00 00 03 01 90 06"));
    }

    #[test]
    fn random_pdus_never_panic() {
        let mut state = 0x9E37_79B9_7F4A_7C15_u64;
        let mut next = || {
            state ^= state << 13;
            state ^= state >> 7;
            state ^= state << 17;
            state
        };
        for _ in 0..20_000 {
            let len = (next() % 40) as usize;
            let mut pdu: Vec<u8> = (0..len).map(|_| next() as u8).collect();
            if let Some(f) = pdu.first_mut() {
                // Mostly the functions the rig answers, where the checks are.
                *f = [1, 2, 3, 4, 5, 6, 15, 16, *f][(next() % 9) as usize];
            }
            let _ = decode(&pdu);
        }
    }
}
