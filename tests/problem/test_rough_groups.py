"""Law 1's batch in one compiled call (copwalk.core.rough_groups.affine_groups, RoughMap.transitions) against
the map's Python path (the same map without the compiled call: RoughMap._group a height), bit for bit, and
against the one-at-a-time transition; on a grid of (sdot, h) that meets every outcome the chain meets,
with and without a friction limit, and with the groups the compiled call leaves to the map among them."""

from __future__ import annotations

import numpy as np
import pytest

from copwalk.config import load_config
from copwalk.core import closed_loop as cl
from copwalk.core import status
from copwalk.problem import Problem
from copwalk.problem import rough
from copwalk.problem.rough import RoughMap
from copwalk.problem.rough_affine import AffineStretch

BASE = ["terrain.distribution=normal", "terrain.sigma=0.006", "control.correction=bezier", "control.law=1"]
SDOTS = [0.2, 0.5, 1.0, 1.8, 2.3, 2.3 + 1e-9, 2.6, 3.0, 5.0]
HEIGHTS = np.concatenate([np.linspace(-0.08, 0.08, 41), [-0.0, 0.0, 0.0031, 0.5, -0.2]])


def _map(sets, scuff_s, compiled=True):
    R = RoughMap(Problem.from_config(load_config(None, BASE + list(sets))))
    if scuff_s is not None:  # the control vector's phase rule: a landing before it is a scuff
        R.ctrl[cl.K_SCUFF_S] = scuff_s
    if not compiled:
        R._ctx = None
    return R


def _bits(a):
    return np.asarray(a, dtype=np.float64).view(np.int64)


def _spy_groups(monkeypatch) -> list:
    """The ``done`` flags of every compiled batch call from now on (a list the calls append to)."""
    done = []
    real = rough.rg.affine_groups

    def spy(*args):
        real(*args)
        done.append(args[-1].done.copy())

    monkeypatch.setattr(rough.rg, "affine_groups", spy)
    return done


@pytest.mark.parametrize("sets,scuff_s,needed", [
    ((), None, {status.COMPLETED, status.FELL_BACK, status.TOOK_OFF, status.GUARD_MISSED, status.IMPOSSIBLE_IMPACT,
                status.STUBBED}),
    (("terrain.friction=0.7",), 0.97, {status.COMPLETED, status.FELL_BACK, status.SLIPPED, status.STUBBED,
                                       status.SCUFF}),
    (("terrain.friction=0.7",), None, {status.COMPLETED, status.SLIPPED, status.IMPOSSIBLE_IMPACT, status.STUBBED,
                                       status.GUARD_MISSED})])
def test_compiled_groups_are_the_python_path(sets, scuff_s, needed, monkeypatch):
    rng = np.random.default_rng(27)
    S, H = (a.ravel() for a in np.meshgrid(SDOTS, HEIGHTS))
    perm = rng.permutation(S.shape[0])
    S, H = S[perm], H[perm]
    done = _spy_groups(monkeypatch)
    R = _map(sets, scuff_s)
    assert R._ctx is not None
    got = R.transitions(S, H)
    want = _map(sets, scuff_s, compiled=False).transitions(S, H)
    assert np.array_equal(got[0], want[0])
    assert np.array_equal(_bits(got[1]), _bits(want[1])) and np.array_equal(_bits(got[2]), _bits(want[2]))
    assert needed <= set(got[0].tolist()), set(got[0].tolist())
    # the compiled call did the groups, but for those it leaves to the map (a record exact on neither grid,
    # a scuff on the corrected stretch)
    d = np.concatenate(done)
    assert d.sum() >= 0.9 * d.shape[0]
    # one at a time (the Python path), and again with the steps from the section now recorded
    one = _map(sets, scuff_s)
    for k in rng.choice(S.shape[0], 60, replace=False).tolist():
        c, x, e = one.transition(S[k], H[k])
        assert c == got[0][k] and _bits(x) == _bits(got[1][k]) and _bits(e) == _bits(got[2][k])
    again = R.transitions(S[::-1], H[::-1])
    assert all(np.array_equal(_bits(a), _bits(b[::-1])) for a, b in zip(again[1:], got[1:]))


