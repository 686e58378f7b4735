#!/usr/bin/env python3
"""Peer-oracle fixtures for "any 6R arm": minimal DH descriptions, modified DH and URDF.

Writes, from the repository root:

- examples/robots/<name>.toml: the standard-DH arms of the Robotics Toolbox for Python
  (roboticstoolbox.models.DH: Puma560, UR5, UR10, KR5, IRB140) in trajeto's minimal
  description format, and examples/robots/random-mdh.toml, a seeded random modified-DH (Craig)
  arm;
- examples/robots/urdf/<name>.urdf: real industrial 6R URDFs taken from PyPI packages
  (rtb-data, example-robot-data; one expanded from xacro with the xacro package), byte for byte,
  and a synthetic random-6r.urdf that exercises what the real ones do not (full roll-pitch-yaw
  origins, unaligned axes, a fixed joint inside the chain, a side branch, URDF defaults);
- crates/kin/tests/fixtures/oracle_dh_<name>.json, oracle_mdh_random.json and
  oracle_urdf_<name>.json: 200 seeded random configurations within the limits with the
  expected pose, from the toolbox's DHRobot.fkine (DH, MDH) or pinocchio (URDF);
- crates/kin/tests/fixtures/urdf_bad/*: small broken URDFs for refusal tests.

Every description is read back (tomllib, or this script's own URDF reader) and checked against
the peer's model before a fixture is written, and every pose is recomputed with a plain numpy
product written here; a difference above 1e-9 (mm, and dimensionless for the rotation) fails.
Deterministic: fixed seeds, stable order, floats as Python repr; running it again on the same
package versions gives byte-identical files.

Usage (see README.md beside this file):
    /work/oracle-venv/bin/python scripts/oracle/make_any_arm_fixtures.py [--root DIR]
"""

from __future__ import annotations

import argparse
import hashlib
import json
import math
import os
import sys
import tomllib
import xml.etree.ElementTree as ET
from importlib.metadata import distribution, version
from pathlib import Path

import numpy as np
import pinocchio as pin
import roboticstoolbox as rtb

REPO = Path(__file__).resolve().parents[2]
GENERATOR = "scripts/oracle/make_any_arm_fixtures.py"
SEED = 20250611
CASES = 200
TOL = 1e-9
FIXTURES = Path("crates/kin/tests/fixtures")
ROBOTS = Path("examples/robots")

# --------------------------------------------------------------------------------------------
# Elementary transforms (numpy, lengths in mm). The second opinion for every peer below.


def rotx(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0, 0, 0], [0, c, -s, 0], [0, s, c, 0], [0, 0, 0, 1]])


def roty(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0, s, 0], [0, 1.0, 0, 0], [-s, 0, c, 0], [0, 0, 0, 1]])


def rotz(a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0, 0], [s, c, 0, 0], [0, 0, 1.0, 0], [0, 0, 0, 1]])


def transl(x: float, y: float, z: float) -> np.ndarray:
    t = np.eye(4)
    t[:3, 3] = (x, y, z)
    return t


def rot_axis(u: np.ndarray, q: float) -> np.ndarray:
    """Rotation by q about the unit vector u (Rodrigues)."""
    x, y, z = u
    c, s, v = math.cos(q), math.sin(q), 1.0 - math.cos(q)
    t = np.eye(4)
    t[:3, :3] = [
        [c + x * x * v, x * y * v - z * s, x * z * v + y * s],
        [y * x * v + z * s, c + y * y * v, y * z * v - x * s],
        [z * x * v - y * s, z * y * v + x * s, c + z * z * v],
    ]
    return t


def pose6(p: list[float]) -> np.ndarray:
    """trajeto's [x y z mm, psi theta phi deg]: R = rotz(phi) roty(theta) rotx(psi)."""
    x, y, z, psi, theta, phi = p
    return transl(x, y, z) @ rotz(math.radians(phi)) @ roty(math.radians(theta)) @ rotx(math.radians(psi))


def pose6_of(t: np.ndarray) -> list[float]:
    """Inverse of pose6 (away from theta = +-90), checked by recomposition."""
    r = t[:3, :3]
    theta = math.atan2(-r[2, 0], math.hypot(r[0, 0], r[1, 0]))
    phi = math.atan2(r[1, 0], r[0, 0])
    psi = math.atan2(r[2, 1], r[2, 2])
    p = [*(t[:3, 3] * 1000.0).tolist(), math.degrees(psi), math.degrees(theta), math.degrees(phi)]
    back = pose6(p)
    back[:3, 3] /= 1000.0
    assert np.abs(back - t).max() < 1e-12, "base/tool transform does not decompose"
    return [round(v, 9) + 0.0 for v in p]


