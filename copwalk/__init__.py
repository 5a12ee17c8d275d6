"""copwalk: batch stability study of planar biped walking under CoP control or monitoring."""

# The one place the version is written: pyproject.toml reads it (`[tool.setuptools.dynamic]`), and
# `copwalk --version`, every result file's `copwalk_version` and the paper's index page take it from
# here. Not from importlib.metadata: an editable install keeps the metadata of the version it was
# installed at, and a checkout on PYTHONPATH has none. CHANGELOG.md says how to release.
__version__ = "0.2.0"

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
