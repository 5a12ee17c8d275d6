"""One-step transitions behind docs/robustness.md's "What fails": the outcome of one transition of the
MFPT chain (from the path at s = 0.5 through a landing at height h to s = 0.5 of the next step) over h,
for both laws, several sdot, epsilon and the restart rules; and the next sdot for +-4 mm.

    PYTHONPATH=$PWD python tools/robustness_transitions.py
"""

from __future__ import annotations

import numpy as np

from copwalk.analysis import mfpt as M
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem


def scan(sets, factor=1.0, heights=np.arange(-0.020, 0.0141, 0.002)):
    pr = Problem.from_config(load_config(None, sets))
    c = M.cycle_section_sdot(pr)
    out = []
    for h in heights:
        code, _, step, s_end, _ = M.walk(pr, M.on_path(pr, c * factor, 0.5), np.array([h, 0.0]), M._stop_at(2, 0.5))
        out.append(f"{h * 1000:+.0f}:" + ("ok" if code == Outcome.COMPLETED else f"{Outcome(code).label}@{step},s={s_end:.2f}"))
    return c, " ".join(out)


if __name__ == "__main__":
    for sets in ([], ["control.law=2", "control.kvs=2"], ["control.law=2", "control.kvs=20"]):
        for f in (0.8, 1.0, 1.2):
            print(sets, f"sdot x {f}:", scan(sets, f)[1])
    for sets in (["control.epsilon=0.1"], ["control.epsilon=0.2"], ["sim.restart=paper"]):
        print(sets, scan(sets)[1])
    for sets in ([], ["control.law=2", "control.kvs=2"], ["control.law=2", "control.kvs=20"]):
        pr = Problem.from_config(load_config(None, sets))
        c = M.cycle_section_sdot(pr)
        print(sets, f"cycle sdot(0.5) {c:.4f}; next sdot(0.5) at h = -4, 0, +4 mm:",
              [round(M.transition(pr, c, h)[1], 4) for h in (-0.004, 0.0, 0.004)])
