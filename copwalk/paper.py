"""The paper's Figs. 4-13 in one call (``copwalk plot --paper``), with an index page of the captions.

>>> from copwalk.paper import make_paper_figures
>>> make_paper_figures("results/figures/paper")      # runs what is missing, then draws

The analyses are run through the Python APIs from the shipped configurations (the packaged
``paper.yaml``; law 2 with ``control.law=2, control.kvs=2 | 20``; the model error of Sect. 6 from the
packaged ``paper-model-error.yaml``) and stored in the output folder as ordinary result files. A
stored file is reused when its ``config_hash`` matches the configuration, so a second call only draws.
The figures are then drawn from the files alone.
"""

from __future__ import annotations

import html
import math
import os
import re
import shlex
import time
from dataclasses import dataclass
from importlib import resources
from pathlib import Path
from typing import Callable

# The paper's captions (Djoudi & Chevallereau, Sects. 5 and 6), verbatim but for the TeX markup: here, as
# in NOTES and figure_facts, a subscript is written x_{i} and a superscript x^{d}, which the index page
# turns into <sub>/<sup> (formula_html); no other markup, so the page shows no TeX source.
CAPTIONS: dict[int, str] = {
    4: "The stick diagram of the desired trajectory. The configuration of the robot are drawn for "
       "s = 0, 0.05, 0.1, 0.15 ..., 0.95, 1. Thus a sequence of pictures of the robot are given. The desired "
       "motions of the robot are such that the configuration of the robot coincides at some instant to each "
       "picture, but it is not imposed that these instants are equally distributed in the period of one step",
    5: "The phase plane for the zero dynamics (25) on single support: ṡ against s",
    6: "The Poincaré map: ṡ_{k+1}(1) = φ(ṡ_{k}(1))",
    7: "The convergence toward a cyclic motion is observed in simulation with the proposed control law, "
       "without modeling error. (a) The trunk evolution is drawn in its phase phase (the absolute trunk "
       "velocity with respect to the absolute trunk orientation), at impact the velocity changes but not the "
       "orientation. It tends toward a limit cycle. (b) During each step, the horizontal position of the CoP "
       "with respect to time l(t) evolves from -0.06 m to 0.18 m. The duration of the step tends toward a "
       "constant value. (c) ṡ(t) tends toward a cyclic motion",
    8: "The phase plane for the zero dynamics on single support, (31), for the second control law with "
       "K_{vs} = 20",
    9: "The evolution of the position of the CoP l(s), for various initial velocities ṡ(0), for the second "
       "control law with K_{vs} = 20",
    10: "The Poincaré return map for the second control law with K_{vs} = 2 (solid line) and K_{vs} = 20 (dotted "
        "line), ṡ_{k+1}(1) is shown against ṡ_{k}(1)",
    11: "The convergence toward a cyclic motion is observed in simulation with the second control law, with "
        "K_{vs} = 20, without modeling error. (a) The trunk evolution is drawn in its phase phase (the absolute "
        "trunk velocity with respect to the absolute trunk orientation), it tends toward a limit cycle. (b) The "
        "horizontal position of the CoP with respect to time l(t) is bounded. It tends toward the same cyclic "
        "evolution as in Fig. 7(b). (c) ṡ(s) tends toward to the same cyclic motion as in Fig. 7(c)",
    12: "The convergence toward a cyclic motion is observed in simulation with the proposed control law, with "
        "modeling error. (a) The trunk evolution is drawn in its phase phase (the absolute trunk velocity with "
        "respect to the absolute trunk orientation), it tends toward a limit cycle. (b) The horizontal position "
        "of the CoP with respect to time l(t) tends toward a cyclic evolution different from Fig. 11(b). "
        "(c) ṡ(s) tends toward a cyclic motion different from the motion in Fig. 7(c)",
    13: "The convergence toward a cyclic motion is observed in simulation with the second control law, with "
        "K_{vs} = 20, with modeling errors. (a) The trunk evolution is drawn in its phase phase (the absolute "
        "trunk velocity with respect to the absolute trunk orientation), it tends toward a limit cycle. (b) The "
        "horizontal position of the CoP with respect to time l(t) is bounded. It tends toward a cyclic "
        "evolution different from Fig. 11(b). (c) ṡ(s) tends toward to the same cyclic motion as in Fig. 7(c)",
}

