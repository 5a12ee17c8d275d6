"""copwalk plot and copwalk.plots: every kind renders from a small result file made here (Agg backend).

Each figure must exist and not be blank (pixel variance above a threshold); the animation has the
frame count it announces; a result file missing a dataset is a one-line error naming it (exit 2).
"""

from __future__ import annotations

import importlib.util
import shutil

import h5py
import matplotlib

matplotlib.use("Agg")

import matplotlib.pyplot as plt  # noqa: E402
import numpy as np  # noqa: E402
import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402

from copwalk.cli import main  # noqa: E402
from copwalk.plots.registry import figure_kinds  # noqa: E402
from tests.helpers import not_blank  # noqa: E402

KINDS = figure_kinds()
# the kinds `copwalk plot` draws without --kind, per result kind (as in 0.1; "cop" only for law 2
# poincare files, "floquet" only for poincare files with full-order multipliers, "animation" only for
# simulations with time series): test_default_kinds_come_from_the_registry pins the registry to them
DEFAULT_KINDS = {
    "poincare": ("phase", "return-map", "cop", "region"),
    "simulate": ("walk", "trunk", "cop-time", "sdot", "tracking", "torque", "reaction", "stick", "animation"),
    "sweep": ("heatmap", "outcomes", "floquet"),
}

SMALL = ("--set", "analysis.grid=100", "--set", "analysis.phase_curves=4", "--set", "analysis.map_samples=20")
LAW2 = ("--set", "control.law=2", "--set", "control.kvs=20")


HAVE_SIM_STORAGE = importlib.util.find_spec("copwalk.storage.simulate") is not None
needs_sim_storage = pytest.mark.skipif(not HAVE_SIM_STORAGE, reason="copwalk.storage.simulate not written yet")


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def files(tmp_path_factory, runner):
    """Small poincare files (law 1, law 2 K_vs = 20 and 2) and, when storage allows, a 2-step simulation."""
    d = tmp_path_factory.mktemp("results")
    out = {}
    for name, extra in (("law1", ()), ("law2", LAW2), ("law2k2", ("--set", "control.law=2", "--set", "control.kvs=2"))):
        path = d / f"poincare-{name}.h5"
        r = runner.invoke(main, ["poincare", "-o", str(path), *SMALL, *extra])
        assert r.exit_code == 0, r.output
        out[name] = path
    if HAVE_SIM_STORAGE:
        from copwalk.config import config_hash, load_config, with_overrides
        from copwalk.analysis.simulate import simulate
        from copwalk.storage.simulate import write_simulation

        cfg = with_overrides(load_config(), {"analysis.grid": 100, "sim.steps": 2, "control.law": 2})
        path = d / "simulate-law2.h5"
        write_simulation(path, simulate(cfg), config_hash(cfg))
        out["sim"] = path
    return out


def _plot(runner, tmp_path, *args):
    r = runner.invoke(main, ["plot", *map(str, args), "-d", str(tmp_path)])
    assert r.exit_code == 0, r.output
    written = [line for line in r.output.splitlines() if line.strip()]
    assert written, r.output
    return written


@pytest.mark.parametrize("kind", ["phase", "return-map", "cop", "region", "stick"])
def test_poincare_kinds_render(runner, files, tmp_path, kind):
    written = _plot(runner, tmp_path, files["law2"], "--kind", kind)
    assert len(written) == 1
    assert written[0].endswith(f"-{kind}.png")
    not_blank(written[0])


def test_default_kinds_of_a_law1_file_skip_the_cop_family(runner, files, tmp_path):
    written = _plot(runner, tmp_path, files["law1"])
    kinds = sorted(w.rsplit("poincare-law1-", 1)[1].split(".")[0] for w in written)
    assert kinds == sorted(k for k in DEFAULT_KINDS["poincare"] if k != "cop")
    for w in written:
        not_blank(w)


def test_several_poincare_files_share_one_return_map(runner, files, tmp_path):
    written = _plot(runner, tmp_path, files["law2k2"], files["law2"], "--kind", "return-map")
    assert written == [str(tmp_path / "poincare-law2k2+poincare-law2-return-map.png")]
    not_blank(written[0])


