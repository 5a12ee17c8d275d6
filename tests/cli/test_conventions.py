"""One convention for every command (issue 13): -o FILE (plot: -d DIR), -q/-v, --json, results on stdout
and notes on stderr, exit codes; and the messages of an interrupted sweep say only what exists."""

from __future__ import annotations

import json
import shutil
from pathlib import Path

import pytest
from click.testing import CliRunner

from copwalk.cli import main

DATA = Path(__file__).resolve().parents[1] / "data"
SMALL = ["--set", "analysis.grid=200", "--set", "analysis.phase_curves=3", "--set", "analysis.map_samples=10"]
COMMANDS = [["poincare"], ["simulate"], ["sweep"], ["optimize"], ["push"], ["mfpt"], ["plot"], ["config"],
            ["robot", "from-urdf"], ["compile"]]


def _help(args) -> str:
    res = CliRunner().invoke(main, [*args, "--help"])
    assert res.exit_code == 0, res.output
    return " ".join(res.output.split())


@pytest.mark.parametrize("args", COMMANDS, ids=[" ".join(c) for c in COMMANDS])
def test_every_command_has_quiet_verbose_and_one_meaning_of_o(args):
    text = _help(args)
    assert "-q, --quiet" in text and "-v, --verbose" in text
    if args[0] == "plot":
        assert "-d, --out-dir DIR" in text and "-o," not in text and "--name NAME" in text and "--dpi DPI" in text
    elif args[0] != "compile":
        assert "-o, --output PATH" in text
    if args[0] in ("poincare", "simulate", "sweep", "optimize", "push", "mfpt", "plot"):
        assert "--json" in text
    if args[0] in ("poincare", "simulate", "sweep", "optimize", "push", "mfpt", "config", "robot"):
        assert "--force" in text


def test_help_names_the_limits_that_end_a_run():
    assert "sim.max_time" in _help(["simulate"])
    sweep = _help(["sweep"])
    assert "--max-cells N" in sweep and "--max-memory SIZE" in sweep and "SPEC [CONFIG]" in sweep


def test_results_on_stdout_notes_on_stderr(tmp_path):
    runner = CliRunner()
    out = tmp_path / "p.h5"
    res = runner.invoke(main, ["poincare", *SMALL, "-o", str(out), "--json", "-q"])
    assert res.exit_code == 0 and res.stderr == ""
    assert json.loads(res.stdout)["output"] == str(out)
    other = ["poincare", *SMALL, "--set", "cop.end=0.17", "-o", str(out), "--json", "-v"]
    assert runner.invoke(main, other).exit_code == 2  # another config's file: refused before the analysis
    forced = runner.invoke(main, [*other, "--force"])
    assert forced.exit_code == 0 and "estimated" in forced.stderr and json.loads(forced.stdout)["output"]
    shutil.copy(DATA / "v0.1" / "sweep-v0.1.h5", tmp_path / "s.h5")
    plot = runner.invoke(main, ["plot", str(tmp_path / "s.h5"), "-d", str(tmp_path / "fig"), "--json", "--dpi", "30",
                                 "--kind", "outcomes"])
    assert plot.exit_code == 0, plot.output
    paths = json.loads(plot.stdout)
    assert paths and all(Path(p).exists() and Path(p).parent == tmp_path / "fig" for p in paths)
    assert plot.stderr == ""


def test_a_figure_of_many_files_has_a_name_that_fits(tmp_path):
    from copwalk.plots.render import NAME_BYTES, Loaded, figure_stem

    takers = [Loaded(tmp_path / f"poincare-law2-kvs{k}-{'x' * 40}.h5", "poincare", None) for k in range(12)]
    stem = figure_stem(takers)
    assert len(stem.encode()) <= NAME_BYTES and stem.startswith(takers[0].stem) and "+11-more-" in stem
    assert figure_stem(takers) == stem and figure_stem(takers[:2]) == f"{takers[0].stem}+{takers[1].stem}"
    assert figure_stem(takers, "mine") == "mine"


