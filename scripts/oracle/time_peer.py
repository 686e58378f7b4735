#!/usr/bin/env python3
"""Peer timings of forward kinematics and the Jacobian, for the side-by-side ratio with
trajeto-kin's criterion benches (`fk/tcp_pose/*`, `jacobian/world/*`).

Times, per call, with timeit on 256 seeded configurations within the limits (the same kind of
input the criterion benches cycle through):

- Robotics Toolbox for Python, `DHRobot.fkine(q)` (returns an SE3) and `DHRobot.jacob0(q)`;
- the same toolbox's compiled ETS path, `ETS.eval(q)` (a 4x4 ndarray) and `ETS.jacob0(q)`;
- pinocchio (C++ through its Python bindings), `forwardKinematics` + `updateFramePlacement`
  and `computeFrameJacobian(..., LOCAL_WORLD_ALIGNED)`, on a model built from the DH table.

Every peer is first checked against the committed fixtures, so all of them compute the same
thing as the Rust code. Each figure is the median over repeats of the mean time per call; the
Python call overhead is part of it, as it is for anyone calling these libraries.

Usage (see README.md beside this file):
    /work/oracle-venv/bin/python scripts/oracle/time_peer.py [--repeat 7] [--min-time 0.3]
"""

from __future__ import annotations

import argparse
import itertools
import json
import math
import statistics
import sys
import timeit
from pathlib import Path

import numpy as np

sys.path.insert(0, str(Path(__file__).resolve().parent))
from make_fixtures import REPO, ROBOTS, toolbox_model  # noqa: E402

FIXTURES = REPO / "crates/kin/tests/fixtures"


def pinocchio_model(spec: dict):
    """Joint k turns about z of frame k-1; frame k = frame k-1 · rotz(q) · tz(d) · tx(a) · rotx(α)."""
    import pinocchio as pin

    model = pin.Model()
    parent, placement = 0, pin.SE3.Identity()
    for k, (d, a, al) in enumerate(zip(spec["d_mm"], spec["a_mm"], spec["alpha_deg"])):
        parent = model.addJoint(parent, pin.JointModelRZ(), placement, f"j{k + 1}")
        al = math.radians(al)
        rx = np.array([[1, 0, 0], [0, math.cos(al), -math.sin(al)], [0, math.sin(al), math.cos(al)]])
        placement = pin.SE3(rx, np.array([a, 0.0, d]))
    flange = model.addFrame(pin.Frame("flange", parent, 0, placement, pin.FrameType.OP_FRAME))
    return model, model.createData(), flange


def per_call_ns(stmt, repeat: int, min_time_s: float) -> float:
    """Median over `repeat` runs of the mean time per call, each run at least `min_time_s` long."""
    timer = timeit.Timer(stmt)
    number, took = timer.autorange()
    number = max(number, int(number * min_time_s / max(took, 1e-9)))
    return statistics.median(timer.repeat(repeat=repeat, number=number)) / number * 1e9


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=7)
    parser.add_argument(
        "--criterion",
        type=Path,
        help="criterion output folder (CARGO_TARGET_DIR/criterion) to print the ratio peer / trajeto-kin from its medians",
    )
    parser.add_argument("--min-time", type=float, default=0.3, help="seconds per repeat")
    args = parser.parse_args()
    try:
        import pinocchio as pin
    except ImportError:
        pin = None
        print("pinocchio not installed: its rows are skipped", file=sys.stderr)

    results: dict[tuple[str, str], float] = {}
    rng = np.random.default_rng(1)
    print(f"per call, median of {args.repeat} repeats of >= {args.min_time} s each, cycling 256 configurations")
    for name, spec in ROBOTS.items():
        fixture = json.loads((FIXTURES / f"peer_{name.replace('-', '_')}.json").read_text())
        robot = toolbox_model(name, spec)
        ets = robot.ets()
        peers = {
            "rtb DHRobot.fkine": (robot.fkine, lambda q: robot.fkine(q).A),
            "rtb DHRobot.jacob0": (robot.jacob0, robot.jacob0),
            "rtb ETS.eval (C)": (ets.eval, ets.eval),
            "rtb ETS.jacob0 (C)": (ets.jacob0, ets.jacob0),
        }
        if pin is not None:
            model, data, flange = pinocchio_model(spec)

            def pin_fk(q, model=model, data=data, flange=flange):
                pin.forwardKinematics(model, data, q)
                return pin.updateFramePlacement(model, data, flange)

            def pin_jac(q, model=model, data=data, flange=flange):
                return pin.computeFrameJacobian(model, data, q, flange, pin.LOCAL_WORLD_ALIGNED)

            peers["pinocchio forwardKinematics+frame"] = (pin_fk, lambda q, f=pin_fk: f(q).homogeneous)
            peers["pinocchio computeFrameJacobian"] = (pin_jac, pin_jac)
        # Same answers as the fixtures (FK 4x4 or Jacobian 6x6).
        for label, (_, check) in peers.items():
            key = "jacobian" if "jac" in label.lower() else "flange"
            worst = max(np.abs(np.asarray(check(np.array(c["q_rad"]))) - np.array(c[key])).max() for c in fixture["cases"])
            assert worst < 1e-9, (name, label, worst)
        lim = np.radians(np.array(spec["limits_deg"]))
        qs = [rng.uniform(lim[:, 0], lim[:, 1]) for _ in range(256)]
        for label, (fn, _) in peers.items():
            it = itertools.cycle(qs)
            ns = per_call_ns(lambda: fn(next(it)), args.repeat, args.min_time)
            # the lambda/iterator overhead is measured apart and subtracted
            it2 = itertools.cycle(qs)
            base = per_call_ns(lambda: next(it2), args.repeat, args.min_time)
            results[(name, label)] = ns - base
            print(f"  {name:11} {label:36} {ns - base:9.0f} ns  (loop overhead {base:.0f} ns removed)")
    if args.criterion:
        print_ratios(args.criterion, results)
    return 0


def print_ratios(criterion: Path, results: dict[tuple[str, str], float]) -> None:
    """Criterion's median estimate of `fk/tcp_pose/<robot>` and `jacobian/world/<robot>`."""
    print(f"ratio peer / trajeto-kin (criterion medians from {criterion})")
    for (name, label), peer_ns in results.items():
        bench = "jacobian/world" if "jac" in label.lower() else "fk/tcp_pose"
        estimates = criterion / bench / name / "new" / "estimates.json"
        if not estimates.exists():
            print(f"  {name:11} {label:36} no {estimates}")
            continue
        ours = json.loads(estimates.read_text())["median"]["point_estimate"]
        print(f"  {name:11} {label:36} {peer_ns:9.0f} ns / {bench} {ours:6.1f} ns = {peer_ns / ours:8.1f} x")


if __name__ == "__main__":
    sys.exit(main())