# What copwalk draws in each figure, where it differs from (or adds to) the paper's figure.
NOTES: dict[int, str] = {
    4: "Configurations q^{d}(s) in the stance-ankle frame; s = 0 and s = 1 bold, the hip and swing-ankle "
       "paths dotted.",
    5: "Curves coloured by outcome (completed, fell back, took off; x where a step fails); the cycle is bold; "
       "shaded: where the CoP at l^{d}(s) keeps R_{z} > 0 (the admissible region).",
    6: "Fixed point (circle) and basin limits (dotted verticals, triangles at the map's ends).",
    7: "(c) is ṡ(t) as in the caption; the dotted line is the reduced model's ṡ_{c}(1).",
    8: "As Fig. 5 for law 2 (K_{vs} = 20); shaded: where some CoP on the foot keeps R_{z} > 0.",
    9: "Curves coloured by ṡ(0); failing curves keep their outcome's line style.",
    10: "K_{vs} = 2 solid, K_{vs} = 20 dotted, as in the paper.",
    11: "(c) is drawn against time, as the text of Sect. 5.3 describes it (the caption says ṡ(s)).",
    12: "(c) is ṡ(s), as the caption and the text of Sect. 6.1; each step coloured by its number.",
    13: "(c) is ṡ(s), as the caption; each step coloured by its number.",
}


@dataclass(frozen=True)
class Analysis:
    """One stored analysis of the paper: file name, kind and dotted overrides."""

    name: str
    kind: str  # "poincare" or "simulate"
    overrides: tuple[tuple[str, object], ...] = ()
    model_error: bool = False


ANALYSES = (
    Analysis("poincare-law1", "poincare"),
    Analysis("poincare-law2-kvs2", "poincare", (("control.law", 2), ("control.kvs", 2.0))),
    Analysis("poincare-law2-kvs20", "poincare", (("control.law", 2), ("control.kvs", 20.0))),
    Analysis("simulate-law1", "simulate"),
    Analysis("simulate-law2-kvs20", "simulate", (("control.law", 2), ("control.kvs", 20.0))),
    Analysis("simulate-law1-model-error", "simulate", model_error=True),
    Analysis("simulate-law2-kvs20-model-error", "simulate", (("control.law", 2), ("control.kvs", 20.0)),
             model_error=True),
)

# figure number -> (analyses it reads, what it draws)
FIGURES: dict[int, tuple[tuple[str, ...], str]] = {
    4: (("poincare-law1",), "stick"),
    5: (("poincare-law1",), "phase"),
    6: (("poincare-law1",), "return-map"),
    7: (("simulate-law1",), "walk-t"),
    8: (("poincare-law2-kvs20",), "phase"),
    9: (("poincare-law2-kvs20",), "cop"),
    10: (("poincare-law2-kvs2", "poincare-law2-kvs20"), "return-map"),
    11: (("simulate-law2-kvs20",), "walk-t"),
    12: (("simulate-law1-model-error",), "walk-s"),
    13: (("simulate-law2-kvs20-model-error",), "walk-s"),
}


def _packaged(name: str) -> Path:
    return Path(str(resources.files("copwalk") / "data" / name))


def analysis_config(analysis: Analysis):
    """The resolved configuration of one analysis (from the packaged paper configurations)."""
    from copwalk.config import load_config, with_overrides

    if analysis.model_error:
        path = _packaged("paper-model-error.yaml")
        if not path.exists():
            path = Path("configs") / "paper-model-error.yaml"
        cfg = load_config(path)
    else:
        cfg = load_config()
    if analysis.overrides:
        cfg = with_overrides(cfg, dict(analysis.overrides))
    return cfg


