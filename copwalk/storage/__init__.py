"""HDF5 result files (h5py): one self-describing file per analysis, layout in docs/hdf5.md.

Every file carries, as root attributes, ``format`` (``copwalk-poincare``, ``copwalk-simulate``,
``copwalk-sweep``), ``format_version``, ``copwalk_version``, ``created`` (UTC, ISO 8601), ``config``
(the resolved configuration as YAML) and ``config_hash`` (:func:`write_header`, for every kind).
Datasets carry a ``units`` attribute (:func:`put`), scalars a ``<name>_units`` one (:func:`put_attrs`).
Every file is written by :func:`atomic_h5`: to a temporary name in the destination folder, renamed
into place only when complete, so an interrupted run never leaves a half-written result under the
requested name.
"""

from __future__ import annotations

import contextlib
import datetime as _dt
import io
import os
from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np

FORMAT_VERSION = 1


from copwalk.errors import ResultFileError  # noqa: E402  (re-exported: copwalk.storage.ResultFileError)


def copwalk_version() -> str:
    from copwalk import __version__

    return __version__


from copwalk.storage.safety import PART_SUFFIX, remove_stale_parts, write_bytes  # noqa: E402,F401


@contextlib.contextmanager
def atomic_h5(path: str | os.PathLike, *, update: bool = False, exclusive: bool = False):
    """Build an HDF5 file in memory; write it to ``path`` only if the block succeeds.

    The image is written by :func:`copwalk.storage.safety.write_bytes`: free space checked, a
    temporary ``.<name>.<pid>.<random>.part`` (those of killed processes are removed), fsync, rename,
    so that a failure (no space, a file-size limit, no permission) is one
    :class:`~copwalk.errors.WriteFailure` line and leaves no file. HDF5 itself never meets a failing
    disk. ``update``: the block starts from a copy of the existing file (a group added to a finished
    result leaves the original as it was if interrupted). ``exclusive``: never replace a file that
    appeared at ``path`` meanwhile (``FileExistsError``). The one writer of every result file.
    """
    path = Path(path)
    from copwalk.storage.safety import check_output_path

    check_output_path(path)
    buf = io.BytesIO()
    if update:
        try:
            buf.write(path.read_bytes())
        except OSError as exc:
            raise ResultFileError(f"{path}: cannot read ({exc.strerror or exc})") from None
        buf.seek(0)
    with h5py.File(buf, "r+" if update else "w") as f:
        yield f
    write_bytes(path, buf.getbuffer(), exclusive=exclusive)


def write_header(f: h5py.File, kind: str, config_yaml: str, config_hash: str) -> None:
    """The root attributes every copwalk result file starts with (docs/hdf5.md)."""
    f.attrs["format"] = f"copwalk-{kind}"
    f.attrs["format_version"] = FORMAT_VERSION
    f.attrs["copwalk_version"] = copwalk_version()
    f.attrs["created"] = _dt.datetime.now(_dt.timezone.utc).isoformat(timespec="seconds")
    f.attrs["config"] = config_yaml
    f.attrs["config_hash"] = config_hash


def put(group: h5py.Group, name: str, data, units: str = "", description: str = "",
        compress: bool = True) -> h5py.Dataset:
    """A dataset with its units (and a description) as attributes; gzip above 1024 values if
    ``compress``, else contiguous and written in full (storage allocated at creation)."""
    arr = np.asarray(data)
    kwargs = {"compression": "gzip", "compression_opts": 4} if compress and arr.size > 1024 else {}
    ds = group.create_dataset(name, data=arr, **kwargs)
    ds.attrs["units"] = units
    if description:
        ds.attrs["description"] = description
    return ds


def put_attrs(obj, values: Mapping[str, object], table: Mapping[str, tuple[str, type]]) -> None:
    """The scalars of ``table`` ({name: (units, type)}) as attributes of ``obj``, from ``values``, each
    with a ``<name>_units`` attribute where it has units."""
    for key, (units, _) in table.items():
        obj.attrs[key] = values[key]
        if units:
            obj.attrs[f"{key}_units"] = units


