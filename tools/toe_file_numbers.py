"""The numbers docs/toe-contact.md ("The commands") quotes from a toe-roll simulate file.

    PYTHONPATH=. copwalk simulate configs/toe-roll.yaml --set sim.speed_factor=1 --steps 3 -o results/toe-roll.h5
    PYTHONPATH=. python tools/toe_file_numbers.py results/toe-roll.h5

Prints the samples, the pivoting ones, the largest |l - l_max| over them (the CoP from the foot's
balance), the CoP of the last flat sample before each rotation and each step's rotation start.
"""

from __future__ import annotations

import sys

import numpy as np

from copwalk.plots.common import result_config
from copwalk.storage import read_result


def main(path: str) -> None:
    sim = read_result(path)
    series = sim.series
    l_max = float(result_config(sim).robot.foot.toe)
    pivot = series["contact"] == 1
    print(f"{path}: {len(series['t'])} samples, {int(pivot.sum())} pivoting, {int((series['mode'] == 1).sum())} late")
    print(f"max |l - l_max| while pivoting: {np.max(np.abs(series['cop'][pivot] - l_max)):.2g} m (l_max = {l_max:g} m)")
    for k in range(1, sim.steps_completed + 1):
        rows = np.flatnonzero(series["step"] == k)
        first = rows[pivot[rows]][0] if pivot[rows].any() else None
        before = series["cop"][first - 1] if first is not None else float("nan")
        print(f"step {k}: rotation {sim.start_mode[k - 1]} at s = {sim.rotation_s[k - 1]:.6g}, CoP just before "
              f"{before:.3g} m, q_f at the landing {np.degrees(sim.qf_impact[k - 1]):.4g} deg, old toe "
              f"({sim.v_toe_x[k - 1]:.3g}, {sim.v_toe_z[k - 1]:.3g}) m/s")


if __name__ == "__main__":
    main(sys.argv[1] if len(sys.argv) > 1 else "results/toe-roll.h5")