def close(a: np.ndarray, b: np.ndarray, what: str) -> None:
    err = np.abs(np.asarray(a) - np.asarray(b)).max()
    assert err <= TOL, f"{what}: peer and numpy differ by {err:.3e}"


# --------------------------------------------------------------------------------------------
# Output


def num(x: float) -> str:
    """A float for TOML (and JSON): Python repr, no negative zero."""
    return repr(float(x) + 0.0)


def dump(doc: dict) -> str:
    """JSON with one case per line: small diffs, still plain JSON (floats as Python repr, exact)."""
    head = "".join(f" {json.dumps(k, ensure_ascii=False)}: {json.dumps(v, ensure_ascii=False)},\n" for k, v in doc.items() if k != "cases")
    cases = ",\n".join("  " + json.dumps(c, separators=(",", ":")) for c in doc["cases"])
    return "{\n" + head + ' "cases": [\n' + cases + "\n ]\n}\n"


class Writer:
    def __init__(self, root: Path) -> None:
        self.root = root
        self.written: list[Path] = []

    def write(self, rel: Path, text: str | bytes) -> Path:
        path = self.root / rel
        path.parent.mkdir(parents=True, exist_ok=True)
        if isinstance(text, bytes):
            path.write_bytes(text)
        else:
            path.write_text(text, encoding="utf-8")
        self.written.append(rel)
        return path


def fixture(robot: str, seed: int, kind: str, peer: str, description: Path, extra: dict, limits: list, convention: str, cases: list) -> dict:
    doc = {"robot": robot, "generator": GENERATOR, "peer": peer, "seed": seed, "kind": kind, "description": description.as_posix()}
    doc.update(extra)
    doc["limits_deg"] = limits
    doc["convention"] = convention
    doc["cases"] = cases
    return doc


def random_configs(rng: np.random.Generator, limits_deg: list[list[float]]) -> list[list[float]]:
    lim = np.array(limits_deg, dtype=float)
    return [rng.uniform(lim[:, 0], lim[:, 1]).tolist() for _ in range(CASES)]


def mm(t: np.ndarray) -> np.ndarray:
    t = np.array(t, dtype=float)
    t[:3, 3] *= 1000.0
    return t


def case(q_deg: list[float], t: np.ndarray) -> dict:
    t = np.array(t, dtype=float)
    t[3] = (0.0, 0.0, 0.0, 1.0)
    return {"q_deg": [float(v) for v in q_deg], "T": [[float(v) + 0.0 for v in row] for row in t]}


def toolbox_peer() -> str:
    return (
        f"roboticstoolbox-python {version('roboticstoolbox-python')} (DHRobot.fkine), "
        f"spatialmath-python {version('spatialmath-python')}, numpy {np.__version__}"
    )


def pinocchio_peer() -> str:
    return (
        f"pinocchio {pin.__version__} (buildModelFromUrdf, forwardKinematics, updateFramePlacements, oMf of the tip frame), "
        f"numpy {np.__version__}"
    )


# --------------------------------------------------------------------------------------------
# Minimal descriptions (TOML) for DH and MDH arms

DESCRIPTION_KEYS = {"name", "description", "convention", "home_deg", "base", "tool", "joint"}
JOINT_KEYS = {"name", "d_mm", "a_mm", "alpha_deg", "theta_offset_deg", "min_deg", "max_deg"}


def toml_text(spec: dict) -> str:
    out = [f"# Written by {GENERATOR}; regenerate rather than edit.", f"name = {json.dumps(spec['name'])}"]
    out.append(f"description = {json.dumps(spec['description'], ensure_ascii=False)}")
    if spec["convention"] != "standard":
        out.append(f"convention = {json.dumps(spec['convention'])}")
    for key in ("base", "tool"):
        if spec.get(key) is not None:
            out.append(f"{key} = [{', '.join(num(v) for v in spec[key])}]")
    for i in range(6):
        out += ["", "[[joint]]", f'name = "J{i + 1}"']
        out += [f"d_mm = {num(spec['d_mm'][i])}", f"a_mm = {num(spec['a_mm'][i])}", f"alpha_deg = {num(spec['alpha_deg'][i])}"]
        if spec["theta_offset_deg"][i] != 0.0:
            out.append(f"theta_offset_deg = {num(spec['theta_offset_deg'][i])}")
        out += [f"min_deg = {num(spec['limits_deg'][i][0])}", f"max_deg = {num(spec['limits_deg'][i][1])}"]
    return "\n".join(out) + "\n"