def _stored_hash(path: Path) -> str | None:
    import h5py

    try:
        with h5py.File(path, "r") as f:
            value = f.attrs.get("config_hash")
    except OSError:
        return None
    if isinstance(value, bytes):
        value = value.decode()
    return None if value is None else str(value)


def _run(analysis: Analysis, cfg, path: Path) -> None:
    from copwalk.config import config_hash

    if analysis.kind == "poincare":
        from copwalk.analysis.poincare import analyse
        from copwalk.storage.poincare import write_poincare

        write_poincare(path, analyse(cfg), config_hash(cfg))
    else:
        from copwalk.analysis.simulate import simulate
        from copwalk.storage.simulate import write_simulation

        write_simulation(path, simulate(cfg), config_hash(cfg))


def ensure_results(out_dir: str | os.PathLike, echo: Callable[[str], None] | None = None) -> dict[str, Path]:
    """Run every analysis of :data:`ANALYSES` whose file in ``out_dir`` is missing or stale."""
    from copwalk.config import config_hash

    say = echo or (lambda _m: None)
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    paths = {}
    for analysis in ANALYSES:
        cfg = analysis_config(analysis)
        path = out / f"{analysis.name}.h5"
        if path.exists() and _stored_hash(path) == config_hash(cfg):
            say(f"reusing {path}")
        else:
            t0 = time.perf_counter()
            _run(analysis, cfg, path)
            say(f"ran {analysis.kind} -> {path} ({time.perf_counter() - t0:.1f} s)")
        paths[analysis.name] = path
    return paths


def draw_figure(number: int, results: dict[str, object]):
    """The matplotlib Figure of paper figure ``number`` from the loaded results (by analysis name)."""
    import matplotlib.pyplot as plt

    from copwalk.plots import poincare as pp
    from copwalk.plots import simulate as ps
    from copwalk.plots.common import law_label
    from copwalk.plots.stick import plot_stick_diagram
    from copwalk.plots.style import style

    names, what = FIGURES[number]
    rs = [results[n] for n in names]
    with style():
        if what == "stick":
            ax = plot_stick_diagram(rs[0], title=f"Fig. {number}: reference path $q^d(s)$, s = 0, 0.05, ..., 1")
            return ax.figure
        if what == "phase":
            label = law_label(rs[0])
            return pp.plot_phase_plane(rs[0], title=f"Fig. {number}: phase plane of the zero dynamics, {label}").figure
        if what == "cop":
            return pp.plot_cop_family(rs[0], title=rf"Fig. {number}: CoP $l(s)$, law 2, $K_{{vs}}$ = {rs[0].kvs:g}").figure
        if what == "return-map":
            if len(rs) == 1:
                return pp.plot_return_map(rs, title=f"Fig. {number}: Poincaré return map, law 1").figure
            labels = [rf"$K_{{vs}}$ = {r.kvs:g}" for r in rs]
            return pp.plot_return_map(rs, labels=labels, title=f"Fig. {number}: return maps, law 2").figure
        if what.startswith("walk"):
            sim = rs[0]
            versus = what.split("-")[1]
            fig, axes = plt.subplots(1, 3, figsize=(13.0, 3.8), layout="constrained",
                                     gridspec_kw={"width_ratios": [1.0, 1.25, 1.25 if versus == "t" else 1.0]})
            law = law_label(sim)
            error = "with model error" if ps._has_model_error(sim) else "no model error"
            fig.suptitle(f"Fig. {number}: simulation, {law}, {error}, {ps._outcome_note(sim)}")
            ps.plot_walk(sim, axes, sdot_versus=versus)
            return fig
    raise ValueError(f"no figure {number}")


def _fmt(v, digits=3) -> str:
    try:
        v = float(v)
    except (TypeError, ValueError):
        return str(v)
    return f"{v:.{digits}g}" if math.isfinite(v) else "–"


PAPER_CYCLE = {1: "(paper, law 1: ṡ_{c}(1) = 3.9 1/s, Δ = 0.68, 1.5 m/s)"}  # law code -> the paper's quote


