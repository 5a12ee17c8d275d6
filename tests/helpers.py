"""Helpers shared by the test modules (not fixtures: those are in tests/conftest.py)."""

from __future__ import annotations

import sys
from pathlib import Path

import h5py
import numpy as np

from copwalk.sweep import SweepResult

FAST = {"analysis": {"grid": 200, "phase_curves": 3, "map_samples": 10}}  # poincare in ~7 ms per cell
CLI = [sys.executable, "-c", "from copwalk.cli import main; main()"]


def write_spec(folder: Path, text: str, name: str = "spec.yaml") -> Path:
    path = folder / name
    path.write_text(text)
    return path


POINCARE_SPEC = """\
base:
  analysis: {grid: 200, phase_curves: 3, map_samples: 10}
analysis: poincare
axes:
  - key: cop.start
    linspace: [-0.06, 0.08, %d]
  - key: cop.end
    values: [0.1, 0.18, 0.21]    # 0.21 m is beyond the toe: invalid cells
"""


def datasets(path: Path) -> dict[str, bytes]:
    """Every dataset of a file as raw bytes (bit-for-bit comparison), by HDF5 path."""
    out = {}
    with h5py.File(path, "r") as f:
        def visit(name, obj):
            if isinstance(obj, h5py.Dataset):
                out[name] = obj[()].tobytes()
        f.visititems(visit)
    return out


def same_result(a: SweepResult, b: SweepResult) -> None:
    assert a.status.tobytes() == b.status.tobytes()
    assert a.done.tobytes() == b.done.tobytes()
    assert list(a.config_hash) == list(b.config_hash)
    assert list(a.message) == list(b.message)
    assert a.data.keys() == b.data.keys()
    for name in a.data:
        assert a.data[name].tobytes() == b.data[name].tobytes(), name


MIN_VARIANCE = 1e-3  # grey-level variance (0..1 scale) of a figure that shows something


def not_blank(path) -> float:
    """The grey-level variance of an image file (asserting it is above MIN_VARIANCE)."""
    import matplotlib.image as mpimg

    img = mpimg.imread(str(path))
    grey = img[..., :3].mean(axis=-1) if img.ndim == 3 else img
    if grey.dtype.kind in "ui":
        grey = grey / 255.0
    var = float(np.var(grey))
    assert var > MIN_VARIANCE, f"{path} looks blank (variance {var:.2e})"
    return var