def read_description(path: Path) -> dict:
    """The description as trajeto will read it: defaults applied, nothing unknown."""
    doc = tomllib.loads(path.read_text(encoding="utf-8"))
    assert set(doc) <= DESCRIPTION_KEYS, f"{path}: unknown keys {set(doc) - DESCRIPTION_KEYS}"
    joints = doc["joint"]
    assert len(joints) == 6, f"{path}: {len(joints)} joints"
    for j in joints:
        assert set(j) <= JOINT_KEYS, f"{path}: unknown joint keys {set(j) - JOINT_KEYS}"
    return {
        "name": doc["name"],
        "description": doc["description"],
        "convention": doc.get("convention", "standard"),
        "base": doc.get("base"),
        "tool": doc.get("tool"),
        "d_mm": [float(j["d_mm"]) for j in joints],
        "a_mm": [float(j["a_mm"]) for j in joints],
        "alpha_deg": [float(j["alpha_deg"]) for j in joints],
        "theta_offset_deg": [float(j.get("theta_offset_deg", 0.0)) for j in joints],
        "limits_deg": [[float(j["min_deg"]), float(j["max_deg"])] for j in joints],
    }


def numpy_dh(spec: dict, q_deg: list[float]) -> np.ndarray:
    """T = base A1 ... A6 tool in mm, from the description's numbers alone.

    standard: A_i = rotz(q_i + offset_i) transz(d_i) transx(a_i) rotx(alpha_i)
    modified: A_i = rotx(alpha_{i-1}) transx(a_{i-1}) rotz(q_i + offset_i) transz(d_i)
    """
    t = pose6(spec["base"]) if spec["base"] is not None else np.eye(4)
    for i, q in enumerate(q_deg):
        theta = math.radians(q) + math.radians(spec["theta_offset_deg"][i])
        d, a, alpha = spec["d_mm"][i], spec["a_mm"][i], math.radians(spec["alpha_deg"][i])
        if spec["convention"] == "standard":
            t = t @ rotz(theta) @ transl(0, 0, d) @ transl(a, 0, 0) @ rotx(alpha)
        else:
            t = t @ rotx(alpha) @ transl(a, 0, 0) @ rotz(theta) @ transl(0, 0, d)
    if spec["tool"] is not None:
        t = t @ pose6(spec["tool"])
    return t


# Standard-DH arms of roboticstoolbox.models.DH: (file name, class, one-line description; {rtb} is
# the toolbox's version).
DH_ARMS = [
    (
        "puma560",
        "Puma560",
        "Unimation PUMA 560; standard DH table and joint limits from the Robotics Toolbox for Python {rtb}, models.DH.Puma560 "
        "(Corke & Armstrong-Helouvry 1994; limits after Wang & Chen 1991); d1 = 26.45 in includes the pedestal",
    ),
    (
        "ur5",
        "UR5",
        "Universal Robots UR5; standard DH table from the Robotics Toolbox for Python {rtb}, models.DH.UR5 (after UR's published DH, "
        "but its d1 is 89.459 mm where UR and ur_description give 89.159); the model has no joint limits, ±180 assumed",
    ),
    (
        "ur10",
        "UR10",
        "Universal Robots UR10; standard DH table from the Robotics Toolbox for Python {rtb}, models.DH.UR10 (after UR's published DH); "
        "the model has no joint limits, ±180 assumed",
    ),
    (
        "kr5",
        "KR5",
        "KUKA KR 5 arc; standard DH table and joint limits from the Robotics Toolbox for Python {rtb}, models.DH.KR5 (after ARTE's KR5_arc "
        "parameters); alpha6 = 180 and d6 = -115 mm carry the toolbox's 11.5 cm tool along z",
    ),
    (
        "irb140",
        "IRB140",
        "ABB IRB 140; standard DH table and joint limits from the Robotics Toolbox for Python {rtb}, models.DH.IRB140 "
        "(after ABB's data sheet and ARTE's IRB140 parameters)",
    ),
]


def dh_spec_from_toolbox(name: str, robot: rtb.DHRobot, description: str) -> dict:
    assert robot.n == 6 and not robot.mdh, f"{name}: not a 6-joint standard-DH model"
    spec = {"name": name, "description": description, "convention": "standard", "base": None, "tool": None}
    for key, t in (("base", robot.base.A), ("tool", robot.tool.A)):
        if not np.array_equal(t, np.eye(4)):
            spec[key] = pose6_of(t)
    spec["d_mm"], spec["a_mm"], spec["alpha_deg"], spec["theta_offset_deg"], spec["limits_deg"] = [], [], [], [], []
    for i, link in enumerate(robot.links):
        assert link.isrevolute and not link.isprismatic, f"{name} joint {i + 1} is not revolute"
        assert not link.isflip, f"{name} joint {i + 1} has flip set: the format cannot express it"
        spec["d_mm"].append(round(float(link.d) * 1000.0, 9) + 0.0)
        spec["a_mm"].append(round(float(link.a) * 1000.0, 9) + 0.0)
        spec["alpha_deg"].append(round(math.degrees(float(link.alpha)), 9) + 0.0)
        spec["theta_offset_deg"].append(round(math.degrees(float(link.offset)), 9) + 0.0)
        if link.qlim is None:
            assert "±180 assumed" in description, f"{name} joint {i + 1} has no qlim"
            spec["limits_deg"].append([-180.0, 180.0])
        else:
            spec["limits_deg"].append([round(math.degrees(float(v)), 9) + 0.0 for v in link.qlim])
    return spec


