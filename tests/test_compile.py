"""Compile visibility: the cold-cache test finds numba's folder without numba, the notice comes once just
before a real compile, `copwalk compile` warms everything, and poincare never touches the hybrid
integrator."""

from __future__ import annotations

import io
import os
import subprocess
import sys
import time
from pathlib import Path

import pytest
from click.testing import CliRunner

from copwalk import compile as cc
from copwalk.cli import main

ROOT = Path(__file__).resolve().parents[1]
CLI = [sys.executable, "-c", "from copwalk.cli import main; main()"]
HYBRID_MODULES = ("hybrid", "closed_loop", "dopri", "resets", "variational")


def _env(**extra) -> dict:
    env = {k: v for k, v in os.environ.items() if k != "COPWALK_COMPILE_NOTICE"}
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), env.get("PYTHONPATH", "")]).rstrip(os.pathsep)
    env.update(extra)
    return env


def test_cache_root_is_the_folder_copwalk_core_chooses(tmp_path):
    """Without NUMBA_CACHE_DIR, copwalk.core names the folder after a hash of its sources and its
    kernels' cache locator uses it; copwalk.compile finds the same one without importing numba."""
    code = ("import os, sys\n"
            "from copwalk.compile import cache_root\n"
            "mine = str(cache_root())\n"
            "assert 'numba' not in sys.modules and 'numpy' not in sys.modules\n"
            "import copwalk.core\n"
            "from copwalk.core import biped\n"
            "kernel = os.path.dirname(biped.link_angles._cache.cache_path)\n"
            "print(mine == str(copwalk.core.cache_root()) == kernel, mine)\n")
    env = _env(XDG_CACHE_HOME=str(tmp_path))
    env.pop("NUMBA_CACHE_DIR", None)
    out = subprocess.run([sys.executable, "-c", code], env=env, capture_output=True, text=True, check=True)
    same, folder = out.stdout.split()
    assert same == "True" and folder.startswith(str(tmp_path / "copwalk" / "numba"))


def test_cache_folder_is_numbas():
    from copwalk.core import biped

    biped.link_angles(biped.T_OFFSET.copy())  # compiled or loaded: its cache object now exists
    assert Path(biped.link_angles._cache._cache_path) == cc.cache_folder()


def test_every_marker_is_a_cached_kernel_of_the_core():
    """A renamed kernel would silently drop out of the cold-cache test: rename the marker too."""
    import importlib

    from numba.core.caching import FunctionCache
    from numba.core.registry import CPUDispatcher

    for group in cc.GROUPS:
        for module, kernel in group.markers:
            obj = getattr(importlib.import_module(f"copwalk.core.{module}"), kernel, None)
            assert isinstance(obj, CPUDispatcher), f"{group.name}: copwalk.core.{module}.{kernel}"
            assert isinstance(obj._cache, FunctionCache), f"{module}.{kernel} has no cache=True"
            assert cc._defined(module, kernel)
    for command, groups in cc.COMMAND_GROUPS.items():
        assert set(groups) <= set(cc.GROUP), command


def test_cold_and_warm_from_index_files(tmp_path, monkeypatch):
    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))
    assert [g.name for g in cc.cold_groups()] == [g.name for g in cc.GROUPS]
    folder = cc.cache_folder()
    folder.mkdir(parents=True)
    tag = f"py{sys.version_info[0]}{sys.version_info[1]}"
    for module, kernel in cc.GROUP["model"].markers:
        (folder / f"{module}.{kernel}-10.{tag}.nbi").write_bytes(b"")
    assert [g.name for g in cc.cold_groups()] == ["reduced", "hybrid", "rough"]
    assert cc.cold_groups(["model"]) == []
    # an index older than its source is stale: numba would compile again
    old = time.time() - 10 * 365 * 86400
    module, kernel = cc.GROUP["model"].markers[0]
    os.utime(folder / f"{module}.{kernel}-10.{tag}.nbi", (old, old))
    assert [g.name for g in cc.cold_groups(["model"])] == ["model"]
    assert cc.estimate(cc.cold_groups(cc.COMMAND_GROUPS["poincare"])) == cc.estimate(cc.GROUPS[:2])


def test_notice_prints_once_just_before_a_real_compile(tmp_path, monkeypatch):
    import numpy as np
    from numba import njit

    monkeypatch.setenv("NUMBA_CACHE_DIR", str(tmp_path))  # everything looks cold
    monkeypatch.setenv("COPWALK_COMPILE_NOTICE", "1")
    stream = io.StringIO()
    try:
        assert cc.arm_notice("poincare", stream=stream)
        assert stream.getvalue() == ""  # nothing yet: no compile has started

        @njit  # a new function: a real compile, which fires numba:compile
        def twice(x):
            return 2 * x

        twice(1.0)
        twice(np.ones(2))  # a second compile: no second notice
        expected = cc.NOTICE.format(seconds=cc.estimate(cc.cold_groups(cc.COMMAND_GROUPS["poincare"])))
        assert stream.getvalue() == expected + "\n"
        assert expected.startswith("compiling copwalk's numerical kernels (once, about ") and expected.endswith(" s)…")
    finally:
        cc.disarm_notice()
    monkeypatch.setenv("COPWALK_COMPILE_NOTICE", "0")
    assert not cc.arm_notice("poincare")


