#!/usr/bin/env python3
"""Peer-oracle fixtures for trajeto-kin's forward kinematics and Jacobian.

Builds the Manutec R3 and Kraft standard-DH models in Peter Corke's Robotics Toolbox for
Python (an implementation independent of trajeto's), draws seeded random configurations within
the joint limits, and writes, per robot, a JSON file with the flange pose (4x4, mm) and the
geometric Jacobian in the base frame at the flange (rows vx vy vz in mm/rad, then wx wy wz in
rad/rad) for every configuration.

The DH tables and ranges are typed in from the thesis (SPEC.md section 1.1), not read from
trajeto's robot files, so the test also checks those files; the script only asserts that the
files agree before writing. Every pose and Jacobian is also recomputed with a plain numpy DH
product and must agree with the toolbox to 1e-9, so a fixture never records a toolbox quirk.

Usage (see README.md beside this file):
    /work/oracle-venv/bin/python scripts/oracle/make_fixtures.py [--out crates/kin/tests/fixtures]
"""

from __future__ import annotations

import argparse
import json
import math
import sys
import tomllib
from importlib.metadata import version
from pathlib import Path

import numpy as np
import roboticstoolbox as rtb

REPO = Path(__file__).resolve().parents[2]
SEED = 20240611
RANDOM_CASES = 200

# Thesis Table 4.1 (Manutec R3) and Table I.1 (Kraft): d (mm), a (mm), alpha (deg), range (deg).
ROBOTS = {
    "manutec-r3": {
        "file": "robots/manutec-r3.toml",
        "d_mm": [665.0, 0.0, 0.0, 730.0, 0.0, 100.0],
        "a_mm": [0.0, 500.0, 0.0, 0.0, 0.0, 0.0],
        "alpha_deg": [-90.0, 0.0, 90.0, -90.0, 90.0, 0.0],
        "limits_deg": [[-165.0, 200.5], [-20.0, 190.0], [-135.0, 135.0], [-190.0, 190.0], [-120.0, 120.0], [-265.0, 265.0]],
        # Hand-picked configurations first: the eight check poses of Table 4.5 (some lie
        # outside the ranges, which does not matter for FK) and two wrist singularities.
        "special_deg": [
            [0, 90, 90, 0, 0, 0],
            [0, 0, 90, 0, 0, 0],
            [0, 90, 0, 0, 0, 0],
            [0, -90, -90, 0, 0, 0],
            [0, -180, 90, 0, 0, 0],
            [0, -180, -90, 0, 0, 0],
            [0, -180, 0, 0, 0, 0],
            [0, 0, 0, 0, 0, 0],
            [30, 45, -60, 120, 0, -75],
            [-165, 190, 135, 190, 120, 265],
        ],
    },
    "kraft": {
        "file": "robots/kraft.toml",
        "d_mm": [352.43, 0.0, 0.0, 0.0, 48.06, 48.06],
        "a_mm": [0.0, 532.65, 264.32, 132.16, 0.0, 0.0],
        "alpha_deg": [90.0, 0.0, 0.0, -90.0, 90.0, 0.0],
        "limits_deg": [[-90.0, 90.0], [0.0, 120.0], [-130.0, -20.0], [-42.0, 58.0], [-52.5, 52.5], [-90.0, 90.0]],
        "special_deg": [
            [0, 0, 0, 0, 0, 0],
            [0, 60, -100, 40, 0, 0],
            [-90, 0, -130, -42, -52.5, -90],
            [90, 120, -20, 58, 52.5, 90],
        ],
    },
}


def check_robot_file(name: str, spec: dict) -> None:
    """The thesis tables typed in here must match trajeto's robot description."""
    toml = tomllib.loads((REPO / spec["file"]).read_text())
    joints = toml["joint"]
    assert len(joints) == 6, name
    for i, j in enumerate(joints):
        got = (j["d_mm"], j["a_mm"], j["alpha_deg"], j.get("theta_offset_deg", 0.0), j["min_deg"], j["max_deg"])
        want = (spec["d_mm"][i], spec["a_mm"][i], spec["alpha_deg"][i], 0.0, *spec["limits_deg"][i])
        assert got == want, f"{name} joint {i + 1}: {spec['file']} has {got}, the thesis {want}"
    assert all(v == 0.0 for v in toml.get("base", [0.0] * 6)), f"{name}: base must be identity"
    assert all(v == 0.0 for v in toml.get("tool", [0.0] * 6)), f"{name}: tool must be identity"