def check_against_toolbox(name: str, spec: dict, robot: rtb.DHRobot) -> None:
    """The description as read back from the TOML must be the toolbox's model."""
    assert spec["convention"] == ("modified" if robot.mdh else "standard"), name
    for i, link in enumerate(robot.links):
        assert abs(spec["d_mm"][i] - link.d * 1000.0) <= TOL, (name, i, "d")
        assert abs(spec["a_mm"][i] - link.a * 1000.0) <= TOL, (name, i, "a")
        assert abs(spec["alpha_deg"][i] - math.degrees(link.alpha)) <= TOL, (name, i, "alpha")
        assert abs(spec["theta_offset_deg"][i] - math.degrees(link.offset)) <= TOL, (name, i, "offset")
        assert not link.isflip and link.isrevolute, (name, i)
        if link.qlim is not None:
            assert np.abs(np.array(spec["limits_deg"][i]) - np.degrees(link.qlim)).max() <= TOL, (name, i, "qlim")
    for key, t in (("base", robot.base.A), ("tool", robot.tool.A)):
        want = mm(t)
        got = pose6(spec[key]) if spec[key] is not None else np.eye(4)
        assert np.abs(got - want).max() <= 1e-6, (name, key)


def dh_fixture(w: Writer, name: str, robot: rtb.DHRobot, toml_rel: Path, seed: int, kind: str, fixture_rel: Path) -> None:
    spec = read_description(w.root / toml_rel)
    check_against_toolbox(name, spec, robot)
    rng = np.random.default_rng(seed)
    cases = []
    for q_deg in random_configs(rng, spec["limits_deg"]):
        t = mm(robot.fkine(np.radians(q_deg)).A)
        close(t, numpy_dh(spec, q_deg), f"{name} q={q_deg}")
        cases.append(case(q_deg, t))
    if kind == "dh":
        convention = (
            "T = base · A1 · … · A6 · tool, standard DH: A_i = rotz(q_i + theta_offset_i) · transz(d_i) · transx(a_i) · rotx(alpha_i); "
            "q_deg are the joint values (the offset is added to them); "
        )
    else:
        convention = (
            "T = base · A1 · … · A6 · tool, modified DH (Craig): A_i = rotx(alpha_{i-1}) · transx(a_{i-1}) · rotz(q_i + theta_offset_i) · transz(d_i), "
            "where row i of d_mm/a_mm/alpha_deg/theta_offset_deg holds d_i, a_{i-1}, alpha_{i-1}, offset_i; q_deg are the joint values (the offset is added to them); "
        )
    convention += (
        ("base = identity; " if spec["base"] is None else "base = pose6(base); ")
        + ("tool = identity; " if spec["tool"] is None else "tool = pose6(tool); ")
        + "T is the TCP pose in the world frame, 4x4 homogeneous, row-major, translation in mm"
    )
    extra = {k: spec[k] for k in ("d_mm", "a_mm", "alpha_deg", "theta_offset_deg")}
    for key in ("base", "tool"):
        if spec[key] is not None:
            extra[key] = spec[key]
    doc = fixture(name, seed, kind, toolbox_peer(), toml_rel, extra, spec["limits_deg"], convention, cases)
    w.write(fixture_rel, dump(doc))


def make_dh(w: Writer) -> None:
    tbv = version("roboticstoolbox-python")
    for k, (name, cls, description) in enumerate(DH_ARMS):
        robot = getattr(rtb.models.DH, cls)()
        spec = dh_spec_from_toolbox(name, robot, description.format(rtb=tbv))
        toml_rel = ROBOTS / f"{name}.toml"
        w.write(toml_rel, toml_text(spec))
        dh_fixture(w, name, robot, toml_rel, SEED + k, "dh", FIXTURES / f"oracle_dh_{name}.json")


