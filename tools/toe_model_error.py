"""Sect. 6's model-error experiments with and without toe rotation (docs/toe-contact.md, "Model errors").

    PYTHONPATH=. python tools/toe_model_error.py [--steps N] [--speed F ...] [--markdown]

For the flat-foot gait (the paper's config, the numba plant of copwalk simulate) and the toe-roll gait
(configs/toe-roll.yaml, the contact-mode plant of copwalk.analysis.toe_contact), under law 1 and law 2
(K_vs = 20, the paper's), with the plant

* ``none``: the controller's model;
* ``paper``: Sect. 6's heavier robot, configs/paper-model-error.yaml (masses +10 % thighs, +30 % shanks,
  +50 % torso; the torso's inertia +30 %, the thighs' and shanks' with their masses);
* ``lighter``: the same errors with the opposite sign (Sect. 6.1's warning: a lighter robot than the
  model may put the CoP outside the sole), and ``lighter x0.3``: 0.3 times them with the opposite sign,

N steps (default 20, the paper's) from sdot(0) = F x the cyclic sdot(0) (default 1.6, the paper's
start, 1.2, inside the toe-roll gait's law-1 basin, and 1.0, on the cycle). Per run: the outcome
(label, step, time), sdot_N(1) and |sdot_N(1)/sdot_c - 1| (sdot_c: the reduced cycle of the
controller's model), the step from which every sdot_k(1) is within 0.1 % of sdot_c and the step from
which every one is within 0.1 % of the last (docs/simulation.md's "converged at step"), and per step
where the plant started rotating (the rotation's s and early / at_s_r / late, runs of equal steps
merged).
"""

from __future__ import annotations

import argparse
import math
import time

import numpy as np

from copwalk.analysis.simulate import simulate
from copwalk.config import load_config, with_overrides
from copwalk.problem import Problem

THRESHOLD = 1e-3  # docs/simulation.md's 0.1 %
PAPER = {"torso": (0.5, 0.3), "thigh": (0.1, 0.1), "shank": (0.3, 0.3)}  # (mass, inertia) errors
ERRORS = {"none": 0.0, "paper": 1.0, "lighter": -1.0, "lighter x0.3": -0.3}  # scales of the paper's errors
GAITS = {"flat foot": None, "toe roll": "configs/toe-roll.yaml"}


def _overrides(law: int, error: str, speed: float) -> list[str]:
    out = [f"control.law={law}", f"sim.speed_factor={speed!r}"]
    scale = ERRORS[error]
    for link, (mass, inertia) in PAPER.items() if scale else ():
        out += [f"plant_error.{link}.mass={scale * mass!r}", f"plant_error.{link}.inertia={scale * inertia!r}"]
    return out


def _from(values, fp: float, rtol: float) -> int | None:
    """First step k (1-based) from which every value is within rtol of fp; None if the last is not."""
    v = np.asarray(values, float)
    if len(v) == 0:
        return None
    close = np.abs(v / fp - 1.0) <= rtol
    k = len(v)
    while k > 0 and close[k - 1]:
        k -= 1
    return k + 1 if k < len(v) else None


def _rotations(modes, ss) -> str:
    """'k1-k2: mode s' runs of the steps' rotation starts."""
    if not len(modes):
        return "–"
    runs = []
    for k, (m, s) in enumerate(zip(modes, ss), start=1):
        tag = "landed flat" if m == "none" else f"{m} {s:.4f}"
        if runs and runs[-1][2] == tag:
            runs[-1][1] = k
        else:
            runs.append([k, k, tag])
    return "; ".join(f"{a}: {t}" if a == b else f"{a}-{b}: {t}" for a, b, t in runs)


def run_case(gait: str, law: int, error: str, speed: float, steps: int) -> dict:
    path = GAITS[gait]
    cfg = load_config(path) if path else load_config()
    problem = Problem.from_config(with_overrides(cfg, _overrides(law, error, speed)))
    fp = float(problem.cycle.fixed_point)
    t0 = time.perf_counter()
    r = simulate(problem, steps, record=False)
    wall = time.perf_counter() - t0
    v = np.asarray(r.sdot_end, float)
    n = len(v)
    if gait == "toe roll":
        done = r.outcome == "completed"
        label, t_end = r.outcome, r.outcome_time
        modes, ss = r.start_mode, r.rotation_s
    else:
        label = r.outcome.name.lower()
        done = label == "completed"
        t_end = r.outcome_time
        modes, ss = (), ()
    last = {"sdot_last": float(v[-1]) if n else math.nan}
    last["rel_last"] = abs(last["sdot_last"] / fp - 1.0) if n else math.nan
    conv_self = None
    if n >= 2:
        close = np.abs(v / v[-1] - 1.0) <= THRESHOLD
        k = n
        while k > 0 and close[k - 1]:
            k -= 1
        conv_self = k + 1 if k + 1 < n else None
    return dict(gait=gait, law=law, error=error, speed=speed, fp=fp, completed=done, label=label, steps_done=n,
                t_end=float(t_end), to_fp=_from(v, fp, THRESHOLD), converged=conv_self if done else None,
                rotation=_rotations(modes, ss), sdot1=float(v[0]) if n else math.nan, wall=wall, **last)


def _outcome(r: dict) -> str:
    if r["completed"]:
        return f"completed {r['steps_done']} steps"
    return f"{r['label']} in step {r['steps_done'] + 1} at t = {r['t_end']:.4f} s"


def _k(v) -> str:
    return "–" if v is None else str(v)


def main() -> None:
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--steps", type=int, default=20)
    ap.add_argument("--speed", type=float, action="append",
                    help="sim.speed_factor (repeatable; default 1.6, 1.2, 1.0)")
    ap.add_argument("--markdown", action="store_true", help="the table as in docs/toe-contact.md")
    args = ap.parse_args()
    speeds = args.speed or [1.6, 1.2, 1.0]
    rows = [run_case(g, law, e, f, args.steps) for g in GAITS for law in (1, 2) for e in ERRORS for f in speeds]
    head = ["gait", "law", "plant error", "start", "outcome", "sdot_1(1)", "sdot_N(1)", "|sdot_N/sdot_c - 1|",
            "within 0.1 % of sdot_c from step", "converged (0.1 % of the last) at step", "rotation start (step: mode s)"]
    if args.markdown:
        print("| " + " | ".join(h.replace("|", "\\|") for h in head) + " |")
        print("|" + "---|" * len(head))
    else:
        print("\t".join(head))
    for r in rows:
        cells = [r["gait"], str(r["law"]), r["error"], f"{r['speed']:g} x", _outcome(r), f"{r['sdot1']:.6g}",
                 f"{r['sdot_last']:.6g}", f"{r['rel_last']:.1e}", _k(r["to_fp"]), _k(r["converged"]), r["rotation"]]
        print(("| " + " | ".join(cells) + " |") if args.markdown else "\t".join(cells))
    for g in GAITS:
        for law in (1, 2):
            fp = next(r["fp"] for r in rows if r["gait"] == g and r["law"] == law)
            print(f"{g}, law {law}: sdot_c(1) = {fp:.9g} (reduced, the controller's model)")
    print(f"wall time {sum(r['wall'] for r in rows):.0f} s")


if __name__ == "__main__":
    main()
