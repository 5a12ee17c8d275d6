"""Speed of Bezier paths (issue 25): a law-1 analysis of a degree-6 path against the four-point path's,
and one optimiser evaluation by degree.

    python benchmarks/bench_bezier.py [--repeat 15]

"One law-1 analysis" is what bench_poincare.py times: the zero-dynamics table built from the path
(``copwalk.problem.reduced.tabulate``) and the fixed point, slope and basin (``search_cycle``), the table
rebuilt each time. The degree-6 path is the paper's path raised to degree 6 (the same curve, so the
same search), evaluated by the kernels with 7 coefficients per joint instead of 5. Also the path's
construction (``Problem.build``: the completion, the impact checks, the clearance scan). The median of
``--repeat`` runs each, both in one run, the two alternating; ratios are meaningful within a run only.
No asserts: the issue's target (within 1.5x) is printed beside the figure.
"""

from __future__ import annotations

import argparse
import dataclasses
import statistics
import time

from copwalk.config import PathConfig, load_config
from copwalk.problem import Problem
from copwalk.problem import paths
from copwalk.problem.reduced import search_cycle, tabulate


def degree6(cfg):
    ctrl = paths.monomial_to_bezier(Problem.from_config(cfg).reference.coeffs)
    ctrl = paths.elevate(paths.elevate(ctrl))
    rows = tuple(tuple(float(x) for x in row) for row in paths.np.degrees(ctrl))
    return dataclasses.replace(cfg, path=PathConfig(bezier=rows))


def law1_analysis(problem):
    zd = tabulate(problem.pc, problem.reference, problem.cop, problem.lp, problem.config.analysis.grid, problem.target)
    return search_cycle(zd)


def main() -> None:
    parser = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    parser.add_argument("--repeat", type=int, default=15)
    args = parser.parse_args()
    four = load_config()
    six = degree6(four)
    problems = {"four-point": Problem.from_config(four), "Bezier degree 6": Problem.from_config(six)}
    for p in problems.values():  # compile and warm
        law1_analysis(p)
    a = law1_analysis(problems["four-point"])
    b = law1_analysis(problems["Bezier degree 6"])
    times = {k: [] for k in problems}
    build = {k: [] for k in problems}
    for _ in range(args.repeat):
        for (name, problem), cfg in zip(problems.items(), (four, six)):
            t0 = time.perf_counter()
            law1_analysis(problem)
            times[name].append(time.perf_counter() - t0)
            t0 = time.perf_counter()
            Problem.build(cfg)
            build[name].append(time.perf_counter() - t0)
    med = {k: statistics.median(v) for k, v in times.items()}
    bmed = {k: statistics.median(v) for k, v in build.items()}
    for name in problems:
        print(f"{name:16s} law-1 analysis {med[name] * 1e3:7.2f} ms   Problem.build {bmed[name] * 1e3:7.2f} ms")
    print(f"ratio degree 6 / four-point: analysis {med['Bezier degree 6'] / med['four-point']:.2f} (target <= 1.5), "
          f"build {bmed['Bezier degree 6'] / bmed['four-point']:.2f}")
    print(f"same gait: fixed points differ by {abs(a.fixed_point - b.fixed_point):.1e}, slopes by "
          f"{abs(a.slope - b.slope):.1e}")
    # one optimiser evaluation (objective and every constraint group, copwalk.optimize.design) by degree
    from copwalk.optimize import at_degree
    from copwalk.optimize.design import Design

    for degree in (None, 4, 6, 8):
        cfg = four if degree is None else at_degree(four, degree)
        design = Design(cfg)
        x = design.x0_values.copy()
        design._raw(x)
        ts = []
        for _ in range(args.repeat):
            t0 = time.perf_counter()
            design._raw(x)
            ts.append(time.perf_counter() - t0)
        name = "four-point" if degree is None else f"Bezier degree {degree}"
        print(f"{name:16s} one optimiser evaluation {statistics.median(ts) * 1e3:6.2f} ms "
              f"({len(design.vars)} variables; target at degree 8: <= 5 ms)")


if __name__ == "__main__":
    main()
