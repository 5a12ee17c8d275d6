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
import os
import shutil
import tempfile
from collections.abc import Mapping
from pathlib import Path

import h5py
import numpy as np

FORMAT_VERSION = 1


from copwalk.errors import ResultFileError  # noqa: E402  (re-exported: copwalk.storage.ResultFileError)


def copwalk_version() -> str:
    from copwalk import __version__

    return __version__


PART_SUFFIX = ".part"


def _part_pid(path: Path, part: Path) -> int | None:
    """The pid in a temporary name ``.<name>.<pid>.<random>.part`` beside ``path`` (None if another)."""
    middle = part.name[len(f".{path.name}."):-len(PART_SUFFIX)]
    pid = middle.split(".", 1)[0]
    return int(pid) if pid.isdigit() else None


def remove_stale_parts(path: Path) -> None:
    """Delete the temporary files of writes of ``path`` that were killed (their process no longer exists)."""
    for part in path.parent.glob(f".{path.name}.*{PART_SUFFIX}"):
        pid = _part_pid(path, part)
        if pid is None or pid == os.getpid():
            continue
        try:
            os.kill(pid, 0)
        except ProcessLookupError:
            with contextlib.suppress(FileNotFoundError):
                part.unlink()
        except PermissionError:  # alive, someone else's
            pass


def _publish(tmp: str, path: Path, exclusive: bool) -> None:
    umask = os.umask(0)
    os.umask(umask)
    os.chmod(tmp, 0o666 & ~umask)  # mkstemp's 0600 would make results private to their writer
    if not exclusive:
        os.replace(tmp, path)
        return
    try:  # link: never replaces a file that another process created meanwhile (FileExistsError)
        os.link(tmp, path)
    except FileExistsError:
        raise
    except OSError:  # a file system without hard links
        os.replace(tmp, path)
        return
    os.unlink(tmp)


@contextlib.contextmanager
def atomic_h5(path: str | os.PathLike, *, update: bool = False, exclusive: bool = False):
    """Open a temporary HDF5 file beside ``path``; move it to ``path`` only if the block succeeds.

    The temporary name is ``.<name>.<pid>.<random>.part``, so that a later write removes those of
    killed processes. ``update``: the block starts from a copy of the existing file (a group added
    to a finished result leaves the original as it was if interrupted). ``exclusive``: never replace
    a file that appeared at ``path`` meanwhile (``FileExistsError``). The one writer of every
    result file.
    """
    path = Path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        remove_stale_parts(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=PART_SUFFIX, dir=path.parent)
    except OSError as exc:
        raise ResultFileError(f"{path}: cannot write here ({exc.strerror or exc})") from None
    os.close(fd)
    try:
        if update:
            shutil.copy2(path, tmp)
        with h5py.File(tmp, "a" if update else "w") as f:
            yield f
        _publish(tmp, path, exclusive)
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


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


_READERS = {  # result kind -> (module, function)
    "poincare": ("copwalk.storage.poincare", "read_poincare"),
    "simulate": ("copwalk.storage.simulate", "read_simulation"),
    "sweep": ("copwalk.storage.sweep", "read_sweep"),
    "optimize": ("copwalk.storage.optimize", "read_optimize"),
}


def read_result(path: str | os.PathLike):
    """Read any copwalk result file back as its result object."""
    import importlib

    kind = result_kind(path)
    if kind not in _READERS:
        raise ResultFileError(f"{path}: unknown result format 'copwalk-{kind}'")
    module, name = _READERS[kind]
    return getattr(importlib.import_module(module), name)(path)