def toolbox_model(name: str, spec: dict) -> rtb.DHRobot:
    links = [
        rtb.RevoluteDH(d=d, a=a, alpha=math.radians(al), offset=0.0, qlim=np.radians(lim))
        for d, a, al, lim in zip(spec["d_mm"], spec["a_mm"], spec["alpha_deg"], spec["limits_deg"])
    ]
    return rtb.DHRobot(links, name=name)


def numpy_fk_jacobian(spec: dict, q: np.ndarray) -> tuple[np.ndarray, np.ndarray]:
    """Second opinion: A_i = rotz(q) transz(d) transx(a) rotx(alpha), J = [z x (p - o); z]."""
    t = np.eye(4)
    axes = []
    for d, a, al, qi in zip(spec["d_mm"], spec["a_mm"], spec["alpha_deg"], q):
        axes.append((t[:3, 2].copy(), t[:3, 3].copy()))
        ct, st = math.cos(qi), math.sin(qi)
        ca, sa = math.cos(math.radians(al)), math.sin(math.radians(al))
        t = t @ np.array([[ct, -st * ca, st * sa, a * ct], [st, ct * ca, -ct * sa, a * st], [0, sa, ca, d], [0, 0, 0, 1]])
    p = t[:3, 3]
    jac = np.array([np.concatenate([np.cross(z, p - o), z]) for z, o in axes]).T
    return t, jac


def make_cases(name: str, spec: dict, rng: np.random.Generator) -> list[dict]:
    robot = toolbox_model(name, spec)
    lim = np.radians(np.array(spec["limits_deg"]))
    qs = [np.radians(np.array(q, dtype=float)) for q in spec["special_deg"]]
    qs += [rng.uniform(lim[:, 0], lim[:, 1]) for _ in range(RANDOM_CASES)]
    cases = []
    for q in qs:
        fk = robot.fkine(q).A
        jac = robot.jacob0(q)
        fk2, jac2 = numpy_fk_jacobian(spec, q)
        assert np.abs(fk - fk2).max() < 1e-9 and np.abs(jac - jac2).max() < 1e-9, (name, q)
        cases.append({"q_rad": q.tolist(), "flange": fk.tolist(), "jacobian": jac.tolist()})
    return cases


def dump(doc: dict) -> str:
    """JSON with one case per line: small diffs, still plain JSON (floats as Python repr, exact)."""
    head = "".join(f" {json.dumps(k)}: {json.dumps(v)},\n" for k, v in doc.items() if k != "cases")
    cases = ",\n".join("  " + json.dumps(c, separators=(",", ":")) for c in doc["cases"])
    return "{\n" + head + ' "cases": [\n' + cases + "\n ]\n}\n"


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--out", type=Path, default=REPO / "crates/kin/tests/fixtures")
    args = parser.parse_args()
    args.out.mkdir(parents=True, exist_ok=True)
    rng = np.random.default_rng(SEED)
    for name, spec in ROBOTS.items():
        check_robot_file(name, spec)
        doc = {
            "robot": name,
            "generator": "scripts/oracle/make_fixtures.py",
            "peer": f"roboticstoolbox-python {version('roboticstoolbox-python')} (DHRobot.fkine, DHRobot.jacob0), "
            f"spatialmath-python {version('spatialmath-python')}, numpy {np.__version__}",
            "seed": SEED,
            "convention": "standard DH, A_i = rotz(q_i) transz(d_i) transx(a_i) rotx(alpha_i); base = tool = identity",
            "flange": "4x4 homogeneous matrix, rows, mm",
            "jacobian": "6x6 geometric Jacobian at the flange in the base frame, rows vx vy vz (mm/rad) wx wy wz (rad/rad)",
            "d_mm": spec["d_mm"],
            "a_mm": spec["a_mm"],
            "alpha_deg": spec["alpha_deg"],
            "limits_deg": spec["limits_deg"],
            "special_cases": len(spec["special_deg"]),
            "cases": make_cases(name, spec, rng),
        }
        path = args.out / f"peer_{name.replace('-', '_')}.json"
        path.write_text(dump(doc))
        json.loads(path.read_text())  # still valid JSON
        print(f"{path.relative_to(REPO) if path.is_relative_to(REPO) else path}: {len(doc['cases'])} cases")
    return 0


if __name__ == "__main__":
    sys.exit(main())