def test_poincare_does_not_compile_or_load_the_hybrid_integrator():
    """In a fresh process, `copwalk poincare` calls no kernel of the full-order loop: none of them is
    compiled, nor even loaded from the cache."""
    code = ("import importlib, pkgutil\n"
            "from click.testing import CliRunner\n"
            "from copwalk.cli import main\n"
            "r = CliRunner().invoke(main, ['poincare', '--no-save', '--set', 'analysis.grid=100',\n"
            "                              '--set', 'analysis.phase_curves=2', '--set', 'analysis.map_samples=4'])\n"
            "assert r.exit_code == 0, r.output\n"
            "import copwalk.core as core\n"
            "from numba.core.registry import CPUDispatcher\n"
            "used = set()\n"
            "for m in pkgutil.iter_modules(core.__path__):\n"
            "    mod = importlib.import_module('copwalk.core.' + m.name)\n"
            "    for name, obj in vars(mod).items():\n"
            "        if isinstance(obj, CPUDispatcher) and obj.__module__ == mod.__name__ and obj.signatures:\n"
            "            used.add(m.name)\n"
            "print(' '.join(sorted(used)))\n")
    out = subprocess.run([sys.executable, "-c", code], env=_env(), capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-2000:]
    used = set(out.stdout.split())
    assert {"biped", "zd_laws"} <= used  # the zero dynamics' entries (copwalk.core.zd_laws)
    assert not used & set(HYBRID_MODULES), used


def test_quiet_commands_do_not_arm_the_notice(monkeypatch, tmp_path):
    monkeypatch.setenv("COPWALK_COMPILE_NOTICE", "1")
    calls = []
    monkeypatch.setattr(cc, "arm_notice", lambda command, stream=None: calls.append(command) or False)
    CliRunner().invoke(main, ["sweep", str(tmp_path / "missing.yaml"), "--quiet"])
    CliRunner().invoke(main, ["config", "--set", "sim.steps=0"])
    CliRunner().invoke(main, ["poincare", "--full-order", "--set", "sim.steps=0"])
    assert calls == ["config", "poincare --full-order"]


@pytest.mark.slow
def test_cold_cache_prints_the_notice_then_the_result(tmp_path):
    """`copwalk config` in an empty cache: the notice on stderr before compiling, the YAML on stdout;
    run again, no notice. Then `copwalk compile` in the same cache compiles the rest with a line per
    group (about 100 s CPU cold: slow)."""
    env = _env(NUMBA_CACHE_DIR=str(tmp_path / "cache"))
    first = subprocess.run([*CLI, "config"], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert first.returncode == 0, first.stderr
    model = cc.estimate([cc.GROUP["model"]])
    assert first.stderr == f"compiling copwalk's numerical kernels (once, about {model} s)…\n"
    assert first.stdout.startswith("# copwalk ")
    again = subprocess.run([*CLI, "config"], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert again.returncode == 0 and again.stderr == "" and again.stdout == first.stdout
    warm = subprocess.run([*CLI, "compile"], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert warm.returncode == 0, warm.stderr
    lines = warm.stderr.splitlines()
    rest = cc.estimate([cc.GROUP["reduced"], cc.GROUP["hybrid"]])
    assert lines[0] == f"compiling copwalk's numerical kernels (once, about {rest} s)…"
    assert lines[1].split()[:4] == ["model", "loaded", "from", "the"]
    assert lines[2].split()[:2] == ["reduced", "compiled"] and lines[3].split()[:2] == ["hybrid", "compiled"]
    quiet = subprocess.run([*CLI, "compile", "-q"], env=env, capture_output=True, text=True, cwd=tmp_path)
    assert quiet.returncode == 0 and quiet.stderr == "" and quiet.stdout == ""
    assert cc.cold_groups() is not None
    probe = subprocess.run([sys.executable, "-c", "from copwalk.compile import cold_groups; print(cold_groups())"],
                           env=env, capture_output=True, text=True, check=True)
    assert probe.stdout.strip() == "[]"


def test_an_unknown_group_is_an_error():
    """The workloads are chosen by name, none falls through to another group's (the hybrid loop's)."""
    with pytest.raises(ValueError, match="no kernel group 'toe'"):
        cc._workload("toe")
    assert {g.name for g in cc.GROUPS} == {"model", "reduced", "hybrid", "rough"}