def test_groups_left_to_the_map(monkeypatch):
    """Where the record is exact on neither grid (here: closed forms on 4 and 8 nodes, every corrected
    stretch) the compiled call leaves the height to the map (the fine table's RK4): the same answers as the
    Python path on the same closed forms; a section past s_c: no compiled call."""
    done = _spy_groups(monkeypatch)
    maps = [_map((), None), _map((), None, compiled=False)]
    for R in maps:
        R.affine = AffineStretch(R, 4, refine=1)
    S, H = (a.ravel() for a in np.meshgrid([1.0, 2.3, 2.6], HEIGHTS))
    got, want = (R.transitions(S, H) for R in maps)
    assert np.array_equal(got[0], want[0])
    assert all(np.array_equal(_bits(a), _bits(b)) for a, b in zip(got[1:], want[1:]))
    assert status.COMPLETED in set(got[0].tolist())
    d = np.concatenate(done)
    assert 0 < d.sum() < d.shape[0], d  # the failed landings done here, the landed ones left to the map
    assert RoughMap(maps[0].problem, section=maps[0].s_c + 0.1)._ctx is None


@pytest.mark.parametrize("law", ["1", "2"])
def test_a_scuff_on_the_corrected_stretch_is_left_to_the_map(law, monkeypatch):
    """The swing foot meeting the next foothold before s_c (a scuff on the corrected stretch: its table ends there)
    is the one landing the compiled calls (law 1's affine_groups, law 2's cheb_groups) hand to the map's Python
    path. No shipped gait reaches it on a 0.5 mm grid of footholds within 80 mm (tools/corrected_scuff_scan.py); the
    paper's does with the correction blended over s_c = 0.8 and the swing foot's contact counted 40 mm above the
    ground (K_IMPACT_H), after step downs of 20-30 mm (the same tool, ``--impact-h 0.04``).
    The answers are the Python path's bit for bit, the scuff among them, and only those heights are left
    (the others here missed guards, which the compiled calls finish)."""
    from copwalk.problem import rough_cheb

    done = []
    for mod, name in ((rough.rg, "affine_groups"), (rough_cheb.rcg, "cheb_groups")):
        real = getattr(mod, name)
        monkeypatch.setattr(mod, name, lambda *a, real=real: (real(*a), done.extend(
            x.done.copy() for x in a if isinstance(x, rough.rg.GroupOut))))
    sets = [f"control.law={law}", "control.kvs=20", "control.blend=0.8", "mfpt.section=0.8"]
    problem = Problem.from_config(load_config(None, BASE + sets)).with_ctrl(K_IMPACT_H=0.04)
    maps = [RoughMap(problem) for _ in range(2)]
    maps[1]._ctx = None
    assert maps[0]._ctx is not None
    hs = np.linspace(-0.03, 0.0, 13)
    scuffed = [h for h in hs if maps[1].landing(h).code2 == status.SCUFF and maps[1].landing(h).s_end2 < 0.8]
    assert 0 < len(scuffed) < len(hs)
    S, H = (a.ravel() for a in np.meshgrid([1.0, 1.8, 2.3, 2.6, 3.0], hs))
    got, want = (R.transitions(S, H) for R in maps)
    assert np.array_equal(got[0], want[0])
    assert all(np.array_equal(_bits(a), _bits(b)) for a, b in zip(got[1:], want[1:]))
    assert status.SCUFF in set(got[0].tolist()) and len(set(got[0].tolist())) > 1
    done = np.concatenate(done)
    assert np.count_nonzero(done == 0) == len(scuffed) < done.shape[0]
