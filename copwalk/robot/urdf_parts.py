"""Parts of a URDF walker read beside the tree (copwalk.robot.urdf): the farthest reach of a link's shapes
along its line, and the motors' rotor inertia from the options, the <copwalk> extension or the
transmissions."""

from __future__ import annotations

import math

import numpy as np


def _fmt(x: float) -> str:
    return f"{x:.6g}"


def _close(a: float, b: float, tol: float) -> bool:
    return abs(a - b) <= tol * max(1.0, abs(a), abs(b))


def _reach(shapes, origin: np.ndarray, u: np.ndarray) -> float:
    """The farthest point of the shapes (box, cylinder, sphere) along the x-z direction u from origin."""
    best = -math.inf
    u3 = np.array([u[0], 0.0, u[1]])
    h3 = np.array([origin[0], 0.0, origin[1]])
    for s in shapes:
        c = float((s.pos - h3) @ u3)
        if s.kind == "box":
            half = 0.5 * np.array(s.size)
            reach = float(np.abs(s.rot.T @ u3) @ half)
        elif s.kind == "cylinder":
            cos = abs(float(s.rot[:, 2] @ u3))
            reach = 0.5 * s.size[1] * cos + s.size[0] * math.sqrt(max(0.0, 1.0 - cos * cos))
        else:
            reach = s.size[0]
        best = max(best, c + reach)
    return best



def rotor_inertia(rd, xml, option, ext, joints, tol) -> tuple[float, str]:
    """The hip and knee motors' inertia at the joint (kg m^2) and where it was read: the option, the
    <copwalk> extension, or the transmissions (Drake's rotor_inertia x gear_ratio^2, ROS's motorInertia x
    mechanicalReduction^2), which must agree for the four joints ``joints``."""
    if option is not None:
        return float(option), "--rotor-inertia"
    if "rotor_inertia" in ext:
        return ext["rotor_inertia"], "<copwalk rotor_inertia>"
    found = {}
    for t in xml.iter("transmission"):
        je = t.find("joint")
        act = t.find("actuator")
        if je is None or act is None or je.get("name") not in joints:
            continue
        values = {}
        for e in act:
            local = e.tag.rsplit("}", 1)[-1].split(":")[-1]
            where = f"<transmission {t.get('name')!r}> <{local}>"
            if local in ("rotor_inertia", "gear_ratio"):  # Drake: <drake:rotor_inertia value=.../>
                values[local] = rd.numbers(e, "value", 1, where)[0]
            elif local in ("motorInertia", "mechanicalReduction"):  # ROS: <motorInertia>0.0003</motorInertia>
                values["rotor_inertia" if local == "motorInertia" else "gear_ratio"] = rd.number_text(e, where)
        if "rotor_inertia" in values:
            found[je.get("name")] = (values["rotor_inertia"] * values.get("gear_ratio", 1.0) ** 2, t.get("name"))
    if not found:
        raise rd.error("<robot>", "no rotor inertia (no <copwalk rotor_inertia=...>, no <transmission> with "
                                       "<actuator><drake:rotor_inertia> or <motorInertia>): pass --rotor-inertia "
                                       "VALUE (kg m^2 at the joint, 0 for none)")
    for name in joints:
        if name not in found:
            raise rd.error(f"joint {name!r}", f"no <transmission> with a rotor inertia, while "
                                                   f"{', '.join(repr(n) for n in found)} have one: copwalk gives "
                                                   f"every hip and knee motor the same")
    first = joints[0]
    for name in joints[1:]:
        if not _close(found[name][0], found[first][0], tol):
            raise rd.error(f"<transmission {found[name][1]!r}>",
                                f"reflected rotor inertia {_fmt(found[name][0])} kg m^2 differs from "
                                f"{_fmt(found[first][0])} at joint {first!r}: copwalk gives every hip and knee "
                                f"motor the same")
    return found[first][0], "<transmission> rotor inertia x reduction^2 of the hips and knees"
