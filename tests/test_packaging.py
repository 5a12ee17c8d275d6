"""`import copwalk` works from any folder, including the parent of a clone named `copwalk`.

The repository is copied (its tracked files, as they are in the working tree) into a temporary
``copwalk/`` folder, installed editable into a throwaway venv that sees this interpreter's packages
(``--system-site-packages``, ``--no-deps``: only copwalk itself is installed), and imported from the
folder that contains the clone, where the clone (no ``__init__.py`` at its top) could be taken as a
namespace package. pyproject.toml's ``package-dir = {"" = "."}`` makes setuptools write a static
``.pth`` path entry instead of its import finder, and the path finder then finds the real package.
"""

from __future__ import annotations

import os
import shutil
import subprocess
import sys
from pathlib import Path

import pytest

ROOT = Path(__file__).resolve().parents[1]


def _copy_tree(dest: Path) -> None:
    """The working tree's files that git tracks or would (not ignored), or the tree less caches and results."""
    try:
        files = subprocess.run(["git", "ls-files", "-z", "--cached", "--others", "--exclude-standard"], cwd=ROOT,
                               capture_output=True, check=True).stdout
    except (OSError, subprocess.CalledProcessError):
        shutil.copytree(ROOT, dest, ignore=shutil.ignore_patterns(".git", "results", "__pycache__", "*.h5", "build",
                                                                  "*.egg-info"))
        return
    for name in files.decode().split("\0"):
        if name and (ROOT / name).is_file():
            (dest / name).parent.mkdir(parents=True, exist_ok=True)
            shutil.copy2(ROOT / name, dest / name)


def test_top_level_layout():
    for name in ("pyproject.toml", "copwalk", "configs", "tests", "results", "README.md"):
        assert (ROOT / name).exists(), name
    assert not (ROOT / "src").exists()
    assert not (ROOT / "copwalk" / "copwalk").exists()


@pytest.mark.slow
def test_import_from_the_parent_of_a_clone_named_copwalk(tmp_path):
    clone = tmp_path / "copwalk"
    _copy_tree(clone)
    venv = tmp_path / "venv"
    subprocess.run([sys.executable, "-m", "venv", "--system-site-packages", str(venv)], check=True)
    python = venv / ("Scripts" if os.name == "nt" else "bin") / "python"
    env = {k: v for k, v in os.environ.items() if k not in ("PYTHONPATH", "PYTHONHOME")}
    install = subprocess.run([str(python), "-m", "pip", "install", "-q", "--no-deps", "--disable-pip-version-check",
                              "-e", str(clone)], env=env, capture_output=True, text=True)
    assert install.returncode == 0, install.stdout[-2000:] + install.stderr[-2000:]
    code = ("import copwalk, sys\n"
            "print(copwalk.__file__)\n"
            "from copwalk import load_config\n"
            "print(load_config().robot.torso.mass)\n")
    for cwd in (tmp_path, clone, tmp_path / "venv"):  # the parent of the clone, the clone, elsewhere
        out = subprocess.run([str(python), "-c", code], cwd=cwd, env=env, capture_output=True, text=True)
        assert out.returncode == 0, f"from {cwd}: {out.stderr[-2000:]}"
        file, mass = out.stdout.split()
        assert Path(file) == clone / "copwalk" / "__init__.py", f"from {cwd}"
        assert float(mass) == 17.05
    script = venv / ("Scripts" if os.name == "nt" else "bin") / "copwalk"
    out = subprocess.run([str(script), "--version"], cwd=tmp_path, env=env, capture_output=True, text=True)
    import copwalk

    assert out.returncode == 0 and out.stdout == f"copwalk {copwalk.__version__}\n", out.stderr
    # the metadata pip recorded is the package's one version (pyproject.toml reads it dynamically)
    meta = subprocess.run([str(python), "-c", "import importlib.metadata as m; print(m.version('copwalk'))"],
                          cwd=tmp_path, env=env, capture_output=True, text=True)
    assert meta.stdout.strip() == copwalk.__version__, meta.stderr
