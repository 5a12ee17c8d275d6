"""The copwalk click group: help, version, the config command and one-line config errors (exit 2)."""

from __future__ import annotations

import subprocess
import sys

import pytest
from click.testing import CliRunner

import copwalk
from copwalk.cli import main
from copwalk.config import config_hash, load_config

COMMANDS = ("poincare", "simulate", "sweep", "plot", "config")


@pytest.fixture
def runner() -> CliRunner:
    return CliRunner()


def test_help_lists_the_commands(runner):
    for flag in ("--help", "-h"):
        result = runner.invoke(main, [flag])
        assert result.exit_code == 0, result.output
        assert "biped" in result.output
        for name in COMMANDS:
            assert name in result.output


def test_version(runner):
    result = runner.invoke(main, ["--version"])
    assert result.exit_code == 0
    assert result.output.strip() == f"copwalk {copwalk.__version__}"


@pytest.mark.parametrize("name", COMMANDS)
def test_each_command_has_help(runner, name):
    result = runner.invoke(main, [name, "-h"])
    assert result.exit_code == 0, result.output
    assert f"copwalk {name}" in result.output


def test_help_does_not_import_heavy_modules():
    code = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from copwalk.cli import main\n"
        "r = CliRunner().invoke(main, ['--help'])\n"
        "assert r.exit_code == 0, r.output\n"
        "heavy = [m for m in ('numpy', 'numba', 'h5py', 'matplotlib', 'scipy', 'copwalk.config') if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True)
    assert out.stdout.strip() == ""


def test_plot_help_lists_the_kinds_without_matplotlib_or_numba():
    """The figure kinds come from the plot modules' decorators, which import neither (nor any numerics)."""
    import os

    code = (
        "import sys\n"
        "from click.testing import CliRunner\n"
        "from copwalk.cli import main\n"
        "r = CliRunner().invoke(main, ['plot', '--help'])\n"
        "assert r.exit_code == 0 and 'return-map' in r.output, r.output\n"
        "heavy = [m for m in ('numba', 'h5py', 'matplotlib', 'scipy', 'copwalk.core') if m in sys.modules]\n"
        "print(','.join(heavy))\n"
    )
    env = {k: v for k, v in os.environ.items() if k != "NUMBA_CACHE_DIR"}
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True, env=env)
    assert out.stdout.strip() == ""


# ---------------------------------------------------------------------------------------------------
# copwalk config


def test_config_prints_the_paper(runner):
    result = runner.invoke(main, ["config"])
    assert result.exit_code == 0, result.output
    assert result.output.startswith("# copwalk ")
    assert f"# hash: {config_hash(load_config())}" in result.output
    assert "q_end: [5.73, 185.08, 40.43, 133.33, 25.81]" in result.output


def test_config_output_is_a_valid_config(runner, tmp_path):
    user = tmp_path / "user.yaml"
    user.write_text("control: {law: 2}\n")
    out = tmp_path / "resolved.yaml"
    result = runner.invoke(main, ["config", str(user), "--set", "control.kvs=2", "--set", "cop.end=0.15",
                                  "-o", str(out)])
    assert result.exit_code == 0, result.output
    cfg = load_config(out)
    assert (cfg.control.law, cfg.control.kvs, cfg.cop.end) == (2, 2.0, 0.15)
    assert f"# source: {user}" in out.read_text()
    again = runner.invoke(main, ["config", str(out)])
    assert f"# hash: {config_hash(cfg)}" in again.output


BAD = [
    # (file content or None for no file, extra args, fragments that the message must contain)
    ("robot:\n  tigh: {mass: 1}\n", [], ["robot.tigh", "did you mean 'thigh'?"]),
    ("control: {law: 3}\n", [], ["control.law", "expected 1"]),
    ("robot: {gravity: fast}\n", [], ["robot.gravity", "expected a number"]),
    ("sim: {joint_offset: [0, 0]}\n", [], ["sim.joint_offset", "exactly 5"]),
    ("cop: {end: 0.25}\n", [], ["cop.end", "0.25 m is beyond the toe (0.2 m)"]),
    ("robot:\n  shank: {inertia: 0.05}\n", [], ["robot.shank.inertia", "mass*com^2 = 0.085"]),
    ("plant_error:\n  shank: {mass: 0.3}\n", [], ["plant_error.shank.inertia"]),
    ("robot:\n  foot: [1, 2\n", [], ["YAML syntax error", "line "]),
    ("control: {law: 1}\n", ["--set", "control.kvs"], ["control.kvs", "malformed override"]),
    ("control: {law: 1}\n", ["--set", "contrl.kvs=2"], ["contrl", "did you mean 'control'?"]),
    ("control: {law: 1}\n", ["--set", "cop.end=0.3"], ["cop.end", "beyond the toe", "[override: cop.end=0.3]"]),
    (None, [], ["missing.yaml", "cannot read file"]),
]


@pytest.mark.parametrize("content, args, fragments", BAD)
def test_config_errors_are_one_line_exit_2(runner, tmp_path, content, args, fragments):
    path = tmp_path / ("missing.yaml" if content is None else "bad.yaml")
    if content is not None:
        path.write_text(content)
    result = runner.invoke(main, ["config", str(path), *args])
    assert result.exit_code == 2, result.output
    assert "Traceback" not in result.output
    assert result.stdout == ""
    lines = result.stderr.splitlines()
    assert len(lines) == 1, result.stderr
    assert lines[0].startswith(f"Error: {path}: ")
    for fragment in fragments:
        assert fragment in lines[0]


def test_override_error_without_a_file_names_the_packaged_source(runner):
    result = runner.invoke(main, ["config", "--set", "sim.steps=0"])
    assert result.exit_code == 2
    assert result.stderr.strip() == ("Error: <packaged paper.yaml>: sim.steps: must be >= 1 (at least one step), "
                                     "got 0 [override: sim.steps=0]")


def test_a_directory_is_reported_by_our_loader(runner, tmp_path):
    result = runner.invoke(main, ["config", str(tmp_path)])
    assert result.exit_code == 2
    assert result.stderr.strip().startswith(f"Error: {tmp_path}: cannot read file")


def test_console_script_exit_code(tmp_path):
    bad = tmp_path / "bad.yaml"
    bad.write_text("control: {nu: 2}\n")
    out = subprocess.run([sys.executable, "-c", "from copwalk.cli import main; main()", "config", str(bad)],
                         capture_output=True, text=True)
    assert out.returncode == 2
    assert out.stderr.strip().startswith(f"Error: {bad}: control.nu: ")
    assert "Traceback" not in out.stderr


def test_a_run_ended_by_max_time_names_the_key(runner):
    """max_time is a limit, not a fall: the summary says which key lifts it."""
    r = runner.invoke(main, ["simulate", "--set", "sim.max_time=1", "--set", "sim.steps=5", "--no-save", "-q"])
    assert r.exit_code == 0, r.output
    assert "max_time: simulated time limit reached" in r.output
    assert "sim.max_time = 1 s of simulated time ended the run" in r.output
