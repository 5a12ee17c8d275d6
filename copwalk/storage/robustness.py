"""`copwalk push` and `copwalk mfpt` result files (formats ``copwalk-push``, ``copwalk-mfpt``; layout in
docs/robustness.md). Each file holds one or more results (law 1, law 2 at several K_vs, several sigma),
one group each, ``/curves/<i>`` or ``/chains/<i>``, with the resolved config of that result as an
attribute; the root carries the base config (the header of docs/hdf5.md).
"""

from __future__ import annotations

import dataclasses
import math
import os

import h5py
import numpy as np

from copwalk.analysis.mfpt import MfptResult
from copwalk.analysis.push import PushCurve
from copwalk.storage import ResultFileError, atomic_h5, get, get_attr, group, put, write_header

_UNITS = {  # dataset or attribute: units
    "phases": "", "forward": "N s", "backward": "N s", "max_impulse": "N s", "tolerance": "N s", "angle": "deg",
    "edges": "1/s", "centres": "1/s", "sigma": "m", "slope": "deg", "mfpt": "steps", "resolvable_bound": "steps",
    "expected_steps": "steps", "stationary_mean": "1/s", "cycle_sdot0": "1/s", "start_expected_steps": "steps",
    "mc_steps": "steps",
}


def _write(f, name: str, results, kind_cls) -> None:
    top = f.create_group(name)
    for i, res in enumerate(results):
        g = top.create_group(str(i))
        for fl in dataclasses.fields(kind_cls):
            v = getattr(res, fl.name)
            if fl.name == "config_yaml":
                g.attrs["config"] = v
            elif isinstance(v, np.ndarray):
                put(g, fl.name, v, _UNITS.get(fl.name, ""))
            else:
                g.attrs[fl.name] = v
                if _UNITS.get(fl.name):
                    g.attrs[f"{fl.name}_units"] = _UNITS[fl.name]


def _read(f, kind: str, name: str, kind_cls) -> list:
    """The ``kind`` file's list of ``kind_cls`` results under /name (ResultFileError for another format)."""
    if str(get_attr(f, "format")) != f"copwalk-{kind}":
        raise ResultFileError(f"{f.filename}: not a copwalk {kind} file")
    top = group(f, name)
    out = []
    for key in sorted(top, key=int):
        g = top[key]
        values = {}
        for fl in dataclasses.fields(kind_cls):
            if fl.name == "config_yaml":
                values[fl.name] = str(get_attr(g, "config"))
            elif fl.name in g:
                values[fl.name] = get(g, fl.name)
            else:
                v = get_attr(g, fl.name)
                values[fl.name] = v.item() if isinstance(v, np.generic) else v
        out.append(kind_cls(**values))
    return out


def write_push(path: str | os.PathLike, curves: list[PushCurve], config_yaml: str, config_hash: str) -> None:
    with atomic_h5(path) as f:
        write_header(f, "push", config_yaml, config_hash)
        _write(f, "curves", curves, PushCurve)


def read_push(path: str | os.PathLike) -> list[PushCurve]:
    with h5py.File(path, "r") as f:
        return _read(f, "push", "curves", PushCurve)


def write_mfpt(path: str | os.PathLike, chains: list[MfptResult], config_yaml: str, config_hash: str) -> None:
    with atomic_h5(path) as f:
        write_header(f, "mfpt", config_yaml, config_hash)
        _write(f, "chains", chains, MfptResult)


def read_mfpt(path: str | os.PathLike) -> list[MfptResult]:
    with h5py.File(path, "r") as f:
        out = _read(f, "mfpt", "chains", MfptResult)
    return [dataclasses.replace(r, mfpt=float(r.mfpt) if r.mfpt is not None else math.inf) for r in out]
