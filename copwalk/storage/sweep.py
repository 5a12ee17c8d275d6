"""`copwalk sweep` result files (format ``copwalk-sweep``, layout and crash safety in docs/sweeps.md).

The file is written so that a SIGKILL at any moment leaves it readable and resumable:

1. it is created complete under a temporary name (``.<name>.<pid>.<random>.part``, by
   :func:`copwalk.storage.atomic_h5`): every attribute, group and dataset, each dataset contiguous
   (no chunking, no compression, never resized) and written in full with its fill value (NaN, -1, 0,
   empty), then closed and linked into place under its real name (never over another file);
2. from then on the only writes are raw bytes inside those pre-allocated datasets: for each chunk of
   cells, first the values, status, config hash and message, a flush, then the chunk's ``done`` flags
   (one byte per cell) and another flush. No HDF5 metadata (object headers, B-trees, heaps, attributes)
   changes after creation, so there is nothing that a kill could leave half-updated; HDF5 only sets and
   clears the superblock's one-byte "open for writing" flag, which the version-0 superblock that h5py
   writes by default does not enforce on reopening.

A cell counts as done only if its ``done`` byte is 1, and that byte is written after the cell's data
reached the operating system, so a resumed run recomputes exactly the cells whose flag is 0 and
overwrites whatever part of them had been written. Each of those flushes is followed by an fsync
(``SweepWriter(fsync=True)``, the default), so the flags never reach the disk before their data and a
power cut loses at most the chunk being written (docs/reliability.md; benchmarks/bench_fsync.py).
"""

from __future__ import annotations

import json
import os
from pathlib import Path

import h5py
import numpy as np

from copwalk.errors import WriteFailure
from copwalk.storage.labels import label_sweep
from copwalk.storage import (FileBusy, ResultFileError, atomic_h5, check_version, get_attr, h5_open_error, put,
                             write_header)
from copwalk.sweep import CELLS, PENDING, Axis, ChunkResult, Field, SweepResult, SweepSpec
from copwalk.sweep.registry import empty_values

KIND = "copwalk-sweep"
MESSAGE_DTYPE = "S256"
HASH_DTYPE = "S16"


class SweepMismatchError(ResultFileError):
    """The output file holds another sweep (different spec hash) or is not a sweep file."""


class SweepFileBusy(FileBusy):
    """The output file is open for writing in another process."""


def _create(path: Path, spec: SweepSpec) -> None:
    from copwalk.config import config_hash

    empty = SweepResult.empty(spec)
    n = spec.n_cells
    try:
        with atomic_h5(path, exclusive=True) as f:
            write_header(f, "sweep", empty.config_yaml, config_hash(spec.base))
            f.attrs["spec"] = empty.spec_yaml
            f.attrs["spec_hash"] = spec.spec_hash
            f.attrs["spec_source"] = spec.source
            f.attrs["name"] = spec.name
            f.attrs["analysis"] = spec.analysis
            f.attrs["combine"] = spec.combine
            f.attrs["n_cells"] = n
            f.attrs["shape"] = json.dumps(list(spec.shape))
            f.attrs["labels"] = json.dumps(list(spec.labels))
            axes = f.create_group("axes")
            axes.attrs["count"] = len(spec.axes)
            for j, axis in enumerate(spec.axes):
                g = axes.create_group(f"{j:02d}")
                g.attrs["keys"] = json.dumps(list(axis.keys))
                g.attrs["values"] = json.dumps(list(axis.values))
                num = axis.numeric()
                if num is not None:
                    _dataset(g, "values", num, "", f"values of {axis.name} (the config's units)")
            cells = f.create_group("cells")
            _dataset(cells, "coords", empty.coords, "", "(cell, axis) index of each cell's value on each axis")
            st = _dataset(cells, "status", empty.status, "",
                          "index of the cell's label in the root attribute 'labels'; -1: not computed")
            st.attrs["labels"] = json.dumps(list(spec.labels))
            _dataset(cells, "config_hash", np.zeros(n, dtype=HASH_DTYPE), "",
                     "copwalk.config.config_hash of the cell's resolved config (empty if invalid)")
            _dataset(cells, "message", np.zeros(n, dtype=MESSAGE_DTYPE), "",
                     "UTF-8 message of an invalid or error cell (at most 255 bytes)")
            _dataset(cells, "done", np.zeros(n, dtype=np.uint8), "",
                     "1 once the cell's data is written (written last, after a flush)")
            results = f.create_group("results")
            for fld in spec.fields:
                _dataset(results, fld.name, empty.data[fld.name], fld.units, fld.description)
            label_sweep(f, spec)  # the root grid view for xarray (virtual datasets over the flat ones)
    except FileExistsError:
        raise SweepFileBusy(f"{path}: created by another process meanwhile") from None