@pytest.mark.parametrize("fmt", ["pdf", "svg"])
def test_other_formats(runner, files, tmp_path, fmt):
    written = _plot(runner, tmp_path, files["law1"], "--kind", "phase", "--format", fmt)
    assert written[0].endswith(f".{fmt}")
    assert (tmp_path / f"poincare-law1-phase.{fmt}").stat().st_size > 1000


def test_default_folder_is_beside_the_result(runner, files, tmp_path):
    src = tmp_path / "here" / "p.h5"
    src.parent.mkdir()
    shutil.copy(files["law1"], src)
    r = runner.invoke(main, ["plot", str(src), "--kind", "phase"])
    assert r.exit_code == 0, r.output
    assert (src.parent / "p-phase.png").exists()


def test_plot_functions_draw_on_the_given_axes(files):
    from copwalk.plots import poincare as pp
    from copwalk.plots.stick import plot_stick_diagram
    from copwalk.storage import read_result

    res = read_result(files["law2"])
    fig, axes = plt.subplots(1, 5)
    try:
        assert pp.plot_phase_plane(res, ax=axes[0]) is axes[0]
        assert pp.plot_return_map([res, read_result(files["law1"])], ax=axes[1]) is axes[1]
        assert pp.plot_cop_family(res, ax=axes[2]) is axes[2]
        assert pp.plot_admissible_region(res, ax=axes[3]) is axes[3]
        assert plot_stick_diagram(res, ax=axes[4]) is axes[4]
        for ax in axes:  # every axis labelled
            assert ax.get_xlabel() and ax.get_ylabel()
            assert "(" in ax.get_xlabel() and "(" in ax.get_ylabel()  # a unit
        assert len(plt.get_fignums()) == 1  # nothing created behind the caller's back
    finally:
        plt.close("all")


@pytest.mark.parametrize("which, dataset", [
    ("law1", "return_map/sdot_k1"),
    ("law1", "region/admissible"),
    pytest.param("sim", "series/cop", marks=needs_sim_storage),
    pytest.param("sim", "steps/ankle_x", marks=needs_sim_storage),
    ("sweep", "cells/status"),
])
def test_missing_dataset_is_named(runner, files, sweep_file, tmp_path, which, dataset):
    broken = tmp_path / "broken.h5"
    shutil.copy(sweep_file if which == "sweep" else files[which], broken)
    with h5py.File(broken, "a") as f:
        del f[dataset]
    r = runner.invoke(main, ["plot", str(broken), "-d", str(tmp_path)])
    assert r.exit_code == 2, r.output
    assert dataset in r.output or f"'{dataset.rsplit('/', 1)[1]}'" in r.output
    assert "Traceback" not in r.output
    assert r.exception is None or isinstance(r.exception, SystemExit)
    assert not list(tmp_path.glob("*.png"))  # nothing drawn from a broken file


def test_unknown_kind_exits_2(runner, files, tmp_path):
    r = runner.invoke(main, ["plot", str(files["law1"]), "--kind", "nonsense", "-d", str(tmp_path)])
    assert r.exit_code == 2
    assert "nonsense" in r.output


def test_kind_for_another_result_kind_exits_2(runner, files, tmp_path):
    r = runner.invoke(main, ["plot", str(files["law1"]), "--kind", "trunk", "-d", str(tmp_path)])
    assert r.exit_code == 2
    assert "needs a simulate file" in r.output


def test_not_a_result_file_exits_2(runner, tmp_path):
    bogus = tmp_path / "x.h5"
    bogus.write_text("not hdf5")
    r = runner.invoke(main, ["plot", str(bogus), "-d", str(tmp_path)])
    assert r.exit_code == 2
    assert "Traceback" not in r.output
    r = runner.invoke(main, ["plot", str(tmp_path / "missing.h5")])
    assert r.exit_code == 2 and "no such file" in r.output


def test_help_lists_every_kind(runner):
    r = runner.invoke(main, ["plot", "--help"])
    assert r.exit_code == 0
    for kind in KINDS:
        assert kind in r.output


SIM_KINDS = [k for k in DEFAULT_KINDS["simulate"] if k != "animation"]


@needs_sim_storage
@pytest.mark.parametrize("kind", SIM_KINDS)
def test_simulate_kinds_render(runner, files, tmp_path, kind):
    written = _plot(runner, tmp_path, files["sim"], "--kind", kind)
    assert len(written) == 1 and written[0].endswith(f"-{kind}.png")
    not_blank(written[0])