def make_mdh(w: Writer) -> None:
    seed = SEED + 100
    rng = np.random.default_rng(seed)
    a = np.round(rng.uniform(0.0, 600.0, 6), 3)
    alpha = rng.choice([0.0, 90.0, -90.0], 6)
    odd = rng.choice(6, 2, replace=False)
    alpha[odd] = np.round(rng.uniform(-175.0, 175.0, 2), 3)
    assert all(v % 90.0 != 0.0 for v in alpha[odd])
    d = np.round(rng.uniform(-300.0, 300.0, 6), 3)
    offset = np.round(rng.uniform(-180.0, 180.0, 6), 3)
    spec = {
        "name": "random-mdh",
        "description": f"Synthetic 6R arm with seeded random modified-DH (Craig) parameters (seed {seed}); not a real robot",
        "convention": "modified",
        "base": None,
        "tool": None,
        "d_mm": [float(v) + 0.0 for v in d],
        "a_mm": [float(v) + 0.0 for v in a],
        "alpha_deg": [float(v) + 0.0 for v in alpha],
        "theta_offset_deg": [float(v) + 0.0 for v in offset],
        "limits_deg": [[-170.0, 170.0]] * 6,
    }
    toml_rel = ROBOTS / "random-mdh.toml"
    w.write(toml_rel, toml_text(spec))
    back = read_description(w.root / toml_rel)
    links = [
        rtb.RevoluteMDH(
            d=back["d_mm"][i] / 1000.0,
            a=back["a_mm"][i] / 1000.0,
            alpha=math.radians(back["alpha_deg"][i]),
            offset=math.radians(back["theta_offset_deg"][i]),
            qlim=np.radians(back["limits_deg"][i]),
        )
        for i in range(6)
    ]
    robot = rtb.DHRobot(links, name="random-mdh")
    assert robot.mdh
    dh_fixture(w, "random-mdh", robot, toml_rel, seed, "mdh", FIXTURES / "oracle_mdh_random.json")


# --------------------------------------------------------------------------------------------
# URDF: this script's own reader, the chain from the root to the tip, and the numpy product


def floats(text: str | None, default: tuple[float, ...]) -> tuple[float, ...]:
    if text is None:
        return default
    v = tuple(float(s) for s in text.split())
    assert len(v) == len(default), text
    return v


def read_urdf(path: Path) -> dict:
    """Links, joints (by name, in file order) and the single root link. Raises ValueError."""
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as e:
        raise ValueError(f"not XML: {e}") from e
    if root.tag != "robot":
        raise ValueError(f"root element is <{root.tag}>, not <robot>")
    links = [l.get("name") for l in root.findall("link")]
    joints = {}
    for j in root.findall("joint"):
        origin = j.find("origin")
        axis = j.find("axis")
        limit = j.find("limit")
        joints[j.get("name")] = {
            "name": j.get("name"),
            "type": j.get("type"),
            "parent": j.find("parent").get("link"),
            "child": j.find("child").get("link"),
            "xyz": floats(origin.get("xyz") if origin is not None else None, (0.0, 0.0, 0.0)),
            "rpy": floats(origin.get("rpy") if origin is not None else None, (0.0, 0.0, 0.0)),
            "axis": floats(axis.get("xyz") if axis is not None else None, (1.0, 0.0, 0.0)),
            "limit": None if limit is None or limit.get("lower") is None else (float(limit.get("lower")), float(limit.get("upper"))),
        }
    for j in joints.values():
        for end in ("parent", "child"):
            if j[end] not in links:
                raise ValueError(f"joint {j['name']}: {end} link {j[end]!r} does not exist")
    children = [j["child"] for j in joints.values()]
    if len(set(children)) != len(children):
        raise ValueError("a link has two parent joints")
    roots = [l for l in links if l not in children]
    if len(roots) != 1:
        raise ValueError(f"{len(roots)} root links: {roots}")
    return {"links": links, "joints": joints, "root": roots[0]}


def urdf_chain(urdf: dict, tip: str) -> list[dict]:
    """Joints from the root to the tip; exactly six revolute joints with limits, the rest fixed."""
    by_child = {j["child"]: j for j in urdf["joints"].values()}
    chain, link = [], tip
    while link != urdf["root"]:
        if link not in by_child:
            raise ValueError(f"link {link!r} is not connected to the root")
        chain.append(by_child[link])
        link = by_child[link]["parent"]
    chain.reverse()
    movable = [j for j in chain if j["type"] != "fixed"]
    for j in movable:
        if j["type"] != "revolute":
            raise ValueError(f"joint {j['name']} is {j['type']}, not revolute")
        if j["limit"] is None:
            raise ValueError(f"joint {j['name']} has no limits")
    if len(movable) != 6:
        raise ValueError(f"{len(movable)} revolute joints between {urdf['root']} and {tip}, not 6")
    return chain


def numpy_urdf(chain: list[dict], q_rad: list[float]) -> np.ndarray:
    """Pose of the tip in the root frame, mm: per joint, transl(xyz) Rz(yaw) Ry(pitch) Rx(roll), then rot(axis, q)."""
    t = np.eye(4)
    q = iter(q_rad)
    for j in chain:
        x, y, z = (1000.0 * v for v in j["xyz"])
        roll, pitch, yaw = j["rpy"]
        t = t @ transl(x, y, z) @ rotz(yaw) @ roty(pitch) @ rotx(roll)
        if j["type"] == "revolute":
            u = np.array(j["axis"])
            t = t @ rot_axis(u / np.linalg.norm(u), next(q))
    return t