def _dataset(group: h5py.Group, name: str, data: np.ndarray, units: str = "", description: str = ""):
    """A contiguous, uncompressed dataset written in full at creation (so its storage is allocated)."""
    return put(group, name, data, units, description, compress=False)


def _open(path: Path, mode: str) -> h5py.File:
    try:
        f = h5py.File(path, mode)
    except OSError as exc:
        err = h5_open_error(path, exc)
        if isinstance(err, FileBusy):
            raise SweepFileBusy(f"{path}: the file is open in another process (HDF5 file lock); "
                                "is another copwalk sweep writing it?") from None
        raise err from None
    try:
        check_version(f, path)
    except ResultFileError:
        f.close()
        raise
    return f


def file_size(spec: SweepSpec) -> int:
    """Bytes of the pre-allocated sweep file of ``spec`` (its datasets; the metadata is a few kB)."""
    n = spec.n_cells
    per_cell = len(spec.axes) * 4 + 1 + 16 + 256 + 1  # coords, status, config hash, message, done
    width = max(spec.step_width, 1)
    for fld in spec.fields:
        per_cell += 8 * (width if fld.per_step else 1)
    return n * per_cell + 64 * 1024 + 8 * sum(len(a) for a in spec.axes)


def check_sweep_file(path: str | os.PathLike, spec: SweepSpec) -> np.ndarray:
    """The ``done`` flags of an existing sweep file of ``spec``; raise SweepMismatchError otherwise."""
    path = Path(path)
    try:
        f = _open(path, "r")
    except ResultFileError as exc:
        if "not an HDF5 file" not in str(exc):
            raise
        raise SweepMismatchError(f"{path}: exists and is not a copwalk sweep file (not HDF5); refusing to "
                                 "overwrite it (use another -o PATH, or --force)") from None
    with f:
        fmt = str(f.attrs.get("format", ""))
        if fmt != KIND:
            what = f"a {fmt} file" if fmt.startswith("copwalk-") else "not a copwalk sweep file"
            raise SweepMismatchError(f"{path}: exists and is {what}; refusing to overwrite it (use another -o PATH, or --force)")
        stored = str(get_attr(f, "spec_hash"))
        if stored != spec.spec_hash:
            source = get_attr(f, "spec_source") if "spec_source" in f.attrs else "?"
            raise SweepMismatchError(
                f"{path}: holds a different sweep (spec hash {stored}, from {source}); this spec ({spec.source}) "
                f"hashes to {spec.spec_hash}. Results are never mixed: use another -o PATH, or --force to "
                f"start again")
        if int(get_attr(f, "n_cells")) != spec.n_cells or "cells/done" not in f:
            raise SweepMismatchError(f"{path}: inconsistent sweep file (cell count or /cells/done)")
        stored_fields = sorted(f["results"]) if "results" in f else []
        # a field added after the file was written (Field.since) may be missing: resuming creates it (fill)
        later = {fld.name for fld in spec.fields if fld.since}
        if not (set(stored_fields) <= {fld.name for fld in spec.fields}
                and {fld.name for fld in spec.fields} - set(stored_fields) <= later):
            raise SweepMismatchError(
                f"{path}: same spec, but written by copwalk {get_attr(f, 'copwalk_version')} with other "
                f"datasets ({', '.join(stored_fields)}); results are never mixed: use another -o PATH, or --force")
        return f["cells/done"][()].astype(bool)


