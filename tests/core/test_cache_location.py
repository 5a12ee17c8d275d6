"""Where copwalk's kernels are cached, and what importing copwalk leaves alone (copwalk/core/jit.py,
copwalk/threads.py): importing an analysis sets no environment variable and no BLAS limit in a user's
session, while copwalk's own kernels still cache into ~/.cache/copwalk/numba/<hash of the core sources>/
and its CLI and pool workers run BLAS on one thread."""

from __future__ import annotations

import json
import os
import shutil
import subprocess
import sys
from pathlib import Path

ROOT = Path(__file__).resolve().parents[2]
BLAS = ("OPENBLAS_NUM_THREADS", "OMP_NUM_THREADS", "MKL_NUM_THREADS")


def _env(tmp_path: Path, pythonpath: Path = ROOT, **extra) -> dict:
    """A fresh session's environment: no numba cache folder, no BLAS thread count, the cache home in
    ``tmp_path``."""
    env = {k: v for k, v in os.environ.items() if k not in ("NUMBA_CACHE_DIR", *BLAS)}
    env["PYTHONPATH"] = str(pythonpath)
    env["XDG_CACHE_HOME"] = str(tmp_path / "cache-home")
    env.update(extra)
    return env


def _run(code: str, env: dict, cwd: Path) -> dict:
    out = subprocess.run([sys.executable, "-c", code], env=env, cwd=cwd, capture_output=True, text=True)
    assert out.returncode == 0, out.stderr[-3000:]
    return json.loads(out.stdout.strip().splitlines()[-1])


BLAS_THREADS = (
    "def blas_threads():\n"
    "    from threadpoolctl import threadpool_info\n"
    "    return sorted(i['num_threads'] for i in threadpool_info() if i['user_api'] == 'blas')\n"
)


def test_importing_an_analysis_leaves_the_session_alone(tmp_path):
    """No NUMBA_CACHE_DIR, no BLAS variable, the same BLAS threads, and a user's own cached function
    stays in numba's default place (its __pycache__), not in copwalk's folder."""
    user = tmp_path / "user_module.py"
    user.write_text("from numba import njit\n\n@njit(cache=True)\ndef twice(x):\n    return 2.0 * x\n")
    code = (
        "import json, os\n"
        "import numpy\n" + BLAS_THREADS +
        "before = blas_threads()\n"
        "import copwalk.analysis.poincare\n"
        "from copwalk.core import biped\n"
        "import numba.core.config\n"
        "import user_module\n"
        "print(json.dumps({'env': sorted(k for k in ('NUMBA_CACHE_DIR', *%r) if k in os.environ),\n"
        "                  'numba_cache_dir': numba.core.config.CACHE_DIR,\n"
        "                  'before': before, 'after': blas_threads(),\n"
        "                  'user': user_module.twice._cache.cache_path,\n"
        "                  'core': biped.link_angles._cache.cache_path}))\n" % (BLAS,)
    )
    env = _env(tmp_path)
    env["PYTHONPATH"] = os.pathsep.join([str(ROOT), str(tmp_path)])
    got = _run(code, env, tmp_path)
    assert got["env"] == [] and got["numba_cache_dir"] == ""
    assert got["after"] == got["before"] and (max(got["before"]) > 1 or os.cpu_count() == 1)
    assert Path(got["user"]) == tmp_path / "__pycache__"
    assert Path(got["core"]).is_relative_to(tmp_path / "cache-home" / "copwalk" / "numba")


def test_kernels_cache_in_the_hashed_folder_and_load_without_numbas_refresh(tmp_path):
    """A kernel compiled in a fresh session writes its files under $XDG_CACHE_HOME/copwalk/numba/<hash>/
    (the folder copwalk.compile reads); the next session loads it from there, bit for bit, without
    importing numba's lowering registries (the lighter load of CoreFunctionCache)."""
    code = (
        "import json, sys\n"
        "import numpy as np\n"
        "from copwalk.compile import cache_folder\n"
        "from copwalk.core import biped\n"
        "b = biped.link_angles(np.array([0.1, 3.0, 0.7, 2.3, 0.4]))\n"
        "print(json.dumps({'b': [float(v).hex() for v in b], 'hits': sum(biped.link_angles.stats.cache_hits.values()),\n"
        "                  'registries': 'numba.np.arraymath' in sys.modules, 'folder': str(cache_folder())}))\n"
    )
    env = _env(tmp_path)
    cold = _run(code, env, tmp_path)
    folder = Path(cold["folder"])
    assert folder.parent.parent == tmp_path / "cache-home" / "copwalk" / "numba"
    assert cold["hits"] == 0 and cold["registries"]  # compiled here: numba's compiler refreshed its context
    names = sorted(p.name for p in folder.iterdir())
    assert any(n.startswith("biped.link_angles-") and n.endswith(".nbi") for n in names), names
    assert any(n.startswith("biped.link_angles-") and n.endswith(".nbc") for n in names), names
    warm = _run(code, env, tmp_path)
    assert warm["hits"] == 1 and warm["b"] == cold["b"] and warm["folder"] == cold["folder"]
    assert not warm["registries"]