def sha256(path: Path) -> str:
    return hashlib.sha256(path.read_bytes()).hexdigest()


def package_file(dist: str, rel: str) -> Path:
    files = [f for f in distribution(dist).files if f.as_posix().endswith(rel)]
    assert len(files) == 1, f"{dist}: {rel} found {len(files)} times"
    return Path(files[0].locate()).resolve()


def expand_xacro(top: Path, find: dict[str, Path]) -> str:
    """xacro (PyPI package) on `top`, with $(find pkg) resolved from `find`. Run from top's folder
    so that the banner names the file alone, as `xacro kr6r900sixx.xacro` does."""
    import xacro
    import xacro.substitution_args as sa

    def eval_find(pkg: str) -> str:
        return str(find[pkg])

    sa._eval_find = eval_find
    sa._eval_dict["find"] = eval_find
    cwd = os.getcwd()
    try:
        os.chdir(top.parent)
        doc = xacro.process_file(top.name)
    finally:
        os.chdir(cwd)
    return doc.toprettyxml(indent="  ")


# Real URDFs: (name, PyPI package, file in it, its sha256, tip); or an xacro to expand.
KR6_XACRO = {
    "xacro/kuka_description/kuka_kr6/urdf/kr6r900sixx.xacro": "e9237ef3e47e2f005165507da1893eb0b5ad3f731904467b0b10cf08f7d76a70",
    "xacro/kuka_description/kuka_kr6/urdf/kr6r900sixx_macro.xacro": "2583e0f77ba6fa5018d9473d5837a8dfbc62f9f1f74eaf91cb01198bf4abe84f",
    "xacro/kuka_description/kuka_resources/urdf/common_constants.xacro": "0417685d24f37aa5ecf89559011c33f7b8ac54cc7aeb7a793f698bd795ce1aff",
    "xacro/kuka_description/kuka_resources/urdf/common_materials.xacro": "2c3e94aa52bacf8279a3d6533a22b162ab601dde5a84c0381abf477ce37752dc",
}
URDFS = [
    ("kr16_2", "rtb-data", "xacro/kuka_description/kuka_kr16/urdf/kr16_2.urdf", "cca192e96b667396283e91d401f6b971b636fae14304c4df42bdf21c9962fcc5", "tool0"),
    ("kr120r2500pro", "rtb-data", "xacro/kuka_description/kuka_kr120/urdf/kr120r2500pro.urdf", "f3b4663df2d989e59bda7ae237e359412360f154cb036d840e5ac8ea453bd0c1", "tool0"),
    ("kr6r900sixx", "rtb-data", "xacro/kuka_description/kuka_kr6/urdf/kr6r900sixx.xacro", None, "tool0"),
    ("ur5", "example-robot-data", "ur_description/urdf/ur5_robot.urdf", "cede880fc2a987ef9dd23bbcda3e0ad1e7b1df8b58d638d100cfbff8ebc806cb", "tool0"),
]


def real_urdf_text(dist: str, rel: str, digest: str | None) -> str | bytes:
    if digest is not None:
        src = package_file(dist, rel)
        assert sha256(src) == digest, f"{src}: not the file these fixtures were made from (sha256 {sha256(src)})"
        return src.read_bytes()
    for r, want in KR6_XACRO.items():
        src = package_file(dist, r)
        assert sha256(src) == want, f"{src}: not the file these fixtures were made from"
    top = package_file(dist, rel)
    kuka = top.parents[2]
    return expand_xacro(top, {"kuka_kr6_support": kuka / "kuka_kr6", "kuka_resources": kuka / "kuka_resources"})


def xml_num(v: float) -> str:
    return repr(round(float(v), 4) + 0.0)


