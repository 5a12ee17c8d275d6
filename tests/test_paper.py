"""The paper driver (copwalk.paper): every figure has its caption and analyses; ``plot --paper`` end
to end on small settings, then a second run that only draws."""

from __future__ import annotations

import matplotlib

matplotlib.use("Agg")

import pytest  # noqa: E402
from click.testing import CliRunner  # noqa: E402

from copwalk.cli import main  # noqa: E402
from tests.helpers import not_blank  # noqa: E402

SMALL = ("--set", "analysis.grid=100", "--set", "analysis.phase_curves=4", "--set", "analysis.map_samples=20")


@pytest.fixture(scope="module")
def runner() -> CliRunner:
    return CliRunner()


@pytest.fixture(scope="module")
def files(tmp_path_factory, runner):
    """A small poincare file."""
    path = tmp_path_factory.mktemp("results") / "poincare-law1.h5"
    r = runner.invoke(main, ["poincare", "-o", str(path), *SMALL])
    assert r.exit_code == 0, r.output
    return {"law1": path}


def test_every_paper_figure_has_a_caption_and_an_analysis():
    from copwalk import paper

    assert sorted(paper.FIGURES) == list(range(4, 14))
    names = {a.name for a in paper.ANALYSES}
    for number, (needs, _) in paper.FIGURES.items():
        assert number in paper.CAPTIONS
        assert set(needs) <= names


def test_paper_takes_no_files(runner, files):
    r = runner.invoke(main, ["plot", "--paper", str(files["law1"])])
    assert r.exit_code == 2


@pytest.mark.slow  # 11 s warm: the figure kinds are drawn one by one in tests/plots; this is the driver end to end
def test_paper_driver_writes_ten_figures_and_the_index(tmp_path, monkeypatch):
    """--paper end to end on small settings (coarse tables, 2 steps); a second run only draws."""
    from copwalk.config import with_overrides
    from copwalk import paper

    full = paper.analysis_config
    small = {"analysis.grid": 100, "analysis.phase_curves": 4, "analysis.map_samples": 20, "sim.steps": 2}
    monkeypatch.setattr(paper, "analysis_config", lambda a: with_overrides(full(a), small))
    lines: list[str] = []
    files = paper.make_paper_figures(tmp_path, echo=lines.append)
    assert sorted(files) == list(range(4, 14))
    for number, path in files.items():
        assert path.name == f"fig{number:02d}.png"
        not_blank(path)
    index = (tmp_path / "index.html").read_text(encoding="utf-8")
    for number in range(4, 14):
        assert f'src="fig{number:02d}.png"' in index
    assert "The Poincaré map" in index  # the paper's caption of Fig. 6
    from tests.test_paper_page import page_problems

    assert page_problems(tmp_path / "index.html") == []  # every image and link there, no TeX in the text
    assert f"-d {tmp_path}" in index  # the command that made it
    assert sum(line.startswith("ran ") for line in lines) == len(paper.ANALYSES)
    lines.clear()
    paper.make_paper_figures(tmp_path, echo=lines.append)
    assert not any(line.startswith("ran ") for line in lines)
    assert sum(line.startswith("reusing ") for line in lines) == len(paper.ANALYSES)
