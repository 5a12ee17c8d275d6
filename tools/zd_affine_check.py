"""Law 1's corrected stretch in closed form (copwalk.core.zd_affine) against the RK4 step (RoughMap._seg) on
many heights: the numbers of issue 27's closed-form report.

    python tools/zd_affine_check.py   (~2-4 min)

For 22 foothold heights in [-14, 14] mm, with and without terrain.friction=0.7, on the paper's l^d and on
one with kinks inside [0, s_c]: the codes of 400 zeta+ in [1e-3, 40] (mismatches against RoughMap._seg),
each threshold of the closed form's verdict against the RK4 step's own (bisection on its code) on 500 and
4000 intervals per unit, and zeta(s_c) against RK4 on 4000.
"""
import sys, math, numpy as np
from copwalk.config import load_config
from copwalk.problem import Problem
from copwalk.problem.rough import RoughMap, _points
from copwalk.core import zd_affine as za, status

def with_grid(pb, n):
    rm = RoughMap(pb); keep, rm.grid = rm.grid, n
    rm.corr_knots = np.ascontiguousarray(rm._knots(0.0, rm.s_c)); rm.grid = keep
    rm.corr_pts = _points(rm.corr_knots); return rm

def run(extra, heights, nodes=za.N_NODES, ref_n=4000):
    cfg = load_config(None, ["mfpt.model=reduced", "control.correction=bezier", "terrain.distribution=normal", "terrain.sigma=0.006"] + extra)
    pb = Problem.from_config(cfg); rm = RoughMap(pb); ref = with_grid(pb, ref_n)
    out = dict(mismatch=[], band=[], band_ref=[], zerr=[], ratio=[], n=0, codes=set(), heights=0)
    for h in heights:
        L = rm.landing(h)
        if L.code != 0 or L.code2 == status.FELL_BACK or not L.ratio > 0:
            continue
        knots = rm.corr_knots if L.s_end2 >= rm.s_c else rm._knots(0.0, L.s_end2)
        grid = za.affine_grid(knots, pb.reference.breaks, nodes)
        rec = np.empty(za.record_size(grid)); za.path_record(grid, rm.p, L.corr_coeffs, rm.cop, rm.lp, rm.mu, rec)
        out["heights"] += 1
        Lr = ref.landing(h); assert np.array_equal(Lr.corr_coeffs, L.corr_coeffs)
        seg = lambda z: rm._seg(L.corr, L.corr_coeffs, z, True)
        segr = lambda z: ref._seg(Lr.corr, Lr.corr_coeffs, z, True)
        zs = np.geomspace(1e-3, 40.0, 400)
        mine = [za.verdict(rec, z) for z in zs]
        # change points of my verdict, by bisection
        cps = []
        for i in range(len(zs) - 1):
            if mine[i][0] != mine[i + 1][0]:
                a, b = zs[i], zs[i + 1]
                for _ in range(80):
                    m = 0.5 * (a + b)
                    if za.verdict(rec, m)[0] == mine[i][0]: a = m
                    else: b = m
                cps.append((a, mine[i][0], mine[i + 1][0]))
        for z, (c2, z2) in zip(zs, mine):
            c1, z1 = seg(z); out["n"] += 1; out["codes"].add(c2)
            if c1 != c2:
                near = min((abs(z - cp) / cp for cp, _, _ in cps), default=np.inf)
                out["mismatch"].append((h, z, c1, c2, near))
            elif c2 == 0:
                zr = segr(z)[1]; e = abs(z2 - zr) / zr
                est = za.zeta_error(rec, z)
                out["zerr"].append(e); out["ratio"].append(e / est)
        for cp, left, right in cps:  # the RK4's own change point near mine
            for f, key in ((seg, "band"), (segr, "band_ref")):
                lo, hi = cp * (1 - 1e-6), cp * (1 + 1e-6)
                cl, ch = f(lo)[0], f(hi)[0]
                if cl != left or ch != right:
                    out[key].append((h, cp, left, right, cl, ch, np.inf)); continue
                for _ in range(60):
                    m = 0.5 * (lo + hi)
                    if f(m)[0] == left: lo = m
                    else: hi = m
                out[key].append((h, cp, left, right, cl, ch, (0.5 * (lo + hi) - cp) / cp))
    return out


def main():
    KINKS = ["cop.profile=table", "cop.s=[0, 0.15, 0.35, 1]", "cop.l=[-0.06, -0.025, 0.04, 0.18]"]
    hs = np.linspace(-0.014, 0.014, 22)
    for extra in ([], ["terrain.friction=0.7"], KINKS, KINKS + ["terrain.friction=0.7"]):
        o = run(extra, hs)
        b = np.array([x[-1] for x in o["band"]]); br = np.array([x[-1] for x in o["band_ref"] if x[2:4] in ((1, 0), (0, 2))])
        kinds = {}
        for x in o["band"]:
            kinds.setdefault((x[2], x[3]), []).append(abs(x[-1]))
        print(extra, "heights", o["heights"], "zeta points", o["n"], "codes", sorted(o["codes"]), "mismatches", len(o["mismatch"]))
        print("   RK4(500) threshold offsets by kind:", {k: "%d max %.1e" % (len(v), max(v)) for k, v in kinds.items()},
              " RK4(4000) fell-back/took-off max %.1e" % np.max(np.abs(br)))
        print("   zeta(s_c) vs RK4(4000) max %.1e" % max(o["zerr"]))


if __name__ == "__main__":
    main()