def random_urdf(seed: int) -> str:
    """A synthetic 6R arm whose chain uses everything URDF allows a serial arm to use."""
    rng = np.random.default_rng(seed)
    axes = ["0 0 -1", "0.6 0.8 0", "0 -0.28 0.96", "-1 0 0", "0.48 0.6 -0.64", "0 1 0"]

    def origin() -> str:
        xyz = " ".join(xml_num(v) for v in rng.uniform(-0.3, 0.3, 3))
        rpy = " ".join(xml_num(v) for v in rng.uniform(-math.pi, math.pi, 3))
        return f'<origin xyz="{xyz}" rpy="{rpy}"/>'

    def limit() -> str:
        lo, hi = -rng.uniform(0.5, 3.1), rng.uniform(0.5, 3.1)
        return f'<limit lower="{xml_num(lo)}" upper="{xml_num(hi)}" effort="0" velocity="1"/>'

    lines = [
        '<?xml version="1.0"?>',
        f"<!-- Synthetic 6R arm for trajeto's URDF tests, written by {GENERATOR} (seed {seed}); not a real robot.",
        "     Random joint origins with full roll-pitch-yaw, unaligned unit axes, a fixed mount between the root and",
        "     the arm, a fixed joint inside the chain (link_3 to link_3b), a side branch (camera_link), joint_1",
        "     without <axis> (URDF default 1 0 0), joint_2 without <origin> (identity), elements out of order. -->",
        '<robot name="random_6r">',
        '  <joint name="link_2-camera" type="fixed">',
        '    <parent link="link_2"/>',
        '    <child link="camera_link"/>',
        f"    {origin()}",
        "  </joint>",
        '  <link name="camera_link"/>',
        '  <link name="world"/>',
        '  <link name="base_link">',
        "    <visual>",
        "      <geometry>",
        '        <box size="0.2 0.2 0.1"/>',
        "      </geometry>",
        "    </visual>",
        "  </link>",
        '  <joint name="world-base_link" type="fixed">',
        '    <parent link="world"/>',
        '    <child link="base_link"/>',
        f"    {origin()}",
        "  </joint>",
    ]
    chain = [("base_link", "link_1"), ("link_1", "link_2"), ("link_2", "link_3"), ("link_3b", "link_4"), ("link_4", "link_5"), ("link_5", "link_6")]
    for i, (parent, child) in enumerate(chain):
        lines += [f'  <link name="{child}"/>', f'  <joint name="joint_{i + 1}" type="revolute">', f'    <parent link="{parent}"/>', f'    <child link="{child}"/>']
        if i != 1:
            lines.append(f"    {origin()}")
        if i != 0:
            lines.append(f'    <axis xyz="{axes[i]}"/>')
        lines += [f"    {limit()}", "  </joint>"]
        if child == "link_3":
            lines += ['  <link name="link_3b"/>', '  <joint name="link_3-link_3b" type="fixed">', '    <parent link="link_3"/>', '    <child link="link_3b"/>', f"    {origin()}", "  </joint>"]
    lines += ['  <link name="tool0"/>', '  <joint name="link_6-tool0" type="fixed">', '    <parent link="link_6"/>', '    <child link="tool0"/>', f"    {origin()}", "  </joint>", "</robot>"]
    return "\n".join(lines) + "\n"


def urdf_fixture(w: Writer, name: str, urdf_rel: Path, tip: str, seed: int) -> None:
    path = w.root / urdf_rel
    urdf = read_urdf(path)
    chain = urdf_chain(urdf, tip)
    movable = [j for j in chain if j["type"] == "revolute"]
    names = [j["name"] for j in movable]
    limits = [[math.degrees(j["limit"][0]), math.degrees(j["limit"][1])] for j in movable]

    model = pin.buildModelFromUrdf(str(path))
    data = model.createData()
    assert model.nq == 6 and model.nv == 6, f"{name}: pinocchio sees nq = {model.nq}"
    assert [model.names[i] for i in range(1, model.njoints)] == names, f"{name}: pinocchio's joints {list(model.names)}"
    for jn, j in zip(names, movable):
        lim = model.lowerPositionLimit[model.joints[model.getJointId(jn)].idx_q], model.upperPositionLimit[model.joints[model.getJointId(jn)].idx_q]
        assert lim == j["limit"], f"{name} {jn}: pinocchio's limits {lim}, the URDF's {j['limit']}"
    root_frame, tip_frame = model.getFrameId(urdf["root"]), model.getFrameId(tip)
    assert root_frame < len(model.frames) and tip_frame < len(model.frames), f"{name}: no frame for {urdf['root']} or {tip}"

    rng = np.random.default_rng(seed)
    cases = []
    for q_deg in random_configs(rng, limits):
        q_rad = [math.radians(v) for v in q_deg]
        q = np.zeros(model.nq)
        for jn, v in zip(names, q_rad):
            q[model.joints[model.getJointId(jn)].idx_q] = v
        pin.forwardKinematics(model, data, q)
        pin.updateFramePlacements(model, data)
        assert np.abs(data.oMf[root_frame].homogeneous - np.eye(4)).max() == 0.0, f"{name}: root frame is not the origin"
        t = mm(data.oMf[tip_frame].homogeneous)
        close(t, numpy_urdf(chain, q_rad), f"{name} q={q_deg}")
        cases.append(case(q_deg, t))
    convention = (
        f"T = pose of link {tip!r} in the frame of the root link {urdf['root']!r}: the product over the joints from the root to the tip of "
        "transl(origin xyz) · Rz(yaw) · Ry(pitch) · Rx(roll) (origin rpy = roll pitch yaw, fixed axes), times rot(unit axis, q) for the six revolute joints; "
        "q_deg in joint_names order (chain order), converted to radians; 4x4 homogeneous, row-major, translation in mm (URDF metres x 1000)"
    )
    extra = {"root": urdf["root"], "tip": tip, "joint_names": names}
    doc = fixture(name, seed, "urdf", pinocchio_peer(), urdf_rel, extra, limits, convention, cases)
    w.write(FIXTURES / f"oracle_urdf_{name.replace('-', '_')}.json", dump(doc))


