"""Checks the supervisor's register map on a running rig with a Modbus client that is not ours
(pymodbus). Usage: modbus_map.py HOST PORT. Exits 1 with the failed checks listed."""

import sys

from pymodbus.client import ModbusTcpClient

UNIT = 1
failures = []


def check(what, ok):
    print(("ok    " if ok else "FAIL  ") + what)
    if not ok:
        failures.append(what)


def exception_code(response):
    return getattr(response, "exception_code", None) if response.isError() else None


def main(host, port):
    client = ModbusTcpClient(host, port=port, timeout=2)
    if not client.connect():
        print(f"cannot connect to {host}:{port}")
        return 1

    r = client.read_input_registers(0, count=16, device_id=UNIT)
    check("input registers 0-15 read", not r.isError() and len(r.registers) == 16)
    if not r.isError():
        check("A/D counts within 0-4095", all(0 <= v <= 4095 for v in r.registers))
        # The slave's and master's joint potentiometers sit between 1 and 9 V on the ±10 V A/D.
        joints = r.registers[0:6] + r.registers[8:14]
        check("joint potentiometers read 1-9 V", all(2457 <= v <= 3891 for v in joints))

    r = client.read_holding_registers(0, count=8, device_id=UNIT)
    check("holding registers 0-7 read", not r.isError() and len(r.registers) == 8)

    r = client.write_register(3, 4095, device_id=UNIT)
    check("a D/A count of 4095 is taken", not r.isError())
    r = client.read_holding_registers(3, count=1, device_id=UNIT)
    check("and reads back", not r.isError() and r.registers == [4095])
    r = client.write_register(3, 4096, device_id=UNIT)
    check("a D/A count of 4096 is exception 3", exception_code(r) == 3)
    r = client.write_registers(0, [100, 200, 5000], device_id=UNIT)
    check("a multiple write above 4095 is exception 3", exception_code(r) == 3)
    r = client.read_holding_registers(0, count=4, device_id=UNIT)
    check("a refused write changes nothing", not r.isError() and r.registers[3] == 4095 and r.registers[0] != 100)

    for table, call in [
        ("input registers", lambda: client.read_input_registers(16, count=1, device_id=UNIT)),
        ("input registers across the end", lambda: client.read_input_registers(15, count=2, device_id=UNIT)),
        ("holding registers", lambda: client.read_holding_registers(8, count=1, device_id=UNIT)),
        ("discrete inputs", lambda: client.read_discrete_inputs(16, count=1, device_id=UNIT)),
        ("coils", lambda: client.read_coils(16, count=1, device_id=UNIT)),
    ]:
        check(f"{table} beyond the map are exception 2", exception_code(call()) == 2)

    r = client.read_coils(0, count=16, device_id=UNIT)
    check("coils 0-15 read", not r.isError() and len(r.bits) >= 16)
    r = client.read_discrete_inputs(0, count=16, device_id=UNIT)
    check("discrete inputs 0-15 read", not r.isError() and len(r.bits) >= 16)

    # The loopback relay (coil 2): the D/A channels come back on the A/D, the coils on the
    # discrete inputs.
    pattern = [False] * 16
    pattern[2] = pattern[5] = pattern[15] = True
    check("coils 0-15 written", not client.write_coils(0, pattern, device_id=UNIT).isError())
    client.write_register(0, 2048, device_id=UNIT)  # 5 V on the 0-10 V channel
    r = client.read_discrete_inputs(0, count=16, device_id=UNIT)
    check("in loopback the discrete inputs read the coils", not r.isError() and list(r.bits[:16]) == pattern)
    r = client.read_input_registers(0, count=16, device_id=UNIT)
    # 5 V on the ±10 V A/D is count 3072; A/D 0 and 8 both read D/A 0.
    check(
        "in loopback A/D 0 and 8 read D/A 0",
        not r.isError() and abs(r.registers[0] - 3072) <= 3 and abs(r.registers[8] - 3072) <= 3,
    )
    client.write_coils(0, [False] * 16, device_id=UNIT)

    r = client.read_input_registers(0, count=1, device_id=2)
    check("another unit id is refused", r.isError())

    # The rig's own registers: the master arm's targets and the slave's true joints.
    r = client.read_input_registers(100, count=8, device_id=UNIT)
    check("the rig's slave truth (input registers 100-107) reads", not r.isError() and len(r.registers) == 8)
    check("the rig's master targets (holding 100-107) take a write", not client.write_register(100, 1000, device_id=UNIT).isError())
    r = client.read_holding_registers(100, count=1, device_id=UNIT)
    check("and read back", not r.isError() and r.registers == [1000])

    client.close()
    print(f"{len(failures)} failed")
    return 1 if failures else 0


if __name__ == "__main__":
    sys.exit(main(sys.argv[1], int(sys.argv[2])))
