"""The MFPT against sigma with and without the post-impact correction (issue 27), from `copwalk mfpt` files:
a markdown table of every chain and one figure, a colour per law (and K_vs), a solid line without the
correction, a dashed one with it (control.correction=bezier, read from each chain's stored config).
`copwalk plot --kind mfpt` draws one line per law and would join the two.

    python tools/mfpt_correction_figure.py FILE.h5 ... [-o docs/figures/robustness/mfpt-correction.png]

MFPTs above the chain's resolvable bound are drawn at the bound as open triangles, not joined to the line.
"""

from __future__ import annotations

import argparse

import numpy as np
import yaml

from copwalk.storage.robustness import read_mfpt


def _name(law, kvs):
    return "law 1" if law == 1 else f"law 2, K_vs = {kvs:g}"


def _settings(r):
    cfg = yaml.safe_load(r.config_yaml) or {}
    corr = (cfg.get("control") or {}).get("correction") or "none"  # left out of the stored YAML at its default
    mu = (cfg.get("terrain") or {}).get("friction")
    model = (cfg.get("mfpt") or {}).get("model") or "full"
    return corr, "none" if mu is None else f"{mu:g}", model


def main():
    ap = argparse.ArgumentParser()
    ap.add_argument("files", nargs="+")
    ap.add_argument("--corrected", nargs="*", default=[], help="more files (read the same way; for the reader)")
    ap.add_argument("-o", "--out", default="")
    a = ap.parse_args()
    chains = [r for f in [*a.files, *a.corrected] for r in read_mfpt(f)]
    rows = sorted(chains, key=lambda r: (r.law, r.kvs if r.law == 2 else 0, _settings(r)[0], r.sigma))
    print("| case | correction | mu | chain | sigma [mm] | MFPT 1/(1-lambda2) [steps] | expected steps from the cycle | "
          "stationary mean sdot [1/s] (cycle) | failures |")
    print("|---|---|---|---|---|---|---|---|---|")
    for r in rows:
        corr, mu, model = _settings(r)
        mf = f"> {r.resolvable_bound:.0e} (above the bound)" if r.above_bound else f"{r.mfpt:.4g}"
        modes = ", ".join(f"{k} {v:.0%}" for k, v in r.failure_modes().items() if v >= 0.005) or "none"
        print(f"| {_name(r.law, r.kvs)} | {corr} | {mu} | {model} | {r.sigma * 1000:g} | {mf} | "
              f"{r.start_expected_steps:.4g} | {r.stationary_mean:.4g} ({r.cycle_sdot0:.4g}) | {modes} |")
    if not a.out:
        return
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7.5, 4.2), layout="constrained")
    cases = sorted({(r.law, r.kvs if r.law == 2 else 0.0) for r in chains})
    for (law, kvs) in cases:
        color = f"C{cases.index((law, kvs))}"
        for corr, ls, mk in (("none", "-", "o"), ("bezier", "--", "s")):
            rs = sorted((r for r in chains if r.law == law and (law == 1 or r.kvs == kvs) and _settings(r)[0] == corr),
                        key=lambda r: r.sigma)
            if not rs:
                continue
            sig = np.array([r.sigma * 1000 for r in rs])
            val = np.array([min(r.mfpt, r.resolvable_bound) for r in rs])
            above = np.array([r.above_bound for r in rs])
            label = f"{_name(law, kvs)}, " + ("no correction" if corr == "none" else "correction")
            ax.plot(sig[~above], val[~above], ls=ls, marker=mk, mfc="none" if corr != "none" else None,
                    color=color, label=label)
            if above.any():
                ax.plot(sig[above], val[above], "^", mfc="none", ms=9, color=color)
    mus = sorted({_settings(r)[1] for r in chains})
    ax.set_yscale("log")
    ax.set_xlabel(r"terrain $\sigma$ [mm]")
    ax.set_ylabel("mean first-passage time [steps]")
    ax.set_title(r"MFPT, $\mu$ = " + ", ".join(mus) + r", $\varepsilon$ = 0.05 s")
    ax.grid(True, which="both", alpha=0.3)
    ax.legend(loc="center left", bbox_to_anchor=(1.02, 0.5), fontsize="small")
    fig.savefig(a.out, dpi=120)
    print(a.out)


if __name__ == "__main__":
    main()