def make_urdf(w: Writer) -> None:
    for k, (name, dist, rel, digest, tip) in enumerate(URDFS):
        urdf_rel = ROBOTS / "urdf" / f"{name}.urdf"
        w.write(urdf_rel, real_urdf_text(dist, rel, digest))
        urdf_fixture(w, name, urdf_rel, tip, SEED + 200 + k)
    seed = SEED + 300
    urdf_rel = ROBOTS / "urdf" / "random-6r.urdf"
    w.write(urdf_rel, random_urdf(seed))
    urdf_fixture(w, "random-6r", urdf_rel, "tool0", seed)


# --------------------------------------------------------------------------------------------
# Broken URDFs for refusal tests


def simple_urdf(name: str, joints: list[tuple[str, str, str, str]], links: list[str], comment: str) -> str:
    """joints: (name, type, parent, child); every joint 0.1 m up its parent's z, axis z, +-170 deg."""
    out = ['<?xml version="1.0"?>', f"<!-- {comment} Written by {GENERATOR}. -->", f'<robot name="{name}">']
    out += [f'  <link name="{l}"/>' for l in links]
    for jn, jt, parent, child in joints:
        out += [
            f'  <joint name="{jn}" type="{jt}">',
            f'    <parent link="{parent}"/>',
            f'    <child link="{child}"/>',
            '    <origin xyz="0 0 0.1" rpy="0 0 0"/>',
            '    <axis xyz="0 0 1"/>',
            '    <limit lower="-2.9670597283903604" upper="2.9670597283903604" effort="0" velocity="1"/>',
            "  </joint>",
        ]
    out.append("</robot>")
    return "\n".join(out) + "\n"


def make_bad_urdfs(w: Writer) -> None:
    bad = FIXTURES / "urdf_bad"

    def arm(n: int) -> tuple[list, list]:
        links = ["base_link"] + [f"link_{i}" for i in range(1, n + 1)]
        joints = [(f"joint_{i}", "revolute", links[i - 1], links[i]) for i in range(1, n + 1)]
        return joints, links

    joints, links = arm(6)
    joints[2] = ("joint_3", "prismatic", "link_2", "link_3")
    files = {
        "prismatic_joint_in_chain.urdf": (simple_urdf("prismatic_in_chain", joints, links, "Broken on purpose: joint_3 is prismatic."), "joint joint_3 is prismatic, not revolute", "link_6"),
    }
    joints, links = arm(7)
    files["seven_revolute_joints.urdf"] = (simple_urdf("seven_revolute", joints, links, "Broken on purpose: seven revolute joints from base_link to link_7."), "7 revolute joints", "link_7")
    joints, links = arm(6)
    joints[3] = ("joint_4", "revolute", "link_3_missing", "link_4")
    files["missing_parent_link.urdf"] = (
        simple_urdf("missing_parent", joints, links, "Broken on purpose: joint_4's parent link link_3_missing does not exist."),
        "parent link 'link_3_missing' does not exist",
        "link_6",
    )
    files["not_xml.urdf"] = (
        "Broken on purpose: this file is plain text, not XML, although its name ends in .urdf.\nrobot = 6R\njoint_1: revolute base_link -> link_1\n",
        "not XML",
        "link_6",
    )
    for fname, (text, reason, tip) in files.items():
        path = w.write(bad / fname, text)
        try:
            urdf_chain(read_urdf(path), tip)
        except ValueError as e:
            assert reason in str(e), f"{fname}: refused for {e}, expected {reason!r}"
        else:
            raise AssertionError(f"{fname} was accepted")


# --------------------------------------------------------------------------------------------


def main() -> int:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--root", type=Path, default=REPO, help="write under this folder instead of the repository (same relative paths)")
    args = parser.parse_args()
    w = Writer(args.root.resolve())
    make_dh(w)
    make_mdh(w)
    make_urdf(w)
    make_bad_urdfs(w)
    for rel in w.written:
        if rel.suffix == ".json":
            n = len(json.loads((w.root / rel).read_text(encoding="utf-8"))["cases"])
            print(f"{rel.as_posix()}: {n} cases")
        else:
            print(rel.as_posix())
    return 0


if __name__ == "__main__":
    sys.exit(main())
