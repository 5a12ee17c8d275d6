"""J at the paper's 1.108 m/s for Bezier gaits of degree 4 to 8 (docs/bezier.md): one `optimize.degree`
chain from the paper's path, each degree started from the previous optimum raised by one degree, under
the optimiser's shipped constraints (torque limit, friction, clearance, R_z; robot.joint_limits as set).

    python tools/bezier_degrees.py [--degree 8] [--speed 1.108] [--set optimize.max_change=90 ...] [--four-point]
"""

from __future__ import annotations

import argparse
import time

from copwalk import load_config
from copwalk.optimize import design_gait


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--degree", type=int, default=8)
    parser.add_argument("--speed", type=float, default=1.108)
    parser.add_argument("--set", action="append", default=[], metavar="KEY=VALUE")
    parser.add_argument("--four-point", action="store_true", help="the four-point family instead (no degree)")
    parser.add_argument("config", nargs="?", default=None)
    args = parser.parse_args()
    sets = args.set + ([] if args.four_point else [f"optimize.degree={args.degree}"])
    cfg = load_config(args.config, sets)
    t0 = time.perf_counter()
    result = design_gait(cfg, speed=args.speed)
    if args.four_point:
        s = result.after.summary if result.after is not None else {"J": float("nan"), "mean_speed": float("nan")}
        print(f"four-point family at {args.speed} m/s ({' '.join(args.set) or 'shipped constraints'}; "
              f"{time.perf_counter() - t0:.0f} s): J = {s['J']:.6g}, speed {s['mean_speed']:.4f} m/s, "
              f"active {', '.join(result.after.active) if result.after else '-'}, outcome {result.outcome.label}")
        return
    print(f"J at {args.speed} m/s, {result.optimisation.design.opt.objective} objective, "
          f"{' '.join(args.set) or 'shipped constraints'} ({time.perf_counter() - t0:.0f} s):")
    print(f"  start (the config's path)  J = {result.before.summary['J']:.6g}")
    for degree, j in result.stages:
        print(f"  degree {degree}                   J = {j:.6g}")
    if result.after is not None:
        print(f"  final: speed {result.after.summary['mean_speed']:.4f} m/s, basin "
              f"[{result.after.summary['basin_min']:.4g}, {result.after.summary['basin_max']:.4g}] 1/s, "
              f"active {', '.join(result.after.active) or 'none'}, outcome {result.outcome.label}")


if __name__ == "__main__":
    main()
