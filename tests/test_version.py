"""One version, written once (``copwalk.__version__``), and every place that shows it shows that one:
``copwalk --version``, the ``copwalk_version`` of a written result file, the paper's index page, the
package metadata pyproject.toml builds, and the newest release in CHANGELOG.md."""

from __future__ import annotations

import os
import re
import subprocess
import sys
import tomllib
import warnings
from pathlib import Path

import h5py
import pytest
from click.testing import CliRunner

import copwalk
from copwalk.cli import main

ROOT = Path(__file__).resolve().parents[1]
SMALL = ("--set", "analysis.grid=100", "--set", "analysis.phase_curves=4", "--set", "analysis.map_samples=20")


def test_the_version_is_a_release_number():
    assert re.fullmatch(r"\d+\.\d+\.\d+", copwalk.__version__)


def test_version_option_in_process_and_from_a_fresh_interpreter():
    assert CliRunner().invoke(main, ["--version"]).output == f"copwalk {copwalk.__version__}\n"
    # the way a user runs it from a checkout: no installed metadata involved
    env = {**os.environ, "PYTHONPATH": str(ROOT)}
    out = subprocess.run([sys.executable, "-m", "copwalk", "--version"], env=env, capture_output=True, text=True,
                         cwd=ROOT.parent, check=True)
    assert out.stdout == f"copwalk {copwalk.__version__}\n"


def test_a_written_result_file_carries_the_version(tmp_path):
    path = tmp_path / "p.h5"
    r = CliRunner().invoke(main, ["poincare", "-o", str(path), "-q", *SMALL])
    assert r.exit_code == 0, r.output
    with h5py.File(path, "r") as f:
        assert f.attrs["copwalk_version"] == copwalk.__version__


def test_the_paper_index_page_carries_the_version(tmp_path):
    from copwalk import paper

    figure = tmp_path / "fig06.png"
    figure.write_bytes(b"")
    html = paper.write_index(tmp_path, {6: figure}, {6: ""}, 1.0).read_text(encoding="utf-8")
    assert f"Made with copwalk {copwalk.__version__} by <code>" in html
    assert f'<meta name="generator" content="copwalk {copwalk.__version__}">' in html


def test_pyproject_reads_the_version_from_the_package(monkeypatch):
    project = tomllib.loads((ROOT / "pyproject.toml").read_text())
    assert "version" not in project["project"] and "version" in project["project"]["dynamic"]
    assert project["tool"]["setuptools"]["dynamic"]["version"] == {"attr": "copwalk.__version__"}
    pyprojecttoml = pytest.importorskip("setuptools.config.pyprojecttoml")
    monkeypatch.chdir(ROOT)
    with warnings.catch_warnings():
        warnings.simplefilter("ignore")  # setuptools calls its [tool.setuptools] support beta
        resolved = pyprojecttoml.read_configuration(ROOT / "pyproject.toml", expand=True)
    assert resolved["project"]["version"] == copwalk.__version__  # what `pip install` would record


def test_the_changelog_names_this_version_as_the_newest_release():
    text = (ROOT / "CHANGELOG.md").read_text(encoding="utf-8")
    headings = re.findall(r"^## \[([^\]]+)\]", text, flags=re.M)
    assert headings[0] == "Unreleased"
    assert headings[1] == copwalk.__version__, "CHANGELOG.md: how to release"
    assert re.search(rf"^## \[{re.escape(copwalk.__version__)}\] - \d{{4}}-\d{{2}}-\d{{2}}$", text, flags=re.M)