def read_attrs(obj, table: Mapping[str, tuple[str, type]]) -> dict:
    """The scalars of ``table`` read back from the attributes of ``obj``, each as its type."""
    return {key: kind(get_attr(obj, key)) for key, (_, kind) in table.items()}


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


class FileBusy(ResultFileError):
    """The file is open for writing in another process (HDF5 file lock)."""


def h5_open_error(path: str | os.PathLike, exc: OSError) -> ResultFileError:
    """The one-line diagnosis of an HDF5 file that does not open: truncated, locked or not HDF5."""
    text = " ".join(str(exc).split())
    low = text.lower()
    if isinstance(exc, BlockingIOError) or "unable to lock file" in low or "errno = 11" in low:
        return FileBusy(f"{path}: the file is open in another process (HDF5 file lock); "
                        "is another copwalk command writing it?")
    if "truncated file" in low:
        return ResultFileError(f"{path}: truncated or damaged HDF5 file (it is shorter than its header says); "
                               "delete it and run again")
    if "file signature not found" in low:
        return ResultFileError(f"{path}: not an HDF5 file (no HDF5 signature)")
    if getattr(exc, "errno", None) is not None:
        from copwalk.storage.safety import cause

        return ResultFileError(f"{path}: cannot open: {cause(exc)}")
    return ResultFileError(f"{path}: damaged HDF5 file ({text[:200]})")


def open_h5(path: str | os.PathLike, mode: str = "r") -> h5py.File:
    """Open an HDF5 file, any failure turned into one ResultFileError line (:func:`h5_open_error`)."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(f"{path}: no such file")
    if path.is_dir():
        raise ResultFileError(f"{path}: is a folder, not a result file")
    try:
        return h5py.File(path, mode)
    except OSError as exc:
        raise h5_open_error(path, exc) from None


def check_version(f: h5py.File, path) -> int:
    """The file's ``format_version``; refuse one newer than this copwalk reads (naming both)."""
    raw = f.attrs.get("format_version", 0)
    try:
        version = int(raw)
    except (TypeError, ValueError):
        raise ResultFileError(f"{path}: format_version {raw!r} is not a number") from None
    if version > FORMAT_VERSION:
        raise ResultFileError(f"{path}: written in format version {version}, newer than the version "
                              f"{FORMAT_VERSION} this copwalk {copwalk_version()} reads; upgrade copwalk")
    return version


def result_kind(path: str | os.PathLike) -> str:
    """'poincare', 'simulate', 'sweep', 'push' or 'mfpt' from the file's ``format`` attribute (its version checked)."""
    path = Path(path)
    with open_h5(path) as f:
        fmt = f.attrs.get("format", "")
        fmt = fmt.decode("utf-8", "replace") if isinstance(fmt, bytes) else str(fmt)
        if not fmt.startswith("copwalk-"):
            raise ResultFileError(f"{path}: not a copwalk result file (no 'format' attribute)")
        check_version(f, path)
    return fmt.removeprefix("copwalk-")


_READERS = {  # result kind -> (module, function)
    "poincare": ("copwalk.storage.poincare", "read_poincare"),
    "simulate": ("copwalk.storage.simulate", "read_simulation"),
    "sweep": ("copwalk.storage.sweep", "read_sweep"),
    "optimize": ("copwalk.storage.optimize", "read_optimize"),
    "push": ("copwalk.storage.robustness", "read_push"),
    "mfpt": ("copwalk.storage.robustness", "read_mfpt"),
}


def read_result(path: str | os.PathLike):
    """Read any copwalk result file back as its result object."""
    import importlib

    kind = result_kind(path)
    if kind not in _READERS:
        raise ResultFileError(f"{path}: unknown result format 'copwalk-{kind}'")
    module, name = _READERS[kind]
    try:
        return getattr(importlib.import_module(module), name)(path)
    except ResultFileError:
        raise
    except (KeyError, ValueError, TypeError, IndexError, OSError) as exc:  # contents that do not parse
        text = " ".join(str(exc).strip("\"'").split())[:200]
        raise ResultFileError(f"{path}: damaged {kind} file ({type(exc).__name__}: {text})") from None
