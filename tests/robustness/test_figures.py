"""The push and mfpt figure kinds draw stored results on a given axes."""

from __future__ import annotations

import math

import matplotlib

matplotlib.use("Agg")
import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402

from copwalk.analysis.mfpt import MfptResult  # noqa: E402
from copwalk.analysis.push import PushCurve  # noqa: E402
from copwalk.plots.registry import figure_kinds  # noqa: E402


def _curve(law, kvs):
    s = np.linspace(0.1, 0.9, 3)
    z = np.zeros(3, np.int64)
    return PushCurve(law, kvs, "hip", 0.0, s, np.array([30.0, 0.0, 60.0]), np.array([0.0, 17.0, 40.0]), z, z, z, z,
                     60.0, 0.1, 8, 10)


def _chain(law, sigma, mfpt):
    e = np.linspace(1.0, 3.0, 4)
    c = 0.5 * (e[1:] + e[:-1])
    v = np.zeros(3)
    return MfptResult(law, 2.0, "normal", sigma, 0.0, 0, "projection", 0.5, e, c, v, v, np.zeros(0, np.int64),
                      np.zeros(0, np.int64), np.zeros(0), np.zeros(0, np.int64), np.zeros((3, 0)), 0.9, mfpt, 1e12, v,
                      np.ones(3) / 3, 2.0, 2.0, mfpt, 0.0, 0.0, 0, 0, mc_steps=np.array([3, 5, 9]),
                      mc_codes=np.array([2, 2, 2]), mc_max_steps=100)


def test_the_push_durations_kind_draws_a_style_per_duration():
    """Two files (an impulse run and a finite one) on two panels: one line per curve and panel, the
    finite curves in another line style, labelled with their duration."""
    import dataclasses

    impulse = [_curve(1, 20.0), _curve(2, 2.0)]
    finite = [dataclasses.replace(c, config_yaml="push:\n  duration: 0.2\n") for c in impulse]
    assert finite[0].duration == 0.2 and impulse[0].duration == 0.0
    assert finite[0].summary()["duration"] == 0.2 and "duration" not in impulse[0].summary()  # JSON as before
    fig, axes = plt.subplots(1, 2)
    try:
        assert figure_kinds()["push-durations"].draw([impulse, finite], axes=axes) is axes
        for ax in axes:
            lines = [ln for ln in ax.lines if ln.get_label() and not ln.get_label().startswith("_")]
            assert len(lines) == 4
            assert {ln.get_linestyle() for ln in lines} == {"-", "--"}
            assert any(ln.get_label().endswith("0.2 s") for ln in lines)
    finally:
        plt.close("all")


def test_push_and_mfpt_kinds_draw_on_the_given_axes():
    kinds = figure_kinds()
    fig, ax = plt.subplots()
    try:
        assert kinds["push"].draw([_curve(1, 20.0), _curve(2, 2.0)], ax=ax) is ax
        assert len(ax.lines) >= 4
        ax.clear()
        chains = [_chain(1, 0.004, 65.0), _chain(1, 0.006, 13.0), _chain(1, 0.0, math.inf)]
        assert kinds["mfpt"].draw(chains, ax=ax) is ax and ax.get_yscale() == "log"
    finally:
        plt.close("all")
