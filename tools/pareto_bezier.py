"""The Pareto front of J against law-1 basin width at 1.108 m/s (docs/bezier.md): the four-point family
and Bezier degrees 5, 6 and 8, by epsilon-constraint. For each family the J optimum J* (objective
torque), then for each cap c the widest basin (objective basin, optimize.j_max = c J*) started from that
J optimum; every point gets design_gait's full-order check. The constraints are the optimiser's shipped
ones with optimize.max_change = 90 (no box active for either family, docs/bezier.md).

    python tools/pareto_bezier.py [--caps 1.02 1.1 1.2 1.35 1.5] [--degrees 5 6 8] [--workers 2]
                                  [--figure docs/figures/bezier-pareto.png] [--set KEY=VALUE ...] [config]
"""

from __future__ import annotations

import argparse
import dataclasses
import json
import math
import time
from concurrent.futures import ProcessPoolExecutor

from copwalk import load_config
from copwalk.optimize import at_degree, check_gait, design_gait


def _with(cfg, **opt):
    return dataclasses.replace(cfg, optimize=dataclasses.replace(cfg.optimize, **opt))


def _row(family: str, cap: str, result, seconds: float) -> dict:
    """One point of the table from a DesignResult (no optimum: NaN and the reason)."""
    if result.after is None:
        return {"family": family, "cap": cap, "J": math.nan, "width": math.nan, "basin": (math.nan, math.nan), "speed": math.nan,
                "outcome": f"{result.outcome.label} ({result.error})", "seconds": seconds}
    s = result.after.summary
    v = result.verification
    return {"family": family, "cap": cap, "J": s["J"], "width": s["basin_max"] - s["basin_min"],
            "basin": (s["basin_min"], s["basin_max"]),
            "speed": s["mean_speed"], "outcome": result.outcome.label + ("" if v.passed else f" ({v.why})"),
            "seconds": seconds, "active": ", ".join(result.after.active) or "none"}


def _four_point(cfg, speed):
    t0 = time.perf_counter()
    res = design_gait(cfg, speed=speed)
    return [("four-point", res, time.perf_counter() - t0)]


def _chain(cfg, speed, degrees):
    """The optimize.degree chain from the paper's path, step by step (design_by_degree's rule: a degree
    whose run ends worse than its start keeps the raised optimum), so each degree's J optimum is kept."""
    out, best, j_prev = [], cfg, math.inf
    for degree in range(4, max(degrees) + 1):
        t0 = time.perf_counter()
        start = _with(at_degree(best, degree), starts=1)
        res = design_gait(start, speed=speed)
        if res.after is None or not res.after.summary["J"] <= j_prev * (1 + 1e-12):
            res = design_gait(_with(start, max_iter=0), speed=speed)
        if res.best_config is None:
            break
        best, j_prev = res.best_config, res.after.summary["J"]
        if degree in degrees:
            out.append((f"Bezier {degree}", res, time.perf_counter() - t0))
    return out


def _j_optimum(job):
    kind, cfg, speed, degrees = job
    return _four_point(cfg, speed) if kind == "four" else _chain(cfg, speed, degrees)


def _widest(job):
    family, cfg, cap, speed, *keep = job
    t0 = time.perf_counter()
    try:
        res = design_gait(cfg, speed=speed)
    except Exception as exc:  # noqa: BLE001 - a point that raises is reported as such, the others still run
        return {"family": family, "cap": f"{cap:g} J*", "J": math.nan, "width": math.nan, "basin": (math.nan, math.nan),
                "speed": math.nan, "outcome": f"raised {type(exc).__name__}: {exc}",
                "seconds": time.perf_counter() - t0, "active": "-", **({"config": None} if keep else {})}
    row = _row(family, f"{cap:g} J*", res, time.perf_counter() - t0)
    if keep:
        row["config"] = res.best_config
    return row