class SweepWriter:
    """The sink of :func:`copwalk.sweep.run_sweep` for an HDF5 file (create, or resume the same spec).

    ``pending()`` lists the cells whose ``done`` flag is 0; ``begin()`` creates the file if needed and
    opens it for writing; ``write(chunk)`` stores a chunk's cells (data, flush, done flags, flush).
    Use as a context manager, or call ``close()``.
    """

    def __init__(self, path: str | os.PathLike, spec: SweepSpec, require_existing: bool = False,
                 fsync: bool = True):
        self.path = Path(path)
        self.spec = spec
        self.fsync = fsync
        self._f: h5py.File | None = None
        if self.path.exists():
            self._done = check_sweep_file(self.path, spec)
            self.fresh = False
        elif require_existing:
            raise ResultFileError(f"{self.path}: no such file, nothing to resume")
        else:
            self._done = np.zeros(spec.n_cells, dtype=bool)
            self.fresh = True

    def pending(self) -> np.ndarray:
        return np.flatnonzero(~self._done)

    @property
    def n_done(self) -> int:
        return int(self._done.sum())

    def begin(self) -> None:
        if self._f is not None:
            return
        if not self.path.exists():
            _create(self.path, self.spec)
        self._f = _open(self.path, "r+")
        results = self._f["results"]
        for fld in self.spec.fields:  # added since the file was written (check_sweep_file): not computed
            if fld.name not in results:
                _dataset(results, fld.name, empty_values([fld], self.spec.n_cells, self.spec.step_width)[fld.name],
                         fld.units, fld.description)
        # the file may have been resumed by someone else in between: trust what is on disk
        self._done = self._f["cells/done"][()].astype(bool)

    def write(self, chunk: ChunkResult) -> None:
        if self._f is None:
            self.begin()
        f = self._f
        idx = np.asarray(chunk.indices, dtype=np.int64)
        if idx.size == 0:
            return
        order = np.argsort(idx, kind="stable")
        idx = idx[order]
        contiguous = bool(idx[-1] - idx[0] == idx.size - 1)
        sel = slice(int(idx[0]), int(idx[-1]) + 1) if contiguous else idx

        def put(ds, values):
            ds[sel] = np.asarray(values)[order]

        results = f["results"]
        for name, arr in chunk.values.items():
            put(results[name], arr)
        cells = f["cells"]
        put(cells["status"], chunk.status)
        put(cells["config_hash"], np.array([h.encode("ascii") for h in chunk.hashes], dtype=HASH_DTYPE))
        put(cells["message"], np.array([m.encode("utf-8") for m in chunk.messages], dtype=MESSAGE_DTYPE))
        try:
            self._sync()  # the data reaches the disk before any of its done flags
            cells["done"][sel] = np.ones(idx.size, dtype=np.uint8)
            self._sync()
        except OSError as exc:  # the data written so far is not flagged done: the cells are recomputed
            from copwalk.storage.safety import cause

            raise WriteFailure(f"{self.path}: cannot write: {cause(exc)}; the cells already done are kept, "
                               "run the same command again to resume") from None
        self._done[idx] = True

    def _sync(self) -> None:
        """Flush HDF5's buffers to the OS and, unless ``fsync=False``, the OS's to the disk (a power
        cut then loses at most the chunk being written; benchmarks/bench_fsync.py measures the cost)."""
        self._f.flush()
        if self.fsync:
            os.fsync(self._f.id.get_vfd_handle())

    def close(self) -> None:
        if self._f is not None:
            self._f.close()
            self._f = None

    def result(self) -> SweepResult:
        self.close()
        return read_sweep(self.path)

    def __enter__(self):
        return self

    def __exit__(self, *exc):
        self.close()


