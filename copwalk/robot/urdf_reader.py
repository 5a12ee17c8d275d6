"""A URDF file as plain records (links, joints, shapes), read with the standard library (``xml.etree``).

:mod:`copwalk.robot.urdf` maps these records onto the paper's walker; this module only parses, with
one-line :class:`UrdfError` messages naming the element.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from copwalk.errors import ConfigError

EXTENSION_KEYS = ("torso_length", "rotor_inertia", "gravity")
_MOVABLE = ("revolute", "continuous", "prismatic", "planar", "floating")


class UrdfError(ConfigError):
    """A URDF that copwalk cannot read as its walker; ``str``: ``<file>: <element>: <problem>``."""


# ---------------------------------------------------------------------------------------------------
# the file, as plain records


@dataclass
class _Shape:
    kind: str  # box, cylinder, sphere, mesh, ...
    rot: np.ndarray  # in the link frame
    pos: np.ndarray
    size: tuple[float, ...]  # box (x, y, z); cylinder (radius, length); sphere (radius,)
    where: str


@dataclass
class _Link:
    name: str
    mass: float = 0.0
    com: np.ndarray = field(default_factory=lambda: np.zeros(3))  # link frame
    inertia: np.ndarray = field(default_factory=lambda: np.zeros((3, 3)))  # about the com, link axes
    has_inertial: bool = False
    collisions: list[_Shape] = field(default_factory=list)
    visuals: list[_Shape] = field(default_factory=list)


@dataclass
class _Joint:
    name: str
    type: str
    parent: str
    child: str
    rot: np.ndarray
    pos: np.ndarray
    axis: np.ndarray


def _rpy(r: float, p: float, y: float) -> np.ndarray:
    """URDF's fixed-axis roll, pitch, yaw: R = Rz(y) Ry(p) Rx(r)."""
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    return np.array([
        [cy * cp, cy * sp * sr - sy * cr, cy * sp * cr + sy * sr],
        [sy * cp, sy * sp * sr + cy * cr, sy * sp * cr - cy * sr],
        [-sp, cp * sr, cp * cr],
    ])


class _Reader:
    def __init__(self, source: str):
        self.source = source

    def error(self, where: str, problem: str) -> UrdfError:
        return UrdfError(self.source, where, problem)

    def numbers(self, elem, attr: str, n: int, where: str, default: str | None = None) -> tuple[float, ...]:
        text = elem.get(attr, default) if elem is not None else default
        if text is None:
            raise self.error(where, f"missing attribute {attr!r}")
        try:
            values = tuple(float(v) for v in text.split())
        except ValueError:
            raise self.error(where, f"{attr}={text!r}: expected {n} number(s)") from None
        if len(values) != n or not all(math.isfinite(v) for v in values):
            raise self.error(where, f"{attr}={text!r}: expected {n} finite number(s)")
        return values

    def number_text(self, elem, where: str) -> float:
        """One finite number as an element's text (ROS transmissions: <motorInertia>0.0003</motorInertia>)."""
        text = (elem.text or "").strip()
        try:
            value = float(text)
        except ValueError:
            raise self.error(where, f"{text!r}: expected a number") from None
        if not math.isfinite(value):
            raise self.error(where, f"{text!r}: expected a finite number")
        return value

    def origin(self, elem, where: str) -> tuple[np.ndarray, np.ndarray]:
        o = elem.find("origin") if elem is not None else None
        if o is None:
            return np.eye(3), np.zeros(3)
        xyz = self.numbers(o, "xyz", 3, f"{where} <origin>", "0 0 0")
        rpy = self.numbers(o, "rpy", 3, f"{where} <origin>", "0 0 0")
        return _rpy(*rpy), np.array(xyz)

    def shape(self, elem, where: str) -> _Shape | None:
        geom = elem.find("geometry")
        if geom is None or len(geom) == 0:
            return None
        g = geom[0]
        rot, pos = self.origin(elem, where)
        if g.tag == "box":
            size = self.numbers(g, "size", 3, f"{where} <box>")
        elif g.tag == "cylinder":
            size = self.numbers(g, "radius", 1, f"{where} <cylinder>") + self.numbers(g, "length", 1, f"{where} <cylinder>")
        elif g.tag == "sphere":
            size = self.numbers(g, "radius", 1, f"{where} <sphere>")
        else:
            size = ()
        return _Shape(g.tag, rot, pos, size, f"{where} <{g.tag}>")

    def link(self, elem) -> _Link:
        name = elem.get("name")
        where = f"link {name!r}"
        link = _Link(name)
        inertial = elem.find("inertial")
        if inertial is not None:
            w = f"{where} <inertial>"
            rot, pos = self.origin(inertial, w)
            mass_elem = inertial.find("mass")
            if mass_elem is None:
                raise self.error(w, "no <mass>")
            (mass,) = self.numbers(mass_elem, "value", 1, f"{w} <mass>")
            if mass < 0:
                raise self.error(f"{w} <mass>", f"value {mass:g} kg is negative")
            ie = inertial.find("inertia")
            if ie is None:
                if mass > 0:
                    raise self.error(w, "no <inertia>")
                tensor = np.zeros((3, 3))
            else:
                v = {k: self.numbers(ie, k, 1, f"{w} <inertia>", "0")[0] for k in ("ixx", "ixy", "ixz", "iyy", "iyz", "izz")}
                tensor = np.array([[v["ixx"], v["ixy"], v["ixz"]],
                                   [v["ixy"], v["iyy"], v["iyz"]],
                                   [v["ixz"], v["iyz"], v["izz"]]])
            link.mass, link.com, link.inertia, link.has_inertial = mass, pos, rot @ tensor @ rot.T, True
        for kind, target in (("collision", link.collisions), ("visual", link.visuals)):
            for i, e in enumerate(elem.findall(kind)):
                s = self.shape(e, f"{where} <{kind}>" + (f"[{i}]" if i else ""))
                if s is not None:
                    target.append(s)
        return link

    def joint(self, elem, links: dict) -> _Joint:
        name = elem.get("name")
        where = f"joint {name!r}"
        jtype = elem.get("type")
        if jtype not in _MOVABLE + ("fixed",):
            raise self.error(where, f"type {jtype!r} is not a URDF joint type")
        ends = []
        for tag in ("parent", "child"):
            e = elem.find(tag)
            if e is None or e.get("link") is None:
                raise self.error(where, f"no <{tag} link=...>")
            if e.get("link") not in links:
                raise self.error(f"{where} <{tag}>", f"link {e.get('link')!r} is not defined")
            ends.append(e.get("link"))
        rot, pos = self.origin(elem, where)
        axis = np.array(self.numbers(elem.find("axis"), "xyz", 3, f"{where} <axis>", "1 0 0"))
        norm = float(np.linalg.norm(axis))
        if jtype != "fixed" and norm == 0.0:
            raise self.error(f"{where} <axis>", "the axis is zero")
        return _Joint(name, jtype, ends[0], ends[1], rot, pos, axis / norm if norm else axis)
