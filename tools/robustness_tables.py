"""Print the markdown tables of docs/robustness.md from the stored results of tools/robustness_runs*.sh.

    python tools/robustness_tables.py results/mfpt-sigma.h5 results/mfpt-mc.h5 ... results/push.h5
"""

from __future__ import annotations

import sys

import numpy as np

from copwalk.outcomes import Outcome
from copwalk.storage import read_result, result_kind


def _name(law, kvs):
    return "law 1" if law == 1 else f"law 2, K_vs = {kvs:g}"


def mfpt_table(chains):
    print("| case | sigma [mm] | restart | eps [s] | mu | MFPT 1/(1-lambda2) [steps] | expected steps from the cycle | "
          "stationary mean sdot [1/s] (cycle) | failures | Monte Carlo: walks, mean +- s.e. [95 % CI] | chain inside |")
    print("|---|---|---|---|---|---|---|---|---|---|---|")
    for r in chains:
        import yaml
        cfg = yaml.safe_load(r.config_yaml)
        eps = cfg["control"]["epsilon"]
        mu = (cfg.get("terrain") or {}).get("friction")  # left out of the stored YAML at its default, none
        mu = "none" if mu is None else f"{mu:g}"
        mf = f"> {r.resolvable_bound:.0e} (above the bound)" if r.above_bound else f"{r.mfpt:.4g}"
        modes = ", ".join(f"{k} {v:.0%}" for k, v in r.failure_modes().items() if v >= 0.005) or "none"
        mc, inside = "", ""
        if len(r.mc_steps):
            mean, se, cens = r.monte_carlo_estimate()
            lo, hi = mean - 1.96 * se, mean + 1.96 * se
            mc = f"{len(r.mc_steps)}, {mean:.4g} +- {se:.2g} [{lo:.4g}, {hi:.4g}]" + (f", {cens} censored" if cens else "")
            inside = "yes" if lo <= r.start_expected_steps <= hi else "**no**"
        print(f"| {_name(r.law, r.kvs)} | {r.sigma * 1000:g} | {r.restart} | {eps:g} | {mu} | {mf} | "
              f"{r.start_expected_steps:.4g} | {r.stationary_mean:.4g} ({r.cycle_sdot0:.4g}) | {modes} | {mc} | {inside} |")


def push_table(curves):
    print("| s | " + " | ".join(f"{_name(c.law, c.kvs)}: forward / backward [N s]" for c in curves) + " |")
    print("|---|" + "---|" * len(curves))
    for i, s in enumerate(curves[0].phases):
        cells = [f"{c.forward[i]:.1f} ({Outcome(int(c.forward_outcome[i])).label}) / {c.backward[i]:.1f} "
                 f"({Outcome(int(c.backward_outcome[i])).label})" for c in curves]
        print(f"| {s:.3f} | " + " | ".join(cells) + " |")


if __name__ == "__main__":
    for path in sys.argv[1:]:
        print(f"\n<!-- {path} -->")
        res = read_result(path)
        (mfpt_table if result_kind(path) == "mfpt" else push_table)(res)
