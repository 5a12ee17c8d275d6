"""copwalk: batch stability study of planar biped walking under CoP control or monitoring."""

from importlib.metadata import PackageNotFoundError, version as _version

try:
    __version__ = _version("copwalk")
except PackageNotFoundError:  # running from a source tree that is not installed
    __version__ = "0.1.0"

__all__ = ["__version__", "load_config", "open_result", "read_result"]


def __getattr__(name):
    # Lazy re-export: `import copwalk` stays cheap (no numpy, no yaml).
    if name == "load_config":
        from copwalk.config import load_config

        return load_config
    if name == "open_result":  # the xarray view of a result file (copwalk.storage.labels)
        from copwalk.storage.labels import open_result

        return open_result
    if name == "read_result":  # the result object of a file (PoincareResult, Simulation, SweepResult)
        from copwalk.storage import read_result

        return read_result
    raise AttributeError(f"module 'copwalk' has no attribute {name!r}")