def figure_facts(number: int, results: dict[str, object]) -> str:
    """One line of copwalk's numbers for the index (beside the paper's), in the x_{i} / x^{d} markup."""
    names, what = FIGURES[number]
    rs = [results[n] for n in names]
    r = rs[0]
    if what in ("phase", "return-map", "cop") and len(rs) == 1:
        paper = PAPER_CYCLE.get(int(r.law))  # the paper's own numbers, where it quotes them
        return (f"ṡ_{{c}}(1) = {_fmt(r.fixed_point)} 1/s, Δ = {_fmt(r.slope, 2)}, basin "
                f"[{_fmt(r.basin_min)}, {_fmt(r.basin_max)}] 1/s, mean speed {_fmt(r.mean_speed)} m/s "
                f"{paper}" if paper else
                f"ṡ_{{c}}(1) = {_fmt(r.fixed_point)} 1/s, Δ = {_fmt(r.slope, 2)}, basin "
                f"[{_fmt(r.basin_min)}, {_fmt(r.basin_max)}] 1/s")
    if what == "return-map":
        return "; ".join(f"K_{{vs}} = {x.kvs:g}: ṡ_{{c}}(1) = {_fmt(x.fixed_point)} 1/s, "
                         f"Δ = {_fmt(x.slope, 2)}, basin [{_fmt(x.basin_min)}, {_fmt(x.basin_max)}] 1/s"
                         for x in rs) + \
            " (paper: Δ ≈ 0.23 for K_{vs} = 2, close to 0 for K_{vs} = 20)"
    if what.startswith("walk"):
        last = r.sdot_end[-1] if len(r.sdot_end) else math.nan
        return (f"{r.steps_completed} of {r.steps_requested} steps ({r.outcome.label}), ṡ(0) = {_fmt(r.sdot0)} 1/s, "
                f"last ṡ_{{k}}(1) = {_fmt(last, 4)} 1/s (reduced cycle {_fmt(r.cycle_sdot_end, 4)}), CoP in "
                f"[{_fmt(r.cop_min)}, {_fmt(r.cop_max)}] m, mean speed {_fmt(r.mean_speed)} m/s, "
                f"max |Γ| = {_fmt(r.max_torque)} N m")
    if what == "stick":
        from copwalk.plots.common import result_problem

        ref = result_problem(r).reference
        return f"step length {_fmt(ref.step_length)} m, α = {_fmt(ref.alpha)}, min swing-foot clearance " \
               f"{_fmt(100 * ref.min_clearance)} cm"
    return ""


_SCRIPT = re.compile(r"([_^])\{([^{}]*)\}")
_SYMBOL = re.compile(r"(?<!\w)([^\W\d_])(?=<su[bp]>)")  # a one-letter symbol before its script


def formula_html(text: str) -> str:
    """``text`` as HTML a browser shows as the formula: escaped, ``l^{d}`` as <i>l</i><sup>d</sup> and
    ``R_{z}`` as <i>R</i><sub>z</sub> (the one markup of CAPTIONS, NOTES and :func:`figure_facts`). The
    symbol is italic as in the paper, which also tells l from I in a sans-serif font."""
    def script(m: re.Match) -> str:
        tag = "sub" if m.group(1) == "_" else "sup"
        return f"<{tag}>{m.group(2)}</{tag}>"

    return _SYMBOL.sub(r"<i>\1</i>", _SCRIPT.sub(script, html.escape(text)))


def paper_command(out_dir: str | os.PathLike, fmt: str = "png") -> str:
    """The ``copwalk plot --paper`` command line that writes the figures and the index into ``out_dir``."""
    words = ["copwalk", "plot", "--paper", "-d", str(out_dir)] + (["--format", fmt] if fmt != "png" else [])
    return shlex.join(words)


