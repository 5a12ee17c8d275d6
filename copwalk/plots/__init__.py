"""Figures of copwalk, drawn from result objects only (compute, then plot; nothing is re-simulated).

One module per result kind, each function ``plot_xxx(result, ax=None, ...)`` drawing on ``ax`` (a new
figure only when ``ax`` is None) and returning the axes:

* :mod:`copwalk.plots.poincare` — phase plane, return map, CoP family, admissible region (Figs. 5, 6, 8-10);
* :mod:`copwalk.plots.simulate` — trunk phase plane, l(t), sdot, tracking errors, torques, reactions
  (Figs. 7, 11-13);
* :mod:`copwalk.plots.sweep` — heat maps, outcome maps, multipliers;
* :mod:`copwalk.plots.stick` — the biped as a stick figure and the reference path's stick diagram (Fig. 4);
* :mod:`copwalk.plots.animation` — the animated walk (GIF, or MP4 with ffmpeg);
* :mod:`copwalk.plots.registry` — the figure kinds of ``copwalk plot --kind``: each is a plot function
  above with its ``@figure_kind(...)`` decorator;
* :mod:`copwalk.plots.render` — figure kinds of result files to image files (``copwalk plot``).

The paper's Figs. 4-13, which run the analyses they need, are :mod:`copwalk.paper`, not part of this
package.

:mod:`copwalk.plots.style` holds the one look of every figure (rc parameters, the colours of the
stance leg, swing leg and torso, of outcomes and sweep labels, legend placements). Importing this
package, or any plot module, imports neither matplotlib nor numba.
"""
