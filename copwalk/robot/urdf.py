"""A planar five-link walker from a URDF, as copwalk's ``robot:`` configuration section.

:func:`import_urdf` reads the file with the standard library (``xml.etree``), finds the paper's topology
(torso -> two hips -> thigh -> knee -> shank -> ankle -> massless foot, rooted at the torso, optionally
below a massless floating or planar base), checks that every joint turns about the root link's y axis
and that both legs are the same, and maps the links' masses, centres of mass and inertias onto
:class:`copwalk.config.schema.RobotConfig`. What a URDF cannot say (torso length, foot, rotor inertia,
gravity) comes from options, a ``<copwalk>`` extension element, the links' collision geometry or, for
the rotor, Drake-style transmissions. docs/urdf.md states every rule; anything that does not fit is a
one-line :class:`UrdfError` naming the element.

Everything is evaluated at the zero configuration, in the root link's frame: x forward, z up (REP 103),
the walking plane x-z. Fixed joints merge their child link into the parent (mass, centre of mass and the
inertia about the y axis through the merged centre of mass).
"""

from __future__ import annotations

import difflib
import xml.etree.ElementTree as ET
from dataclasses import dataclass
from pathlib import Path

import numpy as np

from copwalk.robot.urdf_parts import _reach, rotor_inertia
from copwalk.robot.urdf_reader import EXTENSION_KEYS, UrdfError, _Joint, _Link, _Reader, _Shape

__all__ = ["UrdfError", "UrdfImport", "import_urdf", "EXTENSION_KEYS"]

DIGITS = 12  # imported values are rounded to 12 significant digits (docs/urdf.md: why this is exact)
TOLERANCE = 1e-6  # default: m (positions), rad (axes), relative (left vs right)
DEFAULT_GRAVITY = 9.81  # m/s^2, as configs/paper.yaml (a URDF has no gravity)
_TURNING = ("revolute", "continuous")
_EY = np.array([0.0, 1.0, 0.0])


# ---------------------------------------------------------------------------------------------------
# the walker


@dataclass(frozen=True)
class UrdfImport:
    """The outcome of :func:`import_urdf`: the ``robot:`` section and where each part came from."""

    source: str
    robot: dict  # the robot section, schema order, rounded to DIGITS significant digits
    names: dict  # role -> URDF names: torso, base, hip, knee, ankle, foot (lists of two per leg role)
    origins: dict  # value -> where it was read ("--rotor-inertia", "<copwalk rotor_inertia>", ...)
    notes: tuple[str, ...] = ()

    def to_yaml(self) -> str:
        """A copwalk CONFIG holding only the robot section (merged over the paper's configuration)."""
        import yaml

        n = self.names
        head = [
            f"# copwalk robot section read from {Path(self.source).name} by `copwalk robot from-urdf` (docs/urdf.md)",
            f"# torso {n['torso']!r}; legs: hips {n['hip']}, knees {n['knee']}, ankles {n['ankle']}, feet {n['foot']}",
        ]
        if n["base"]:
            head.append(f"# base joints above the torso (ignored): {n['base']}")
        head += [f"# {key}: {where}" for key, where in self.origins.items()]
        head += [f"# note: {note}" for note in self.notes]
        body = yaml.safe_dump({"robot": self.robot}, sort_keys=False, default_flow_style=False, width=1000)
        return "\n".join(head) + "\n" + body


def _round(x: float) -> float:
    return float(f"{float(x):.{DIGITS}g}") + 0.0  # + 0.0: no -0.0


