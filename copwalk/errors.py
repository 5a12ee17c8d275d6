"""Exceptions that cross layers; a light module so the CLI can catch them without heavy imports."""


class ConfigError(Exception):
    """A configuration problem; ``str`` is one line ``<source>: <dotted.key>: <problem>``."""

    def __init__(self, source: str, key: str, problem: str):
        super().__init__(source, key, problem)
        self.source = source
        self.key = key
        self.problem = problem

    def __str__(self) -> str:
        parts = [self.source, self.key, self.problem] if self.key else [self.source, self.problem]
        return ": ".join(" ".join(str(p).split()) for p in parts)


class ResultFileError(ValueError):
    """A result file is missing, of the wrong kind, lacks a dataset, or cannot be written; str says which."""

    exit_code = 1


class OutputRefused(ResultFileError):
    """An output that would be wrong to write: under a file, a folder, or an existing result not ours
    to replace (exit code 2, nothing written)."""

    exit_code = 2


class WriteFailure(ResultFileError):
    """The environment refused a write: no space, file-size limit, permission (exit code 1); nothing
    is left behind."""

    exit_code = 1


class LimitError(ValueError):
    """A request above a documented limit (cells, memory, disk); str gives the estimate and the option
    that raises the limit (exit code 2)."""

    exit_code = 2
