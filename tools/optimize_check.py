"""Re-analyse optimised gaits independently: each written YAML through `copwalk poincare --json` and
`copwalk simulate --json`, against the numbers the optimiser stored (docs/optimize.md).

    PYTHONPATH=. python tools/optimize_check.py results/opt/paper-opt   # <stem>.h5 and <stem>-opt.yaml
"""

from __future__ import annotations

import json
import subprocess
import sys

import numpy as np

from copwalk.config import load_config
from copwalk.optimize.gait import Evaluator
from copwalk.storage import read_result

KEYS = ("fixed_point", "slope", "mean_speed", "basin_min", "basin_max", "max_torque", "min_rz", "max_friction")


def run(*args):
    out = subprocess.run([sys.executable, "-m", "copwalk", *args], capture_output=True, text=True, check=True)
    return json.loads(out.stdout)


def main(stems) -> None:
    for stem in stems:
        stored = read_result(f"{stem}.h5").gaits["after"]["summary"]
        yaml = f"{stem}-opt.yaml"
        p = run("poincare", yaml, "--no-save", "--json")
        s = run("simulate", yaml, "--no-save", "--json")
        worst = max(abs(p[k] - float(stored[k])) / max(abs(float(stored[k])), 1e-12) for k in KEYS)
        print(f"{stem}: poincare vs the stored summary, largest relative difference over {', '.join(KEYS)}: "
              f"{worst:.1e}")
        cfg = load_config(yaml)  # the optimiser's own numbers: the closed form on optimize.grid
        g = Evaluator(cfg, cfg.optimize.grid).gait(cfg)
        own = {"fixed_point": g.fixed_point, "slope": g.slope, "mean_speed": g.speed,
               "max_torque": float(np.abs(g.torque).max()), "min_rz": float(g.rz.min())}
        fine = Evaluator(cfg, cfg.analysis.grid, clearance_points=4001).gait(cfg)
        margin = np.min(fine.swing_height - cfg.optimize.clearance * np.sin(np.pi * fine.clearance_s))
        tq = np.abs(fine.torque).max()
        print(f"  on analysis.grid and 4001 clearance points: clearance margin {margin:.2e} m, max |Gamma| {tq:.5g} N m, "
              f"min R_z {fine.rz.min():.5g} N, max |R_x/R_z| {np.max(np.abs(fine.rx / fine.rz)):.4g}, "
              f"|swing foot at s = 1| {abs(fine.impact_height):.2e} m, Delta {fine.slope:.4g}")
        diffs = ", ".join(f"{k} {abs(p[k] - v) / abs(v):.1e}" for k, v in own.items())
        print(f"  poincare (analysis.grid {cfg.analysis.grid}) vs the optimiser (optimize.grid {cfg.optimize.grid}), "
              f"relative: {diffs}")
        print(f"  poincare: sdot_c(1) {p['fixed_point']:.6g} 1/s, Delta {p['slope']:.6g}, mean speed "
              f"{p['mean_speed']:.6g} m/s, basin [{p['basin_min']:.6g}, {p['basin_max']:.6g}] 1/s, max |Gamma| "
              f"{p['max_torque']:.5g} N m, min R_z {p['min_rz']:.5g} N, max |R_x/R_z| {p['max_friction']:.4g}")
        print(f"  simulate: {s['outcome']}, {s['steps']} steps, converged from step {s['convergence_step']}, "
              f"max |torque| {s['max_torque']:.5g} N m, CoP in [{s['cop_min']:.4g}, {s['cop_max']:.4g}] m, "
              f"min R_z {s['min_rz']:.5g} N, max |R_x/R_z| {s['friction_needed']:.4g}")


if __name__ == "__main__":
    main(sys.argv[1:])
