"""The survivable foothold edges of one step from the cycle, and which limit acts at each (issue 27).

    python tools/contact_edges.py [--friction none --friction 0.7 --friction 1] [--curve 1 --curve 2:2 ...]
                                  [--set KEY=VALUE] [--phase-rule]

For each friction coefficient (terrain.friction; none: no cone) and control law: from the path at the
MFPT section (s = mfpt.section) with the cycle's sdot there, the largest step down and step up of the
next foothold that the transition to the next section survives (bisection to 1e-5 m on full-order
transitions, copwalk.analysis.mfpt._edge, as the chain does), with the outcome just beyond each edge.
``--phase-rule`` restores issue 12's rule (a touch-down before s = 0.9 is a scuff) for comparison.
"""

from __future__ import annotations

import argparse

from copwalk.analysis import mfpt as M
from copwalk.config import load_config
from copwalk.outcomes import Outcome
from copwalk.problem import Problem

SEARCH = 0.08  # m: each edge is searched between 0 and this far up or down


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("--friction", action="append", default=[])
    ap.add_argument("--curve", action="append", default=[])
    ap.add_argument("--set", action="append", default=[])
    ap.add_argument("--phase-rule", action="store_true")
    a = ap.parse_args()
    frictions = a.friction or ["none", "0.7", "1"]
    curves = a.curve or ["1", "2:2", "2:20"]
    print("| mu | case | step down: edge [mm], beyond it | step up: edge [mm], beyond it |")
    print("|---|---|---|---|")
    for mu in frictions:
        for curve in curves:
            law, _, kvs = curve.partition(":")
            sets = [*a.set, f"control.law={law}", f"terrain.friction={'null' if mu == 'none' else mu}"]
            if kvs:
                sets.append(f"control.kvs={kvs}")
            problem = Problem.from_config(load_config(None, sets))
            if a.phase_rule:
                problem = problem.with_ctrl(K_SCUFF_S=0.9)
            sdot = M.cycle_section_sdot(problem)
            step = lambda sd, h, problem=problem: M.transition(problem, sd, h)  # _edge takes the one-step map
            lo, lo_code = M._edge(step, sdot, 0.0, -SEARCH)
            hi, hi_code = M._edge(step, sdot, 0.0, SEARCH)
            case = "law 1" if law == "1" else f"law 2, K_vs = {kvs}"
            print(f"| {mu} | {case} | {lo * 1e3:.3f}, {Outcome(lo_code).label} | {hi * 1e3:.3f}, "
                  f"{Outcome(hi_code).label} |", flush=True)


if __name__ == "__main__":
    main()
