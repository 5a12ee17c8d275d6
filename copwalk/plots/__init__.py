"""Figures of copwalk: functions that take computed results and an ``ax`` and return their artists.

Nothing here simulates or creates figures on its own; :mod:`copwalk.plots.style` holds the common look
(:func:`~copwalk.plots.style.apply_style`, the colours of the stance leg, swing leg and torso) and
:mod:`copwalk.plots.stick` draws the biped as a stick figure (:func:`~copwalk.plots.stick.draw_stick`).
"""