def _text(v) -> str:
    return v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)


def _json_attr(f, name: str, path):
    try:
        return json.loads(get_attr(f, name))
    except (json.JSONDecodeError, TypeError):
        raise ResultFileError(f"{path}: damaged sweep file: attribute '{name}' is not valid JSON") from None


def read_sweep(path: str | os.PathLike) -> SweepResult:
    """Read a sweep file back as a :class:`copwalk.sweep.SweepResult` (also a partial one)."""
    path = Path(path)
    if not path.exists():
        raise ResultFileError(f"{path}: no such file")
    with _open(path, "r") as f:
        if str(f.attrs.get("format", "")) != KIND:
            raise ResultFileError(f"{path}: not a copwalk sweep file")
        analysis = str(get_attr(f, "analysis"))
        labels = _json_attr(f, "labels", path)
        if not isinstance(labels, list) or not all(isinstance(x, str) for x in labels):
            raise ResultFileError(f"{path}: attribute 'labels' is not a JSON list of names")
        labels = tuple(labels)
        if analysis not in CELLS:
            raise ResultFileError(f"{path}: unknown analysis {analysis!r} (written by copwalk "
                                  f"{get_attr(f, 'copwalk_version')}?)")
        axes = []
        for j in range(int(f["axes"].attrs["count"])):
            g = f["axes"][f"{j:02d}"]
            axes.append(Axis(tuple(_json_attr(g, "keys", path)), tuple(_json_attr(g, "values", path))))
        cells = f["cells"]
        done = cells["done"][()].astype(bool)
        # the datasets the file has, in the current schema's order first (a file of another version reads too)
        known = [fld.name for fld in CELLS[analysis].fields]
        names = sorted(f["results"], key=lambda name: (known.index(name) if name in known else len(known), name))
        fields: list[Field] = []
        data = {}
        for name in names:
            ds = f["results"][name]
            fields.append(Field(name, "f8" if ds.dtype.kind == "f" else "i8", _text(ds.attrs.get("units", "")),
                                _text(ds.attrs.get("description", "")), per_step=ds.ndim == 2))
            data[name] = ds
        n = int(get_attr(f, "n_cells"))
        for name, ds in [*((f"cells/{k}", cells[k]) for k in ("status", "done", "config_hash", "message",
                                                              "coords") if k in cells),
                         *((f"results/{k}", ds) for k, ds in data.items())]:
            if ds.shape[:1] != (n,):
                raise ResultFileError(f"{path}: dataset '{name}' has shape {ds.shape}, expected {n} cells")
        raw = cells["status"][()]
        bad = (raw < PENDING) | (raw >= len(labels))
        if bad.any():
            i = int(np.flatnonzero(bad)[0])
            raise ResultFileError(f"{path}: damaged sweep file: cells/status[{i}] = {int(raw[i])} is not a code "
                                  f"of its {len(labels)} labels (-1 to {len(labels) - 1})")
        # a cell whose done flag is 0 may hold part of a chunk killed before its flags: not a result
        status = raw.astype(np.int8)
        status[~done] = PENDING
        data = {name: ds[()] for name, ds in data.items()}
        for fld in fields:
            data[fld.name][~done] = fld.fill
        hashes = np.array([_text(h) for h in cells["config_hash"][()]], dtype=object)
        messages = np.array([_text(m) for m in cells["message"][()]], dtype=object)
        hashes[~done] = ""
        messages[~done] = ""
        return SweepResult(
            name=str(get_attr(f, "name")), analysis=analysis, combine=str(get_attr(f, "combine")),
            axes=tuple(axes), shape=tuple(_json_attr(f, "shape", path)), labels=labels, status=status,
            done=done, config_hash=hashes, message=messages,
            coords=cells["coords"][()], data=data, fields=tuple(fields), spec_yaml=str(get_attr(f, "spec")),
            spec_hash=str(get_attr(f, "spec_hash")), config_yaml=str(get_attr(f, "config")), source=str(path),
        )