def _second(job):
    """Second starts where the first ones stall (docs/bezier.md): Bezier 8 along its front (each cap
    started from the previous cap's widest gait), Bezier 6 from Bezier 5's widest gait at 1.1 J*_5
    raised to degree 6 (the same curve, so the same J and width, and feasible under the cap)."""
    kind, cfg, speed = job
    out = []
    if kind == 8:
        (_, opt8, _), = _chain(cfg, speed, (8,))
        j8, start, c_prev = opt8.after.summary["J"], opt8.best_config, None
        for c in (1.02, 1.1, 1.2):
            row = _widest((f"Bezier 8, from the {c_prev:g} J* gait" if c > 1.02 else "Bezier 8",
                           _with(start, objective="basin", j_max=c * j8, starts=1), c, speed, True))
            row["ratio"] = row["J"] / j8
            out.append(row)
            start, c_prev = row.pop("config") or start, c
    else:
        (_, opt5, _), (_, opt6, _) = _chain(cfg, speed, (5, 6))
        j5, j6 = opt5.after.summary["J"], opt6.after.summary["J"]
        row5 = _widest(("Bezier 5", _with(opt5.best_config, objective="basin", j_max=1.1 * j5, starts=1), 1.1, speed, True))
        row5["ratio"] = row5["J"] / j5
        out.append(row5)
        start = _with(at_degree(row5.pop("config"), 6), objective="basin", j_max=1.2 * j6, starts=1)
        row = _widest(("Bezier 6, from Bezier 5's 1.1 J*_5 gait raised", start, 1.2, speed, True))
        row["ratio"] = row["J"] / j6
        out.append(row)
        row.pop("config")
    return out


def _paper(cfg) -> dict:
    """The paper path's row: its own gait (Sect. 5.1's path), its full-order check."""
    t0 = time.perf_counter()
    report_, check = check_gait(cfg)
    s = report_.summary
    return {"family": "paper path", "cap": "-", "J": s["J"], "width": s["basin_max"] - s["basin_min"],
            "basin": (s["basin_min"], s["basin_max"]),
            "speed": s["mean_speed"], "outcome": "optimal" if check.passed else f"failed ({check.why})",
            "seconds": time.perf_counter() - t0, "active": "-", "ratio": math.nan}


def front(cfg, speed: float, caps, degrees, workers: int = 1) -> tuple[dict, list[dict]]:
    """(the paper path's row, the rows of every family: its J optimum, then one per cap)."""
    with ProcessPoolExecutor(max_workers=workers) as pool:
        paper = pool.submit(_paper, cfg)
        optima = [item for part in pool.map(_j_optimum, [("four", cfg, speed, degrees),
                                                         ("bezier", cfg, speed, tuple(degrees))]) for item in part]
        rows = {family: [_row(family, "J*", res, sec)] for family, res, sec in optima}
        jobs = [(family, _with(res.best_config, objective="basin", j_max=c * res.after.summary["J"], starts=1),
                 c, speed) for family, res, _ in optima if res.best_config is not None for c in caps]
        for row in pool.map(_widest, jobs):
            rows[row["family"]].append(row)
        paper = paper.result()
    for family in rows.values():
        for r in family:
            r["ratio"] = r["J"] / family[0]["J"]
    return paper, [r for family in rows.values() for r in family]


def table(paper: dict, rows: list[dict]) -> str:
    lines = ["| family | cap | J (N² m s) | J / J* | basin width (1/s) | width / paper path's | basin max / min | speed (m/s) | full-order check "
             "| active | s |", "|---|---|---|---|---|---|---|---|---|---|---|"]
    for r in [paper, *rows]:
        lines.append(f"| {r['family']} | {r['cap']} | {r['J']:.6g} | {r['ratio']:.4f} | {r['width']:.5g} | {r['width'] / paper['width']:.3f} "
                     f"| [{r['basin'][0]:.5g}, {r['basin'][1]:.5g}] {r['basin'][1] / r['basin'][0]:.3f} "
                     f"| {r['speed']:.4f} | {r['outcome']} | {r['active']} | {r['seconds']:.0f} |")
    return "\n".join(lines)


def compare(rows: list[dict]) -> str:
    """Each Bezier front against the four-point one: at each four-point point (J_4, w_4), the widest
    Bezier point with J <= J_4 (a front is non-decreasing in J, so this is a lower bound of the Bezier
    front at J_4) against w_4."""
    four = [r for r in rows if r["family"] == "four-point" and r["outcome"] == "optimal"]
    out = []
    for family in dict.fromkeys(r["family"] for r in rows if r["family"] != "four-point"):
        mine = [r for r in rows if r["family"] == family and r["outcome"] == "optimal"]
        for f in four:
            below = [r for r in mine if r["J"] <= f["J"]]
            b = max(below, key=lambda r: r["width"], default=None)
            if b is None:
                out.append(f"{family} vs four-point {f['cap']} (J {f['J']:.6g}, width {f['width']:.5g}): no point at J <= it")
                continue
            verdict = "at least as wide" if b["width"] >= f["width"] else "NARROWER"
            out.append(f"{family} vs four-point {f['cap']} (J {f['J']:.6g}, width {f['width']:.5g}): "
                       f"{b['cap']} at J {b['J']:.6g} has width {b['width']:.5g}, {verdict}")
    return "\n".join(out)


