"""How well the accuracy estimates of the Floquet multipliers and of the gait sensitivity norm cover
their errors, over configs and tolerances (the numbers behind docs/stability.md's estimate section).

    python tools/estimate_scan.py            # about 10 s once compiled

For each case and asked tolerance ``a`` (rtol = atol), the reported value is the run at a/10 and its
error is its distance from a run at 1e-14. Two estimates are compared, both as estimate / error
(below 1: the estimate does not cover the error):

* one decade: the change from the run at ``a`` (copwalk before 2026-12-24);
* two decades: the larger change over (10a -> a, a -> a/10) (copwalk.analysis.floquet.two_decade_change).

Multipliers: the dominant one, the estimate being its condition number x the 2-norm of the change of
DP. GSN: each disturbance's norm. At a = 1e-12 the reference is one decade from the reported run, so
those rows say less.
"""

from __future__ import annotations

import numpy as np

from copwalk.analysis.floquet import CHECK_FACTOR, floquet, monodromy, sorted_eig
from copwalk.analysis.gsn import DISTURBANCES, norms_at
from copwalk.config import load_config
from copwalk.problem import Problem

CASES = (["control.law=1"], ["control.law=2", "control.kvs=2"], ["control.law=2", "control.kvs=5"],
         ["control.law=2", "control.kvs=20"], ["control.law=1", "control.epsilon=0.1"],
         ["control.law=2", "control.kvs=2", "control.epsilon=0.1"])
ASKED = (1e-9, 1e-10, 1e-11, 1e-12)
REFERENCE = 1e-14


def main() -> None:
    worst = {"floquet": [np.inf, np.inf], "gsn": [np.inf, np.inf]}
    for sets in CASES:
        problem = Problem.from_config(load_config(None, sets))
        z = floquet(problem).fixed_state
        print(" ".join(sets))
        J_ref = monodromy(problem, z, REFERENCE, REFERENCE)[0]
        ref = sorted_eig(J_ref)[0][0]
        N_ref = norms_at(problem, z, REFERENCE, REFERENCE)
        for a in ASKED:
            # the tolerances exactly as copwalk.analysis.floquet forms them (a 1-ulp change of the
            # tolerance moves the GSN at 1e-11 by ~1e-10 relative: the step sequence changes)
            runs = (a / CHECK_FACTOR, a, a * CHECK_FACTOR)
            J = [monodromy(problem, z, t, t)[0] for t in runs]
            ev, cond = sorted_eig(J[0])
            err = abs(ev[0] - ref)
            one = cond[0] * np.linalg.norm(J[0] - J[1], 2)
            two = max(one, cond[0] * np.linalg.norm(J[1] - J[2], 2))
            fl = (one / err, two / err)
            N = [norms_at(problem, z, t, t) for t in runs]
            err_g = np.abs(N[0] - N_ref)
            one_g = np.abs(N[0] - N[1])
            gs = (one_g / err_g, np.maximum(one_g, np.abs(N[1] - N[2])) / err_g)
            print(f"  asked {a:.0e}  multiplier: one decade {fl[0]:8.3g}, two {fl[1]:8.3g}   GSN ("
                  + ", ".join(DISTURBANCES) + "): one decade " + " ".join(f"{r:7.3g}" for r in gs[0])
                  + ", two " + " ".join(f"{r:7.3g}" for r in gs[1]))
            worst["floquet"] = [min(worst["floquet"][k], fl[k]) for k in range(2)]
            worst["gsn"] = [min(worst["gsn"][k], float(np.min(gs[k]))) for k in range(2)]
    # the step sequence's jumps: the same tolerance one unit in the last place apart
    problem = Problem.from_config(load_config(None, ["control.law=2", "control.kvs=5"]))
    z = floquet(problem).fixed_state
    near = 1e-10 / CHECK_FACTOR
    g1, g2 = norms_at(problem, z, 1e-11, 1e-11)[0], norms_at(problem, z, near, near)[0]
    print(f"law 2 K_vs=5, ground GSN at rtol = atol = 1e-11: {g1:.15g}; at {1e-10 / CHECK_FACTOR!r}: {g2:.15g} "
          f"(change {abs(g1 - g2):.2g}, {abs(g1 - g2) / g1:.2g} relative)")
    for what, (one, two) in worst.items():
        print(f"smallest estimate / error, {what}: one decade {one:.3g}, two decades {two:.3g}")


if __name__ == "__main__":
    main()
