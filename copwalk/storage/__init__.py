"""HDF5 result files (h5py): one self-describing file per analysis, layout in docs/hdf5.md.

Every file carries, as root attributes, ``format`` (``copwalk-poincare``, ``copwalk-simulate``,
``copwalk-sweep``), ``format_version``, ``copwalk_version``, ``created`` (UTC, ISO 8601), ``config``
(the resolved configuration as YAML) and ``config_hash``. Datasets carry a ``units`` attribute.
A file is written to a temporary name in the destination folder and renamed into place, so an
interrupted run never leaves a half-written result under the requested name.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import os
import tempfile
from pathlib import Path

import h5py
import numpy as np

FORMAT_VERSION = 1


from copwalk.errors import ResultFileError  # noqa: E402  (re-exported: copwalk.storage.ResultFileError)


def copwalk_version() -> str:
    from copwalk import __version__

    return __version__


@contextlib.contextmanager
def atomic_h5(path: str | os.PathLike):
    """Open a temporary HDF5 file beside ``path``; rename it to ``path`` only if the block succeeds."""
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.", suffix=".part", dir=path.parent)
    except OSError as exc:
        raise ResultFileError(f"{path}: cannot write here ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        with h5py.File(tmp, "w") as f:
            yield f
        umask = os.umask(0)
        os.umask(umask)
        os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make results private to their writer
        os.replace(tmp, path)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def write_header(f: h5py.File, kind: str, config_yaml: str, config_hash: str) -> None:
    f.attrs["format"] = f"copwalk-{kind}"
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["copwalk_version"] = copwalk_version()
    f.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    f.attrs["config"] = config_yaml
    f.attrs["config_hash"] = config_hash


def put(group: h5py.Group, name: str, data, units: str = "", description: str = "") -> h5py.Dataset:
    """A dataset with its units (and a description) as attributes."""
    arr = np.asarray(data)
    kwargs = {"compression": "gzip", "compression_opts": 4} if arr.size > 1024 else {}
    ds = group.create_dataset(name, data=arr, **kwargs)
    ds.attrs["units"] = units
    if description:
        ds.attrs["description"] = description
    return ds


def get(group: h5py.Group, name: str) -> np.ndarray:
    """Read a dataset, or raise ResultFileError naming it."""
    if name not in group:
        raise ResultFileError(f"{group.file.filename}: dataset '{group.name.rstrip('/')}/{name}' is missing")
    return group[name][()]


def group(parent: h5py.Group, name: str) -> h5py.Group:
    """A sub-group, or raise ResultFileError naming it."""
    if name not in parent:
        raise ResultFileError(f"{parent.file.filename}: group '{parent.name.rstrip('/')}/{name}' is missing")
    return parent[name]


def get_attr(obj, name: str):
    if name not in obj.attrs:
        raise ResultFileError(f"{obj.file.filename}: attribute '{name}' of '{obj.name}' is missing")
    value = obj.attrs[name]
    return value.decode() if isinstance(value, bytes) else value


def result_kind(path: str | os.PathLike) -> str:
    """'poincare', 'simulate' or 'sweep' from the file's ``format`` attribute."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(f"{path}: no such file")
    try:
        with h5py.File(path, "r") as f:
            fmt = str(f.attrs.get("format", ""))
    except OSError as exc:
        raise ResultFileError(f"{path}: not an HDF5 file ({exc})") from None
    if not fmt.startswith("copwalk-"):
        raise ResultFileError(f"{path}: not a copwalk result file (no 'format' attribute)")
    return fmt.removeprefix("copwalk-")


def read_result(path: str | os.PathLike):
    """Read any copwalk result file back as its result object."""
    kind = result_kind(path)
    if kind == "poincare":
        from copwalk.storage.poincare import read_poincare

        return read_poincare(path)
    if kind == "simulate":
        from copwalk.storage.simulate import read_simulation

        return read_simulation(path)
    if kind == "sweep":
        from copwalk.storage.sweep import read_sweep

        return read_sweep(path)
    raise ResultFileError(f"{path}: unknown result format 'copwalk-{kind}'")
