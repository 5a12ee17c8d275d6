"""The toe-roll figures: drawn from the stored run only, with the stance foot at the recorded q_f about
its toe, the sub-phase boundary s_r marked (on the run and on a toe-roll poincare result), the CoP up to
the toe; a flat-foot result gets no s_r mark."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402

from copwalk.cli import main  # noqa: E402
from copwalk.plots.render import load_results  # noqa: E402
from tests.helpers import not_blank  # noqa: E402
from tests.toe_fixture import toe_problem, write_toe_file  # noqa: E402

TOE_KINDS = ("stick", "toe-phase", "toe-cop", "toe-foot", "toe-stick")
SMALL = ("--set", "analysis.grid=200", "--set", "analysis.phase_curves=3", "--set", "analysis.map_samples=10")


@pytest.fixture(scope="module")
def toe_file(tmp_path_factory):
    return write_toe_file(tmp_path_factory.mktemp("toe") / "toe.h5")


@pytest.fixture(scope="module")
def sim(toe_file):
    (item,) = load_results([toe_file])
    assert item.kind == "toe-simulate"
    return item.result


@pytest.fixture(autouse=True)
def _close():
    yield
    plt.close("all")


def _gid(ax, gid):
    return [a for a in ax.get_children() if a.get_gid() == gid]


def test_default_kinds_render(toe_file, tmp_path):
    from copwalk.plots.render import default_kinds

    assert default_kinds(load_results([toe_file])[0]) == TOE_KINDS
    r = CliRunner().invoke(main, ["plot", str(toe_file), "-d", str(tmp_path)])
    assert r.exit_code == 0, r.output
    written = r.output.split()
    assert written == [str(tmp_path / f"toe-{k}.png") for k in TOE_KINDS]
    for path in written:
        not_blank(path)


def test_a_flat_kind_on_a_toe_file_is_one_line(toe_file, tmp_path):
    r = CliRunner().invoke(main, ["plot", str(toe_file), "--kind", "walk", "-d", str(tmp_path)])
    assert r.exit_code == 2 and "--kind walk needs a simulate file" in r.output and "Traceback" not in r.output


def test_stick_frames_draw_the_foot_at_q_f(sim):
    from copwalk.plots.toe import plot_toe_stick

    ax = plot_toe_stick(sim)
    h_p, l_min, l_max = (float(v) for v in (toe_problem().config.robot.foot.height, toe_problem().config.robot.foot.heel,
                                            toe_problem().config.robot.foot.toe))
    soles = [a for a in ax.get_lines() if str(a.get_gid()).startswith("stance-sole row ")]
    assert len(soles) >= 8
    turned = 0
    for line in soles:
        row = int(line.get_gid().split()[-1])
        qf = sim.series["qf"][row]
        x, z = np.asarray(line.get_xdata(), float), np.asarray(line.get_ydata(), float)
        # heel to toe: the sole turned heel up by q_f, the toe on the ground where it stood flat
        assert np.arctan2(z[0] - z[1], x[1] - x[0]) == pytest.approx(qf, abs=1e-12)
        assert np.hypot(x[1] - x[0], z[1] - z[0]) == pytest.approx(l_min + l_max, abs=1e-12)
        assert (x[1], z[1]) == pytest.approx((l_max, -h_p), abs=1e-12)
        turned += qf > 0.0
    assert turned >= 2  # frames in the rotation sub-phase


def test_the_stance_ankle_rides_on_the_turned_foot(sim):
    from copwalk.plots.stick import draw_stick
    from copwalk.problem.model import Biped

    biped = Biped(toe_problem().pp)
    h_p, l_min, l_max = biped.foot
    row = int(np.argmax(sim.series["qf"]))
    qf = sim.series["qf"][row]
    fig, ax = plt.subplots()
    links = draw_stick(ax, biped, sim.series["q"][row], foot_angle=qf)
    ankle = np.array([links[0].get_xdata()[0], links[0].get_ydata()[0]])
    # A - T = R(q_f)(-l_max, h_p) (docs/toe-rotation.md)
    expect = np.array([l_max - l_max * np.cos(qf) + h_p * np.sin(qf), -h_p + l_max * np.sin(qf) + h_p * np.cos(qf)])
    np.testing.assert_allclose(ankle, expect, rtol=0, atol=1e-12)
    knee = biped.joint_positions(sim.series["q"][row])[1] + expect
    np.testing.assert_allclose([links[0].get_xdata()[1], links[0].get_ydata()[1]], knee, rtol=0, atol=1e-12)


def test_phase_plane_marks_s_r_and_the_rotation(sim):
    from copwalk.plots.toe import plot_toe_phase

    ax = plot_toe_phase(sim)
    (line,) = _gid(ax, "s_r")
    assert list(line.get_xdata()) == [0.65, 0.65]
    (starts,) = _gid(ax, "rotation-start")
    np.testing.assert_array_equal(starts.get_xdata(), sim.rotation_s)


def test_cop_reaches_the_toe(sim):
    from copwalk.plots.toe import plot_toe_cop

    ax = plot_toe_cop(sim)
    l_max = float(toe_problem().config.robot.foot.toe)
    pivot = _gid(ax, "cop-pivot")
    assert len(pivot) == 2  # one run per step
    for line in pivot:
        np.testing.assert_allclose(line.get_ydata(), l_max, rtol=0, atol=1e-12)
        assert min(line.get_xdata()) == pytest.approx(0.65, abs=1e-12) and max(line.get_xdata()) > 0.99
    (toe,) = _gid(ax, "toe")
    (heel,) = _gid(ax, "heel")
    assert list(toe.get_ydata()) == [l_max, l_max]
    assert list(heel.get_ydata()) == [-0.06, -0.06]
    assert len(_gid(ax, "s_r")) == 1
    lo, hi = ax.get_ylim()
    assert lo < -0.06 and hi > l_max


def test_reference_stick_turns_the_foot(sim):
    from copwalk.plots.stick import plot_stick_diagram

    ax = plot_stick_diagram(sim, s_values=[0.0, 0.5, 1.0])
    soles = _gid(ax, "stance-sole")
    assert len(soles) == 1  # only s = 1 is in the rotation sub-phase
    x, z = soles[0].get_xdata(), soles[0].get_ydata()
    assert np.arctan2(z[0] - z[1], x[1] - x[0]) == pytest.approx(np.radians(2.0), abs=1e-12)


@pytest.mark.parametrize("config, marked", [("configs/toe-roll.yaml", True), ("copwalk/data/paper.yaml", False)])
def test_poincare_phase_and_cop_mark_s_r(tmp_path, config, marked):
    from copwalk.plots.poincare import plot_cop_family, plot_phase_plane

    path = tmp_path / "p.h5"
    r = CliRunner().invoke(main, ["poincare", config, *SMALL, "-o", str(path)])
    assert r.exit_code == 0, r.output
    (item,) = load_results([path])
    for plot in (plot_phase_plane, plot_cop_family):
        ax = plot(item.result)
        lines = _gid(ax, "s_r")
        assert len(lines) == (1 if marked else 0)
        if marked:
            assert list(lines[0].get_xdata()) == [0.65, 0.65]