def test_ctrl_c_while_validating_says_nothing_was_saved(tmp_path, monkeypatch):
    import copwalk.sweep as sweep_pkg

    spec = tmp_path / "s.yaml"
    spec.write_text("analysis: poincare\naxes: [{key: cop.end, values: [0.15, 0.18]}]\n")

    def interrupted(*args, **kwargs):
        raise KeyboardInterrupt

    monkeypatch.setattr(sweep_pkg, "warm", lambda spec: 0.01)
    monkeypatch.setattr(sweep_pkg, "run_sweep", interrupted)
    out = tmp_path / "out.h5"
    res = CliRunner().invoke(main, ["sweep", str(spec), "-o", str(out), "--workers", "1"])
    assert res.exit_code == 130
    assert "nothing saved" in res.stderr and "finished cells are in" not in res.stderr
    assert not out.exists()


def test_the_animation_reports_its_frames(tmp_path):
    """Long figure work shows progress: the CLI's bar is fed by the writer's frame callback."""
    from copwalk.plots.animation import animate_walk
    from copwalk.storage import read_result

    seen = []
    n = animate_walk(read_result(DATA / "v0.1" / "simulate-v0.1.h5"), tmp_path / "w.gif", max_frames=3,
                     dpi=20, progress=lambda i, total: seen.append((i, total)))
    assert seen == [(i, n) for i in range(n)] and (tmp_path / "w.gif").stat().st_size > 0


def test_sweep_applies_config_and_set_under_the_spec(tmp_path):
    from copwalk.config import load_config
    from copwalk.config.loader import ConfigError
    from copwalk.sweep import load_spec

    spec = tmp_path / "s.yaml"
    spec.write_text("analysis: poincare\nbase: {analysis: {grid: 200}}\naxes: [{key: cop.start, values: [-0.06]}]\n")
    under = load_config(None, ("cop.end=0.15", "analysis.grid=300"))
    got = load_spec(spec, under=under)
    assert got.base.cop.end == 0.15 and got.base.analysis.grid == 200  # the spec's base wins over CONFIG
    assert load_spec(spec).base.cop.end == 0.18  # without CONFIG: the packaged paper.yaml
    assert got.spec_hash != load_spec(spec).spec_hash  # so a file of the other base is never resumed
    spec.write_text("analysis: poincare\nbase: other.yaml\n")
    with pytest.raises(ConfigError, match="give one of them"):
        load_spec(spec, under=under)


def test_sweep_force_replaces_another_specs_file(tmp_path):
    from copwalk.storage import read_result

    spec = tmp_path / "one.yaml"
    spec.write_text("base:\n  analysis: {grid: 200, phase_curves: 3, map_samples: 10}\nanalysis: poincare\n"
                    "axes: [{key: cop.end, values: [0.18]}]\n")
    out = tmp_path / "other.h5"
    shutil.copy(DATA / "v0.1" / "sweep-v0.1.h5", out)
    before = out.read_bytes()
    runner = CliRunner()
    args = ["sweep", str(spec), "-o", str(out), "--workers", "1"]
    assert runner.invoke(main, args).exit_code == 2 and out.read_bytes() == before
    res = runner.invoke(main, [*args, "--force"])
    assert res.exit_code == 0, res.output
    assert "--force: replacing" in res.stderr and read_result(out).n_cells == 1


@pytest.mark.parametrize("command", ["push", "mfpt"])
def test_push_and_mfpt_refuse_to_overwrite_before_any_work(command, tmp_path):
    """The robustness commands guard their -o like every writer: a file that is not their own result
    is refused at once (no simulation run), and left as it was; --force is the way to replace it."""
    target = tmp_path / "notes.h5"
    target.write_bytes(b"not a copwalk result")
    res = CliRunner().invoke(main, [command, "-o", str(target)])
    assert res.exit_code == 2 and "refusing to overwrite" in res.output and "Traceback" not in res.output
    assert len(res.output.strip().splitlines()) == 1
    assert target.read_bytes() == b"not a copwalk result"