@needs_sim_storage
def test_animation_has_the_expected_frames(files, tmp_path):
    from PIL import Image

    from copwalk.plots.animation import animate_walk, frame_times
    from copwalk.storage import read_result

    sim = read_result(files["sim"])
    expected = len(frame_times(sim, fps=10, max_frames=12))
    assert 1 < expected <= 12
    n = animate_walk(sim, tmp_path / "walk.gif", fps=10, max_frames=12, dpi=40)
    assert n == expected
    with Image.open(tmp_path / "walk.gif") as im:
        assert im.n_frames == expected


def test_frame_times_follow_fps_and_speed():
    from types import SimpleNamespace

    from copwalk.plots.animation import frame_times

    sim = SimpleNamespace(t=np.linspace(0.0, 2.0, 50))
    assert len(frame_times(sim, fps=10)) == 21
    assert len(frame_times(sim, fps=10, speed=2.0)) == 11
    assert len(frame_times(sim, fps=10, max_frames=5)) == 5


@needs_sim_storage
def test_simulation_plot_functions_take_ax(files):
    from copwalk.plots import simulate as ps
    from copwalk.storage import read_result

    sim = read_result(files["sim"])
    fig, axes = plt.subplots(2, 4)
    try:
        assert ps.plot_trunk_phase(sim, ax=axes[0, 0]) is axes[0, 0]
        assert ps.plot_cop_time(sim, ax=axes[0, 1]) is axes[0, 1]
        assert ps.plot_sdot_time(sim, ax=axes[0, 2]) is axes[0, 2]
        assert ps.plot_sdot_time(sim, ax=axes[0, 3], versus="s") is axes[0, 3]
        assert ps.plot_tracking_errors(sim, ax=axes[1, 0]) is axes[1, 0]
        assert ps.plot_torques(sim, ax=axes[1, 1]) is axes[1, 1]
        assert list(ps.plot_reactions(sim, ax=axes[1, 2:])) == list(axes[1, 2:])
        angle, _ = ps.trunk_angle(sim)
        q = np.asarray(sim.q)
        assert np.allclose(angle, q[:, 4] - q[:, 0] - q[:, 1] + np.pi)
        assert len(plt.get_fignums()) == 1
    finally:
        plt.close("all")


@pytest.fixture(scope="module")
def sweep_file(tmp_path_factory, runner):
    d = tmp_path_factory.mktemp("sweep")
    spec = d / "tiny.yaml"
    spec.write_text(
        "name: tiny\nanalysis: poincare\n"
        "base: {analysis: {grid: 60, phase_curves: 2, map_samples: 5}}\n"
        "axes:\n  - {key: cop.start, values: [-0.06, 0.1]}\n  - {key: cop.end, values: [0.0, 0.2]}\n")
    path = d / "tiny.h5"
    r = runner.invoke(main, ["sweep", str(spec), "-o", str(path), "--workers", "1", "-q"])
    assert r.exit_code == 0, r.output
    return path


@pytest.mark.parametrize("kind", DEFAULT_KINDS["sweep"])
def test_sweep_kinds_render(runner, sweep_file, tmp_path, kind):
    written = _plot(runner, tmp_path, sweep_file, "--kind", kind)
    assert len(written) == 1 and written[0].endswith(f"-{kind}.png")
    not_blank(written[0])


def test_outcome_map_has_one_legend_entry_per_label(sweep_file):
    from copwalk.plots.sweep import plot_outcome_map
    from copwalk.storage import read_result

    res = read_result(sweep_file)
    ax = plot_outcome_map(res)
    try:
        entries = [t.get_text().split(" (")[0] for t in ax.get_legend().get_texts()]
        assert sorted(entries) == sorted(lab.replace("_", " ") for lab in res.counts())
    finally:
        plt.close("all")


def test_key_units():
    from copwalk.plots.sweep import key_unit

    assert key_unit("cop.end") == "m"
    assert key_unit("control.kvs") == "1/s"
    assert key_unit("plant_error.torso.mass") == "–"
    assert key_unit("robot.torso.mass") == "kg"
    assert key_unit("sim.joint_offset[2]") == "deg"


