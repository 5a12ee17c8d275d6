"""Output paths checked before any work, files written whole or not at all, and power-cut safety.

Every result file goes through :func:`write_bytes`: the complete file image is written to a temporary
``.<name>.<pid>.<random>.part`` beside the target, fsynced, renamed into place and the folder fsynced.
Any failure (ENOSPC, EFBIG, EACCES, ...) removes the temporary file and raises one
:class:`~copwalk.errors.WriteFailure` line naming the path and the cause; the target is untouched.
docs/reliability.md lists the promises and their tests.
"""

from __future__ import annotations

import contextlib
import errno
import os
import tempfile
from pathlib import Path

from copwalk.errors import OutputRefused, WriteFailure

PART_SUFFIX = ".part"
SPACE_MARGIN = 1 << 20  # bytes kept free beyond a file's size (the file system's own metadata)


def human_bytes(n: float) -> str:
    """'12.3 MB' (powers of 1000, as df -H)."""
    for unit in ("B", "kB", "MB", "GB", "TB", "PB"):
        if abs(n) < 1000 or unit == "PB":
            return f"{n:.0f} {unit}" if unit == "B" else f"{n:.3g} {unit}"
        n /= 1000.0
    return f"{n:.3g} PB"  # pragma: no cover


def cause(exc: OSError) -> str:
    """The cause of an OS error in words: 'no space left on device (ENOSPC)'."""
    code = getattr(exc, "errno", None)
    if code is None:
        return " ".join(str(exc).split())
    name = errno.errorcode.get(code, str(code))
    return f"{os.strerror(code).lower()} ({name})"


def _first_existing(path: Path) -> Path:
    p = path
    while not os.path.lexists(p) and p != p.parent:
        p = p.parent
    return p


def check_output_path(path: str | os.PathLike) -> None:
    """Refuse, before any work, an output ``path`` that cannot be a file: under a regular file, a
    folder itself, or in a folder this process cannot write (one line naming the path)."""
    path = Path(path)
    if path.is_dir():
        raise OutputRefused(f"{path}: is a folder; -o takes a file name")
    anchor = _first_existing(path.parent)
    if not anchor.is_dir():
        raise OutputRefused(f"{path}: cannot create it: {anchor} is a file, not a folder")
    if not os.access(anchor, os.W_OK | os.X_OK):
        raise WriteFailure(f"{path}: cannot write: permission denied in {anchor}")


def free_bytes(folder: str | os.PathLike) -> int:
    """Bytes an unprivileged process may still write in the file system of ``folder``."""
    st = os.statvfs(_first_existing(Path(folder)))
    return st.f_bavail * st.f_frsize


def check_free_space(path: str | os.PathLike, nbytes: int) -> None:
    """Refuse to start writing ``nbytes`` at ``path`` if its file system has less free space."""
    path = Path(path)
    free = free_bytes(path.parent)
    if nbytes + SPACE_MARGIN > free:
        raise WriteFailure(f"{path}: not enough free space: the file needs {human_bytes(nbytes)}, "
                           f"{human_bytes(free)} free in {_first_existing(path.parent)}")


def fsync_dir(folder: str | os.PathLike) -> None:
    """Make a rename in ``folder`` durable (a power cut after it keeps the new name)."""
    with contextlib.suppress(OSError):  # some file systems cannot open or fsync a folder
        fd = os.open(folder, os.O_RDONLY | getattr(os, "O_DIRECTORY", 0))
        try:
            os.fsync(fd)
        finally:
            os.close(fd)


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


def write_bytes(path: str | os.PathLike, data: bytes | memoryview, *, exclusive: bool = False) -> None:
    """Write the whole file ``data`` at ``path``: free space checked, temporary file, fsync, rename,
    folder fsync. ``exclusive``: never replace a file that appeared at ``path`` (FileExistsError).
    Any OS failure: the temporary file is removed and one WriteFailure line names path and cause."""
    path = Path(path)
    check_output_path(path)
    try:
        path.parent.mkdir(parents=True, exist_ok=True)
        check_free_space(path, len(data))
        remove_stale_parts(path)
        fd, tmp = tempfile.mkstemp(prefix=f".{path.name}.{os.getpid()}.", suffix=PART_SUFFIX, dir=path.parent)
    except OSError as exc:
        raise WriteFailure(f"{path}: cannot write: {cause(exc)}") from None
    try:
        try:
            view = memoryview(data)
            while view.nbytes:
                view = view[os.write(fd, view):]
            os.fsync(fd)
        finally:
            os.close(fd)
        _publish(tmp, path, exclusive)
        fsync_dir(path.parent)
    except FileExistsError:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise
    except OSError as exc:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise WriteFailure(f"{path}: cannot write: {cause(exc)}; nothing was written") from None
    except BaseException:
        with contextlib.suppress(FileNotFoundError):
            os.unlink(tmp)
        raise


def check_overwrite(path: str | os.PathLike, kind: str, config_hash: str, force: bool = False) -> None:
    """Refuse (exit 2, the file unchanged) to replace an existing ``path`` unless it is a copwalk
    ``kind`` result of the same config hash (a rerun) or ``force`` is given."""
    path = Path(path)
    if force or not os.path.lexists(path):
        return
    fmt, stored = _identity(path)
    if fmt == f"copwalk-{kind}" and stored == config_hash:
        return
    what = (f"a {fmt} file" if fmt.startswith("copwalk-") and fmt != f"copwalk-{kind}"
            else f"a {kind} result of another config (hash {stored[:8]})" if fmt == f"copwalk-{kind}"
            else "not a copwalk result")
    raise OutputRefused(f"{path}: exists and is {what}; refusing to overwrite it (use --force, or another -o PATH)")


def _identity(path: Path) -> tuple[str, str]:
    """(format, config_hash) root attributes of an HDF5 file, ('', '') if it is not one."""
    import h5py

    try:
        with h5py.File(path, "r") as f:
            get = lambda k: f.attrs.get(k, b"")  # noqa: E731
            fmt, h = get("format"), get("config_hash")
    except (OSError, ValueError):
        return "", ""
    text = lambda v: v.decode("utf-8", "replace") if isinstance(v, bytes) else str(v)  # noqa: E731
    return text(fmt), text(h)


def write_text(path: str | os.PathLike, text: str, force: bool = False) -> None:
    """Write a text output (a YAML config) whole: an existing file is replaced only by the same text
    (a rerun) or with ``force``; anything else is refused (exit 2, the file unchanged)."""
    path = Path(path)
    check_output_path(path)
    data = text.encode("utf-8")
    if path.exists() and not force:
        try:
            same = path.read_bytes() == data
        except OSError:
            same = False
        if not same:
            raise OutputRefused(f"{path}: exists with other contents; refusing to overwrite it "
                                "(use --force, or another -o PATH)")
    write_bytes(path, data)