def figure(paper: dict, rows: list[dict], path: str) -> None:
    import matplotlib

    matplotlib.use("Agg")
    import matplotlib.pyplot as plt

    fig, ax = plt.subplots(figsize=(7, 4.5))
    for family in dict.fromkeys(r["family"] for r in rows):
        pts = sorted((r["J"], r["width"]) for r in rows if r["family"] == family and math.isfinite(r["J"]))
        ax.plot([p[0] for p in pts], [p[1] for p in pts], "o-", label=family)
    ax.plot([paper["J"]], [paper["width"]], "k*", ms=12, label="paper path")
    ax.axhline(1.3 * paper["width"], color="grey", ls="--", lw=0.8, label="1.3 x paper path's width")
    ax.set_xlabel(r"J (N$^2$ m s)")
    ax.set_ylabel(r"law-1 basin width in $\dot s_k(1)$ (1/s)")
    ax.set_title("J against basin width at 1.108 m/s (optimize.max_change = 90)")
    ax.grid(alpha=0.3)
    ax.legend(fontsize=8)
    fig.tight_layout()
    fig.savefig(path, dpi=120)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--caps", type=float, nargs="+", default=[1.02, 1.1, 1.2, 1.35, 1.5])
    parser.add_argument("--degrees", type=int, nargs="+", default=[5, 6, 8])
    parser.add_argument("--speed", type=float, default=1.108)
    parser.add_argument("--workers", type=int, default=2)
    parser.add_argument("--figure", default=None)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--json", default=None, help="write the rows there (or, with --load, read them)")
    parser.add_argument("--load", action="store_true", help="reprint and replot the rows of --json, no run")
    parser.add_argument("--second-starts", action="store_true", help="only the second starts (docs/bezier.md)")
    parser.add_argument("config", nargs="?", default=None)
    args = parser.parse_args()
    if args.second_starts:
        cfg = load_config(args.config, ["optimize.max_change=90", *args.set])
        t0 = time.perf_counter()
        with ProcessPoolExecutor(max_workers=args.workers) as pool:
            rows = [r for part in pool.map(_second, [(8, cfg, args.speed), (6, cfg, args.speed)]) for r in part]
        paper = _paper(cfg)
        print(f"second starts at {args.speed} m/s, optimize.max_change=90 ({time.perf_counter() - t0:.0f} s wall):")
        print(table(paper, rows))
        return
    if args.load:
        with open(args.json) as f:
            saved = json.load(f)
        paper, rows = saved["paper"], saved["rows"]
        print(f"Pareto front from {args.json} ({saved['header']}):")
    else:
        cfg = load_config(args.config, ["optimize.max_change=90", *args.set])
        t0 = time.perf_counter()
        paper, rows = front(cfg, args.speed, args.caps, args.degrees, args.workers)
        header = (f"{args.speed} m/s, optimize.max_change=90 {' '.join(args.set)}, "
                  f"{time.perf_counter() - t0:.0f} s wall, {args.workers} workers")
        print(f"Pareto front at {header}:")
        if args.json:
            with open(args.json, "w") as f:
                json.dump({"header": header, "paper": paper, "rows": rows}, f, indent=1)
    print(table(paper, rows))
    print(compare(rows))
    for family in dict.fromkeys(r["family"] for r in rows):
        best = rows[[r["family"] for r in rows].index(family)]["J"]
        # the cap binds on the optimiser's closed-form J; the report's J (the walked cycle) may exceed
        # it by the solver's tolerance, hence 1e-4
        within = [r["width"] for r in rows if r["family"] == family and r["J"] <= 1.2 * best * (1 + 1e-4)
                  and r["outcome"] == "optimal"]
        w = max(within, default=math.nan)
        print(f"{family}: widest basin within J <= 1.2 J* = {w:.5g} 1/s = {w / paper['width']:.3f} x the paper path's")
    if args.figure:
        figure(paper, rows, args.figure)
        print(f"figure: {args.figure}")


if __name__ == "__main__":
    main()