def _close(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def import_urdf(path: str | Path, *, rotor_inertia: float | None = None, torso_length: float | None = None,
                gravity: float | None = None, foot: tuple[float, float, float] | None = None,
                tolerance: float = TOLERANCE, shank_length: float | None = None) -> UrdfImport:
    """Read the walker of the URDF at ``path`` (docs/urdf.md); options override what the file says.

    ``foot`` is (height, heel, toe) in m; ``shank_length`` (m) ends a point foot's shank (default: its
    collision or visual geometry); ``tolerance`` bounds, in m, rad or relative, the centre of
    mass off the link line, the hips apart, an axis off y, a tilted sole and left minus right.
    Raises :class:`UrdfError` (one line naming the element) when the file does not fit.
    """
    source = str(path)
    rd = _Reader(source)
    try:
        root = ET.parse(path).getroot()
    except ET.ParseError as exc:
        raise rd.error("", f"not well-formed XML: {exc}") from None
    except OSError as exc:
        raise rd.error("", f"cannot read file: {exc.strerror or exc}") from None
    if root.tag != "robot":
        raise rd.error(f"<{root.tag}>", "the top element must be <robot>")
    links: dict[str, _Link] = {}
    for e in root.findall("link"):
        if not e.get("name"):
            raise rd.error("<link>", "a link without a name")
        if e.get("name") in links:
            raise rd.error(f"link {e.get('name')!r}", "defined twice")
        links[e.get("name")] = rd.link(e)
    joints: dict[str, _Joint] = {}
    for e in root.findall("joint"):
        if not e.get("name"):
            raise rd.error("<joint>", "a joint without a name")
        if e.get("name") in joints:
            raise rd.error(f"joint {e.get('name')!r}", "defined twice")
        joints[e.get("name")] = rd.joint(e, links)
    return _Walker(rd, root, links, joints, tolerance).read(rotor_inertia, torso_length, gravity, foot, shank_length)


class _Walker:
    """The tree of a parsed URDF at its zero configuration, in the root link's frame."""

    def __init__(self, rd: _Reader, root, links: dict, joints: dict, tol: float):
        self.rd, self.xml, self.links, self.joints, self.tol = rd, root, links, joints, tol
        parent_of: dict[str, _Joint] = {}
        for j in joints.values():
            if j.child in parent_of:
                raise rd.error(f"joint {j.name!r}", f"link {j.child!r} is already the child of joint "
                                                    f"{parent_of[j.child].name!r}")
            parent_of[j.child] = j
        roots = [name for name in links if name not in parent_of]
        if len(roots) != 1:
            raise rd.error("<robot>", f"expected one root link, found {len(roots)} ({', '.join(roots[:4]) or 'a cycle'})")
        self.root = roots[0]
        self.children: dict[str, list[_Joint]] = {name: [] for name in links}
        for j in joints.values():
            self.children[j.parent].append(j)
        # world placements at the zero configuration, and the fixed-joint groups ("bodies")
        self.rot = {self.root: np.eye(3)}
        self.pos = {self.root: np.zeros(3)}
        self.body_of = {self.root: self.root}
        order = [self.root]
        for name in order:
            for j in self.children[name]:
                self.rot[j.child] = self.rot[name] @ j.rot
                self.pos[j.child] = self.pos[name] + self.rot[name] @ j.pos
                self.body_of[j.child] = self.body_of[name] if j.type == "fixed" else j.child
                order.append(j.child)
        if len(order) != len(links):
            raise rd.error("<robot>", "the joints do not form a tree")
        self.members: dict[str, list[str]] = {}
        for name in order:
            self.members.setdefault(self.body_of[name], []).append(name)

    # ---- bodies ----
    def movable(self, body: str) -> list[_Joint]:
        return [j for m in self.members[body] for j in self.children[m] if j.type != "fixed"]

    def mass_properties(self, body: str) -> tuple[float, np.ndarray, float]:
        """(mass, centre of mass (3,), inertia about the y axis through it) of a body, root frame."""
        mass, first = 0.0, np.zeros(3)
        for m in self.members[body]:
            link = self.links[m]
            mass += link.mass
            first += link.mass * (self.pos[m] + self.rot[m] @ link.com)
        if mass == 0.0:
            return 0.0, self.pos[body].copy(), 0.0
        com = first / mass
        iyy = 0.0
        for m in self.members[body]:
            link = self.links[m]
            c = self.pos[m] + self.rot[m] @ link.com
            iyy += _EY @ self.rot[m] @ link.inertia @ self.rot[m].T @ _EY + link.mass * ((c[0] - com[0]) ** 2 + (c[2] - com[2]) ** 2)
        return mass, com, iyy

    def shapes(self, body: str) -> list[_Shape]:
        """Collision shapes of the body's links, or their visuals where a link has no collision."""
        out = []
        for m in self.members[body]:
            link = self.links[m]
            for s in link.collisions or link.visuals:
                out.append(_Shape(s.kind, self.rot[m] @ s.rot, self.pos[m] + self.rot[m] @ s.pos, s.size, s.where))
        return out

    def axis(self, j: _Joint) -> np.ndarray:
        return self.rot[j.child] @ j.axis

    def check_axis(self, j: _Joint, parallel: bool = True) -> None:
        a = self.axis(j)
        off = float(np.linalg.norm(np.cross(a, _EY))) if parallel else abs(float(a @ _EY))
        if off > self.tol:
            want = "parallel to" if parallel else "perpendicular to"
            ax = " ".join(f"{v:.4g}" + "" for v in a)
            raise self.rd.error(f"joint {j.name!r} <axis>", f"({ax}) in the root link's frame is not {want} its y axis "
                                f"(off by {off:.3g} rad, tolerance {self.tol:g}): copwalk reads planar walkers whose "
                                f"joints all turn about the root's y axis (x forward, z up)")

    def one_child(self, body: str, role: str, expect: str, above: _Joint, above_role: str) -> _Joint:
        kids = self.movable(body)
        if len(kids) != 1:
            names = ", ".join(repr(j.name) for j in kids) or "none"
            raise self.rd.error(f"link {body!r}", f"{len(kids)} movable child joints ({names}) on the {role} below "
                                                  f"the {above_role} {above.name!r}: expected one, the {expect}")
        j = kids[0]
        if j.type not in _TURNING:
            raise self.rd.error(f"joint {j.name!r}", f"type {j.type!r}: the {expect} must be revolute")
        return j

    # ---- the walker ----
    def read(self, rotor_inertia, torso_length, gravity, foot, shank_length=None) -> UrdfImport:
        rd, tol = self.rd, self.tol
        # base: massless bodies with one movable child, above the torso
        body, base = self.root, []
        while self.mass_properties(body)[0] == 0.0 and len(self.movable(body)) == 1:
            j = self.movable(body)[0]
            if j.type in _TURNING or j.type == "planar":
                self.check_axis(j)
            elif j.type == "prismatic":
                self.check_axis(j, parallel=False)
            base.append(j.name)
            body = j.child
        torso = body
        hips = self.movable(torso)
        if len(hips) != 2:
            names = ", ".join(repr(j.name) for j in hips) or "none"
            raise rd.error(f"link {torso!r}", f"{len(hips)} movable child joints ({names}): expected the torso with "
                                              f"two hips (copwalk reads walkers rooted at the torso, optionally "
                                              f"below a massless floating or planar base)")
        for j in hips:
            if j.type not in _TURNING:
                raise rd.error(f"joint {j.name!r}", f"type {j.type!r}: a hip must be revolute")
        legs = []
        for hip in hips:
            knee = self.one_child(hip.child, "thigh", "knee", hip, "hip")
            if not self.movable(knee.child):  # a point foot: the shank ends at the contact (HZD tools' walkers)
                legs.append((hip, knee, None))
                continue
            ankle = self.one_child(knee.child, "shank", "ankle", knee, "knee")
            extra = self.movable(ankle.child)
            if extra:
                raise rd.error(f"joint {extra[0].name!r}", f"a movable joint below the ankle {ankle.name!r}: "
                                                           f"copwalk's foot is one rigid, massless link")
            legs.append((hip, knee, ankle))
        if (legs[0][2] is None) != (legs[1][2] is None):
            point, with_ankle = (legs[0], legs[1]) if legs[0][2] is None else (legs[1], legs[0])
            raise rd.error(f"link {point[1].child!r}", f"no movable joint below {point[1].name!r} (a point foot) while "
                                                      f"the other leg has the ankle {with_ankle[2].name!r}: one leg has "
                                                      f"an ankle and the other a point foot, and copwalk's two legs are "
                                                      f"the same")
        self.point_foot = legs[0][2] is None
        for leg in legs:
            for j in leg:
                if j is not None:
                    self.check_axis(j)
        torso_m, torso_c, torso_i = self.mass_properties(torso)
        if torso_m <= 0.0:
            raise rd.error(f"link {torso!r}", "no <inertial> with a positive mass: copwalk needs the torso's mass, "
                                              "centre of mass and inertia")
        hip_xz = [self.pos[leg[0].child][[0, 2]] for leg in legs]
        gap = float(np.linalg.norm(hip_xz[1] - hip_xz[0]))
        if gap > tol:
            raise rd.error(f"joint {legs[1][0].name!r} <origin>",
                           f"the hip is {gap:.3g} m from joint {legs[0][0].name!r} in the x-z plane (tolerance "
                           f"{tol:g} m): copwalk's hips share one axis")
        hip = 0.5 * (hip_xz[0] + hip_xz[1])
        per_leg = [self.leg(leg, foot, shank_length) for leg in legs]
        self.same_legs(legs, per_leg)
        thigh = {k: 0.5 * (per_leg[0]["thigh"][k] + per_leg[1]["thigh"][k]) for k in per_leg[0]["thigh"]}
        shank = {k: 0.5 * (per_leg[0]["shank"][k] + per_leg[1]["shank"][k]) for k in per_leg[0]["shank"]}
        feet = tuple(0.5 * (a + b) for a, b in zip(per_leg[0]["foot"], per_leg[1]["foot"]))
        origins: dict[str, str] = {}
        if self.point_foot:
            origins["foot"] = "a point foot: no ankle joint below the knees (height, heel, toe 0)"
            origins["shank_length"] = per_leg[0]["shank_from"]
        elif per_leg[0]["foot_from"] == "boxes":
            feet_names = " and ".join(repr(leg[2].child) for leg in legs)
            origins["foot"] = (f"the boxes of links {feet_names} (sole: the bottom face; heel, toe: the back and "
                               f"front faces, x forward)")
        else:
            origins["foot"] = per_leg[0]["foot_from"]
        # torso: its line runs from the hip through its centre of mass
        offset = torso_c[[0, 2]] - hip
        d = float(np.linalg.norm(offset))
        if d <= tol:
            d, u = 0.0, None
        else:
            u = offset / d
        if torso_i < -tol * max(1.0, torso_m * d * d):
            raise rd.error(f"link {torso!r} <inertial>", f"inertia about y {torso_i:.6g} kg m^2 is negative")
        ext = self.extension()
        length, origins["torso_length"] = self.torso_length(torso, torso_length, ext, hip, u, d)
        rotor, origins["rotor_inertia"] = self.rotor(rotor_inertia, ext, legs)
        if gravity is not None:
            g, origins["gravity"] = float(gravity), "--gravity"
        elif "gravity" in ext:
            g, origins["gravity"] = ext["gravity"], "<copwalk gravity>"
        else:
            g, origins["gravity"] = DEFAULT_GRAVITY, f"default {DEFAULT_GRAVITY} m/s^2 (a URDF has no gravity)"
        if not g > 0:
            raise rd.error("gravity", f"{_fmt(g)} m/s^2: gravity must be > 0")
        if not 0.0 <= d <= length:
            raise rd.error(f"link {torso!r} <inertial>", f"the centre of mass is {_fmt(d)} m from the hip, beyond the "
                                                         f"torso length {_fmt(length)} m ({origins['torso_length']})")
        robot = {
            "gravity": _round(g),
            "rotor_inertia": _round(rotor),
            "foot": {"height": _round(feet[0]), "heel": _round(feet[1]), "toe": _round(feet[2])},
            "torso": {"length": _round(length), "mass": _round(torso_m), "com": _round(d),
                      "inertia": _round(max(torso_i, 0.0) + torso_m * d * d)},
            "thigh": {k: _round(v) for k, v in thigh.items()},
            "shank": {k: _round(v) for k, v in shank.items()},
        }
        names = {"torso": torso, "base": base, "hip": [leg[0].name for leg in legs],
                 "knee": [leg[1].name for leg in legs],
                 "ankle": [None if leg[2] is None else leg[2].name for leg in legs],
                 "foot": [leg[1].child if leg[2] is None else leg[2].child for leg in legs]}
        return UrdfImport(rd.source, robot, names, origins)

    def leg(self, leg, foot, shank_length=None) -> dict:
        """Thigh and shank parameters (length, mass, com, inertia about the proximal joint) and the foot."""
        rd, tol = self.rd, self.tol
        hip, knee, ankle = leg
        out = {}
        if ankle is None:
            contact, out["shank_from"] = self.contact(knee, shank_length)
            points = [self.pos[hip.child][[0, 2]], self.pos[knee.child][[0, 2]], contact]
        else:
            points = [self.pos[j.child][[0, 2]] for j in leg]
        for key, joint, body, a, b in (("thigh", knee, hip.child, points[0], points[1]),
                                       ("shank", ankle, knee.child, points[1], points[2])):
            length = float(np.linalg.norm(b - a))
            if length <= tol:
                where = f"joint {joint.name!r} <origin>" if joint is not None else f"link {body!r}"
                raise rd.error(where, f"at the proximal joint: a {key} of length 0")
            u = (b - a) / length
            mass, com, iyy = self.mass_properties(body)
            if mass <= 0.0:
                raise rd.error(f"link {body!r}", f"no <inertial> with a positive mass: copwalk needs the {key}'s "
                                                 f"mass, centre of mass and inertia")
            r = com[[0, 2]] - a
            along = float(r @ u)
            off = abs(float(r[0] * u[1] - r[1] * u[0]))
            where = f"link {body!r} <inertial>"
            if off > tol:
                end = repr(joint.name) if joint is not None else "the contact point"
                raise rd.error(where, f"the centre of mass is {off:.3g} m off the {key}'s line from joint "
                                      f"{(hip if key == 'thigh' else knee).name!r} to {end} "
                                      f"(tolerance {tol:g} m)")
            if not -tol <= along <= length + tol:
                raise rd.error(where, f"the centre of mass is {_fmt(along)} m along the {key}, outside its "
                                      f"length {_fmt(length)} m")
            along = min(max(along, 0.0), length)
            if iyy < -tol * max(1.0, mass * along * along):
                raise rd.error(where, f"inertia about y {iyy:.6g} kg m^2 is negative")
            out[key] = {"length": length, "mass": mass, "com": along, "inertia": max(iyy, 0.0) + mass * along * along}
        if ankle is None:
            if foot is not None:
                raise rd.error("--foot", "the walker has point feet (no ankle joint): its foot is height, heel and "
                                         "toe 0")
            out["foot"], out["foot_from"] = (0.0, 0.0, 0.0), "point foot"
            return out
        foot_body = ankle.child
        for m in self.members[foot_body]:
            if self.links[m].mass > 0.0:
                raise rd.error(f"link {m!r} <inertial>", f"mass {self.links[m].mass:g} kg: copwalk's feet are massless")
        if foot is not None:
            out["foot"], out["foot_from"] = tuple(float(v) for v in foot), "--foot"
        else:
            out["foot"], out["foot_from"] = self.sole(foot_body, self.pos[ankle.child][[0, 2]]), "boxes"
        h, heel, toe = out["foot"]
        if not (h > 0 and heel >= 0 and toe > 0):
            raise rd.error(f"link {foot_body!r}", f"foot height {_fmt(h)}, heel {_fmt(heel)}, toe {_fmt(toe)} m: "
                                                  f"the sole must lie below the ankle, the toe in front of it")
        return out

    def sole(self, body: str, ankle: np.ndarray) -> tuple[float, float, float]:
        """(h_p, l_min, l_max) from the foot's boxes at the zero configuration."""
        rd, tol = self.rd, self.tol
        boxes = [s for s in self.shapes(body) if s.kind == "box"]
        if not boxes:
            raise rd.error(f"link {body!r}", "no <collision> or <visual> box to read the sole from: add one, or pass "
                                             "--foot HEIGHT HEEL TOE")
        xs, zs = [], []
        for s in boxes:
            for c in s.rot.T:
                if min(np.linalg.norm(c - e) for e in np.vstack([np.eye(3), -np.eye(3)])) > tol:
                    raise rd.error(s.where, "tilted in the root link's frame at the zero configuration: copwalk reads "
                                            "the sole as the box's bottom face, horizontal when every joint is at 0 "
                                            "(or pass --foot HEIGHT HEEL TOE)")
            half = 0.5 * np.array(s.size)
            for sx in (-1, 1):
                for sy in (-1, 1):
                    for sz in (-1, 1):
                        corner = s.pos + s.rot @ (half * np.array([sx, sy, sz]))
                        xs.append(corner[0])
                        zs.append(corner[2])
        return float(ankle[1] - min(zs)), float(ankle[0] - min(xs)), float(max(xs) - ankle[0])

    def contact(self, knee: _Joint, option) -> tuple[np.ndarray, str]:
        """A point foot's contact (x, z): along the shank's line from the knee through its centre of mass,
        at ``option`` m or at the farthest point of the shank's collision (else visual) shapes."""
        rd, tol = self.rd, self.tol
        body = knee.child
        a = self.pos[body][[0, 2]]
        _, com, _ = self.mass_properties(body)
        r = com[[0, 2]] - a
        d = float(np.linalg.norm(r))
        if d <= tol:
            raise rd.error(f"link {body!r} <inertial>", "a point-foot shank's centre of mass is at the knee, so its "
                                                       "line is undefined; pass --shank-length")
        u = r / d
        if option is not None:
            return a + float(option) * u, "--shank-length"
        shapes = [s for s in self.shapes(body) if s.kind in ("box", "cylinder", "sphere")]
        if not shapes:
            raise rd.error(f"link {body!r}", "a point foot's shank without a box, cylinder or sphere in its "
                                             "<collision> or <visual> to end it: pass --shank-length")
        length = _reach(shapes, a, u)
        where = ", ".join(dict.fromkeys(s.where for s in shapes))
        return a + length * u, f"farthest point of {where} along the shank's line (knee -> centre of mass)"

    def same_legs(self, legs, per_leg) -> None:
        (a, b), tol = per_leg, self.tol
        for key, joint_ix, body_ix in (("thigh", 1, 0), ("shank", 2, 1)):
            for k, unit in (("length", "m"), ("mass", "kg"), ("com", "m"), ("inertia", "kg m^2")):
                va, vb = a[key][k], b[key][k]
                if not _close(va, vb, tol):
                    if k == "length":
                        where = f"joint {legs[1][joint_ix].name!r} <origin>"
                        other = f"joint {legs[0][joint_ix].name!r}"
                    else:
                        where = f"link {legs[1][body_ix].child!r} <inertial>"
                        other = f"link {legs[0][body_ix].child!r}"
                    raise self.rd.error(where, f"{key} {k} {_fmt(vb)} {unit} differs from {_fmt(va)} {unit} at {other} "
                                               f"(tolerance {tol:g}): copwalk's two legs are the same")
        for k, va, vb in zip(("height", "heel", "toe"), a["foot"], b["foot"]):
            if not _close(va, vb, tol):  # (point feet are all 0)
                raise self.rd.error(f"link {legs[1][2].child!r}", f"foot {k} {_fmt(vb)} m differs from {_fmt(va)} m at "
                                                                  f"link {legs[0][2].child!r}: copwalk's two feet are "
                                                                  f"the same")

    def extension(self) -> dict[str, float]:
        """The attributes of ``<copwalk .../>`` under <robot> (docs/urdf.md)."""
        elems = self.xml.findall("copwalk")
        if not elems:
            return {}
        if len(elems) > 1:
            raise self.rd.error("<copwalk>", "given more than once")
        out = {}
        for key, text in elems[0].attrib.items():
            if key not in EXTENSION_KEYS:
                match = difflib.get_close_matches(key, EXTENSION_KEYS, n=1, cutoff=0.6)
                hint = f"did you mean {match[0]!r}?" if match else "valid: " + ", ".join(EXTENSION_KEYS)
                raise self.rd.error(f"<copwalk {key}>", f"unknown attribute ({hint})")
            out[key] = self.rd.numbers(elems[0], key, 1, f"<copwalk {key}>")[0]
        return out

    def torso_length(self, torso: str, option, ext, hip, u, d) -> tuple[float, str]:
        if option is not None:
            return float(option), "--torso-length"
        if "torso_length" in ext:
            return ext["torso_length"], "<copwalk torso_length>"
        shapes = [s for s in self.shapes(torso) if s.kind in ("box", "cylinder", "sphere")]
        if not shapes:
            raise self.rd.error(f"link {torso!r}", "no torso length: no box, cylinder or sphere in its <collision> or "
                                                   "<visual>; pass --torso-length or add <copwalk torso_length=...>")
        if u is None:
            raise self.rd.error(f"link {torso!r} <inertial>", "the centre of mass is at the hip, so the torso's line is "
                                                             "undefined; pass --torso-length or add "
                                                             "<copwalk torso_length=...>")
        best = _reach(shapes, hip, u)
        where = ", ".join(dict.fromkeys(s.where for s in shapes))
        return best, f"farthest point of {where} along the torso's line (hip -> centre of mass)"

    def rotor(self, option, ext, legs) -> tuple[float, str]:
        return rotor_inertia(self.rd, self.xml, option, ext, [leg[i].name for leg in legs for i in (0, 1)], self.tol)