def test_an_edit_of_a_core_source_moves_the_cache_folder(tmp_path):
    """The folder is keyed on the core sources: a copy of copwalk with one core file edited caches its
    kernels elsewhere, and copwalk.compile (which does not import numba) names the same folder."""
    copy = tmp_path / "tree"
    shutil.copytree(ROOT / "copwalk", copy / "copwalk", ignore=shutil.ignore_patterns("__pycache__"))
    code = (
        "import json\n"
        "from copwalk.compile import cache_root\n"
        "from copwalk.core import biped\n"
        "print(json.dumps({'root': str(cache_root()), 'kernel': biped.link_angles._cache.cache_path}))\n"
    )
    original = _run(code, _env(tmp_path, copy), tmp_path)
    assert Path(original["kernel"]).parent == Path(original["root"])
    with open(copy / "copwalk" / "core" / "path.py", "a", encoding="utf-8") as f:
        f.write("\n# an edit\n")
    edited = _run(code, _env(tmp_path, copy), tmp_path)
    assert Path(edited["kernel"]).parent == Path(edited["root"])
    assert edited["root"] != original["root"]
    assert Path(edited["root"]).parent == Path(original["root"]).parent == tmp_path / "cache-home" / "copwalk" / "numba"


def test_the_cli_and_the_pool_workers_run_blas_on_one_thread(tmp_path):
    """copwalk's own processes: the command line sets one BLAS thread before numpy loads (children
    inherit it), the pool initializer limits a BLAS already loaded; a thread count the user set stays."""
    code = (
        "import json, os\n" + BLAS_THREADS +
        "from copwalk.cli import main\n"
        "try:\n"
        "    main(['config', '--help'])\n"
        "except SystemExit:\n"
        "    pass\n"
        "cli = {v: os.environ.get(v) for v in %r}\n"
        "import numpy\n"
        "print(json.dumps({'cli': cli, 'threads': blas_threads()}))\n" % (BLAS,)
    )
    got = _run(code, _env(tmp_path), tmp_path)
    assert got["cli"] == dict.fromkeys(BLAS, "1") and set(got["threads"]) == {1}
    user = _run(code, _env(tmp_path, OMP_NUM_THREADS="2"), tmp_path)
    assert user["cli"] == {"OPENBLAS_NUM_THREADS": None, "OMP_NUM_THREADS": "2", "MKL_NUM_THREADS": None}
    worker = (
        "import json, os\n"
        "import numpy\n" + BLAS_THREADS +
        "before = blas_threads()\n"
        "from copwalk.sweep import init_worker\n"
        "init_worker()\n"
        "print(json.dumps({'before': before, 'after': blas_threads(), 'numba': os.environ['NUMBA_NUM_THREADS']}))\n"
    )
    got = _run(worker, _env(tmp_path), tmp_path)
    assert got["numba"] == "1" and set(got["after"]) == {1}
    assert max(got["before"]) > 1 or os.cpu_count() == 1  # the limit is the initializer's, not the default


def test_a_numba_cache_dir_the_user_set_holds_the_kernels(tmp_path):
    """$NUMBA_CACHE_DIR, if the user sets it, replaces copwalk's folder (numba's layout inside), and
    copwalk.compile looks there too."""
    code = (
        "import json\n"
        "from copwalk.compile import cache_folder\n"
        "from copwalk.core import biped\n"
        "print(json.dumps({'kernel': biped.link_angles._cache.cache_path, 'folder': str(cache_folder())}))\n"
    )
    got = _run(code, _env(tmp_path, NUMBA_CACHE_DIR=str(tmp_path / "mine")), tmp_path)
    assert got["kernel"] == got["folder"] and Path(got["kernel"]).parent == tmp_path / "mine"
