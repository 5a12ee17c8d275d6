"""The correction's keys on the command line: reported when on, absent at the default, refused where
the MFPT chain cannot take them."""

from __future__ import annotations

import json

from click.testing import CliRunner

from copwalk.cli import main

UNEVEN = ["--set", "terrain.distribution=table", "--set", "terrain.heights=[-0.003,0.003]", "--set",
          "sim.speed_factor=1.0", "--steps", "2", "--no-save"]


def test_simulate_reports_the_correction_only_when_on():
    runner = CliRunner()
    on = runner.invoke(main, ["simulate", *UNEVEN, "--set", "control.correction=bezier", "--set", "control.blend=0.4",
                              "--json"])
    off = runner.invoke(main, ["simulate", *UNEVEN, "--json"])
    assert on.exit_code == 0 and off.exit_code == 0, on.output + off.output
    j_on, j_off = json.loads(on.output), json.loads(off.output)
    assert (j_on["correction"], j_on["blend"]) == ("bezier", 0.4)
    assert "correction" not in j_off and "blend" not in j_off
    assert j_on["max_torque"] < j_off["max_torque"]  # the transient is gone
    text = runner.invoke(main, ["simulate", *UNEVEN, "--set", "control.correction=bezier"])
    assert "correction       bezier" in text.output and "s_c = 0.5" in text.output
    assert "correction" not in runner.invoke(main, ["simulate", *UNEVEN]).output


def test_bad_correction_keys_are_one_line_and_exit_2():
    runner = CliRunner()
    for sets, words in ((["control.correction=spline"], "control.correction"), (["control.blend=0"], "control.blend"),
                        (["control.blend=1.5"], "control.blend")):
        res = runner.invoke(main, ["simulate", "--no-save", *[a for s in sets for a in ("--set", s)]])
        assert res.exit_code == 2 and words in res.output and len(res.output.strip().splitlines()) == 1, res.output
    res = runner.invoke(main, ["mfpt", "--no-save", "--sigma", "0.004", "--set", "control.correction=bezier", "--set",
                               "control.blend=0.8"])
    assert res.exit_code == 2 and "mfpt.section" in res.output and "Traceback" not in res.output, res.output