def write_index(out_dir: Path, files: dict[int, Path], facts: dict[int, str], seconds: float,
                command: str | None = None) -> Path:
    """``index.html``: each figure beside the paper's caption, copwalk's note and numbers (``facts``, in
    the x_{i} / x^{d} markup), with copwalk's version and ``command``, the command that made the page
    (default: :func:`paper_command` for ``out_dir``). tests/test_paper_page.py checks every image and
    link of it, and that its text holds no TeX."""
    from copwalk import __version__

    command = command or paper_command(out_dir)
    rows = []
    for number, path in files.items():
        sources = ", ".join(f"<code>{html.escape(n)}.h5</code>" for n in FIGURES[number][0])
        rows.append(
            f'<section id="fig{number:02d}"><a href="{html.escape(path.name)}">'
            f'<img src="{html.escape(path.name)}" alt="Fig. {number}"></a>'
            f'<div class="text"><h2>Fig. {number}</h2>'
            f'<p class="caption"><b>Paper:</b> {formula_html(CAPTIONS[number])}</p>'
            f'<p class="note"><b>copwalk:</b> {formula_html(NOTES.get(number, ""))}</p>'
            f'<p class="facts">{formula_html(facts.get(number, ""))}</p>'
            f'<p class="src">from {sources}</p></div>'
            "</section>")
    contents = " · ".join(f'<a href="#fig{n:02d}">Fig. {n}</a>' for n in files)
    version = html.escape(__version__)
    page = f"""<!doctype html>
<html lang="en"><head><meta charset="utf-8">
<meta name="generator" content="copwalk {version}">
<title>copwalk {version}: Djoudi &amp; Chevallereau, Figs. 4-13</title>
<style>
body {{ font-family: system-ui, sans-serif; max-width: 1500px; margin: 1em auto; padding: 0 1em; color: #222; }}
section {{ display: flex; gap: 1.5em; align-items: flex-start; border-top: 1px solid #ddd; padding: 1em 0; }}
section img {{ max-width: 820px; width: 60vw; height: auto; }}
.text {{ flex: 1; min-width: 18em; }}
.caption {{ font-style: italic; }}
.facts {{ font-size: 0.95em; }}
.src, .made {{ color: #555; font-size: 0.9em; }}
sub, sup {{ font-size: 0.7em; line-height: 0; }}
</style></head><body>
<h1>Stability Analysis of Bipedal Walking with Control or Monitoring of the Center of Pressure</h1>
<p>D. Djoudi and C. Chevallereau, Figs. 4-13 redrawn by copwalk {version} from the result files named
under each figure, which the command below stores beside this page. Each figure is beside the paper's
caption, a note on what copwalk draws differently, and copwalk's numbers.</p>
<p class="made">Made with copwalk {version} by <code>{html.escape(command)}</code> ({seconds:.0f} s).</p>
<nav>{contents}</nav>
{chr(10).join(rows)}
</body></html>
"""
    path = out_dir / "index.html"
    path.write_text(page, encoding="utf-8")
    return path


def make_paper_figures(out_dir: str | os.PathLike = "results/figures/paper", fmt: str = "png",
                       echo: Callable[[str], None] | None = None, command: str | None = None) -> dict[int, Path]:
    """Run the missing analyses, draw Figs. 4-13 as ``fig04.<fmt>`` ... ``fig13.<fmt>`` and the index.

    Returns {figure number: path}. ``echo`` receives one progress line per analysis and figure.
    ``command``: what the index names as the command that made it (default: :func:`paper_command`).
    """
    import matplotlib.pyplot as plt

    from copwalk.storage import read_result

    t0 = time.perf_counter()
    say = echo or (lambda _m: None)
    out = Path(out_dir)
    paths = ensure_results(out, say)
    results = {name: read_result(p) for name, p in paths.items()}
    files: dict[int, Path] = {}
    facts: dict[int, str] = {}
    for number in FIGURES:
        fig = draw_figure(number, results)
        path = out / f"fig{number:02d}.{fmt}"
        from copwalk.plots.style import style

        with style():
            fig.savefig(path, format=fmt)
        plt.close(fig)
        files[number] = path
        facts[number] = figure_facts(number, results)
        say(f"wrote {path}")
    write_index(out, files, facts, time.perf_counter() - t0, command or paper_command(out, fmt))
    return files