def test_every_plot_function_takes_ax_and_is_documented():
    import inspect

    from copwalk.plots import poincare, simulate, stick, sweep, toe

    for module in (poincare, simulate, sweep, stick, toe):
        for name, fn in inspect.getmembers(module, inspect.isfunction):
            if not name.startswith("plot_") or fn.__module__ != module.__name__:
                continue
            params = inspect.signature(fn).parameters
            assert "ax" in params, f"{module.__name__}.{name} has no ax="
            assert params["ax"].default is None
            assert fn.__doc__ and "Returns" in fn.__doc__, f"{name}: say what it returns"


def test_sweep_and_walk_panels_draw_on_given_axes(sweep_file):
    from copwalk.plots.sweep import heat_fields, plot_heatmaps
    from copwalk.storage import read_result

    res = read_result(sweep_file)
    n = len(heat_fields(res))
    fig, axes = plt.subplots(1, n)
    try:
        assert list(plot_heatmaps(res, ax=axes)) == list(axes)
        assert len(plt.get_fignums()) == 1
    finally:
        plt.close("all")


def test_geometric_sweep_axes_get_a_log_scale():
    from copwalk.plots.sweep import _edges, _geometric

    assert _geometric(np.geomspace(0.2, 200, 7))
    assert not _geometric(np.linspace(0.2, 200, 7))
    assert not _geometric(np.array([-1.0, 1.0, 3.0]))
    edges = _edges(np.geomspace(1.0, 100.0, 3))
    np.testing.assert_allclose(edges, np.geomspace(10 ** -0.5, 10 ** 2.5, 4))  # midpoints in log space


# ---------------------------------------------------------------------------------------------------
# the registry of figure kinds


def test_every_kind_is_registered_once_with_its_function():
    from copwalk.plots import registry

    assert list(KINDS) == ["phase", "return-map", "cop", "region", "walk", "trunk", "cop-time", "sdot", "tracking",
                           "torque", "reaction", "animation", "stick", "toe-phase", "toe-cop", "toe-foot", "toe-stick", "heatmap", "outcomes", "floquet", "sensitivity",
                           "push", "push-durations", "mfpt", "convergence", "stick-compare", "torque-compare"]
    for name, kind in KINDS.items():
        assert kind.name == name and callable(kind.draw) and kind.help
        assert set(kind.reads) <= {"poincare", "simulate", "toe-simulate", "sweep", "push", "mfpt", "optimize"}
        assert kind.draw.__module__ in registry.MODULES
    with pytest.raises(ValueError, match="registered twice"):
        registry.figure_kind("phase", reads=("poincare",), help="again")(lambda r: None)


def test_default_kinds_come_from_the_registry(files, sweep_file):
    from copwalk.plots.render import default_kinds, load_results

    law2, law1, sweep = load_results([files["law2"], files["law1"], sweep_file])
    assert default_kinds(law2) == DEFAULT_KINDS["poincare"]
    assert default_kinds(law1) == tuple(k for k in DEFAULT_KINDS["poincare"] if k != "cop")
    assert default_kinds(sweep) == DEFAULT_KINDS["sweep"]
    if HAVE_SIM_STORAGE:
        (sim,) = load_results([files["sim"]])
        assert sorted(default_kinds(sim)) == sorted(DEFAULT_KINDS["simulate"])


def test_a_new_kind_is_one_decorator(runner, files, tmp_path, request):
    from copwalk.plots import registry

    request.addfinalizer(lambda: registry.KINDS.pop("toy-map", None))  # the toy kind is gone after the test

    @registry.figure_kind("toy-map", reads=("poincare",), default=False, help="the sampled return map, bare")
    def plot_toy(result, ax=None):
        fig, ax = plt.subplots()
        ax.plot(result.map_x, result.map_y, "o-")
        return ax

    help_text = runner.invoke(main, ["plot", "--help"]).output
    assert "toy-map" in help_text and "the sampled return map, bare" in help_text
    written = _plot(runner, tmp_path, files["law1"], "--kind", "toy-map")
    assert written == [str(tmp_path / "poincare-law1-toy-map.png")]
    not_blank(written[0])
    assert not any("toy-map" in w for w in _plot(runner, tmp_path / "all", files["law1"]))  # not a default
