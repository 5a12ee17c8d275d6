"""The index page of ``copwalk plot --paper`` as a person opens it: every image and link it names is
there (relative files exist, anchors exist), its text holds no TeX source, and it names copwalk's
version and the command that made it. Checked on a page written from stand-in figures and numbers
(the real page runs every analysis: tests/test_paper.py's slow test checks it the same way) and on
the shipped docs/figures/index.html."""

from __future__ import annotations

import re
from html.parser import HTMLParser
from pathlib import Path
from types import SimpleNamespace
from urllib.parse import unquote, urlsplit

import pytest

import copwalk
from copwalk import paper
from copwalk.outcomes import Outcome

ROOT = Path(__file__).resolve().parents[1]
SHIPPED = ROOT / "docs" / "figures" / "index.html"
TEX = ("$", "_{", "^{", "\\")


class Page(HTMLParser):
    """What a browser would fetch and show: image sources, link targets, element ids, visible text."""

    def __init__(self):
        super().__init__(convert_charrefs=True)
        self.images: list[str] = []
        self.links: list[str] = []
        self.ids: set[str] = set()
        self.text: list[str] = []
        self.prose: list[str] = []  # the text outside <code> (file names and commands are shown as typed)
        self._hidden = 0  # inside <style>, <script> or <title>: not page text
        self._code = 0

    def handle_starttag(self, tag, attrs):
        attrs = dict(attrs)
        if "id" in attrs:
            self.ids.add(attrs["id"])
        if tag == "img":
            self.images.append(attrs.get("src") or "")
        if tag == "a" and "href" in attrs:
            self.links.append(attrs["href"] or "")
        if tag in ("style", "script", "title"):
            self._hidden += 1
        if tag == "code":
            self._code += 1

    def handle_endtag(self, tag):
        if tag in ("style", "script", "title"):
            self._hidden -= 1
        if tag == "code":
            self._code -= 1

    def handle_data(self, data):
        if not self._hidden:
            self.text.append(data)
            self.prose.append("" if self._code else data)


def page_problems(path: Path) -> list[str]:
    """Every broken image, broken link and piece of TeX on the page at ``path`` (empty: none)."""
    page = Page()
    page.feed(path.read_text(encoding="utf-8"))
    page.close()
    problems = []
    if not page.images:
        problems.append("no image")
    for kind, target in [("img", t) for t in page.images] + [("a", t) for t in page.links]:
        parts = urlsplit(target)
        if parts.scheme or parts.netloc:
            problems.append(f"{kind} {target!r}: not a file beside the page")
            continue
        if parts.path and not (path.parent / unquote(parts.path)).is_file():
            problems.append(f"{kind} {target!r}: no such file")
        if kind == "img" and not parts.path:
            problems.append(f"img {target!r}: no source")
        if parts.fragment and not parts.path and parts.fragment not in page.ids:
            problems.append(f"a {target!r}: no element with that id")
    text = "".join(page.text)
    problems += [f"TeX {mark!r} in the text" for mark in TEX if mark in text]
    text = "".join(page.prose)
    if "^" in text:
        problems.append("'^' in the text")
    # an underscore is only ever part of an outcome's label (fell_back), never of a formula (ṡ_k)
    words = re.sub("|".join(sorted((o.label for o in Outcome), key=len, reverse=True)), "", text)
    problems += [f"{m.group()!r} in the text" for m in re.finditer(r"\S*_\S*", words)]
    return problems


def page_text(path: Path) -> str:
    page = Page()
    page.feed(path.read_text(encoding="utf-8"))
    return " ".join("".join(page.text).split())


def _stand_in_results():
    """Results with the fields figure_facts reads (the real ones come from the analyses)."""
    law1 = SimpleNamespace(law=1, kvs=0.0, fixed_point=3.72, slope=0.685, basin_min=1.18, basin_max=6.74,
                           mean_speed=1.11)
    law2 = [SimpleNamespace(law=2, kvs=k, fixed_point=3.72, slope=s, basin_min=0.872, basin_max=7.77, mean_speed=1.1)
            for k, s in ((2.0, 0.22), (20.0, 1.2e-4))]
    walk = SimpleNamespace(sdot_end=[3.5, 3.7], steps_completed=2, steps_requested=2, outcome=Outcome.COMPLETED,
                           sdot0=3.01, cycle_sdot_end=3.721, cop_min=-0.06, cop_max=0.18, mean_speed=1.2,
                           max_torque=186.0)
    results = {"poincare-law1": law1, "poincare-law2-kvs2": law2[0], "poincare-law2-kvs20": law2[1]}
    results.update({a.name: walk for a in paper.ANALYSES if a.kind == "simulate"})
    return results


