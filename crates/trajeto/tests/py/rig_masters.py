"""Who may drive the rig's outputs, seen by a Modbus client that is not ours (pymodbus).

Usage:
  rig_masters.py poll HOST PORT PERIOD_MS SECONDS
      A SCADA poller: reads coils 0-15 every PERIOD_MS for at most SECONDS and prints
      "coils N" (N the 16 lines as an integer) at the first read and at each change, flushed.
      It never writes, so it must not keep the coils on for a dead controller.
  rig_masters.py masters HOST PORT
      A first master writes the outputs; a second one is refused with exception 6 and changes
      nothing, though it may read and move the master arm; once the first closes its
      connection, every coil is off and the second takes control. Exits 1 with the failed
      checks listed.
"""

import sys
import time

from pymodbus.client import ModbusTcpClient

UNIT = 1


def client(host, port):
    c = ModbusTcpClient(host, port=port, timeout=2, retries=0)
    if not c.connect():
        print(f"cannot connect to {host}:{port}", flush=True)
        sys.exit(2)
    return c


def coils_word(response):
    return sum(1 << i for i, on in enumerate(response.bits[:16]) if on)


def poll(host, port, period_ms, seconds):
    poller = client(host, port)
    last = None
    end = time.monotonic() + seconds
    while time.monotonic() < end:
        r = poller.read_coils(0, count=16, device_id=UNIT)
        if not r.isError():
            coils = coils_word(r)
            if coils != last:
                print(f"coils {coils}", flush=True)
                last = coils
        time.sleep(period_ms / 1000)
    poller.close()
    return 0


failures = []


def check(what, ok):
    print(("ok    " if ok else "FAIL  ") + what, flush=True)
    if not ok:
        failures.append(what)


def exception_code(response):
    return getattr(response, "exception_code", None) if response.isError() else None


def masters(host, port):
    first, second = client(host, port), client(host, port)
    on = [True, True] + [False] * 14
    check("the first master writes the coils", not first.write_coils(0, on, device_id=UNIT).isError())
    check("and a D/A channel", not first.write_register(3, 2000, device_id=UNIT).isError())
    r = second.write_coils(0, [False] * 16, device_id=UNIT)
    check("a second master's coil write is exception 6", exception_code(r) == 6)
    r = second.write_registers(0, [1, 2, 3], device_id=UNIT)
    check("and its register write too", exception_code(r) == 6)
    r = second.read_coils(0, count=16, device_id=UNIT)
    check("it reads the coils unchanged", not r.isError() and r.bits[:16] == on)
    r = second.read_holding_registers(3, count=1, device_id=UNIT)
    check("and the D/A channel unchanged", not r.isError() and r.registers == [2000])
    r = second.write_register(100, 1000, device_id=UNIT)
    check("it may move the master arm (the rig's own registers)", not r.isError())

    first.close()
    # The rig sees the close at once; a bounded wait for it.
    end = time.monotonic() + 5
    coils = None
    while time.monotonic() < end and coils != 0:
        r = second.read_coils(0, count=16, device_id=UNIT)
        coils = None if r.isError() else coils_word(r)
        time.sleep(0.01)
    check("the first master's close drops every coil", coils == 0)
    r = second.write_coils(0, on, device_id=UNIT)
    check("then the second takes control", not r.isError())
    r = second.read_coils(0, count=16, device_id=UNIT)
    check("and its coils are on", not r.isError() and r.bits[:16] == on)
    second.write_coils(0, [False] * 16, device_id=UNIT)
    second.close()
    print(f"{len(failures)} failed", flush=True)
    return 1 if failures else 0


if __name__ == "__main__":
    mode, host, port = sys.argv[1], sys.argv[2], int(sys.argv[3])
    if mode == "poll":
        sys.exit(poll(host, port, int(sys.argv[4]), float(sys.argv[5])))
    sys.exit(masters(host, port))