@pytest.fixture
def written(tmp_path, monkeypatch):
    """index.html from write_index with copwalk's own captions, notes and facts, the figures stand-in files."""
    import copwalk.plots.common as common

    reference = SimpleNamespace(step_length=0.461, alpha=1.98, min_clearance=0.02)
    monkeypatch.setattr(common, "result_problem", lambda r: SimpleNamespace(reference=reference))
    results = _stand_in_results()
    files, facts = {}, {}
    for number in paper.FIGURES:
        files[number] = tmp_path / f"fig{number:02d}.png"
        files[number].write_bytes(b"\x89PNG\r\n\x1a\n")
        facts[number] = paper.figure_facts(number, results)
    return paper.write_index(tmp_path, files, facts, 12.0)


def test_the_page_links_every_figure_and_shows_no_tex(written):
    assert page_problems(written) == []
    page = Page()
    page.feed(written.read_text(encoding="utf-8"))
    assert page.images == [f"fig{n:02d}.png" for n in range(4, 14)]
    assert {f"#fig{n:02d}" for n in range(4, 14)} <= set(page.links)


def test_the_formulas_are_sub_and_superscripts(written):
    html = written.read_text(encoding="utf-8")
    assert "<i>ṡ</i><sub>k+1</sub>(1) = φ(<i>ṡ</i><sub>k</sub>(1))" in html  # the caption of Fig. 6
    for formula in ("<i>q</i><sup>d</sup>(s)", "<i>l</i><sup>d</sup>(s)", "<i>R</i><sub>z</sub> &gt; 0"):  # the notes
        assert formula in html
    assert "<i>K</i><sub>vs</sub> = 20: <i>ṡ</i><sub>c</sub>(1) = 3.72 1/s" in html  # figure_facts' markup converted
    assert "last <i>ṡ</i><sub>k</sub>(1) = 3.7 1/s" in html
    text = page_text(written)
    assert "The Poincaré map: ṡk+1(1) = φ(ṡk(1))" in text  # what a person reads, with the scripts


def test_the_page_names_the_version_and_the_command(written):
    text = page_text(written)
    assert f"Made with copwalk {copwalk.__version__} by copwalk plot --paper -d {written.parent} (12 s)." in text


def test_formula_html_escapes_and_converts_only_its_markup():
    assert (paper.formula_html("R_{z} > 0 & l^{d}(s) <")
            == "<i>R</i><sub>z</sub> &gt; 0 &amp; <i>l</i><sup>d</sup>(s) &lt;")
    assert paper.formula_html("fell_back, x_{<b>}") == "fell_back, <i>x</i><sub>&lt;b&gt;</sub>"
    assert paper.formula_html("lmax_{2}") == "lmax<sub>2</sub>"  # only a one-letter symbol is italic


def test_the_checker_finds_what_a_reader_would_meet(tmp_path):
    (tmp_path / "a.png").write_bytes(b"")
    good = '<p id="x">text</p><img src="a.png"><a href="a.png">a</a><a href="#x">x</a>'
    bad = {
        '<img src="missing.png">': "no such file",
        '<a href="#nowhere">': "no element with that id",
        '<a href="sub/a.png">': "no such file",
        '<a href="https://example.org/a.png">': "not a file beside the page",
        "<p>ṡ_{k+1}(1)</p>": "TeX '_{'",
        "<p>q^d(s)</p>": "'^'",
        "<p>$K_{vs}$</p>": "TeX '$'",
        "<p>ṡ_k(1)</p>": "ṡ_k(1)' in the text",
        r"<p>\dot s</p>": "TeX '\\\\'",
    }
    page = tmp_path / "index.html"
    page.write_text(good + "<p>fell_back</p><code>a_b.h5</code><style>a_{b} {}</style>", encoding="utf-8")
    assert page_problems(page) == []
    for fragment, problem in bad.items():
        page.write_text(good + fragment, encoding="utf-8")
        found = page_problems(page)
        assert any(problem in p for p in found), (fragment, found)


def test_the_shipped_page():
    """docs/figures/index.html, as copied from `copwalk plot --paper -d results/paper` (docs/figures.md)."""
    assert page_problems(SHIPPED) == []
    text = page_text(SHIPPED)
    assert re.search(rf"Made with copwalk {re.escape(copwalk.__version__)} by copwalk plot --paper -d \S+ \(\d+ s\)\.",
                     text), "docs/figures/index.html was not made by this version (CHANGELOG.md: how to release)"
    html = SHIPPED.read_text(encoding="utf-8")
    for number in paper.FIGURES:  # the page holds this copwalk's captions and notes
        assert paper.formula_html(paper.CAPTIONS[number]) in html and paper.formula_html(paper.NOTES[number]) in html
